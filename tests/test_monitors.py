"""Stability monitors: a violation stops the run cleanly, with a restart file and a status."""

import json

from helpers import modified, run_cli
from lammps_susp import LammpsRunError, run, scene_from_dict
from lammps_susp.monitors import monitors
from lammps_susp.plan import prepare

import pytest


def fast_walls(tmp_path):
    """Walls at 0.01 m/s with c = 0.018 m/s: Mach 0.56, above the monitor's 0.5 (check only
    warns below Mach 1), reached as soon as the first fluid layer follows the walls."""
    data = modified("fluid.sound_speed", 0.018)
    data["run"].update(end_time=0.2, output_interval=0.01)
    return scene_from_dict(data)


def test_speed_monitor_stops_the_run_cleanly(tmp_path):
    out = tmp_path / "out"
    with pytest.raises(LammpsRunError, match="stopped by the speed monitor at step"):
        run(fast_walls(tmp_path), out, progress=False)
    s = json.loads((out / "summary.json").read_text())
    assert s["status"].startswith("stopped by the speed monitor at step")
    assert "largest fluid speed over the speed of sound = 0.5" in s["status"]
    assert "limit 0.5" in s["status"] and "restart.lammps" in s["status"]
    assert 0 < s["n_steps"] < s["n_steps_planned"]
    assert (out / "restart.lammps").stat().st_size > 0
    # the outputs up to the stop are kept
    profile = (out / "profile.csv").read_text().splitlines()
    assert len(profile) > 1
    assert any("Mach number" in w for w in s["warnings"])


def test_stopped_run_exits_1_with_one_line(tmp_path):
    path = tmp_path / "fast.toml"
    path.write_text(
        "[scene]\nname='fast'\n[domain]\nlx=0.004\nly=0.004\nheight=0.01\nresolution=20\n"
        "[fluid]\ndensity=1000.0\nviscosity=0.1\nsound_speed=0.018\n[walls]\nspeed=0.01\n"
        "[run]\nend_time=0.2\noutput_interval=0.01\n"
    )
    proc = run_cli("run", path, "-o", tmp_path / "out", "--no-progress")
    assert proc.returncode == 1
    lines = [line for line in proc.stderr.strip().splitlines() if "warning" not in line]
    assert len(lines) == 1 and "stopped by the speed monitor" in lines[0]


def test_monitors_of_a_scene():
    names = [m["name"] for m in monitors(prepare(scene_from_dict(modified("run.dt", 1e-4))))]
    assert names == ["non-finite values", "density deviation", "speed", "fluid in a solid"]
