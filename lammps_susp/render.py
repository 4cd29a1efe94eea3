"""Render a plan into LAMMPS input with the Jinja templates in ``templates/``.

Python computes every number here; the templates only place them (``StrictUndefined``: a
missing value is an error, not an empty string). A scene gets only the blocks it needs.
"""

from __future__ import annotations

import math
from functools import lru_cache
from pathlib import Path

import jinja2

from . import __version__
from .plan import Plan

#: neighbour skin in lattice spacings
SKIN_FACTOR = 0.3
TYPES = {"fluid": 1, "wall": 2}


def templates_dir() -> Path:
    """Installed templates (inside the package), or the source tree's when run from it."""
    here = Path(__file__).resolve().parent
    for candidate in (here / "templates", here.parent / "templates"):
        if (candidate / "base.lmp.j2").exists():
            return candidate
    raise FileNotFoundError("lammps-susp templates not found: reinstall the package")


@lru_cache(maxsize=None)
def _environment() -> jinja2.Environment:
    return jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(templates_dir())),
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
        autoescape=False,
    )


def context(plan: Plan) -> dict:
    """Plain values for the templates."""
    scene, geo, num = plan.scene, plan.geometry, plan.numerics
    g = scene.body_force
    g_mag = math.hypot(*g)
    body_force = None
    if g_mag > 0.0:
        body_force = {"vector": list(g), "magnitude": g_mag,
                      "direction": [x / g_mag for x in g]}
    walls = [("wall_bottom", scene.walls.bottom), ("wall_top", scene.walls.top)]
    return {
        "version": __version__,
        "scene_name": scene.name,
        "source": scene.source,
        "atom_style": "atomic",
        "n_types": len(TYPES),
        "types": TYPES,
        "spacing": geo.spacing,
        "box": [list(b) for b in geo.box],
        "height": geo.height,
        "mass_by_type": [{"type": t, "mass": num.mass} for t in TYPES.values()],
        "rho0": num.rest_density,
        "sound_speed": num.sound_speed,
        "viscosity": num.viscosity,
        "support": geo.support,
        "background_pressure": num.background_pressure,
        "body_force": body_force,
        "skin": SKIN_FACTOR * geo.spacing,
        "dt": num.dt,
        "moving_walls": [{"group": name, "velocity": list(v)} for name, v in walls
                         if any(x != 0.0 for x in v)],
        "output_every": num.output_every,
        "n_steps": num.n_steps,
    }


def render_input(plan: Plan, include_run: bool = True) -> str:
    """The LAMMPS input of a plan; without the final ``run`` when the caller drives the run."""
    template = _environment().get_template("channel.lmp.j2")
    text = template.render(context(plan))
    if not include_run:
        head, sep, _ = text.rpartition("# ---- run\n")
        if not sep:
            raise RuntimeError("template has no '# ---- run' section")
        text = head
    return text
