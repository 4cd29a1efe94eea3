"""Validation against exact solutions (docs/model.md, "Exact results").

Both scenes are the examples (examples/*.toml): H = 0.01 m, resolution 20 (dx = 0.5 mm),
8 x 8 lattice sites across the periodic box, nu = 1e-4 m^2/s, c = 0.1 m/s, p0 = 0.5 Pa.
Each runs on the CPU styles and, when a KOKKOS build is in the cache, on the /kk styles
(--kokkos). Profiles are the mean fluid x-velocity in slabs one lattice spacing thick (profile.csv),
compared with the series at the slabs' centres, z measured from the walls' fluid-side
surfaces. The errors measured, and those of an independent implementation of the model,
are on docs/validation.md.
"""

import numpy as np
import pandas as pd
import pytest

from helpers import EXAMPLES
from lammps_susp import lammps_build, run, theory

pytestmark = pytest.mark.validation

H, NU = 0.01, 1.0e-4


def _profiles(result):
    return {round(t, 10): g for t, g in result.profile().groupby("time")}


_KOKKOS = lammps_build.find_builds("openmp")
#: every validation on the CPU styles and on the /kk styles of a KOKKOS build (tests/test_kokkos.py)
BACKENDS = [
    "cpu",
    pytest.param(
        "kokkos",
        marks=[
            pytest.mark.kokkos,
            pytest.mark.skipif(
                not _KOKKOS,
                reason="no KOKKOS build of LAMMPS: lammps-susp build-lammps --kokkos openmp",
            ),
        ],
    ),
]


def _run(example: str, backend: str, tmp_path_factory):
    kokkos = _KOKKOS[0].folder if backend == "kokkos" else False
    return run(
        EXAMPLES / example, tmp_path_factory.mktemp(backend) / "out", progress=False, kokkos=kokkos
    )


@pytest.fixture(scope="module", params=BACKENDS)
def couette(request, tmp_path_factory):
    return _run("couette-startup.toml", request.param, tmp_path_factory)


@pytest.fixture(scope="module", params=BACKENDS)
def poiseuille(request, tmp_path_factory):
    return _run("poiseuille-startup.toml", request.param, tmp_path_factory)


def test_couette_startup_against_series(couette):
    """Max error over the slabs at most 0.5 % of the wall speed U = 0.01 m/s, at 4 times
    (seen: at most 0.12 %, at t = 0.05 s)."""
    profiles = _profiles(couette)
    u = 0.01
    for t in (0.05, 0.1, 0.2, 0.5):
        g = profiles[t]
        exact = theory.couette_startup(g.z.to_numpy(), t, H, NU, -u, u)
        error = np.abs(g.vx.to_numpy() - exact).max() / u
        assert error <= 0.005, f"t = {t}: max error {error:.2%} of U"


def test_couette_steady_profile(couette):
    """At t = 1 s = H^2/nu (transient below 1e-4 U) the profile is linear within 0.5 % of U
    (seen: 0.08 %)."""
    g = _profiles(couette)[1.0]
    u = 0.01
    linear = -u + 2.0 * u * g.z.to_numpy() / H
    error = np.abs(g.vx.to_numpy() - linear).max() / u
    assert error <= 0.005, f"steady max error {error:.2%} of U"
    assert len(g) == 20


def test_poiseuille_startup_centreline(poiseuille):
    """Centre-line speed (mean of the two slabs beside z = H/2) within 0.5 % of u_max, 5
    times (seen: +0.08 % at 0.05 s to +0.44 % at 1 s; without the lattice's viscosity
    factor, lammps_susp.kernel.lattice_laplacian_factor, +0.65 %)."""
    profiles = _profiles(poiseuille)
    g_x = 0.08
    u_max = theory.poiseuille_centreline(H, NU, g_x)
    for t in (0.05, 0.1, 0.2, 0.5, 1.0):
        g = profiles[t]
        z = g.z.to_numpy()
        centre = np.abs(z - H / 2) < 0.6 * H / 20
        assert centre.sum() == 2
        measured = g.vx.to_numpy()[centre].mean()
        exact = theory.poiseuille_startup(z[centre], t, H, NU, g_x).mean()
        error = abs(measured - exact) / u_max
        assert error <= 0.005, f"t = {t}: centre-line error {error:.2%} of u_max"


def test_single_phase_relative_viscosity_is_one(couette):
    """The x-force on each wall gives the wall shear stress; at steady state (t >= 0.8 s)
    effective viscosity / mu within 0.3 % of 1 (seen: 0.9988; 0.9967 without the lattice's
    viscosity factor, lammps_susp.kernel.lattice_laplacian_factor), the same on both walls."""
    df = pd.read_csv(couette.out / "rheology.csv")
    assert list(df.columns) == [
        "time",
        "shear_stress_top",
        "shear_stress_bottom",
        "effective_viscosity",
        "relative_viscosity",
    ]
    steady = df[df.time >= 0.8 - 1e-9]
    assert len(steady) >= 4
    assert np.all(np.abs(steady.relative_viscosity - 1.0) <= 0.003)
    np.testing.assert_allclose(steady.shear_stress_top, steady.shear_stress_bottom, rtol=1e-3)
    # the stress itself: mu gamma_dot = 0.1 Pa s * 2 1/s
    np.testing.assert_allclose(steady.shear_stress_top, 0.2, rtol=0.003)
