"""Validation of rigid bodies against exact results (docs/model.md, "Exact results").

Single bodies (Einstein's viscosity at the end has its own settings): dx = 0.5 mm, shear rate
2 1/s, resolution 20 across H = 0.01 m, walls at +-0.01 m/s (the spheroid: 30 across 15 mm,
+-0.015 m/s), fluid started with the steady Couette profile, 2 MPI ranks.
"""

import copy
import math

import numpy as np
import pandas as pd
import pytest

from lammps_susp import analysis, run, scene_from_dict, theory
from helpers import BASE, EXAMPLES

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


def box_study(tmp_path, example: str, box_scales: list[float]) -> dict:
    """``lammps-susp study examples/EXAMPLE --box-scales ... --np 2``: study.json's contents."""
    from lammps_susp.study import study

    return study(
        EXAMPLES / example,
        None,
        tmp_path / "study",
        box_scales=box_scales,
        np_per_case=2,
        progress=False,
    )


def test_sphere_on_the_centre_plane_turns_at_half_the_shear_rate(tmp_path):
    """Sphere radius 4 dx (280 particles) in a 24 x 24 dx box, Re_p = gamma a^2/nu = 0.08:
    after 0.3 s (7 viscous times a^2/nu) omega_y within 3 % of gamma_dot/2 = 1 rad/s.
    Seen: 0.982 (confinement 2a/H = 0.4 and the periodic images slow a sphere by about that
    much; the box-size test below separates them)."""
    body = {"shape": "sphere", "radius": 4 * DX, "center": [0.006, 0.006, 0.005]}
    result = run(scene(0.012, 0.012, body, 0.3), tmp_path / "out", np=2, progress=False)
    traj = analysis.body_trajectory(result.out, 1)
    omega = traj.wy.iloc[-1]
    assert abs(omega / (SHEAR / 2) - 1.0) <= 0.03, f"omega_y = {omega:.4f} rad/s"
    # it stays on the centre plane and does not drift or tumble out of the plane
    assert abs(traj.z.iloc[-1] - 0.005) < 0.01 * DX
    assert abs(traj.wx).max() < 1e-6 and abs(traj.wz).max() < 1e-6


def test_sphere_turns_at_half_the_shear_rate_in_an_unbounded_box(tmp_path):
    """examples/sphere-rotation.toml (the sphere above, 0.9 s) in boxes 1, 1.25 and 1.5 times
    as large (24 x 24 x 20 dx to 36 x 36 x 30 dx, the same dx and shear rate), omega_y
    averaged over the last quarter of the run, extrapolated to an unbounded box by e(s) =
    e_inf + C s^-3 (lammps-susp study --box-scales; a torque-free sphere's disturbance is a
    stresslet, whose images' velocity gradient at the sphere decays as s^-3): within 1 % of
    gamma_dot/2 (seen: -0.21 %; the s^-2 fit +0.27 %). The walls and the periodic images
    slow it in each box (seen: -1.9 %, -1.2 %, -0.7 %). About 6 minutes here."""
    result = box_study(tmp_path, "sphere-rotation.toml", [1.0, 1.25, 1.5])
    assert result["error"] == "rotation_rel_error"
    errors = [case["rotation_rel_error"] for case in result["cases"]]
    assert errors[0] < errors[-1] < 0.0, errors  # confinement slows it, less in larger boxes
    unbounded = result["box_extrapolation"]["error_unbounded"]
    assert abs(unbounded) <= 0.01, result["box_extrapolation"]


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
    data["bodies"] = [
        {"shape": "sphere", "radius": 3 * DX, "center": centre.tolist(), "density": density}
    ]
    result = run(scene_from_dict(data), tmp_path / name, np=2, progress=False)
    traj = analysis.body_trajectory(result.out, 1)
    u = analysis.particles(result.out)
    first = u.trajectory[0].positions.copy()
    last_ts = u.trajectory[-1]
    last, velocity = last_ts.positions.copy(), last_ts.velocities.copy()
    d = first[:, :2] - centre[:2]
    d -= 0.008 * np.round(d / 0.008)
    beside = (
        (u.atoms.types == "1")
        & (np.abs(first[:, 2] - centre[2]) < 0.6 * DX)
        & (np.hypot(d[:, 0], d[:, 1]) > 6 * DX)
    )
    fluid_dz = np.mean(last[beside, 2] - first[beside, 2])
    fluid_vz = np.mean(velocity[beside, 2])
    return (
        traj.z.iloc[-1] - traj.z.iloc[0] - fluid_dz,
        traj.vz.iloc[-1] - fluid_vz,
        result.summary["bodies"][0],
    )


