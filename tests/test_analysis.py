"""Analysis against exact data: a synthetic run whose body follows Jeffery's orbit exactly."""

import json
import math

import numpy as np
import pandas as pd
import pytest

from helpers import R_E, SHEAR, run_cli, synthetic_run
from lammps_susp import analysis, outputs, theory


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
        4 * math.pi / (SHEAR * kappa * math.sqrt(1 - lam**2)), rel=2e-3
    )


def test_the_error_against_the_sampled_shape(tmp_path):
    # a spheroid of r_e = 2 whose particles make one of r_e = 2.1 (along x at phi = pi/2, its
    # other half-axes 1.0 along y and 0.98 along z), turning exactly as eq. 27 says for 2.1:
    # its period is eq. 28's for the sampled r_e (in the flow-gradient plane, over z's
    # half-axis), and off the shape's by their ratio
    out = synthetic_run(tmp_path / "run", orbit=(2.1 / 0.98, SHEAR))
    summary = json.loads((out / outputs.SUMMARY).read_text())
    summary["bodies"][0].update(
        orientation=[1.0, 0.0, 0.0, 0.0],
        equivalent_half_axes=[0.98e-3, 1.0e-3, 2.1e-3],
        equivalent_axes=[[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]],
    )
    (out / outputs.SUMMARY).write_text(json.dumps(summary))
    result = analysis.jeffery(out)
    assert result["sampled_aspect_ratio"] == pytest.approx(2.1 / 0.98, rel=1e-12)
    assert abs(result["period_rel_error_sampled"]) < 1e-3
    ratio = theory.jeffery_period(2.1 / 0.98, SHEAR) / theory.jeffery_period(R_E, SHEAR)
    assert result["period_rel_error"] == pytest.approx(ratio - 1, abs=1e-3)
    # Fig. 7 draws eq. 27 for the sampled r_e too
    from lammps_susp import figures

    assert all(p.stat().st_size > 0 for p in figures.plot_jeffery(out))
    # without the record (runs before it): no sampled shape, no error against it
    assert analysis.jeffery(synthetic_run(tmp_path / "old"))["period_rel_error_sampled"] is None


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


def test_results_hold_the_keys_their_types_declare(tmp_path):
    """jeffery's result (jeffery.json), its rate fit and sphere_rotation's result have the
    keys of JefferyResult, RateFit and SphereRotation, in their order."""
    out = synthetic_run(tmp_path / "run")
    result = analysis.jeffery(out)
    assert list(result) == list(analysis.JefferyResult.__annotations__)
    assert list(result["rate_fit"]) == list(analysis.RateFit.__annotations__)
    s = json.loads((out / outputs.SUMMARY).read_text())
    s["bodies"][0].update(shape="sphere", half_axes=[1e-3] * 3)
    (out / outputs.SUMMARY).write_text(json.dumps(s))
    assert list(analysis.sphere_rotation(out)) == list(analysis.SphereRotation.__annotations__)


def test_analyze_command_writes_json_and_plots(tmp_path):
    out = synthetic_run(tmp_path / "run")
    proc = run_cli("analyze", out)
    assert proc.returncode == 0, proc.stderr
    data = json.loads((out / "jeffery.json").read_text())
    for key in (
        "aspect_ratio",
        "shear_rate",
        "period_measured",
        "period_analytic",
        "period_rel_error",
        "n_half_periods",
        "rate_fit",
    ):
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


# ---------------------------------------------------------------- the channel's reference

H, NU, U = 0.01, 1e-4, 0.01


def channel_run(folder, profile, initial="rest", accel=0.0, walls=(-U, U), bodies=()):
    """summary.json and profile.csv of a channel run (rho 1000, nu 1e-4 m^2/s, H 1 cm) whose
    profile.csv holds ``profile``: {time: (z, vx)}."""
    folder.mkdir()
    summary = {
        "wall_velocity": {"top": [walls[1], 0, 0], "bottom": [walls[0], 0, 0]},
        "height": H,
        "rest_density": 1000.0,
        "viscosity": 0.1,
        "body_force": [accel, 0.0, 0.0],
        "initial_velocity": initial,
        "bodies": list(bodies),
    }
    (folder / outputs.SUMMARY).write_text(json.dumps(summary))
    rows = [(t, zi, vi) for t, (z, v) in profile.items() for zi, vi in zip(z, v)]
    pd.DataFrame(rows, columns=["time", "z", "vx"]).to_csv(folder / outputs.PROFILE, index=False)
    return folder


