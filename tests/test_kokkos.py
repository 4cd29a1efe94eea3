"""The KOKKOS styles against the CPU styles, inside one KOKKOS build of LAMMPS, and runs with
--kokkos through the package.

Needs a KOKKOS build with the OpenMP backend in the cache (``lammps-susp build-lammps
--kokkos openmp``; .ci/run makes one): without it every test here is skipped with that
reason. The CPU styles are compared with the /kk styles inside the same build, because the
PyPI wheel is another LAMMPS version. The static fields agree to round-off (the full
neighbour lists of the /kk styles sum in another order): 1e-12 relative is asked; short runs
to 1e-8 relative.
"""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from helpers import EXAMPLES, cli_command, run_cli
from lammps_susp import lammps_build, run, scene_from_dict

HERE = Path(__file__).resolve().parent
BUILDS = lammps_build.find_builds("openmp")
pytestmark = [
    pytest.mark.kokkos,
    pytest.mark.skipif(
        not BUILDS,
        reason="no KOKKOS build of LAMMPS in the cache: lammps-susp build-lammps --kokkos openmp",
    ),
]


@pytest.fixture(scope="module")
def build():
    return BUILDS[0]


def _cases(build, what: str, out: Path) -> None:
    proc = subprocess.run(
        [sys.executable, str(HERE / "kokkos_cases.py"), str(build.folder), what, str(out)],
        capture_output=True,
        text=True,
        timeout=900,
        env={**__import__("os").environ, "OMP_PROC_BIND": "false"},
    )
    assert proc.returncode == 0, proc.stderr[-3000:]


def _rel(a, b) -> float:
    scale = np.abs(a).max()
    return float(np.abs(a - b).max() / scale) if scale > 0 else float(np.abs(a - b).max())


@pytest.fixture(scope="module")
def forces(build, tmp_path_factory):
    out = tmp_path_factory.mktemp("kokkos") / "forces.npz"
    _cases(build, "forces", out)
    return dict(np.load(out))


@pytest.mark.parametrize(
    "config", ["channel", "rigid", "two_bodies", "transport", "mixed", "mixed_rigid"]
)
@pytest.mark.parametrize("mode", ["kk1", "kk2"])
def test_kk_styles_give_the_cpu_styles_fields(forces, config, mode):
    """Forces, number densities, pressures (p* of solids), solid fractions; with two bodies
    in contact also the global virial and the repulsion's energy; with the keyword transport
    also the transport velocity's force; mixed: the keyword viscous mixed 0.3 (the CPU
    style's scalar loops, which test_pair_sph_adami checks against NumPy)."""
    keys = (
        ["f", "n", "p", "solid_fraction"]
        + (["virial", "pe"] if config == "two_bodies" else [])
        + (["transport"] if config == "transport" else [])
    )
    for key in keys:
        cpu, kk = forces[f"{config}/cpu/{key}"], forces[f"{config}/{mode}/{key}"]
        assert cpu.shape == kk.shape and np.abs(cpu).max() > 0.0, key
        assert _rel(cpu, kk) < 1e-12, (key, _rel(cpu, kk))
    np.testing.assert_array_equal(forces[f"{config}/cpu/id"], forces[f"{config}/{mode}/id"])


def test_the_two_bodies_touch(forces):
    """The contact case has a repulsion to compare: its energy is not zero."""
    assert forces["two_bodies/cpu/pe"][0] > 0.0


@pytest.fixture(scope="module")
def runs(build, tmp_path_factory):
    out = tmp_path_factory.mktemp("kokkos-runs")
    _cases(build, "runs", out)
    return out, dict(np.load(out / "runs.npz"))


@pytest.mark.parametrize("scene", ["couette", "sphere", "sphere-transport"])
def test_short_runs_equal_their_cpu_runs(runs, scene):
    """The CPU input on the CPU styles and the KOKKOS input (compute sph/adami/atom,
    force/sum/kk, ave/time/kk) on the /kk styles: positions, velocities, the slab profile,
    the wall forces and the bodies' state agree to 1e-8; with the transport velocity too
    (fix sph/adami/transport/kk on the /kk style's force)."""
    out, arrays = runs
    if scene == "sphere-transport":
        assert "sph/adami/transport/kk" in arrays[f"{scene}/kk1/fixes"]
        assert "sph/adami/transport" in arrays[f"{scene}/cpu/fixes"]
    for key in ("x", "v"):
        assert _rel(arrays[f"{scene}/cpu/{key}"], arrays[f"{scene}/kk1/{key}"]) < 1e-8, key
    for raw in ("profile.lammps", "rheology.lammps") + (
        ("bodies.lammps",) if "sphere" in scene else ()
    ):
        a = _numbers(out / f"{scene}-cpu" / raw)
        b = _numbers(out / f"{scene}-kk1" / raw)
        assert a.shape == b.shape and a.size > 0, raw
        assert np.abs(a - b).max() <= 1e-8 * np.abs(a).max(), raw


