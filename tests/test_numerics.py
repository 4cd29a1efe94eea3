"""Derived numerical parameters: eq. 26, the speed of sound and the defaults' formulas."""

import math

import pytest

from lammps_susp import SceneError, scene_from_dict
from lammps_susp.kernel import lattice_number_density, viscous_stiffness
from lammps_susp.numerics import BACKGROUND_PRESSURE_FACTOR, DT_SAFETY
from lammps_susp.plan import prepare
from lammps_susp.render import render_input
from helpers import BASE, modified


def test_speed_of_sound_from_the_wall_speed():
    num = prepare(scene_from_dict(BASE)).numerics
    # U = 0.01 m/s, nu = 1e-4, H = 0.01: U^2/delta = nu U/(H delta) = 0.01 -> c = 0.1 m/s
    assert num.sound_speed == pytest.approx(0.1, rel=1e-12)
    assert num.mach == pytest.approx(0.1, rel=1e-12)


@pytest.mark.parametrize("placed", ["bodies", "random_bodies"])
def test_scenes_with_bodies_get_the_transport_velocity_and_no_background_pressure(placed):
    """p_b = 8 rho0 c^2 and p0 = 0 (the hydrostatic head with gravity) for bodies, listed or
    drawn; a given value of either wins; without bodies p_b = 0 and p0 = 0.05 rho0 c^2."""
    data = modified("domain.lx", 0.012)
    data["domain"]["ly"] = 0.012
    sphere = {"shape": "sphere", "radius": 0.001}
    if placed == "bodies":
        data["bodies"] = [{**sphere, "center": [0.006, 0.006, 0.005]}]
    else:
        data["random_bodies"] = [{**sphere, "count": 1}]
    num = prepare(scene_from_dict(data)).numerics
    assert num.transport_pressure == pytest.approx(8 * 1000 * 0.1**2, rel=1e-12)
    assert num.background_pressure == 0.0
    data["body_force"] = {"acceleration": [0.0, 0.0, -0.5]}
    data["fluid"]["sound_speed"] = 0.1
    num = prepare(scene_from_dict(data)).numerics
    assert num.background_pressure == pytest.approx(1000 * 0.5 * 0.01, rel=1e-12)
    data["fluid"].update(transport_pressure=0.0)
    num = prepare(scene_from_dict(data)).numerics
    assert num.transport_pressure == 0.0  # then p0 = max(0.05 rho0 c^2, the head)
    assert num.background_pressure == pytest.approx(1000 * 0.5 * 0.01, rel=1e-12)
    data.pop("body_force")
    num = prepare(scene_from_dict(data)).numerics
    assert num.background_pressure == pytest.approx(0.05 * 1000 * 0.1**2, rel=1e-12)
    data["fluid"].update(transport_pressure=3.0, background_pressure=0.25)
    num = prepare(scene_from_dict(data)).numerics
    assert (num.transport_pressure, num.background_pressure) == (3.0, 0.25)
    assert prepare(scene_from_dict(BASE)).numerics.transport_pressure == 0.0


def test_pair_viscosity_is_mu_over_the_lattice_laplacian_factor():
    num = prepare(scene_from_dict(BASE)).numerics
    assert num.viscosity == 0.1
    assert num.pair_viscosity == pytest.approx(0.1 / 0.9979098477759507, rel=1e-12)


@pytest.mark.parametrize(
    "ratio,beta", [(-1.0 / 3.0, 0.0), (0.0, 1.0 / 6.0), (1.0 / 3.0, 1.0 / 3.0), (5.0 / 3.0, 1.0)]
)
def test_bulk_viscosity_ratio_sets_the_central_part_its_viscosity_factor_and_step(ratio, beta):
    """zeta/mu = 2 beta - 1/3; the pair style's mu is mu over (1 - beta) 0.99791 + beta 0.92861
    (the Morris and the central form's lattice sums for a shear along the axes); the viscous
    limit of eq. 26 is shorter by the blend's stiffness, the acoustic one unchanged; the input
    carries the keyword only off the Morris term."""
    base = prepare(scene_from_dict(BASE))
    data = modified("fluid.bulk_viscosity_ratio", ratio)
    plan = prepare(scene_from_dict(data))
    num = plan.numerics
    assert num.viscous_central_part == pytest.approx(beta, abs=1e-15)
    factor = (1.0 - beta) * 0.9979098477759507 + beta * 0.928613762307373
    assert num.pair_viscosity == pytest.approx(0.1 / factor, rel=1e-12)
    (visc_key,) = [k for k in num.dt_limits if k.startswith("viscous")]
    (base_key,) = [k for k in base.numerics.dt_limits if k.startswith("viscous")]
    stiffness = viscous_stiffness(plan.geometry.spacing, plan.geometry.support, beta)
    assert num.dt_limits[visc_key] == pytest.approx(
        base.numerics.dt_limits[base_key] / stiffness, rel=1e-12
    )
    assert num.dt_limits["acoustic (0.25 h/c)"] == base.numerics.dt_limits["acoustic (0.25 h/c)"]
    keyword = f"viscous mixed {beta!r}"
    assert (keyword in render_input(plan)) == (beta > 0.0)