def test_heavy_body_settles_and_neutral_body_stays(tmp_path):
    """Heavy sphere (rho_b = 2 rho): compared with the Stokes speed 2 (rho_b - rho) g a^2/(9 mu)
    of its volume-equivalent radius (the lattice sphere holds 136 particles: a = 3.19 dx,
    U_s = 5.65e-4 m/s). The walls 2.2 diameters away, the periodic images and the not yet
    terminal start slow it; a hydrodynamic radius below the volume one (see the Jeffery
    test) speeds it up: between 0.4 and 1.2 U_s (seen: 0.61). The neutrally buoyant sphere's
    buoyancy (the hydrostatic pressure that the walls' Adami pressure carries) balances its
    weight: relative to the fluid beside it, it moves less than 2 % as far as the heavy one
    (seen: 0.9 %)."""
    heavy_dz, heavy_vz, info = _settling(tmp_path, 2000.0, "heavy")
    radius = (3.0 * info["volume"] / (4.0 * math.pi)) ** (1.0 / 3.0)
    stokes = 2 * 1000.0 * 0.1 * radius**2 / (9 * 0.1)
    assert 0.4 * stokes < -heavy_vz < 1.2 * stokes, (
        f"settling speed {-heavy_vz:.3e} m/s relative to the fluid, Stokes {stokes:.3e}"
    )
    assert heavy_dz < 0.0
    neutral_dz, _, _ = _settling(tmp_path, 1000.0, "neutral")
    # displacement, not the final velocity: sound waves (period 2H/c = 0.02 s) still rock
    # the neutral body by a few 1e-5 m/s; the displacement integrates them out
    assert abs(neutral_dz) < 0.02 * abs(heavy_dz), (neutral_dz, heavy_dz)


def spheroid_scene(lx_dx, ly_dx, end_time, sound_speed=None, dt=None):
    """Prolate spheroid r_e = 1.5 (a = 4.5 dx, b = 3 dx, 180 particles) on the centre plane
    of a channel 30 dx high, lx_dx x ly_dx lattice spacings across (2a/H = 0.3), Re_p =
    gamma a^2/nu = 0.38, axis in the flow-gradient plane starting at phi = -0.4 rad; the axis
    first passes phi = 0 at 0.3 s, then every half period (3.4 s by eq. 28). Sound speed c
    as given, or lammps-susp's own (0.15 m/s, from the wall speed); the fluid's pressures
    lammps-susp's own for a scene with bodies (the transport velocity with p_b = 8 rho0 c^2, no
    background pressure: docs/bodies.md). Time step dt as given, or lammps-susp's own."""
    h = 30 * DX
    data = copy.deepcopy(BASE)
    data["domain"].update(lx=lx_dx * DX, ly=ly_dx * DX, height=h, resolution=30)
    data["fluid"].update(viscosity=0.0267, initial_velocity="couette")
    if sound_speed:
        data["fluid"]["sound_speed"] = sound_speed
    data["walls"] = {"speed": SHEAR * h / 2}
    # the body's state every 0.02 s; the particles (not used here) at the start and the end
    data["run"] = {"end_time": end_time, "output_interval": 0.02, "particles_interval": end_time}
    if dt:
        data["run"]["dt"] = dt
    data["bodies"] = [
        {
            "shape": "spheroid",
            "a": 4.5 * DX,
            "b": 3 * DX,
            "center": [lx_dx / 2 * DX, ly_dx / 2 * DX, h / 2],
            "theta": math.pi / 2,
            "phi": -0.4,
        }
    ]
    return scene_from_dict(data)


