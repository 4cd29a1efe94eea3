"""Validation of rigid bodies against exact results (model.md, "Jeffery orbits").

All at resolution 20 across H = 0.01 m (dx = 0.5 mm), walls at +-0.01 m/s (shear rate
2 1/s), fluid started with the steady Couette profile, 2 MPI ranks.
"""

import copy
import math

import numpy as np
import pytest

from lammps_susp import analysis, run, scene_from_dict, theory
from test_scene import BASE

pytestmark = pytest.mark.validation
DX = 5e-4
SHEAR = 2.0


def scene(lx, ly, body, end_time, viscosity=0.1, output_interval=0.02, **extra):
    data = copy.deepcopy(BASE)
    data["domain"].update(lx=lx, ly=ly)
    data["fluid"].update(viscosity=viscosity, initial_velocity="couette")
    data["run"] = {"end_time": end_time, "output_interval": output_interval}
    data["bodies"] = [body]
    data.update(extra)
    return scene_from_dict(data)


def test_sphere_on_the_centre_plane_turns_at_half_the_shear_rate(tmp_path):
    """Sphere radius 4 dx (280 particles) in a 24 x 24 dx box, Re_p = gamma a^2/nu = 0.08:
    after 0.3 s (7 viscous times a^2/nu) omega_y within 3 % of gamma_dot/2 = 1 rad/s.
    Seen: 0.978 (confinement 2a/H = 0.4 slows a sphere by about that much)."""
    body = {"shape": "sphere", "radius": 4 * DX, "center": [0.006, 0.006, 0.005]}
    result = run(scene(0.012, 0.012, body, 0.3), tmp_path / "out", np=2, progress=False)
    traj = analysis.body_trajectory(result.out, 1)
    omega = traj.wy.iloc[-1]
    assert abs(omega / (SHEAR / 2) - 1.0) <= 0.03, f"omega_y = {omega:.4f} rad/s"
    # it stays on the centre plane and does not drift or tumble out of the plane
    assert abs(traj.z.iloc[-1] - 0.005) < 0.01 * DX
    assert abs(traj.wx).max() < 1e-6 and abs(traj.wz).max() < 1e-6


def _settling(tmp_path, density, name):
    """Sphere radius 3 dx in a 16 x 16 dx box between walls at rest, gravity g = 0.1 m/s^2
    along -z, fluid and body at rest at the start; 0.1 s (4 viscous times a^2/nu).

    The weakly compressible fluid column itself sinks under gravity by about delta H/4, its
    density varying by delta = g H/c^2, and a neutral body rightly sinks with it: c = 1 m/s
    (instead of the default 0.32 m/s, delta = 1 %) makes delta = 0.1 %, and the body is
    measured relative to the fluid beside it (a slab one lattice spacing thick at its height,
    more than 2 radii away): displacement and final velocity along z."""
    data = copy.deepcopy(BASE)
    data["domain"].update(lx=0.008, ly=0.008)
    data["walls"] = {}
    data["fluid"]["sound_speed"] = 1.0
    data["body_force"] = {"acceleration": [0.0, 0.0, -0.1]}
    data["run"] = {"end_time": 0.1, "output_interval": 0.01}
    centre = np.array([0.004, 0.004, 0.005])
    data["bodies"] = [{"shape": "sphere", "radius": 3 * DX, "center": centre.tolist(),
                       "density": density}]
    result = run(scene_from_dict(data), tmp_path / name, np=2, progress=False)
    traj = analysis.body_trajectory(result.out, 1)
    u = analysis.particles(result.out)
    first = u.trajectory[0].positions.copy()
    last_ts = u.trajectory[-1]
    last, velocity = last_ts.positions.copy(), last_ts.velocities.copy()
    d = first[:, :2] - centre[:2]
    d -= 0.008 * np.round(d / 0.008)
    beside = ((u.atoms.types == "1") & (np.abs(first[:, 2] - centre[2]) < 0.6 * DX)
              & (np.hypot(d[:, 0], d[:, 1]) > 6 * DX))
    fluid_dz = np.mean(last[beside, 2] - first[beside, 2])
    fluid_vz = np.mean(velocity[beside, 2])
    return (traj.z.iloc[-1] - traj.z.iloc[0] - fluid_dz, traj.vz.iloc[-1] - fluid_vz,
            result.summary["bodies"][0])


