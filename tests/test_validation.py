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


#: the example with the viscous term's bulk viscosity zeta = mu/3 (a third of it the central
#: form: [fluid] bulk_viscosity_ratio), on the CPU styles
BULK = "cpu, zeta = mu/3"


def _run(example: str, backend: str, tmp_path_factory):
    kokkos = _KOKKOS[0].folder if backend == "kokkos" else False
    folder = tmp_path_factory.mktemp("kokkos" if backend == "kokkos" else "cpu")
    scene = EXAMPLES / example
    if backend == BULK:
        text = scene.read_text(encoding="utf-8")
        assert "\n[fluid]\n" in text
        scene = folder / example
        scene.write_text(
            text.replace("\n[fluid]\n", "\n[fluid]\nbulk_viscosity_ratio = 0.3333333333333333\n"),
            encoding="utf-8",
        )
    return run(scene, folder / "out", progress=False, kokkos=kokkos)


@pytest.fixture(scope="module", params=BACKENDS)
def couette(request, tmp_path_factory):
    return _run("couette-startup.toml", request.param, tmp_path_factory)


@pytest.fixture(scope="module", params=BACKENDS)
def poiseuille(request, tmp_path_factory):
    return _run("poiseuille-startup.toml", request.param, tmp_path_factory)


@pytest.fixture(scope="module")
def couette_bulk(tmp_path_factory):
    return _run("couette-startup.toml", BULK, tmp_path_factory)


@pytest.fixture(scope="module")
def poiseuille_bulk(tmp_path_factory):
    return _run("poiseuille-startup.toml", BULK, tmp_path_factory)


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


def test_couette_with_the_bulk_viscosity_against_series(couette_bulk):
    """[fluid] bulk_viscosity_ratio = 1/3 (a third of the viscous term the central form): the
    start-up and the steady profile within the same 0.5 % of U as the Morris term."""
    test_couette_startup_against_series(couette_bulk)
    test_couette_steady_profile(couette_bulk)


@pytest.mark.xfail(
    strict=True,
    reason="with a third of the viscous term the central form the wall stress is 1.4 % high "
    "at 0.8 s and 0.2 % at 1 s (docs/validation.md): its part of the viscosity depends on the "
    "particles' arrangement, which the shear deforms",
)
def test_single_phase_relative_viscosity_with_the_bulk_viscosity_is_one(couette_bulk):
    """The same 0.3 % as the Morris term's, from 0.8 s."""
    test_single_phase_relative_viscosity_is_one(couette_bulk)


@pytest.mark.xfail(
    strict=True,
    reason="with a third of the viscous term the central form the centre line is 0.6 % slow "
    "from 0.5 s (docs/validation.md)",
)
def test_poiseuille_startup_centreline_with_the_bulk_viscosity(poiseuille_bulk):
    """The same 0.5 % of u_max as the Morris term's, 5 times."""
    test_poiseuille_startup_centreline(poiseuille_bulk)