def _second_half_period_error(result) -> float:
    """The second half period (the passages' second interval) against eq. 28."""
    times = result["passage_times"]
    assert len(times) >= 3, times
    return (times[2] - times[1]) / (theory.jeffery_period(1.5, SHEAR) / 2) - 1.0


@pytest.fixture(scope="module")
def spheroid(tmp_path_factory):
    """The spheroid in a box 40 x 32 dx across (38 400 particles besides the walls), 7.6 s: two
    half periods (the third passage at 7.41 s). Sound speed 0.075 m/s, half lammps-susp's own
    (five times the wall speed), and dt = 2.5 ms (0.88 of eq. 26's acoustic limit; the
    default takes 0.8): the steps of a box this size fit in CI (5 minutes here). dt does not
    move the period (half of it: the same to 1e-5), c hardly (0.3 points between c and c/2 at
    equal p0 in Pa; docs/bodies.md, Accuracy of discretised bodies)."""
    out = tmp_path_factory.mktemp("spheroid") / "out"
    run(spheroid_scene(40, 32, 7.6, sound_speed=0.075, dt=0.0025), out, np=2, progress=False)
    return analysis.jeffery(out), analysis.body_trajectory(out)


def test_spheroid_turns_in_its_jeffery_orbit(spheroid):
    """Regression guard for the orbit: the axis stays in the flow-gradient plane, turns the
    right way all along, and the period (the two half periods) is within 10 % of eq. 28
    (seen: +2.2 %). In the plane within 0.01 rad: the scene is symmetric about it, but
    round-off breaks the symmetry and the fluid's particle noise, which the transport
    velocity's push stirs, grows it until the axis wobbles out of the plane by about 1e-3
    rad (seen: 5e-4 rad at t = 7.6 s with p_b = 8 rho0 c^2, 3e-12 with rho0 c^2;
    docs/bodies.md); a torque out of the plane of the order of the one in it would turn the
    axis by O(1) rad within a period."""
    result, traj = spheroid
    assert result["n_half_periods"] == 2
    assert np.allclose(traj.theta, math.pi / 2, atol=0.01)
    assert abs(result["period_rel_error"]) < 0.10
    phi = analysis.unwrapped_angle(traj.phi)
    assert np.all(np.diff(phi) > 0)  # dphi/dt > 0 all along (eq. 27)


def test_spheroid_half_period_within_4_percent_of_eq_28(spheroid):
    """Resolution 30 (a = 4.5 dx, b = 3 dx), Re_p 0.38, box 40 x 32 x 30 dx. The second half
    period, after the start transient, within 4 % of eq. 28 (seen: +2.18 %, the first half
    period +2.17 %; with p_b = rho0 c^2 +3.1 % and +3.2 %), and the mean rotation (rate fit)
    within 2 % of gamma_dot/2 (seen 0.992). What is left is the discretised body's strain
    coefficient (lambda 0.410, against eq. 27's 0.385; docs/bodies.md) and the box (a quarter
    of a point); which lattice sites the body takes moves a half period by about 1 point
    (docs/bodies.md)."""
    result, _ = spheroid
    error = _second_half_period_error(result)
    assert abs(error) <= 0.04, error
    assert abs(result["rate_fit"]["mean_rate_ratio"] - 1.0) <= 0.02, result["rate_fit"]