def test_heavy_body_settles_and_neutral_body_stays(tmp_path):
    """Heavy sphere (rho_b = 2 rho): compared with the Stokes speed 2 (rho_b - rho) g a^2/(9 mu)
    of its volume-equivalent radius (the lattice sphere holds 136 particles: a = 3.19 dx,
    U_s = 5.65e-4 m/s). The walls 2.2 diameters away, the periodic images and the not yet
    terminal start slow it; a hydrodynamic radius below the volume one (see the Jeffery
    test) speeds it up: between 0.4 and 1.2 U_s (seen: 0.60). The neutrally buoyant sphere's
    buoyancy (the hydrostatic pressure that the walls' Adami pressure carries) balances its
    weight: relative to the fluid beside it, it moves less than 2 % as far as the heavy one
    (seen: 0.2 %)."""
    heavy_dz, heavy_vz, info = _settling(tmp_path, 2000.0, "heavy")
    radius = (3.0 * info["volume"] / (4.0 * math.pi)) ** (1.0 / 3.0)
    stokes = 2 * 1000.0 * 0.1 * radius**2 / (9 * 0.1)
    assert 0.4 * stokes < -heavy_vz < 1.2 * stokes, (
        f"settling speed {-heavy_vz:.3e} m/s relative to the fluid, Stokes {stokes:.3e}")
    assert heavy_dz < 0.0
    neutral_dz, _, _ = _settling(tmp_path, 1000.0, "neutral")
    # displacement, not the final velocity: sound waves (period 2H/c = 0.02 s) still rock
    # the neutral body by a few 1e-5 m/s; the displacement integrates them out
    assert abs(neutral_dz) < 0.02 * abs(heavy_dz), (neutral_dz, heavy_dz)


@pytest.fixture(scope="module")
def spheroid(tmp_path_factory):
    """Prolate spheroid r_e = 1.5 (a = 4.5 dx, b = 3 dx, 180 particles) on the centre plane
    of a channel 30 dx high, 24 x 16 dx across (2a/H = 0.3), Re_p = gamma a^2/nu = 0.38,
    axis in the flow-gradient plane starting at phi = -0.4 rad; 4.4 s, one half period
    after the first passage of phi = 0 (at 0.3 s)."""
    h = 30 * DX
    data = copy.deepcopy(BASE)
    data["domain"].update(lx=24 * DX, ly=16 * DX, height=h, resolution=30)
    data["fluid"].update(viscosity=0.0267, initial_velocity="couette")
    data["walls"] = {"speed": SHEAR * h / 2}
    data["run"] = {"end_time": 4.4, "output_interval": 0.02}
    data["bodies"] = [{"shape": "spheroid", "a": 4.5 * DX, "b": 3 * DX,
                       "center": [12 * DX, 8 * DX, h / 2], "theta": math.pi / 2, "phi": -0.4}]
    out = tmp_path_factory.mktemp("spheroid") / "out"
    run(scene_from_dict(data), out, np=2, progress=False)
    return analysis.jeffery(out), analysis.body_trajectory(out)


def test_spheroid_turns_in_its_jeffery_orbit(spheroid):
    """Regression guard for the orbit: the axis stays in the flow-gradient plane, turns the
    right way, and the half period is within 10 % of eq. 28 (seen: +6 %, see next test)."""
    result, traj = spheroid
    assert result["n_half_periods"] == 1
    assert np.allclose(traj.theta, math.pi / 2, atol=1e-6)
    assert abs(result["period_rel_error"]) < 0.10
    phi = analysis.unwrapped_angle(traj.phi)
    assert np.all(np.diff(phi) > 0)  # dphi/dt > 0 all along (eq. 27)


@pytest.mark.xfail(strict=True, raises=AssertionError,
                   reason="known: the discretised spheroid (3 particles across its half "
                          "minor axis) turns in a period 5-6 % longer than eq. 28; it behaves "
                          "like r_e = 1.65 (see the README, Bodies: accuracy)")
def test_spheroid_half_period_within_5_percent_of_eq_28(spheroid):
    result, _ = spheroid
    assert abs(result["period_rel_error"]) <= 0.05, result["period_rel_error"]
