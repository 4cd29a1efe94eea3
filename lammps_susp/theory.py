"""Exact and classical results that simulations are checked against (pure functions, SI units).

Sources (the manual's Model page states each): Morris, Fox & Zhu 1997 (start-up flows);
Jeffery 1922 and Bretherton 1962 (orbits); Einstein 1906 (dilute viscosity).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

#: most series terms summed; fewer are needed once the decay exp(-n^2 pi^2 nu t/L^2) is below
#: 1e-16 (at t = 0 the exact initial state, rest, is returned instead of the series)
MAX_SERIES_TERMS = 20000


def _terms(t: float, nu: float, height: float) -> int:
    """Terms after which exp(-n^2 pi^2 nu t/L^2) < 1e-16."""
    tau = np.pi**2 * nu * t / height**2
    return int(min(MAX_SERIES_TERMS, np.ceil(np.sqrt(37.0 / tau)) + 1))


def couette_steady(z: ArrayLike, height: float, u_bottom: float, u_top: float) -> np.ndarray:
    """Steady plane Couette flow u = U_b + (U_t - U_b) z/L, walls at z = 0 and z = height [m/s].

    Also the profile at every time of a run started with it (``[fluid] initial_velocity =
    "couette"``): it is a steady solution, so it stays.
    """
    z = np.asarray(z, dtype=float)
    return u_bottom + (u_top - u_bottom) * z / height


def poiseuille_steady(z: ArrayLike, height: float, nu: float, accel: float) -> np.ndarray:
    """Steady plane Poiseuille flow F z (L - z)/(2 nu) driven by a body force F [m/s]."""
    z = np.asarray(z, dtype=float)
    return accel * z * (height - z) / (2.0 * nu)


def couette_startup(
    z: ArrayLike, t: float, height: float, nu: float, u_bottom: float, u_top: float
) -> np.ndarray:
    """Plane Couette flow started impulsively from rest, walls at z = 0 and z = height [m/s].

    u = U_b + (U_t - U_b) z/L + sum_n 2/(n pi) (U_t (-1)^n - U_b) sin(n pi z/L)
        exp(-n^2 pi^2 nu t/L^2)
    """
    z = np.asarray(z, dtype=float)
    if t <= 0.0:
        return np.where(z <= 0.0, u_bottom, np.where(z >= height, u_top, 0.0))
    zeta = z / height
    u = u_bottom + (u_top - u_bottom) * zeta
    n = np.arange(1, _terms(t, nu, height) + 1)[:, None]
    coeff = 2.0 / (n * np.pi) * (u_top * (-1.0) ** n - u_bottom)
    decay = np.exp(-((n * np.pi) ** 2) * nu * t / height**2)
    return u + np.sum(coeff * np.sin(n * np.pi * zeta.ravel()[None, :]) * decay, axis=0).reshape(
        z.shape
    )


def poiseuille_startup(
    z: ArrayLike, t: float, height: float, nu: float, accel: float
) -> np.ndarray:
    """Plane Poiseuille flow started from rest by a body force ``accel`` [m/s^2], walls at rest.

    u = F z (L - z)/(2 nu) - sum_{n>=0} 4 F L^2/(nu pi^3 (2n+1)^3) sin((2n+1) pi z/L)
        exp(-(2n+1)^2 pi^2 nu t/L^2)
    """
    z = np.asarray(z, dtype=float)
    if t <= 0.0:
        return np.zeros_like(z)
    steady = accel * z * (height - z) / (2.0 * nu)
    k = (2 * np.arange(_terms(t, nu, height)) + 1)[:, None]
    coeff = 4.0 * accel * height**2 / (nu * np.pi**3 * k**3)
    decay = np.exp(-((k * np.pi) ** 2) * nu * t / height**2)
    series = np.sum(coeff * np.sin(k * np.pi * z.ravel()[None, :] / height) * decay, axis=0)
    return steady - series.reshape(z.shape)


def poiseuille_centreline(height: float, nu: float, accel: float) -> float:
    """Steady centre-line speed F L^2 / (8 nu) [m/s]."""
    return accel * height**2 / (8.0 * nu)


def shear_rate(top: Sequence[float], bottom: Sequence[float], height: float) -> float:
    """gamma_dot = (U_top - U_bottom)/H along x [1/s] of walls moving at the velocities
    ``top`` and ``bottom`` (vectors) a height H apart."""
    return (top[0] - bottom[0]) / height


def jeffery_period(aspect_ratio: float, shear_rate: float) -> float:
    """Full Jeffery period T = 2 pi/gamma_dot (r_e + 1/r_e) [s] (eq. 28)."""
    return 2.0 * np.pi / shear_rate * (aspect_ratio + 1.0 / aspect_ratio)


def jeffery_rate(phi: ArrayLike, aspect_ratio: float, shear_rate: float) -> np.ndarray:
    """dphi/dt = gamma_dot/(r_e^2 + 1) (r_e^2 cos^2 phi + sin^2 phi) [1/s] (eq. 27)."""
    phi = np.asarray(phi, dtype=float)
    r2 = aspect_ratio**2
    return shear_rate / (r2 + 1.0) * (r2 * np.cos(phi) ** 2 + np.sin(phi) ** 2)


def strain_coefficient(aspect_ratio: float) -> float:
    """lambda = (r_e^2 - 1)/(r_e^2 + 1): eq. 27 reads dphi/dt = gamma_dot/2 (1 + lambda cos 2 phi)."""
    r2 = aspect_ratio**2
    return (r2 - 1.0) / (r2 + 1.0)


def aspect_ratio_from_strain_coefficient(lam: float) -> float:
    """r_e of the spheroid whose eq. 27 has the coefficient lambda (``|lambda| < 1``)."""
    if not -1.0 < lam < 1.0:
        raise ValueError(f"strain coefficient {lam} outside (-1, 1): no spheroid has it")
    return float(np.sqrt((1.0 + lam) / (1.0 - lam)))


def jeffery_angle(t: ArrayLike, aspect_ratio: float, shear_rate: float) -> np.ndarray:
    """phi(t) with phi(0) = 0, unwrapped: tan phi = r_e tan(gamma_dot t/(r_e + 1/r_e))."""
    t = np.asarray(t, dtype=float)
    psi = shear_rate * t / (aspect_ratio + 1.0 / aspect_ratio)
    turns = np.floor(psi / np.pi + 0.5)
    return np.arctan(aspect_ratio * np.tan(psi - turns * np.pi)) + turns * np.pi


def equivalent_aspect_ratio(period: float, shear_rate: float) -> float:
    """r_e >= 1 of a spheroid with Jeffery period ``period`` (Bretherton 1962).

    X = gamma_dot T/(2 pi), r_e = (X + sqrt(X^2 - 4))/2; the oblate equivalent is 1/r_e.
    """
    x = shear_rate * period / (2.0 * np.pi)
    if x < 2.0:
        raise ValueError(
            f"a period of {period} s at shear rate {shear_rate} 1/s is shorter "
            "than a sphere's (4 pi/gamma_dot): no spheroid has it"
        )
    return 0.5 * (x + np.sqrt(x * x - 4.0))


def einstein_relative_viscosity(volume_fraction: float) -> float:
    """Dilute suspension of spheres: mu_r = 1 + 2.5 phi (Einstein 1906)."""
    return 1.0 + 2.5 * volume_fraction