@pytest.mark.slow
def test_spheroid_in_a_wider_box_turns_within_5_percent_of_eq_28(tmp_path):
    """The CI test's spheroid in a box 48 x 32 dx across (46 000 particles), 8 s, the
    default dt: the periodic images along the flow further off, the second half period
    closer to eq. 28 (seen with p0 = 0.01 rho0 c^2 and without the transport velocity, before
    they became the defaults: +3.8 % against +4.3 %; the first +4.9 %), the mean rotation
    within 3 % (seen 0.988). 6.3 minutes here."""
    out = tmp_path / "out"
    run(spheroid_scene(48, 32, 8.0, sound_speed=0.075), out, np=2, progress=False)
    result = analysis.jeffery(out)
    error = _second_half_period_error(result)
    assert abs(error) <= 0.05, error
    assert abs(result["rate_fit"]["mean_rate_ratio"] - 1.0) <= 0.03, result["rate_fit"]


def _unbounded_period_error(tmp_path, example: str) -> dict:
    """``lammps-susp study EXAMPLE --box-scales 1,1.27,1.55 --np 2``: the spheroid's period
    over its half periods in the example's box and in boxes 1.27 and 1.55 times as large
    (same lattice spacing, shear rate, c and pressures), extrapolated to an unbounded box by
    e(s) = e_inf + C s^-3 (docs/bodies.md, "Confinement and periodic images, separated")."""
    result = box_study(tmp_path, example, [1.0, 1.27, 1.55])
    assert result["error"] == "period_rel_error"
    return result["box_extrapolation"]


@pytest.mark.slow
def test_prolate_spheroid_period_within_2_percent_of_eq_28_unbounded(tmp_path):
    """Issue 16's target for the prolate spheroid (examples/jeffery-accuracy-prolate.toml:
    r_e = 1.5, a = 4.5 dx, b = 3 dx, resolution 30, Re_p 0.38, lammps-susp's defaults: the
    transport velocity at 8 rho0 c^2): the discretisation error of its period, the box's
    share taken off by the extrapolation, within 2 % of eq. 28 (seen: +2.16 %, +2.01 %,
    +1.99 % in the three boxes, unbounded +1.91 % +- 0.03). About 50 minutes here."""
    fit = _unbounded_period_error(tmp_path, "jeffery-accuracy-prolate.toml")
    assert abs(fit["error_unbounded"]) <= 0.02, fit


@pytest.mark.slow
@pytest.mark.xfail(
    strict=True,
    reason="issue 16's target not met: the disc's period is +3.5 % unbounded at the default "
    "p_b = 8 rho0 c^2 (docs/bodies.md)",
)
def test_oblate_spheroid_period_within_2_percent_of_eq_28_unbounded(tmp_path):
    """The same for the oblate spheroid (examples/jeffery-accuracy-oblate.toml: r_e = 0.5,
    4.5 particles across its thin axis, the thickness of the paper's case (c) at the paper's
    resolution; resolution 30, Re_p 0.34): its period over two half periods, box-extrapolated,
    within 2 % of eq. 28. Not met yet (seen: +3.43 %, +3.30 %, +3.59 %, unbounded +3.51 % +-
    0.24), hence expected to fail; strict, so that meeting it fails the mark and the test is
    made a plain one. About 50 minutes here."""
    fit = _unbounded_period_error(tmp_path, "jeffery-accuracy-oblate.toml")
    assert abs(fit["error_unbounded"]) <= 0.02, fit


# Dilute suspension: Einstein's 1 + 2.5 phi (issue 4, item 9)


