"""Running: the output contract, the overwrite guard, MPI ranks, the CLI."""

import json

import numpy as np
import pandas as pd
import pytest

from helpers import modified, run_cli
from lammps_susp import OutputExistsError, analysis, run, scene_from_dict

SMALL = modified("run.end_time", 0.05)  # resolution 20, 8 x 8 sites across: 1792 particles

SUMMARY_KEYS = {
    "scene",
    "n_particles",
    "n_steps",
    "dt",
    "end_time",
    "wall_time_s",
    "atom_steps_per_s",
    "n_ranks",
    "lammps_version",
    "status",
}


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    return run(scene_from_dict(SMALL), tmp_path_factory.mktemp("serial") / "out", progress=False)


def test_output_files_exist(serial):
    for name in (
        "input.lmp",
        "log.lammps",
        "particles.lammpstrj",
        "profile.csv",
        "rheology.csv",
        "summary.json",
    ):
        assert (serial.out / name).stat().st_size > 0, name


def test_summary_contract(serial):
    s = json.loads((serial.out / "summary.json").read_text())
    assert SUMMARY_KEYS <= set(s)
    assert s["status"] == "ok" and s["n_ranks"] == 1
    assert s["n_particles"] == {"total": 1792, "fluid": 1280, "wall_bottom": 256, "wall_top": 256}
    assert s["n_steps"] * s["dt"] == pytest.approx(s["end_time"]) and s["end_time"] >= 0.05
    assert s["atom_steps_per_s"] == pytest.approx(1792 * s["n_steps"] / s["wall_time_s"])
    assert s["lammps_version"] == "20250722"


def test_profile_contract(serial):
    df = pd.read_csv(serial.out / "profile.csv")
    assert list(df.columns) == ["time", "z", "vx"]
    times = np.sort(df.time.unique())
    s = serial.summary
    assert np.allclose(times, np.arange(len(times)) * s["output_interval"], rtol=0, atol=1e-12)
    for _, g in df.groupby("time"):
        # slab centres (k + 1/2) dx, from the bottom wall's surface z = 0 to the top's z = H
        assert np.allclose(g.z, (np.arange(20) + 0.5) * 5e-4, rtol=0, atol=1e-12)
    late = df[df.time == times[-1]]
    assert late.vx.iloc[0] < 0 < late.vx.iloc[-1]  # bottom wall moves -x, top +x


def test_dump_reads_with_mdanalysis(serial):
    u = analysis.particles(serial.out)
    assert len(u.atoms) == 1792 and len(u.trajectory) == serial.summary["n_outputs"]
    ts = u.trajectory[0]
    density = ts.data["density"]
    fluid = u.atoms.types == "1"
    # mass = rho0/n0: the summed density is exactly rho0 on the undisturbed lattice
    assert np.allclose(density[fluid], 1000.0, rtol=1e-12)
    # and the pressure the background pressure p0 = 0.05 rho0 c^2 = 0.5 Pa (c = 0.1 m/s)
    assert np.allclose(ts.data["pressure"][fluid], 0.5, rtol=1e-10)
    # a single-phase scene: no transport velocity, and the record says so
    assert serial.summary["transport_pressure"] == 0.0 == serial.summary["transport_shift"]


def test_profile_vs_theory(serial):
    df = analysis.profile_vs_theory(serial.out)
    late = df[df.time == df.time.max()]
    assert np.abs(late.error).max() < 0.02 * 0.01


def test_existing_results_are_never_overwritten_silently(serial):
    before = (serial.out / "summary.json").read_text()
    with pytest.raises(OutputExistsError, match="already holds results of an earlier run"):
        run(scene_from_dict(SMALL), serial.out, progress=False)
    assert (serial.out / "summary.json").read_text() == before


def test_overwrite_replaces_results(tmp_path):
    out = tmp_path / "out"
    run(scene_from_dict(modified("run.end_time", 0.005)), out, progress=False)
    (out / "notes.txt").write_text("mine")
    result = run(
        scene_from_dict(modified("run.end_time", 0.01)), out, overwrite=True, progress=False
    )
    assert result.summary["end_time"] >= 0.01
    assert (out / "notes.txt").read_text() == "mine"


def test_folder_with_other_files_is_refused(tmp_path):
    (tmp_path / "data.txt").write_text("x")
    with pytest.raises(OutputExistsError, match="1 other file"):
        run(scene_from_dict(SMALL), tmp_path, progress=False)


@pytest.mark.mpi
def test_two_ranks_give_the_serial_profile(serial, tmp_path):
    result = run(scene_from_dict(SMALL), tmp_path / "np2", np=2, progress=False)
    assert result.summary["n_ranks"] == 2 and result.summary["status"] == "ok"
    a, b = serial.profile(), result.profile()
    assert a.shape == b.shape
    assert np.abs(a.vx - b.vx).max() <= 1e-10 * 0.01


def test_two_openmp_threads_give_the_serial_profile(serial, tmp_path):
    """--threads 2: sph/adami/omp and LAMMPS's /omp fixes; only summation order differs."""
    result = run(scene_from_dict(SMALL), tmp_path / "t2", threads=2, progress=False)
    assert result.summary["threads"] == 2 and result.summary["status"] == "ok"
    assert "sph/adami/omp" in (result.out / "log.lammps").read_text()
    a, b = serial.profile(), result.profile()
    assert a.shape == b.shape
    assert np.abs(a.vx - b.vx).max() <= 1e-10 * 0.01


def test_cli_run_without_scene_runs_the_builtin_couette(tmp_path):
    proc = run_cli("run", "--no-progress", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    out = tmp_path / "runs" / "couette-001"
    assert json.loads((out / "summary.json").read_text())["status"] == "ok"
    assert "couette-001" in proc.stdout
    again = run_cli("run", "--no-progress", cwd=tmp_path)  # a new folder, never overwriting
    assert again.returncode == 0 and (tmp_path / "runs" / "couette-002").is_dir()


def test_cli_refuses_existing_output_with_exit_2(serial):
    proc = run_cli("run", "-o", serial.out)
    assert proc.returncode == 2
    assert len(proc.stderr.strip().splitlines()) == 1 and "--overwrite" in proc.stderr


def test_cli_bad_arguments_one_line(tmp_path):
    for args in (["run", "--np", "0"], ["run", "--bogus"], ["frobnicate"]):
        proc = run_cli(*args, cwd=tmp_path)
        assert proc.returncode == 2, args
        assert len(proc.stderr.strip().splitlines()) == 1 and "Traceback" not in proc.stderr


def test_cli_render_prints_the_input():
    proc = run_cli("render")
    assert proc.returncode == 0
    assert "pair_style      sph/adami" in proc.stdout and proc.stdout.rstrip().endswith(
        'if              "${driver} == no" then "run 700"'
    )


def test_cli_info():
    proc = run_cli("info")
    assert proc.returncode == 0 and "loaded: sph/adami" in proc.stdout
