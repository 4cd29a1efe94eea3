"""The Wendland C4 kernel against its defining properties (docs/model.md, "Kernel")."""

import numpy as np
import pytest

from lammps_susp.kernel import (
    SUPPORT_FACTOR,
    central_lattice_moments,
    dw,
    lattice_laplacian_factor,
    lattice_number_density,
    lattice_offsets,
    w,
)

R = 2.0e-3


def test_kernel_integrates_to_one():
    # W is a polynomial of degree 9 in r on [0, R]: Gauss-Legendre with 10 nodes is exact
    nodes, weights = np.polynomial.legendre.leggauss(10)
    r = 0.5 * R * (nodes + 1.0)
    integral = 0.5 * R * np.sum(weights * 4.0 * np.pi * r**2 * w(r, R))
    assert integral == pytest.approx(1.0, abs=1e-13)


def test_kernel_vanishes_at_and_beyond_support():
    assert w(R, R) == 0.0 and dw(R, R) == 0.0
    assert np.all(w(np.array([1.01, 2.0, 5.0]) * R, R) == 0.0)


def test_derivative_matches_finite_difference():
    r = np.linspace(0.05, 0.95, 19) * R
    step = 1e-7 * R
    numeric = (w(r + step, R) - w(r - step, R)) / (2 * step)
    assert np.allclose(dw(r, R), numeric, rtol=1e-7, atol=0.0)


def test_value_at_origin():
    assert w(0.0, R) == pytest.approx(495.0 / (32.0 * np.pi * R**3), rel=1e-15)


def test_lattice_neighbours_and_sum():
    # docs/model.md: 171 neighbours counting itself, sum_j W_ij dx^3 = 1.0009
    dx = 1.0e-3
    support = SUPPORT_FACTOR * dx
    assert len(lattice_offsets(dx, support)) == 171
    assert lattice_number_density(dx, support) * dx**3 == pytest.approx(1.0009, abs=5e-5)


def test_lattice_laplacian_factor_is_the_morris_operator_on_a_quadratic_field():
    """The Morris term (1/n_i^2 + 1/n_j^2) mu (v_i - v_j) dW/dr / r summed over the full
    lattice, with the mass rho0/n0, for v = (a x^2 + b y^2 + c z^2 + linear terms) e_x, over
    mu lap v = 2 mu (a + b + c): the factor, whatever the field's axes (the lattice is
    cubic) and its linear part; it tends to 1 as the support covers more lattice sites, the
    continuum's exact second moment, and is 0.99791 at the paper's 3.4 dx."""
    dx = 1.0e-3
    support = SUPPORT_FACTOR * dx
    d = lattice_offsets(dx, support)
    r = np.linalg.norm(d, axis=1)
    away = r > 0
    n0 = lattice_number_density(dx, support)
    x = d[away]
    a, b, c, lin = 0.7, -0.2, 1.3, np.array([0.4, -0.9, 0.25])
    v_j = a * x[:, 0] ** 2 + b * x[:, 1] ** 2 + c * x[:, 2] ** 2 + x @ lin  # v_i = 0 at i
    # acceleration rho0 n0 ... / (m = rho0/n0): mu/rho0 * n0 * sum 2/n0^2 (v_i - v_j) F
    morris = n0 * np.sum(2.0 / n0**2 * (0.0 - v_j) * dw(r[away], support) / r[away])
    assert morris / (2.0 * (a + b + c)) == pytest.approx(
        lattice_laplacian_factor(dx, support), rel=1e-12
    )
    assert lattice_laplacian_factor(dx, support) == pytest.approx(0.99791, abs=1e-5)
    factors = [lattice_laplacian_factor(dx, f * dx) for f in (3.0, 3.4, 4.0, 6.0)]
    assert all(abs(1 - f2) < abs(1 - f1) for f1, f2 in zip(factors, factors[1:]))


def test_central_lattice_moments_are_the_central_operator_on_quadratic_fields():
    """The central form 5 (1/n_i^2 + 1/n_j^2) mu (e_ij . (v_i - v_j)) e_ij dW/dr / r summed
    over the full lattice (mass rho0/n0) for v = z^2/2 e_x (a shear along the lattice axes)
    and v = x^2/2 e_x (a longitudinal gradient), over the continuum's mu (lap v + 2 grad div
    v) = mu e_x and 3 mu e_x: the two factors. The Morris term's factor is the mean of the
    two over all directions, (2 shear + 3 longitudinal)/5; both tend to 1 as the support
    covers more sites, and at 3.4 dx the shear is 7 % weak, the longitudinal 4 % strong."""
    dx = 1.0e-3
    support = SUPPORT_FACTOR * dx
    d = lattice_offsets(dx, support)
    r = np.linalg.norm(d, axis=1)
    away = r > 0
    x, r = d[away], r[away]
    n0 = lattice_number_density(dx, support)
    factors = []
    for v_j in (0.5 * x[:, 2] ** 2, 0.5 * x[:, 0] ** 2):  # the x component; v_i = 0
        e_dv = x[:, 0] * (0.0 - v_j) / r**2  # (e . dv) |r| / |r|^2 with e = x / |r|
        ax = n0 * np.sum(5.0 * 2.0 / n0**2 * e_dv * x[:, 0] * dw(r, support) / r)
        factors.append(ax)
    shear, longitudinal = central_lattice_moments(dx, support)
    assert factors[0] == pytest.approx(shear, rel=1e-12)
    assert factors[1] / 3.0 == pytest.approx(longitudinal, rel=1e-12)
    assert (2 * shear + 3 * longitudinal) / 5 == pytest.approx(
        lattice_laplacian_factor(dx, support), rel=1e-12
    )
    assert shear < 0.94 and longitudinal > 1.04
    wide = [central_lattice_moments(dx, f * dx) for f in (3.4, 4.0, 6.0, 8.0)]
    assert all(abs(1 - b[0]) < abs(1 - a[0]) for a, b in zip(wide, wide[1:]))
    assert abs(1 - wide[-1][0]) < 2e-3 and abs(1 - wide[-1][1]) < 1e-3
