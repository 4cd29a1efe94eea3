"""Checks before a run: the report, warnings for doubtful settings, refusal of unstable ones."""

import copy
import json
import subprocess

import pytest

from helpers import BASE, cli_command, modified, run_cli
from lammps_susp import SceneError, run, scene_from_dict
from lammps_susp.check import assess
from lammps_susp.plan import prepare


def test_report_of_the_builtin_scene():
    proc = run_cli("check", "--json")
    assert proc.returncode == 0, proc.stderr
    values = json.loads(proc.stdout)
    assert values["mach"] == pytest.approx(0.1)
    assert values["density_variation"] == pytest.approx(0.01)
    assert values["reynolds"] == pytest.approx(1.0)
    assert values["dt_limited_by"].startswith("viscous")
    assert values["refusals"] == [] and values["warnings"] == []
    text = run_cli("check").stdout
    for word in ("time step", "Mach number", "Reynolds number", "density variation", "run time"):
        assert word in text
    assert values["viscous_central_part"] == 0.0
    assert "the Morris term (bulk viscosity -mu/3)" in text


def test_report_names_the_viscous_blend_and_its_bulk_viscosity(tmp_path):
    data = modified("fluid.bulk_viscosity_ratio", 1.0 / 3.0)
    rep = assess(prepare(scene_from_dict(data)))
    assert rep.values["viscous_central_part"] == pytest.approx(1.0 / 3.0)
    # mu = 0.1 Pa s: zeta = mu/3
    assert "0.667 Morris + 0.333 central (bulk viscosity 0.03333 Pa s)" in rep.format()


def test_supersonic_settings_are_refused_before_the_run(tmp_path):
    data = modified("fluid.sound_speed", 0.005)  # walls at 0.01 m/s: Mach 2
    path = tmp_path / "fast.toml"
    path.write_text(
        "[scene]\nname='fast'\n[domain]\nlx=0.004\nly=0.004\nheight=0.01\nresolution=20\n"
        "[fluid]\ndensity=1000.0\nviscosity=0.1\nsound_speed=0.005\n[walls]\nspeed=0.01\n"
        "[run]\nend_time=0.01\n"
    )
    proc = run_cli("check", path)
    assert proc.returncode == 2 and "refused: Mach number 2 >= 1" in proc.stdout
    proc = run_cli("run", path, "-o", tmp_path / "out")
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1
    assert "Mach number 2 >= 1" in proc.stderr and not (tmp_path / "out").exists()
    with pytest.raises(SceneError, match="supersonic"):
        run(scene_from_dict(data), tmp_path / "api", progress=False)


def test_doubtful_settings_are_warned_about():
    data = modified("fluid.sound_speed", 0.025)  # Mach 0.4
    warnings = assess(prepare(scene_from_dict(data))).warnings
    assert any("Mach number 0.4 > 0.3" in w for w in warnings)
    assert any("density variation 16 % > 3 %" in w for w in warnings)

    data = copy.deepcopy(BASE)
    data["walls"] = {}
    data["body_force"] = {"acceleration": [0.0, 0.0, -9.81]}
    data["fluid"].update(sound_speed=1.0, background_pressure=10.0)
    data["run"]["dt"] = 1e-4
    warnings = assess(prepare(scene_from_dict(data))).warnings
    assert any("below the hydrostatic head" in w for w in warnings)


def test_thin_bodies_are_warned_about_and_contact_limits_the_time_step():
    data = copy.deepcopy(BASE)
    data["domain"].update(lx=0.008, ly=0.008)
    data["bodies"] = [
        {"shape": "spheroid", "a": 0.0015, "b": 0.0006, "center": [0.002, 0.004, 0.005]},
        {"shape": "sphere", "radius": 0.0015, "center": [0.006, 0.004, 0.005]},
    ]
    plan = prepare(scene_from_dict(data))
    report = assess(plan)
    assert any("body 1 (spheroid) is 2.4 particles across" in w for w in report.warnings)
    assert not any("body 2 (sphere) is" in w and "particles across" in w for w in report.warnings)
    assert "contact (0.2 sqrt(M/k))" in plan.numerics.dt_limits


def test_a_reader_that_stops_early_gets_no_traceback():
    """lammps-susp check | head: the pipe closes before the report is written; the command
    stops with status 1 and nothing on stderr (it printed a BrokenPipeError traceback)."""
    proc = subprocess.Popen(
        cli_command() + ["check"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    proc.stdout.close()  # long before the child has imported lammps_susp
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 1, err
    assert err == ""


def test_the_transport_velocitys_shift_number_is_reported_and_a_large_one_warned_about():
    """The shift number p_b dt^2/(rho0 h^2), h = 1.7 dx: at the default p_b = 8 rho0 c^2
    and the acoustic step 0.8 x 0.25 h/c it is 8 x 0.2^2 = 0.32 before dt is rounded down to
    whole output intervals; four times p_b is above the largest measured stable."""
    import tomllib

    from helpers import EXAMPLES
    from lammps_susp import numerics

    data = tomllib.loads((EXAMPLES / "jeffery-accuracy-oblate.toml").read_text())
    plan = prepare(scene_from_dict(data))
    num = plan.numerics
    assert num.dt_limited_by.startswith("acoustic")
    h = 1.7 * plan.geometry.spacing
    expected = 8.0 * num.sound_speed**2 * num.dt**2 / h**2
    report = assess(plan)
    assert report.values["transport_shift"] == pytest.approx(expected, rel=1e-12)
    assert 0.9 * 0.32 < expected <= 0.32
    assert "shift number" in dict(report.rows)["transport pressure"]
    assert not any("shift number" in w for w in report.warnings)

    data["fluid"]["transport_pressure"] = 4 * 8.0 * 1000.0 * 0.075**2
    report = assess(prepare(scene_from_dict(data)))
    assert report.values["transport_shift"] == pytest.approx(4 * expected, rel=1e-12)
    assert 4 * expected > numerics.TRANSPORT_SHIFT_STABLE
    assert any(
        f"shift number p_b dt^2/(rho0 h^2) = {4 * expected:.2g} is above" in w
        for w in report.warnings
    )

    single_phase = assess(prepare(scene_from_dict(copy.deepcopy(BASE))))
    assert single_phase.values["transport_shift"] == 0.0
    assert "no transport velocity" in dict(single_phase.rows)["transport pressure"]
