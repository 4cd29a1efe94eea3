"""Restart and resume: a run killed mid-way continues from its newest restart file, and its
CSV outputs then equal those of an uninterrupted run, no row missing or duplicated."""

import copy
import json
import signal
import subprocess
import time

import numpy as np
import pandas as pd
import pytest

from helpers import cli_command, modified, run_cli
from lammps_susp import (
    OutputExistsError,
    SceneError,
    environment,
    outputs,
    rawfiles,
    run,
    scene_from_dict,
)
from lammps_susp.monitors import monitors
from lammps_susp.plan import prepare
from lammps_susp.render import render_input
from lammps_susp.runner import job_description

CHANNEL = modified("run.end_time", 0.3)
CHANNEL["run"].update(output_interval=0.01, restart_interval=0.03)


def with_bodies():
    data = copy.deepcopy(CHANNEL)
    data["domain"].update(lx=0.008, ly=0.008)
    data["fluid"]["initial_velocity"] = "couette"
    # particle dump every 2nd output, restarts every 3rd: some restarts fall between frames
    data["run"].update(
        end_time=0.06, output_interval=0.002, restart_interval=0.006, particles_interval=0.004
    )
    data["bodies"] = [
        {"shape": "sphere", "radius": 0.0012, "center": [0.0003, 0.004, 0.0035]},
        {
            "shape": "spheroid",
            "a": 0.0015,
            "b": 0.001,
            "center": [0.0045, 0.004, 0.0065],
            "theta": 1.0,
            "phi": 0.3,
        },
    ]
    return data


def start_and_kill(data, out, after_step):
    """The run of ``data`` in its own process, killed (SIGKILL) once a restart file at or
    after ``after_step`` exists, as a crash or a cluster's time limit would."""
    plan = prepare(scene_from_dict(data))
    outputs.prepare_folder(out, False)
    (out / outputs.INPUT).write_text(render_input(plan))
    (out / outputs.RESUME_INPUT).write_text(render_input(plan, resume=True))
    outputs.write_json(
        out / outputs.JOB,
        {
            **job_description(plan),
            "warnings": [],
            "monitors": monitors(plan),
            "restart_every": plan.numerics.restart_every,
        },
    )
    proc = subprocess.Popen([*environment.python_module_command("lammps_susp.driver"), str(out)])
    progress = out / outputs.PROGRESS
    deadline = time.time() + 120
    while time.time() < deadline and proc.poll() is None:
        if progress.exists() and json.loads(progress.read_text())["step"] >= after_step:
            break
        time.sleep(0.02)
    time.sleep(0.2)  # let it run past the restart, so outputs must be cut back
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert not (out / outputs.SUMMARY).exists(), "the run ended before it could be killed"
    return json.loads(progress.read_text())


