"""Error against resolution and run time: the study command and its order of convergence."""

import json

import numpy as np
import pandas as pd
import pytest

from helpers import run_cli, synthetic_run
from lammps_susp.study import COLUMNS, StudyRow, convergence_order, measure

SCENE = """[scene]
name = "couette-study"
[domain]
lx = 0.008
ly = 0.008
height = 0.01
resolution = 20
[fluid]
density = 1000.0
viscosity = 0.1
sound_speed = 0.1
background_pressure = 0.5
[walls]
speed = 0.01
[run]
end_time = 0.1
output_interval = 0.02
"""


def test_order_of_convergence_of_exact_data():
    r = np.array([10, 20, 40])
    assert convergence_order(r, 3.0 / r**2) == pytest.approx(2.0)
    assert convergence_order(r, [0.1, None, 0.025]) == pytest.approx(1.0)
    assert convergence_order([10], [0.1]) is None


def test_couette_study(tmp_path):
    path = tmp_path / "scene.toml"
    path.write_text(SCENE)
    out = tmp_path / "study"
    proc = run_cli("study", path, "--resolutions", "10,14,20", "-o", out, "--no-progress")
    assert proc.returncode == 0, proc.stderr
    df = pd.read_csv(out / "study.csv")
    assert list(df.columns) == COLUMNS
    assert list(df.resolution) == [10, 14, 20]
    assert np.all(np.diff(df.n_particles) > 0) and np.all(np.diff(df.n_steps) > 0)
    # the start-up profile error falls with resolution, at about second order
    errors = df.profile_max_error.to_numpy()
    assert np.all(np.diff(errors) < 0)
    result = json.loads((out / "study.json").read_text())
    assert 1.0 < result["convergence_order"] < 3.0
    assert "observed order of convergence" in proc.stdout
    for name in ("study_error_vs_time.png", "study_error_vs_resolution.png"):
        assert (out / name).stat().st_size > 0
    again = run_cli("study", path, "--resolutions", "10", "-o", out)
    assert again.returncode == 2 and "--overwrite" in again.stderr


def test_jeffery_columns_of_a_spheroid_run(tmp_path):
    out = synthetic_run(tmp_path / "run")
    s = json.loads((out / "summary.json").read_text())
    s.update(spacing=5e-4, n_particles={"total": 100}, dt=0.05, n_steps=1200, wall_time_s=3.0)
    (out / "summary.json").write_text(json.dumps(s))
    row = measure(out)
    assert list(row) == COLUMNS == list(StudyRow.__annotations__)
    assert row["resolution"] == 20 and row["profile_max_error"] is None
    assert abs(row["period_rel_error"]) < 1e-3 and row["period_analytic"] > 0


def test_a_spheroid_study_reports_the_error_against_the_sampled_shape():
    # format_result prints the sampled errors and their order beside the order of the error
    # against the shape's own eq. 28 (a synthetic result: the order of 0.04, 0.01 is 2)
    from lammps_susp.study import format_result

    cases = []
    for res, error, sampled in ((20, 0.05, 0.04), (40, 0.02, 0.01)):
        row = dict.fromkeys(COLUMNS)
        row.update(resolution=res, n_particles=10 * res, n_steps=res, wall_time_s=1.0)
        row.update(period_rel_error=error, period_rel_error_sampled=sampled)
        cases.append(row)
    result = {
        "scene": "s",
        "error": "period_rel_error",
        "axis": "resolution",
        "convergence_order": convergence_order([20, 40], [0.05, 0.02]),
        "convergence_order_sampled": convergence_order([20, 40], [0.04, 0.01]),
        "cases": cases,
    }
    text = format_result(result)
    assert "observed order of convergence: 1.32" in text
    assert "against eq. 28 for the body as sampled: 0.04, 0.01; observed order 2.00" in text


def test_bad_resolutions_are_refused(tmp_path):
    path = tmp_path / "scene.toml"
    path.write_text(SCENE)
    for value, message in (
        ("10,x", "comma-separated whole numbers"),
        ("5", "resolution = 5: must be at least 7"),
    ):
        proc = run_cli("study", path, "--resolutions", value, "-o", tmp_path / "s")
        assert proc.returncode == 2 and message in proc.stderr, proc.stderr
    assert not (tmp_path / "s").exists()


