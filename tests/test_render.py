"""Rendering: golden input, only the commands a scene needs, and the input runs with lmp."""

import os
import subprocess
from pathlib import Path

import pytest

from helpers import BASE, EXAMPLES, lmp_executable, modified
from lammps_susp import scene_from_dict
from lammps_susp.plan import prepare
from lammps_susp.render import render_input

GOLDEN = Path(__file__).parent / "golden"


def _body(text: str) -> str:
    """The input without its first line (it names the scene file's path)."""
    return text.split("\n", 1)[1]


def _two_bodies():
    data = modified("run.end_time", 0.01)
    data["domain"].update(lx=0.008, ly=0.008)
    data["bodies"] = [
        {"shape": "sphere", "radius": 0.0012, "center": [0.0003, 0.004, 0.005]},
        {
            "shape": "spheroid",
            "a": 0.0015,
            "b": 0.001,
            "center": [0.0045, 0.004, 0.005],
            "theta": 1.0,
            "phi": 0.3,
            "density": 2000.0,
        },
    ]
    data["contact"] = {"walls": True}
    return scene_from_dict(data, source="two-bodies")


SCENES = {
    "couette-startup": lambda: EXAMPLES / "couette-startup.toml",
    "poiseuille-startup": lambda: EXAMPLES / "poiseuille-startup.toml",
    "two-bodies": _two_bodies,
}


@pytest.mark.parametrize("name", sorted(SCENES))
def test_golden_input(name):
    text = _body(render_input(prepare(SCENES[name]())))
    golden = GOLDEN / f"{name}.lmp"
    if os.environ.get("UPDATE_GOLDEN") == "1":
        golden.write_text(text)
    assert text == golden.read_text(), f"rendered input differs from {golden}"


def test_single_phase_input_has_only_what_it_needs():
    text = render_input(prepare(scene_from_dict(BASE)))
    for absent in ("molecule", "rigid", "repulsion", "atom_style      bond", "gravity", "hybrid"):
        assert absent not in text
    assert "velocity        wall_top set 0.01 0.0 0.0 units box" in text
    assert "fix             wall_motion wall nve/noforce" in text


def test_walls_at_rest_get_no_motion_fix_and_body_force_is_passed_twice():
    data = modified("walls.speed", 0.0)
    data["body_force"] = {"acceleration": [0.08, 0.0, 0.0]}
    text = render_input(prepare(scene_from_dict(data)))
    assert "nve/noforce" not in text and "velocity        wall" not in text
    assert "gravity 0.08 0.0 0.0" in text  # the Adami term of the pair style
    assert "fix             body_force fluid gravity 0.08 vector 1.0 0.0 0.0" in text


def test_input_without_run_section():
    plan = prepare(scene_from_dict(BASE))
    full, head = render_input(plan), render_input(plan, include_run=False)
    assert (
        full.startswith(head)
        and "\nrun " not in head
        and full.rstrip().endswith(
            f'if              "${{driver}} == no" then "run {plan.numerics.n_steps}"'
        )
    )


def test_rendered_input_runs_unchanged_with_lmp(tmp_path, clean_env):
    data = modified("run.end_time", 0.01)
    (tmp_path / "in.lmp").write_text(render_input(prepare(scene_from_dict(data))))
    proc = subprocess.run(
        [lmp_executable(), "-in", "in.lmp", "-nocite"],
        cwd=tmp_path,
        env=clean_env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    assert (tmp_path / "particles.lammpstrj").stat().st_size > 0
    assert (tmp_path / "profile.lammps").stat().st_size > 0


def test_one_moving_wall_alone_is_moved():
    data = modified("walls.speed", ...)
    data["walls"] = {"top": [0.01, 0.0, 0.0], "bottom": [0.0, 0.0, 0.0]}
    text = render_input(prepare(scene_from_dict(data)))
    assert "fix             wall_motion wall_top nve/noforce" in text
    assert "velocity        wall_bottom" not in text
    # a resumed run takes the walls' velocity from the restart file
    resumed = render_input(prepare(scene_from_dict(data)), resume=True)
    assert "velocity        wall_top" not in resumed and "wall_top nve/noforce" in resumed


def test_the_transport_velocity_only_where_the_scene_asks_for_it():
    """[fluid] transport_pressure > 0: the pair style's keyword transport and the fix that
    moves the fluid with the transport velocity; without it neither."""
    plain = render_input(prepare(scene_from_dict(modified("run.end_time", 0.01))))
    assert " transport " not in plain and "sph/adami/transport" not in plain
    text = render_input(prepare(scene_from_dict(modified("fluid.transport_pressure", 12.5))))
    pair = next(line for line in text.splitlines() if line.startswith("pair_style"))
    assert pair.endswith(" transport 12.5")
    assert "fix             transport fluid sph/adami/transport" in text
    # after the fluid's integrator: the fix adds to the positions fix nve has moved
    assert text.index("fix             integrate fluid nve") < text.index("sph/adami/transport")
