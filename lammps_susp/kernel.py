"""The Wendland C4 kernel of the model and its sums on the simple cubic lattice (NumPy).

Same formulas as the C++ pair style (custom_src/pair_sph_adami.cpp); the tests check both.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike

#: kernel support radius in lattice spacings (paper: kappa h = 3.4 dx)
SUPPORT_FACTOR = 3.4
#: wall thickness in lattice layers: the smallest whole number >= the support
WALL_LAYERS = int(np.ceil(SUPPORT_FACTOR))


def w(r: ArrayLike, support: float) -> np.ndarray:
    """Wendland C4 kernel W(r) [1/m^3]; 495/(32 pi R^3) (1-q)^6 (1 + 6q + 35/3 q^2), q = r/R."""
    q = np.asarray(r, dtype=float) / support
    a = np.clip(1.0 - q, 0.0, None)
    return 495.0 / (32.0 * np.pi * support**3) * a**6 * (1.0 + 6.0 * q + 35.0 / 3.0 * q * q)


def dw(r: ArrayLike, support: float) -> np.ndarray:
    """dW/dr [1/m^4]; -495/(32 pi R^4) (56/3) q (1-q)^5 (1 + 5q)."""
    q = np.asarray(r, dtype=float) / support
    a = np.clip(1.0 - q, 0.0, None)
    return -495.0 / (32.0 * np.pi * support**4) * (56.0 / 3.0) * q * a**5 * (1.0 + 5.0 * q)


def lattice_offsets(spacing: float, support: float) -> np.ndarray:
    """Offsets (m) of all simple cubic lattice sites within the support, the origin included."""
    n = int(np.ceil(support / spacing))
    k = np.arange(-n, n + 1)
    grid = np.stack(np.meshgrid(k, k, k, indexing="ij"), axis=-1).reshape(-1, 3) * spacing
    return grid[np.linalg.norm(grid, axis=1) < support]


def lattice_number_density(spacing: float, support: float) -> float:
    """``n0 = sum_j W(|x_j|)`` over the full sc lattice [1/m^3] (= 1.0009/dx^3 for R = 3.4 dx)."""
    return float(w(np.linalg.norm(lattice_offsets(spacing, support), axis=1), support).sum())


def lattice_laplacian_factor(spacing: float, support: float) -> float:
    """What the Morris viscous term gives for mu lap v on the full sc lattice, over mu lap v:
    ``-(1/n0) sum_j (z_j^2) dW/dr / r`` (any axis; 1 in the continuum, where the kernel's
    second moment is exact). 0.99791 for R = 3.4 dx: the discrete operator acts like a
    viscosity that much lower, so lammps-susp gives the pair style mu over this factor."""
    offsets = lattice_offsets(spacing, support)
    r = np.linalg.norm(offsets, axis=1)
    away = r > 0.0
    f = dw(r[away], support) / r[away]
    n0 = lattice_number_density(spacing, support)
    return float(-(offsets[away, 2] ** 2 * f).sum() / n0)


def central_lattice_moments(
    spacing: float, support: float, weight: Callable[[np.ndarray], np.ndarray] | None = None
) -> tuple[float, float]:
    """What the central viscous form (``viscous central``: 5 (e_ij . v_ij) e_ij in place of
    the Morris term's v_ij) gives on the full sc lattice over the continuum's operator
    mu (lap v + 2 grad div v), for a shear along the lattice axes (v_x(z)) and for a
    longitudinal gradient (v_x(x)): ``5 S_xz`` and ``5 S_xx / 3`` with
    ``S_ab = -(1/n0) sum_j w(q_j) a_j^2 b_j^2 / r_j^2 dW/dr / r_j``. Both are 1 where the
    lattice's fourth moments are isotropic (S_xx = 3 S_xz), as in the continuum; 0.929 and
    1.044 for R = 3.4 dx. ``weight``: a radial factor w(q), q = r/R, on every pair (1)."""
    offsets = lattice_offsets(spacing, support)
    r = np.linalg.norm(offsets, axis=1)
    away = r > 0.0
    x, z, r = offsets[away, 0], offsets[away, 2], r[away]
    f = -dw(r, support) / r / r**2
    if weight is not None:
        f = f * weight(r / support)
    n0 = lattice_number_density(spacing, support)
    return float(5.0 * (f * x**2 * z**2).sum() / n0), float(5.0 / 3.0 * (f * x**4).sum() / n0)


def mixed_viscous_lattice_factor(spacing: float, support: float, beta: float) -> float:
    """What the viscous term 1 - beta times the Morris term plus beta times its central form
    (``viscous mixed beta``) gives on the full sc lattice for a shear along the lattice axes,
    over the continuum's mu: ``(1 - beta) lattice_laplacian_factor + beta 5 S_xz``
    (central_lattice_moments). The channel's shear flows are along the lattice axes, so
    lammps-susp gives the pair style mu over this factor: their viscosity is then mu."""
    morris = lattice_laplacian_factor(spacing, support)
    if beta == 0.0:
        return morris
    shear, _ = central_lattice_moments(spacing, support)
    return (1.0 - beta) * morris + beta * shear


def viscous_stiffness(spacing: float, support: float, beta: float, points: int = 17) -> float:
    """The largest rate of the viscous term 1 - beta Morris + beta central on the sc lattice
    over the Morris term's: the largest eigenvalue over wave vectors k and polarisations of
    its symbol, ``(1 - beta) 2 S(k) I + beta 10 T(k)`` with ``S(k) = sum_j F_j (1 - cos k.x_j)``,
    ``T(k) = sum_j F_j (1 - cos k.x_j) e_j e_j^T``, ``F = -dW/dr / r`` (k on a grid of
    ``points`` per axis over the Brillouin zone's octant, its edges included: by the lattice's
    symmetry that covers it). The
    time step's viscous limit is this many times shorter than the Morris term's (1 for beta =
    0; the continuum's longitudinal modes would say 1 + 2 beta)."""
    offsets = lattice_offsets(spacing, support)
    r = np.linalg.norm(offsets, axis=1)
    away = r > 0.0
    x, r = offsets[away], r[away]
    f = -dw(r, support) / r
    e = x / r[:, None]
    grid = np.linspace(0.0, np.pi / spacing, points)
    k = np.stack(np.meshgrid(grid, grid, grid, indexing="ij"), axis=-1).reshape(-1, 3)
    c = 1.0 - np.cos(k @ x.T)  # (k, j)
    s = c @ f
    t = np.einsum("kj,j,ja,jb->kab", c, f, e, e)
    symbol = (1.0 - beta) * 2.0 * s[:, None, None] * np.eye(3) + beta * 10.0 * t
    return float(np.linalg.eigvalsh(symbol).max() / (2.0 * s.max()))