Z = (np.arange(20) + 0.5) * H / 20  # slab centres at resolution 20


def erfc_couette(z, t):
    """Couette start-up from rest while the walls' boundary layers do not meet (sqrt(nu t)
    << H): each wall drags a semi-infinite fluid, u = U_w erfc(d / (2 sqrt(nu t)))."""
    s = 2.0 * math.sqrt(NU * t)
    return np.array([U * math.erfc((H - zi) / s) - U * math.erfc(zi / s) for zi in z])


def test_a_run_started_with_the_couette_profile_is_compared_with_it(tmp_path):
    steady = -U + 2 * U * Z / H  # the wall profile, at every time
    times = (0.0, 0.01, 0.1)
    out = channel_run(tmp_path / "c", {t: (Z, steady) for t in times}, initial="couette")
    df = analysis.profile_vs_theory(out)
    np.testing.assert_allclose(df.vx_exact, np.tile(steady, len(times)), rtol=0, atol=1e-15)
    assert np.abs(df.error).max() < 1e-15
    assert df.attrs == {"reference": "exact steady Couette", "exact": True}
    # the same profile from a run started from rest is far from its start-up solution
    rest = analysis.profile_vs_theory(channel_run(tmp_path / "r", {t: (Z, steady) for t in times}))
    assert rest.attrs["reference"] == "exact Couette start-up"
    early = rest[rest.time == 0.01]
    np.testing.assert_allclose(early.vx_exact, erfc_couette(Z, 0.01), atol=1e-6 * U)
    assert np.abs(early.error).max() > 0.4 * U
    np.testing.assert_allclose(rest[rest.time == 0.0].vx_exact, 0.0)  # at rest at t = 0


def test_a_body_force_is_compared_with_poiseuille(tmp_path):
    g = 0.08
    late = 5 * H**2 / NU  # five viscous times: steady to 1e-20
    early = 0.01  # sqrt(nu t) = 0.1 H: the centre accelerates freely, u = g t
    centre = np.array([0.5 * H])
    out = channel_run(
        tmp_path / "p",
        {early: (centre, [0.0]), late: (Z, np.zeros_like(Z))},
        accel=g,
        walls=(0.0, 0.0),
    )
    df = analysis.profile_vs_theory(out)
    assert df.attrs["reference"] == "exact Poiseuille start-up"
    assert df.vx_exact.iloc[0] == pytest.approx(g * early, rel=1e-3)
    np.testing.assert_allclose(df.vx_exact.iloc[1:], g * Z * (H - Z) / (2 * NU), rtol=1e-12)
    # the walls' steady profile and the body force's start-up add
    both = analysis.profile_vs_theory(
        channel_run(tmp_path / "b", {early: (centre, [0.0])}, initial="couette", accel=g)
    )
    assert both.attrs["reference"] == "exact steady Couette + Poiseuille start-up"
    assert both.vx_exact.iloc[0] == pytest.approx(g * early, rel=1e-3)  # + 0 at the centre
    assert analysis.channel_steady(Z, analysis.summary(out)) == pytest.approx(
        g * Z * (H - Z) / (2 * NU), rel=1e-12
    )


def test_with_bodies_the_reference_is_named_single_phase(tmp_path):
    body = {
        "index": 1,
        "shape": "sphere",
        "half_axes": [1e-3] * 3,
        "n_particles": 10,
        "particle_mass": 1e-7,
        "orientation": [1, 0, 0, 0],
    }
    out = channel_run(
        tmp_path / "s", {0.1: (Z, np.zeros_like(Z))}, initial="couette", bodies=[body]
    )
    df = analysis.profile_vs_theory(out)
    assert df.attrs == {
        "reference": "single-phase steady Couette (without the bodies)",
        "exact": False,
    }