def test_viscous_stiffness_is_the_blends_largest_rate_on_the_lattice():
    """1 for the Morris term; above 1 and below the continuum's longitudinal 1 + 2 beta for a
    blend, growing with beta; the grid of 17 wave numbers per axis gives the largest rate of
    a grid of 33 to 1e-3."""
    dx, support = 1.0, 3.4
    assert viscous_stiffness(dx, support, 0.0) == pytest.approx(1.0, rel=1e-12)
    values = [viscous_stiffness(dx, support, b) for b in (1.0 / 6.0, 1.0 / 3.0, 0.5, 1.0)]
    assert values == sorted(values)
    for b, s in zip((1.0 / 6.0, 1.0 / 3.0, 0.5, 1.0), values):
        assert 1.0 < s < 1.0 + 2.0 * b
    for b, s in zip((1.0 / 6.0, 1.0 / 3.0, 0.5, 1.0), values):
        assert s == pytest.approx(viscous_stiffness(dx, support, b, points=33), rel=1e-3)


def test_speed_of_sound_from_the_body_force():
    data = modified("walls.speed", 0.0)
    data["body_force"] = {"acceleration": [0.08, 0.0, 0.0]}
    num = prepare(scene_from_dict(data)).numerics
    # |g| H / delta = 0.08 * 0.01 / 0.01 dominates (U = g H^2/(8 nu) = 0.01 m/s)
    assert num.reference_velocity == pytest.approx(0.01, rel=1e-12)
    assert num.sound_speed == pytest.approx(math.sqrt(0.08), rel=1e-12)
    assert num.sound_speed_reason.startswith("body force")


def test_background_pressure_default_and_given():
    num = prepare(scene_from_dict(BASE)).numerics
    # 0.05 rho0 c^2 with c = 0.1 m/s
    assert BACKGROUND_PRESSURE_FACTOR == 0.05
    assert num.background_pressure == pytest.approx(0.05 * 1000 * 0.1**2, rel=1e-12)
    # with gravity along z and a given slow c, at least the hydrostatic head rho0 |g_z| H
    data = modified("fluid.sound_speed", 0.1)
    data["body_force"] = {"acceleration": [0.0, 0.0, -1.0]}
    num = prepare(scene_from_dict(data)).numerics
    assert num.background_pressure == pytest.approx(1000 * 1.0 * 0.01, rel=1e-12)
    num = prepare(scene_from_dict(modified("fluid.background_pressure", 2.0))).numerics
    assert num.background_pressure == 2.0


def test_time_step_follows_eq_26_with_the_safety_factor():
    plan = prepare(scene_from_dict(BASE))
    num, geo = plan.numerics, plan.geometry
    h = 1.7 * geo.spacing
    assert num.dt_limits["acoustic (0.25 h/c)"] == pytest.approx(0.25 * h / 0.1)
    assert num.dt_limits["viscous (h^2 rho0/(8 mu))"] == pytest.approx(h * h * 1000 / (8 * 0.1))
    assert num.dt_limited_by.startswith("viscous")
    k = num.output_every
    assert DT_SAFETY * num.dt_max * k / (k + 1) < num.dt <= DT_SAFETY * num.dt_max
    assert num.output_interval == pytest.approx(0.1 / 20, rel=1e-12)
    assert num.end_time >= 0.1 and num.end_time - num.dt < 0.1


def test_body_force_limit_enters_eq_26():
    data = modified("body_force.acceleration", [0.0, 0.0, -9.81e4])
    data["fluid"]["sound_speed"] = 30.0
    num = prepare(scene_from_dict(data)).numerics
    h = 1.7 * 5e-4
    assert num.dt_limits["body force (sqrt(h/(16|g|)))"] == pytest.approx(
        math.sqrt(h / (16 * 9.81e4))
    )


def test_given_time_step_is_kept_up_to_rounding():
    num = prepare(scene_from_dict(modified("run.dt", 5e-4))).numerics
    assert num.dt == pytest.approx(5e-4, rel=1e-12)
    assert num.n_steps == 200


def test_mass_gives_the_rest_density_on_the_lattice():
    plan = prepare(scene_from_dict(BASE))
    dx = plan.geometry.spacing
    n0 = lattice_number_density(dx, 3.4 * dx)
    assert plan.numerics.mass * n0 == pytest.approx(1000.0, rel=1e-14)


def test_particle_dump_interval_is_a_whole_number_of_outputs():
    """Default: a frame at every output; given: rounded to outputs (0.026 s with outputs of
    0.005 s: every 5th output); shorter than the outputs: refused, naming both."""
    num = prepare(scene_from_dict(BASE)).numerics
    assert num.particles_every == num.output_every
    data = modified("run.particles_interval", 0.026)
    data["run"]["output_interval"] = 0.005
    num = prepare(scene_from_dict(data)).numerics
    assert num.particles_every == 5 * num.output_every
    # shorter than a given output interval, or than the default one (end_time / 20)
    for given in (True, False):
        data = modified("run.particles_interval", 0.004)
        if given:
            data["run"]["output_interval"] = 0.005
        with pytest.raises(
            SceneError,
            match=r"^s.toml: \[run\] particles_interval = 0.004: "
            r"shorter than the output interval, 0.005 s",
        ):
            prepare(scene_from_dict(data, source="s.toml"))
