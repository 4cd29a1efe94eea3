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
from .monitors import SOLID_FRACTION_LIMIT, overlap_distance
from .plan import Plan
from .quoting import comment_text

TYPES = {"fluid": 1, "wall": 2}
FIRST_BODY_TYPE = 3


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


def body_types(plan: Plan) -> list[int]:
    """Atom type of each body: one type per distinct body particle mass, from 3."""
    types: dict[float, int] = {}
    for mass in plan.numerics.body_mass:
        types.setdefault(mass, FIRST_BODY_TYPE + len(types))
    return [types[m] for m in plan.numerics.body_mass]


def _sph_args(plan: Plan, solid_types: list[int]) -> str:
    num, geo = plan.numerics, plan.geometry
    args = (
        f"fluid {TYPES['fluid']} solid {' '.join(map(str, solid_types))} "
        f"rho0 {num.rest_density!r} c {num.sound_speed!r} mu {num.pair_viscosity!r} "
        f"cutoff {geo.support!r} p0 {num.background_pressure!r}"
    )
    if any(plan.scene.body_force):
        args += " gravity " + " ".join(repr(x) for x in plan.scene.body_force)
    if num.transport_pressure > 0.0:
        # the background pressure of the transport velocity (fix sph/adami/transport)
        args += f" transport {num.transport_pressure!r}"
    if num.viscous_central_part > 0.0:
        # a bulk viscosity other than the Morris term's: beta of its central form
        args += f" viscous mixed {num.viscous_central_part!r}"
    if geo.bodies:
        # torque consistent with the symmetric stress: without it a sphere in shear turns
        # about 1.5x too fast (docs/styles/pair_sph_adami.rst)
        args += " rigid yes"
    return args


def _bodies(plan: Plan, types: list[int]) -> list[dict]:
    out, first = [], 1
    for bg, t in zip(plan.geometry.bodies, types):
        n = bg.n_particles
        images: list[dict] = []  # runs of consecutive atom IDs with the same non-zero image
        for k, img in enumerate(bg.images):
            if not img.any():
                continue
            image = [int(v) for v in img]
            if images and images[-1]["image"] == image and images[-1]["last"] == first + k - 1:
                images[-1]["last"] = first + k
            else:
                images.append({"first": first + k, "last": first + k, "image": image})
        out.append(
            {
                "index": bg.body.index,
                "shape": bg.body.shape,
                "n": n,
                "type": t,
                "velocity": list(bg.body.velocity) if any(bg.body.velocity) else None,
                "first_id": first,
                "last_id": first + n - 1,
                "positions": bg.positions.tolist(),
                "images": images,
                "overlap_cutoff": bg.overlap_cutoff,
            }
        )
        first += n
    return out


def _contact(plan: Plan, types: list[int]) -> dict | None:
    c = plan.numerics.contact
    if c is None:
        return None
    lo, hi = min(types), max(types)
    span = f"{lo}*{hi}" if hi > lo else f"{lo}"
    pairs = [{"types": f"{span} {span}"}]
    if c.walls:
        pairs.append({"types": f"{TYPES['wall']} {span}"})
    return {"f0": c.f0, "tau": c.tau, "d0": c.d0, "cutoff": c.cutoff, "pairs": pairs}


def context(plan: Plan, kokkos: bool = False) -> dict:
    """Plain values for the templates; ``kokkos``: for a KOKKOS build, with the outputs that
    keep the atoms' data on the device between outputs."""
    scene, geo, num = plan.scene, plan.geometry, plan.numerics
    g = scene.body_force
    g_mag = math.hypot(*g)
    body_force = None
    if g_mag > 0.0:
        body_force = {"magnitude": g_mag, "direction": [x / g_mag for x in g]}
    walls = [("wall_bottom", scene.walls.bottom), ("wall_top", scene.walls.top)]
    moving = [{"group": name, "velocity": list(v)} for name, v in walls if any(x != 0.0 for x in v)]
    btypes = body_types(plan)
    distinct = sorted(set(btypes))
    masses = [{"type": t, "mass": num.mass} for t in TYPES.values()]
    masses += [{"type": t, "mass": m} for t, m in sorted(dict(zip(btypes, num.body_mass)).items())]
    ramps = []
    if scene.initial_velocity == "couette":
        for k, name in ((0, "vx"), (1, "vy")):
            if scene.walls.bottom[k] != 0.0 or scene.walls.top[k] != 0.0:
                ramps.append(
                    {"component": name, "bottom": scene.walls.bottom[k], "top": scene.walls.top[k]}
                )
    return {
        "version": __version__,
        "scene_name": scene.name,  # letters, digits and -_. (scene.NAME_PATTERN)
        "source": comment_text(scene.source),  # the header comment stays one line
        "atom_style": "bond" if geo.bodies else "atomic",
        "n_types": len(TYPES) + len(distinct),
        "types": TYPES,
        "body_types": distinct,
        "spacing": geo.spacing,
        "box": [list(b) for b in geo.box],
        "height": geo.height,
        "mass_by_type": masses,
        "sph_args": _sph_args(plan, [TYPES["wall"]] + distinct),
        "rho0": num.rest_density,
        "sound_speed": num.sound_speed,
        "body_force": body_force,
        "mobile_group": "mobile" if geo.bodies else "fluid",
        "skin": num.skin,
        "comm_cutoff": num.comm_cutoff,
        "dt": num.dt,
        "transport": num.transport_pressure > 0.0,
        "initial_ramps": ramps,
        "moving_walls": moving,
        "moving_wall_group": "wall"
        if len(moving) == len(walls)
        else (moving[0]["group"] if moving else None),
        "bodies": _bodies(plan, btypes),
        "n_body_particles": sum(b.n_particles for b in geo.bodies),
        "contact": _contact(plan, btypes),
        "dump_extra": "mol " if geo.bodies else "",
        "thermo_extra": "v_monitor_overlap " if geo.bodies else "",
        "solid_fraction_limit": SOLID_FRACTION_LIMIT,
        "body_overlap": overlap_distance(plan) if geo.bodies else None,
        "output_every": num.output_every,
        "particles_every": num.particles_every,
        "n_steps": num.n_steps,
        "kokkos": kokkos,
        "fields": "c_sph_fields" if kokkos else "f_sph_fields",
    }


def render_input(
    plan: Plan, include_run: bool = True, resume: bool = False, kokkos: bool = False
) -> str:
    """The LAMMPS input of a plan; without the final ``run`` when the caller drives the run.

    ``resume``: the input that continues a run from the restart file named by the LAMMPS
    variable ``restart`` (``-var restart FILE``), appending to the output files.
    ``kokkos``: the input for a KOKKOS build (run with -k on -sf kk): the per-atom fields by
    compute sph/adami/atom instead of fix pair, the wall forces by compute force/sum.
    """
    name = "suspension.lmp.j2" if plan.geometry.bodies else "channel.lmp.j2"
    template = _environment().get_template(name)
    return template.render(
        {
            **context(plan, kokkos),
            "resume": resume,
            "file_mode": "append" if resume else "file",
            "include_run": include_run,
        }
    )
