"""lammps-susp build-lammps: its refusals, the pruning of KOKKOS styles, the Kokkos alias, and
(with a build in the cache) that the same inputs find the same build without rebuilding."""

from __future__ import annotations

import time
from pathlib import Path

import pytest

from helpers import run_cli
from lammps_susp import lammps_build
from lammps_susp.errors import SetupError


@pytest.mark.parametrize(
    "args,message",
    [
        (["--kokkos", "openmp", "--arch", "HOPPER90"], "--arch is for --kokkos cuda"),
        (["--kokkos", "cuda", "--arch", "hopper-90"], "--arch must be a Kokkos GPU architecture"),
        (
            ["--kokkos", "openmp", "--lammps-source", "/nonexistent/lammps"],
            "LAMMPS source /nonexistent/lammps does not exist",
        ),
    ],
)
def test_refusals_are_one_line(args, message):
    proc = run_cli("build-lammps", *args)
    assert proc.returncode == 1, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], proc.stderr


def test_a_folder_that_is_not_lammps_is_named(tmp_path):
    (tmp_path / "src").mkdir()
    proc = run_cli(
        "build-lammps",
        "--kokkos",
        "openmp",
        "--lammps-source",
        tmp_path,
        "--kokkos-source",
        tmp_path,
    )
    assert proc.returncode == 1
    assert "is not a LAMMPS source tree with the KOKKOS package" in proc.stderr


def test_unknown_backend_is_refused_by_the_parser():
    proc = run_cli("build-lammps", "--kokkos", "sycl")
    assert proc.returncode == 2 and "invalid choice: 'sycl'" in proc.stderr


def test_pruning_keeps_the_needed_styles_and_what_they_include(tmp_path):
    k = tmp_path / "KOKKOS"
    k.mkdir()
    files = {
        "kokkos.cpp": "",
        "kokkos.h": "",  # the package's core
        "fix_nve_kokkos.cpp": '#include "fix_nve_kokkos.h"\n',
        "fix_nve_kokkos.h": "",
        "pair_hybrid_kokkos.cpp": '#include "pair_lj_helper_kokkos.h"\n',
        "pair_hybrid_kokkos.h": "",
        "pair_lj_helper_kokkos.h": "",  # included: kept
        "pair_lj_cut_kokkos.cpp": "",
        "pair_lj_cut_kokkos.h": "",  # unused: removed
        "angle_harmonic_kokkos.cpp": "",
        "npair_kokkos.cpp": "",
    }
    for name, text in files.items():
        (k / name).write_text(text)
    removed = lammps_build.prune_kokkos_styles(k)
    assert removed == [
        "angle_harmonic_kokkos.cpp",
        "pair_lj_cut_kokkos.cpp",
        "pair_lj_cut_kokkos.h",
    ]
    assert sorted(p.name for p in k.iterdir()) == sorted(set(files) - set(removed))


def test_the_kokkos_alias_is_added_once(tmp_path):
    rel, anchor, line = lammps_build.MIRROR_PATCH
    (tmp_path / "src" / "KOKKOS").mkdir(parents=True)
    (tmp_path / "src" / "KOKKOS" / "x_kokkos.h").write_text("typename T::host_mirror_type m;")
    target = tmp_path / "lib" / "kokkos" / rel
    target.parent.mkdir(parents=True)
    target.write_text("class UnorderedMap {\n" + anchor + "};\n")
    assert lammps_build.patch_kokkos(tmp_path) is True
    assert target.read_text().count(line) == 1
    assert lammps_build.patch_kokkos(tmp_path) is False
    assert target.read_text().count(line) == 1


def _default_build():
    try:
        return lammps_build.cached_build("openmp") if lammps_build.shared_sources() else None
    except SetupError:
        return None


@pytest.mark.kokkos
@pytest.mark.skipif(
    _default_build() is None, reason="no OpenMP KOKKOS build of the shared sources in the cache"
)
def test_the_same_inputs_find_the_same_build():
    cached = _default_build()
    start = time.perf_counter()
    found = lammps_build.build("openmp", progress=False)
    assert time.perf_counter() - start < 120  # digests of the sources, no compiling
    assert found.folder == cached.folder and Path(found.plugin).exists()