def _einstein_intrinsic_viscosity(tmp_path, lattice_radius: int) -> tuple[float, int]:
    """(mu_r - 1)/phi of one sphere of radius a = n dx on the centre plane of a channel
    H = 10 a high and 10 a x 10 a across (periodic: a square array of spheres), dx = 1 mm,
    nu = 1e-3 m^2/s, shear rate 1 1/s (Re_p = gamma a^2/nu <= 0.009), fluid started with the
    Couette profile. mu_r is the relative viscosity from the wall forces (rheology.csv)
    divided by that of the same channel without the sphere and with the same transport
    velocity (which removes the walls' own -0.13 %; the transport velocity alone raises
    the channel's mu_r by 2e-4 and 1e-4 at a = 2 and 3 dx, 0.05 and 0.02 of (mu_r - 1)/phi),
    both averaged over t = 0.5-0.75 H^2/nu, after the sphere's disturbance has
    crossed to the walls ((H/2)^2/nu = 0.25 H^2/nu). phi = N dx^3/(L^2 H) with the N lattice
    particles of the sphere. Returns it and N."""
    h = 10 * lattice_radius * 1e-3
    viscous_time = h * h / 1.0e-3
    values = {}
    transport_pressure = 0.0  # the sphere's run sets it, before the reference's
    for with_sphere in (True, False):
        data = {
            "scene": {"name": "einstein"},
            "domain": {"lx": h, "ly": h, "height": h, "resolution": 10 * lattice_radius},
            "fluid": {"density": 1000.0, "viscosity": 1.0, "initial_velocity": "couette"},
            "walls": {"speed": h / 2},
            "run": {"end_time": 0.75 * viscous_time, "output_interval": 0.025 * viscous_time},
        }
        if with_sphere:
            data["bodies"] = [
                {"shape": "sphere", "radius": lattice_radius * 1e-3, "center": [h / 2] * 3}
            ]
        else:  # the sphere run's transport velocity, which the fluid alone does not get
            data["fluid"]["transport_pressure"] = transport_pressure
        out = tmp_path / f"a{lattice_radius}-{'sphere' if with_sphere else 'fluid'}"
        result = run(scene_from_dict(data), out, threads=2, progress=False)
        rheology = pd.read_csv(out / "rheology.csv")
        late = rheology[rheology.time >= 0.5 * viscous_time * (1 - 1e-9)]
        values[with_sphere] = late.relative_viscosity.mean()
        if with_sphere:
            n = result.summary["bodies"][0]["n_particles"]
            transport_pressure = result.summary["transport_pressure"]
    phi = n * 1e-9 / h**3
    return (values[True] / values[False] - 1.0) / phi, n


def test_dilute_spheres_raise_the_viscosity_as_einstein(tmp_path):
    """Einstein's intrinsic viscosity 2.5 from spheres of radius 2 and 3 lattice spacings,
    extrapolated in the resolution: the measured value converges at second order in dx/a
    (seen: 1.46 at a = 2 dx, 1.99 at 3 dx; with p_b = rho0 c^2 and without the transport
    velocity, 2.30 at 4 dx, not run here), so Richardson's (9 c_3 - 4 c_2)/5 removes the
    leading error (seen: 2.42; 2.52 with p_b = rho0 c^2).

    Tolerance 8 %: the remaining discretisation error (the two extrapolations differ by
    2.5 %), the walls 5 radii from the sphere (they raise its stresslet by O((a/h)^3), about
    1 % per wall times a coefficient of order one), the periodic images (O(phi), phi =
    0.005) and the averaging window (the ratio still grows by about 1 % of the rise after
    it). A sphere that did not turn with the flow would give 4 instead of 2.5, and every
    missing 0.1 dx of hydrodynamic radius -10 % at a = 3 dx."""
    c2, n2 = _einstein_intrinsic_viscosity(tmp_path, 2)
    c3, n3 = _einstein_intrinsic_viscosity(tmp_path, 3)
    assert (n2, n3) == (32, 136)
    assert c2 < c3, (c2, c3)  # converging with the resolution
    extrapolated = (9.0 * c3 - 4.0 * c2) / 5.0
    phi = 0.005
    einstein = (theory.einstein_relative_viscosity(phi) - 1.0) / phi
    assert abs(extrapolated - einstein) <= 0.08 * einstein, (
        f"(mu_r - 1)/phi: {c2:.3f} (a = 2 dx), {c3:.3f} (3 dx), extrapolated "
        f"{extrapolated:.3f}, Einstein {einstein:.3f}"
    )
