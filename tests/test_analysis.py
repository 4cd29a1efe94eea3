"""Analysis against exact data: a synthetic run whose body follows Jeffery's orbit exactly."""

import json
import math

import numpy as np
import pandas as pd
import pytest

from conftest import run_cli
from lammps_susp import analysis, outputs, theory

R_E, SHEAR = 2.0, 0.5


def synthetic_run(folder, r_e=R_E, shear=SHEAR, t_end=60.0, phi0=-0.3, orbit=None):
    """summary.json and bodies.csv of a spheroid turning exactly as eq. 27 says; with orbit =
    (r, gamma), as eq. 27 says for aspect ratio r at shear rate gamma instead."""
    folder.mkdir()
    t = np.arange(0.0, t_end, 0.05)
    r_orbit, shear_orbit = orbit or (r_e, shear)
    # start phi0: shift time so that Jeffery's solution passes through it at t = 0
    t0 = math.atan(math.tan(phi0) / r_orbit) * (r_orbit + 1 / r_orbit) / shear_orbit
    phi = theory.jeffery_angle(t + t0, r_orbit, shear_orbit)
    axis = np.stack([np.sin(phi), np.zeros_like(phi), np.cos(phi)], axis=1)
    wrapped = np.arctan2(axis[:, 0], axis[:, 2])
    rows = pd.DataFrame({c: 0.0 for c in outputs.BODY_COLUMNS}, index=range(len(t)))
    rows["time"], rows["body"], rows["theta"], rows["phi"] = t, 1, math.pi / 2, wrapped
    rows[["ax", "ay", "az"]] = axis
    rows["qw"] = 1.0
    rows.to_csv(folder / outputs.BODIES, index=False)
    summary = {"wall_velocity": {"top": [shear * 0.005, 0, 0], "bottom": [-shear * 0.005, 0, 0]},
               "height": 0.01, "rest_density": 1000.0, "viscosity": 0.1,
               "bodies": [{"index": 1, "shape": "spheroid", "half_axes": [r_e * 1e-3, 1e-3, 1e-3]}]}
    (folder / outputs.SUMMARY).write_text(json.dumps(summary))
    return folder


def test_period_of_an_exact_orbit(tmp_path):
    out = synthetic_run(tmp_path / "run")
    result = analysis.jeffery(out)
    exact = theory.jeffery_period(R_E, SHEAR)
    assert result["n_half_periods"] == 3  # T/2 = 15.7 s: passages near 0.3, 16, 32, 47 s
    assert result["period_measured"] == pytest.approx(exact, rel=1e-3)
    assert abs(result["period_rel_error"]) < 1e-3
    assert result["equivalent_aspect_ratio"] == pytest.approx(R_E, rel=1e-2)
    assert result["shear_rate"] == pytest.approx(SHEAR)


def test_rate_fit_separates_the_mean_rotation_from_the_shape(tmp_path):
    exact = analysis.jeffery(synthetic_run(tmp_path / "exact"))["rate_fit"]
    assert exact["mean_rate_ratio"] == pytest.approx(1.0, rel=1e-3)
    assert exact["strain_coefficient"] == pytest.approx(theory.strain_coefficient(R_E), rel=1e-3)
    assert exact["rate_aspect_ratio"] == pytest.approx(R_E, rel=1e-3)
    # a body turning 10 % slower on average and as if it were a spheroid of r_e = 2.5
    off = analysis.jeffery(synthetic_run(tmp_path / "off", orbit=(2.5, 0.9 * SHEAR)))
    assert off["rate_fit"]["mean_rate_ratio"] == pytest.approx(0.9, rel=1e-3)
    assert off["rate_fit"]["rate_aspect_ratio"] == pytest.approx(2.5, rel=1e-3)
    # and the two factors give the measured period: T = 4 pi/(gamma kappa sqrt(1 - lambda^2))
    kappa, lam = off["rate_fit"]["mean_rate_ratio"], off["rate_fit"]["strain_coefficient"]
    assert off["period_measured"] == pytest.approx(
        4 * math.pi / (SHEAR * kappa * math.sqrt(1 - lam**2)), rel=2e-3)


def test_oblate_passages_use_the_fast_angle(tmp_path):
    out = synthetic_run(tmp_path / "run", r_e=0.5, phi0=1.2)
    result = analysis.jeffery(out)
    assert result["period_measured"] == pytest.approx(theory.jeffery_period(0.5, SHEAR), rel=1e-3)
    assert result["equivalent_aspect_ratio"] == pytest.approx(0.5, rel=1e-2)
    assert result["rate_fit"]["rate_aspect_ratio"] == pytest.approx(0.5, rel=1e-3)


def test_rate_against_eq_27(tmp_path):
    out = synthetic_run(tmp_path / "run")
    traj = analysis.body_trajectory(out)
    phi = analysis.unwrapped_angle(traj.phi)
    rate = analysis.rotation_rate(traj.time, phi)
    np.testing.assert_allclose(rate[1:-1], theory.jeffery_rate(phi[1:-1], R_E, SHEAR), rtol=1e-3)


def test_analyze_command_writes_json_and_plots(tmp_path):
    out = synthetic_run(tmp_path / "run")
    proc = run_cli("analyze", out)
    assert proc.returncode == 0, proc.stderr
    data = json.loads((out / "jeffery.json").read_text())
    for key in ("aspect_ratio", "shear_rate", "period_measured", "period_analytic",
                "period_rel_error", "n_half_periods", "rate_fit"):
        assert key in data
    assert "mean rotation 1.000" in proc.stdout and "as for r_e = 2" in proc.stdout
    assert (out / "jeffery_angle_body1.png").stat().st_size > 0
    assert (out / "jeffery_rate_body1.png").stat().st_size > 0


def test_analyze_refuses_folders_without_what_it_needs(tmp_path):
    proc = run_cli("analyze", tmp_path)
    assert proc.returncode == 2 and "not the output folder of a run" in proc.stderr
    out = synthetic_run(tmp_path / "run")
    proc = run_cli("analyze", out, "--body", "3")
    assert proc.returncode == 2 and "has no body 3" in proc.stderr


def test_theory_formulas():
    # eq. 28 and Bretherton's inversion are each other's inverse; a sphere turns at gamma/2
    for r in (0.2, 0.5, 2.0, 5.0):
        period = theory.jeffery_period(r, SHEAR)
        assert theory.equivalent_aspect_ratio(period, SHEAR) == pytest.approx(max(r, 1 / r))
    assert theory.jeffery_rate(0.7, 1.0, SHEAR) == pytest.approx(SHEAR / 2)
    assert theory.einstein_relative_viscosity(0.02) == pytest.approx(1.05)