def test_the_transport_velocity_moves_the_fluid_in_both_runs(runs):
    """The transport-velocity run is not the plain one: the fluid atoms are elsewhere (by far
    more than the 1e-8 the two inputs agree to)."""
    _, arrays = runs
    for mode in ("cpu", "kk1"):
        plain, moved = arrays[f"sphere/{mode}/x"], arrays[f"sphere-transport/{mode}/x"]
        assert np.abs(moved - plain).max() > 1e-4 * 5e-4, mode  # 1e-4 dx


def _numbers(path: Path) -> np.ndarray:
    rows = []
    for line in path.read_text().splitlines():
        parts = line.split()
        try:
            rows.append([float(p) for p in parts])
        except ValueError:
            continue
    width = max(len(r) for r in rows)
    return np.array([r + [0.0] * (width - len(r)) for r in rows])


# ---------------------------------------------------------------- through the package


@pytest.fixture(scope="module")
def couette_kokkos(build, tmp_path_factory):
    return run(
        EXAMPLES / "couette-startup.toml",
        tmp_path_factory.mktemp("kk-couette") / "out",
        progress=False,
        kokkos=build.folder,
    )


def test_a_kokkos_run_keeps_the_output_folder_contract(couette_kokkos, build):
    out = couette_kokkos.out
    names = {p.name for p in out.iterdir()}
    assert {
        "input.lmp",
        "job.json",
        "summary.json",
        "profile.csv",
        "rheology.csv",
        "particles.lammpstrj",
        "log.lammps",
    } <= names
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "ok" and summary["kokkos"]["backend"] == "openmp"
    assert summary["kokkos"]["build"] == str(build.folder)
    assert "sph/adami/atom" in (out / "input.lmp").read_text()
    assert "fix             sph_fields" not in (out / "input.lmp").read_text()
    # the dump's per-atom fields under the same column names as a CPU run's
    header = (out / "particles.lammpstrj").read_text().splitlines()[8]
    assert header.endswith("density pressure solid_fraction")


def test_cli_runs_on_the_kokkos_build_and_says_so(tmp_path, build):
    proc = run_cli(
        "run", "-o", tmp_path / "out", "--kokkos", build.folder, "--no-progress", "--threads", "2"
    )
    assert proc.returncode == 0, proc.stderr
    assert "on KOKKOS openmp" in proc.stdout
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["threads"] == 2 and summary["kokkos"]["backend"] == "openmp"


def test_gpus_without_a_cuda_build_is_one_line(tmp_path, build):
    proc = run_cli(
        "run", "-o", tmp_path / "out", "--kokkos", build.folder, "--gpus", "1", "--no-progress"
    )
    assert proc.returncode == 1
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "--gpus needs a CUDA build" in lines[0]
    assert not (tmp_path / "out").exists()


def test_resume_on_another_backend_is_refused(couette_kokkos):
    with pytest.raises(Exception, match="started on a KOKKOS build"):
        run(EXAMPLES / "couette-startup.toml", couette_kokkos.out, progress=False, resume=True)


def test_check_says_what_runs_where():
    proc = run_cli("check", EXAMPLES / "suspension-2-spheres.toml", "--kokkos", "cuda")
    assert proc.returncode == 0, proc.stderr
    text = proc.stdout
    assert "sph/adami/kk and repulsion/exp/kk on the GPU" in text
    assert "fix rigid/small has no KOKKOS variant" in text