def test_a_run_started_with_the_couette_profile_is_measured_against_it(tmp_path):
    """The steady profile is the reference at every time: from t = 0.02 s on the start-up
    series from rest would be 0.4 U off at the first output (tests/test_analysis.py)."""
    from lammps_susp import analysis

    path = tmp_path / "scene.toml"
    path.write_text(SCENE.replace("[walls]", 'initial_velocity = "couette"\n[walls]'))
    out = tmp_path / "study"
    proc = run_cli("study", path, "--resolutions", "10", "-o", out, "--no-progress")
    assert proc.returncode == 0, proc.stderr
    error = pd.read_csv(out / "study.csv").profile_max_error.iloc[0]
    assert 0.0 < error < 0.01
    df = analysis.profile_vs_theory(out / "res_10")
    assert df.attrs["reference"] == "exact steady Couette"
    first = df[np.isclose(df.time, 0.02)]
    np.testing.assert_allclose(first.vx_exact, -0.01 + 0.02 * first.z / 0.01, rtol=1e-12)
    assert np.abs(first.error).max() < 0.01 * 0.01


SPHEROID = """[scene]
name = "spheroid-box"
[domain]
lx = 0.020
ly = 0.016
height = 0.015
resolution = 30
[fluid]
density = 1000.0
viscosity = 0.0267
initial_velocity = "couette"
[walls]
speed = 0.015
[run]
end_time = 1.0
[[bodies]]
shape = "spheroid"
a = 0.00225
b = 0.0015
center = [0.010, 0.008, 0.0075]
theta = 1.5707963267948966
phi = -0.4
"""


def test_box_scale_keeps_the_body_the_lattice_and_the_shear_rate(tmp_path):
    """at_box_scale: lengths of the same parity in lattice spacings (40 x 32 x 30 -> 50 x 40
    x 38 at 1.25), the body at the box's centre on the same lattice sites (180 particles),
    the walls' speed with the height (shear rate 2 1/s), the sound speed and background
    pressure the base scene's (not re-derived from the faster walls)."""
    from lammps_susp import scene_from_dict
    from lammps_susp.plan import prepare
    from lammps_susp.scene import load_scene
    from lammps_susp.study import at_box_scale

    path = tmp_path / "scene.toml"
    path.write_text(SPHEROID)
    base = load_scene(path)
    plan0 = prepare(base)
    scaled = at_box_scale(base, 1.25)
    plan1 = prepare(scaled)
    dx = base.domain.spacing
    assert [round(x / dx) for x in (scaled.domain.lx, scaled.domain.ly, scaled.domain.height)] == [
        50,
        40,
        38,
    ]
    assert scaled.domain.spacing == pytest.approx(dx, rel=1e-12)
    assert 2 * scaled.walls.top[0] / scaled.domain.height == pytest.approx(2.0, rel=1e-12)
    assert plan1.numerics.sound_speed == plan0.numerics.sound_speed
    assert plan1.numerics.background_pressure == plan0.numerics.background_pressure
    b0, b1 = plan0.geometry.bodies[0], plan1.geometry.bodies[0]
    assert b1.n_particles == b0.n_particles == 180
    centre = np.array([scaled.domain.lx / 2, scaled.domain.ly / 2, scaled.domain.height / 2])
    np.testing.assert_allclose(
        b1.center_of_mass - centre, b0.center_of_mass - np.array([0.010, 0.008, 0.0075]), atol=1e-12
    )
    assert scene_from_dict(scaled.data).name == "spheroid-box-box1.25"


def test_unbounded_box_extrapolation_of_exact_data():
    """e(s) = e_inf + C s^-3 recovered from exact data (standard error 0), and the p = 2 fit
    for comparison; two points give no standard error, one no fit."""
    from lammps_susp.study import extrapolate_to_unbounded

    s = np.array([1.0, 1.25, 1.5, 2.0])
    fit = extrapolate_to_unbounded(s, 0.02 + 0.03 * s**-3)
    assert fit["error_unbounded"] == pytest.approx(0.02, abs=1e-12)
    assert fit["coefficient"] == pytest.approx(0.03, abs=1e-12)
    assert fit["standard_error"] == pytest.approx(0.0, abs=1e-12)
    assert fit["with_exponent_2"] != pytest.approx(0.02, abs=1e-4)
    two = extrapolate_to_unbounded(s[:2], [0.05, 0.04])
    assert two["standard_error"] is None and two["points"] == 2
    assert extrapolate_to_unbounded([1.0], [0.05]) is None


def test_a_study_needs_one_axis(tmp_path):
    """No axis, or a box-size study at two resolutions: one line each, nothing run."""
    path = tmp_path / "scene.toml"
    path.write_text(SPHEROID)
    for args, message in (
        ([], "study needs --resolutions or --box-scales"),
        (
            ["--resolutions", "20,30", "--box-scales", "1,1.5"],
            "a box-size study runs at one resolution",
        ),
        (["--box-scales", "1,-2"], "comma-separated positive numbers"),
    ):
        proc = run_cli("study", path, *args, "-o", tmp_path / "s")
        assert proc.returncode == 2 and message in proc.stderr, proc.stderr
    assert not (tmp_path / "s").exists()