@pytest.mark.parametrize("case", ["channel", "bodies"])
def test_killed_run_resumes_to_the_uninterrupted_result(tmp_path, case):
    data = CHANNEL if case == "channel" else with_bodies()
    reference = run(scene_from_dict(data), tmp_path / "reference", progress=False)
    out = tmp_path / "killed"
    n_steps = reference.summary["n_steps"]
    state = start_and_kill(data, out, after_step=n_steps // 3)
    assert 0 < state["step"] < n_steps
    resumed = run(scene_from_dict(data), out, progress=False, resume=True)
    assert resumed.summary["status"] == "ok" and resumed.summary["n_steps"] == n_steps
    names = ["profile.csv", "rheology.csv"] + (["bodies.csv"] if case == "bodies" else [])
    for name in names:
        a = pd.read_csv(reference.out / name)
        b = pd.read_csv(out / name)
        assert a.shape == b.shape, name
        key = (
            ["time", "body"]
            if name == "bodies.csv"
            else ["time", "z"]
            if "profile" in name
            else ["time"]
        )
        assert not b.duplicated(key).any(), name
        np.testing.assert_array_equal(a[key].to_numpy(), b[key].to_numpy())
        # the restarts sit at the same steps in both runs: the same trajectory, to round-off
        # (read_restart orders the atoms differently in memory, so sums run in another
        # order), column by column against the column's scale
        for column in a.columns:
            scale = np.abs(a[column]).max()
            assert np.abs(a[column] - b[column]).max() <= 1e-8 * scale, (name, column)
    steps = dump_steps(out / "particles.lammpstrj")
    assert steps == dump_steps(reference.out / "particles.lammpstrj")
    every = reference.summary["particles_every"]
    assert steps == list(range(0, n_steps + 1, every))
    assert every == reference.summary["output_every"] * (1 if case == "channel" else 2)


def dump_steps(path):
    """The step of each frame of a LAMMPS text dump."""
    lines = path.read_text().splitlines()
    return [int(lines[k + 1]) for k, line in enumerate(lines) if line == "ITEM: TIMESTEP"]


def test_resume_refuses_what_it_cannot_continue(tmp_path):
    scene = scene_from_dict(CHANNEL)
    with pytest.raises(OutputExistsError, match="holds no run to resume"):
        run(scene, tmp_path / "empty", progress=False, resume=True)
    done = run(scene_from_dict(modified("run.end_time", 0.01)), tmp_path / "done", progress=False)
    (done.out / outputs.PROGRESS).write_text(
        json.dumps({"step": 1, "restart": "x", "wall_time_s": 0})
    )
    with pytest.raises(SceneError, match="the scene differs"):
        run(scene, done.out, progress=False, resume=True)
    with pytest.raises(OutputExistsError, match="is complete: nothing to resume"):
        run(scene_from_dict(modified("run.end_time", 0.01)), done.out, progress=False, resume=True)


def test_cli_resume_needs_the_folder(tmp_path):
    proc = run_cli("run", "--resume", cwd=tmp_path)
    assert proc.returncode == 2 and "--resume needs the output folder" in proc.stderr


def test_ctrl_c_saves_the_state_and_resume_finishes_the_run(tmp_path):
    """SIGINT to a one-rank run: it stops between chunks, writes a restart at that step and
    says so in one line (exit status 130) and in summary.json; --resume then completes it
    with every output once."""
    path = tmp_path / "scene.toml"
    path.write_text(
        "[scene]\nname='t'\n[domain]\nlx=0.004\nly=0.004\nheight=0.01\nresolution=20\n"
        "[fluid]\ndensity=1000.0\nviscosity=0.1\n[walls]\nspeed=0.01\n"
        "[run]\nend_time=0.6\noutput_interval=0.01\nrestart_interval=0.3\n"
    )
    out = tmp_path / "out"
    # the child starts with SIGINT's default action, as in a terminal: a test session started
    # in the background (e.g. `.ci/run &`) ignores SIGINT, children inherit that, and Python
    # then leaves it ignored (no KeyboardInterrupt)
    proc = subprocess.Popen(
        cli_command() + ["run", str(path), "-o", str(out), "--no-progress"],
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    deadline = time.time() + 60
    while time.time() < deadline and not (out / "profile.lammps").exists():
        time.sleep(0.05)
    time.sleep(0.8)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130 and "interrupted at step" in err and "--resume" in err
    assert len(err.strip().splitlines()) == 1, err
    state = json.loads((out / outputs.PROGRESS).read_text())
    assert state["restart"] == "restart.a.lammps" and 0 < state["step"] < 840
    summary = json.loads((out / outputs.SUMMARY).read_text())
    assert summary["status"].startswith(f"interrupted at step {state['step']} of 840")
    assert summary["resume_from"] == {"restart": "restart.a.lammps", "step": state["step"]}
    assert outputs.restart_step(out / "restart.a.lammps") == state["step"]
    proc = run_cli("run", path, "-o", out, "--resume", "--no-progress")
    assert proc.returncode == 0, proc.stderr
    profile = pd.read_csv(out / "profile.csv")
    assert not profile.duplicated(["time", "z"]).any()
    assert np.allclose(np.unique(profile.time), np.arange(61) * 0.01, atol=1e-9)
    # LAMMPS repeats fix ave/chunk's header where a resumed run appends, which
    # lammps.formats.AvgChunkFile does not read (a bare ValueError): why rawfiles reads it
    raw = out / outputs.PROFILE_RAW
    assert raw.read_text().count("# Chunk-averaged data for fix") == 2
    assert len(rawfiles.read_chunk_file(raw)) == 61
    environment.prepare()
    from lammps.formats import AvgChunkFile

    with pytest.raises(ValueError):
        AvgChunkFile(str(raw))