def test_interrupted_kokkos_run_resumes(tmp_path, build):
    """A run stopped by its restart interval's end (end_time reached in two calls): the
    second call with --resume continues from the restart file on the same build."""
    data = {
        "scene": {"name": "kk-resume"},
        "domain": {"lx": 0.004, "ly": 0.004, "height": 0.005, "resolution": 10},
        "fluid": {"density": 1000.0, "viscosity": 0.1, "sound_speed": 0.1},
        "walls": {"speed": 0.01},
        "run": {"end_time": 0.04, "output_interval": 0.005, "restart_interval": 0.02},
    }
    full = run(scene_from_dict(data), tmp_path / "full", progress=False, kokkos=build.folder)
    part = run(scene_from_dict(data), tmp_path / "part", progress=False, kokkos=build.folder)
    # make 'part' look interrupted after its first restart: the outputs after it are cut
    # back by --resume, which then writes them again
    progress = json.loads((part.out / "progress.json").read_text())
    (part.out / "summary.json").unlink()
    resumed = run(scene_from_dict(data), part.out, progress=False, kokkos=build.folder, resume=True)
    assert resumed.summary["status"] == "ok" and progress["step"] < resumed.summary["n_steps"]
    a = pd.read_csv(full.out / "profile.csv")
    b = pd.read_csv(resumed.out / "profile.csv")
    assert a.shape == b.shape
    np.testing.assert_allclose(a.vx, b.vx, rtol=1e-8, atol=1e-12)


def test_sigterm_stops_a_kokkos_run_at_the_next_output_step(tmp_path, build):
    """fix susp/stop in a KOKKOS run (it reads no atom data): SIGTERM just after the output
    of step s, in chunks of 2100 steps, ends the run at an output step soon after s with a
    restart file there."""
    scene = tmp_path / "scene.toml"
    scene.write_text(
        "[scene]\nname='kk-signal'\n[domain]\nlx=0.004\nly=0.004\nheight=0.01\n"
        "resolution=20\n[fluid]\ndensity=1000.0\nviscosity=0.1\n[walls]\n"
        "speed=0.01\n[run]\nend_time=300.0\noutput_interval=0.01\n"
        "restart_interval=100.0\n"
    )
    out = tmp_path / "out"
    proc = subprocess.Popen(
        cli_command()
        + ["run", str(scene), "-o", str(out), "--kokkos", str(build.folder), "--no-progress"],
        text=True,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    deadline, seen = time.time() + 120, None
    while seen is None and time.time() < deadline and proc.poll() is None:
        try:
            rows = (out / "rheology.lammps").read_text().splitlines()
        except OSError:
            rows = []
        steps = [
            int(r.split()[0])
            for r in rows
            if r.strip() and not r.startswith("#") and len(r.split()) >= 3
        ]
        seen = next((st for st in steps if st > 42), None)
        time.sleep(0.005)
    assert seen is not None, proc.poll()
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 143 and "interrupted at step" in err, err
    summary = json.loads((out / "summary.json").read_text())
    step = summary["n_steps"]
    assert step % 14 == 0 and seen < step <= seen + 140 and step < 2100, (seen, step)
    progress = json.loads((out / "progress.json").read_text())
    assert progress["step"] == step


@pytest.mark.mpi
def test_two_ranks_give_one_rank_with_bodies(tmp_path, build):
    """Two spheres in shear on 1 and 2 ranks (the box split along x, so solid atoms and
    their p*, v* cross the rank boundary): the bodies' trajectories agree to 1e-8."""
    data = {
        "scene": {"name": "kk-ranks"},
        "domain": {"lx": 0.008, "ly": 0.004, "height": 0.005, "resolution": 10},
        "fluid": {
            "density": 1000.0,
            "viscosity": 0.1,
            "sound_speed": 0.1,
            "initial_velocity": "couette",
        },
        "walls": {"speed": 0.01},
        "bodies": [
            {"shape": "sphere", "radius": 0.001, "center": [0.0038, 0.002, 0.0018]},
            {
                "shape": "spheroid",
                "a": 0.0012,
                "b": 0.0008,
                "theta": 1.0,
                "phi": 0.3,
                "center": [0.0072, 0.002, 0.0032],
            },
        ],
        "run": {"end_time": 0.01, "output_interval": 0.005},
    }
    frames = {}
    for np_ in (1, 2):
        r = run(
            scene_from_dict(data),
            tmp_path / f"np{np_}",
            np=np_,
            progress=False,
            kokkos=build.folder,
        )
        assert r.summary["n_ranks"] == np_
        frames[np_] = pd.read_csv(tmp_path / f"np{np_}" / "bodies.csv")
    a, b = frames[1], frames[2]
    assert a.shape == b.shape and len(a) == 6
    for cols in (["x", "y", "z"], ["vx", "vy", "vz"], ["wx", "wy", "wz"]):
        scale = np.abs(a[cols].to_numpy()).max()
        assert scale > 0.0
        assert np.abs(a[cols].to_numpy() - b[cols].to_numpy()).max() <= 1e-8 * scale, cols
