"""Signals, damaged restart files, full disks and failed writes (issue items 4 and 5).

Every case is made for real: signals are sent to the ``lammps-susp`` process, the disk that
fills is a small tmpfs, the read-only folder a read-only mount (both need root and are
skipped with one line without it), the failed write a folder where the package writes a
temporary file (the file layer's own EISDIR), the damaged restart files truncated copies
of real ones. Each case checks the CLI's promise: one line on stderr, exit status 1, 2,
130 or 143, the files that were complete still complete, and the folder resumable (or
left untouched where it is not).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import re
import shutil
import signal
import subprocess
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from helpers import cli_command, run_cli
from lammps_susp import outputs, rawfiles
from lammps_susp.driver import chunk_length
from lammps_susp.errors import DamagedOutputError, OutputExistsError, SceneError
from lammps_susp.runner import lammps_reads_restart

SCENE = (
    "[scene]\nname='t'\n[domain]\nlx=0.004\nly=0.004\nheight=0.01\nresolution=20\n"
    "[fluid]\ndensity=1000.0\nviscosity=0.1\n[walls]\nspeed=0.01\n[run]\n"
)


def scene_file(
    folder: Path,
    end_time: float,
    restart_interval: float,
    particles_interval: float | None = None,
    output_interval: float = 0.01,
) -> Path:
    """A 1792-particle Couette scene with outputs every 0.01 s (14 steps) unless asked."""
    path = folder / "scene.toml"
    extra = f"particles_interval={particles_interval}\n" if particles_interval else ""
    path.write_text(
        SCENE + f"end_time={end_time}\noutput_interval={output_interval}\n"
        f"restart_interval={restart_interval}\n{extra}"
    )
    return path


def output_steps(out: Path) -> list[int]:
    """The steps of the rows of rheology.lammps so far (LAMMPS flushes it at each)."""
    try:
        lines = (out / outputs.RHEOLOGY_RAW).read_text().splitlines()
    except OSError:
        return []
    return [
        int(line.split()[0])
        for line in lines
        if line.strip() and not line.startswith("#") and len(line.split()) == 3
    ]


def wait_for_output_step(out: Path, proc: subprocess.Popen, after: int = 0, timeout=120) -> int:
    """The first output step after ``after`` as soon as rheology.lammps has it."""
    deadline = time.time() + timeout
    while time.time() < deadline and proc.poll() is None:
        steps = [s for s in output_steps(out) if s > after]
        if steps:
            return steps[0]
        time.sleep(0.005)
    proc.kill()
    raise AssertionError(f"no output step after {after} in {out} (exit {proc.returncode})")


def _default_signals() -> None:
    for s in (signal.SIGINT, signal.SIGTERM, signal.SIGUSR1, signal.SIGALRM):
        signal.signal(s, signal.SIG_DFL)


def start(*args, cwd=None) -> subprocess.Popen:
    """The CLI in a child process, its signals at their default actions as in a terminal (a
    test session started in the background ignores SIGINT, and
    children inherit that)."""
    return subprocess.Popen(
        cli_command() + [str(a) for a in args],
        cwd=cwd,
        text=True,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        preexec_fn=_default_signals,
    )


def wait_for_restart(out: Path, proc: subprocess.Popen, step: int = 1, timeout=120) -> dict:
    """progress.json once it names a restart at ``step`` or later."""
    deadline = time.time() + timeout
    path = out / outputs.PROGRESS
    while time.time() < deadline and proc.poll() is None:
        try:
            state = json.loads(path.read_text())
            if state["step"] >= step:
                return state
        except (OSError, ValueError, KeyError):
            pass
        time.sleep(0.02)
    proc.kill()
    raise AssertionError(f"no restart at step >= {step} in {out} (exit {proc.returncode})")


def run_watched(out: Path, *args, timeout=240) -> subprocess.CompletedProcess:
    """The CLI run to its end; if it does not end in ``timeout`` seconds, the test fails
    with what each process of the run was doing (state, kernel wait channel and, where
    py-spy is installed, its Python and native stacks), then the processes are killed."""
    proc = subprocess.Popen(
        cli_command() + [str(a) for a in args],
        text=True,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    try:
        stdout, stderr = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        report = [describe_process(pid) for pid in processes_naming(out)]
        proc.kill()
        proc.communicate()
        raise AssertionError(
            f"{' '.join(map(str, args[:2]))} did not end in {timeout} s; "
            "its processes:\n" + "\n".join(report)
        ) from None
    return subprocess.CompletedProcess(proc.args, proc.returncode, stdout, stderr)


def describe_process(pid: int) -> str:
    base = Path(f"/proc/{pid}")
    try:
        cmd = (base / "cmdline").read_bytes().replace(b"\0", b" ").decode()[:160]
        state = (base / "stat").read_text().rsplit(")", 1)[1].split()[0]
        wchan = (base / "wchan").read_text()
    except OSError as err:
        return f"{pid}: gone ({err.strerror})"
    text = f"{pid} [{state}, {wchan}] {cmd}"
    if shutil.which("py-spy"):
        dump = subprocess.run(
            ["py-spy", "dump", "--native", "--pid", str(pid)],
            capture_output=True,
            text=True,
            timeout=30,
        )
        text += "\n" + (dump.stdout or dump.stderr)[-3000:]
    return text


def finish(proc: subprocess.Popen, timeout=120) -> tuple[int, list[str]]:
    _, err = proc.communicate(timeout=timeout)
    return proc.returncode, err.strip().splitlines()


def processes_naming(path: Path) -> list[int]:
    """Live processes whose command line names ``path`` (mpirun, the ranks)."""
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            cmdline = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode()
            state = (entry / "stat").read_text().rsplit(")", 1)[1].split()[0]
        except OSError:
            continue
        if str(path) in cmdline and state != "Z":
            found.append(int(entry.name))
    return found


def assert_none_left(out: Path, within: float = 5.0) -> None:
    deadline = time.time() + within
    while processes_naming(out) and time.time() < deadline:
        time.sleep(0.05)
    assert processes_naming(out) == [], "a process of the run outlived the command"


def assert_complete_profile(out: Path, end_time: float) -> None:
    profile = pd.read_csv(out / "profile.csv")
    assert not profile.duplicated(["time", "z"]).any()
    times = np.unique(profile.time)
    assert np.allclose(times, np.arange(round(end_time / 0.01) + 1) * 0.01, atol=1e-9)


def digest(folder: Path) -> dict[str, str]:
    return {
        p.name: hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.iterdir())
        if p.is_file()
    }


def assert_no_partial_files(out: Path) -> None:
    """What a failed run leaves: no temporary file, every JSON and CSV file whole."""
    assert not list(out.glob("*.tmp")), list(out.glob("*.tmp"))
    for path in out.glob("*.json"):
        json.loads(path.read_text())
    for path in out.glob("*.csv"):
        assert len(pd.read_csv(path)) > 0, path
    if (out / outputs.PROGRESS).exists():
        state = outputs.read_progress(out)
        assert outputs.restart_step(out / state["restart"]) == state["step"]


@contextlib.contextmanager
def mounted(folder: Path, *options: str, source: str = "tmpfs", fstype=("-t", "tmpfs")):
    """``folder`` as a mount of its own (root only; the test is skipped when refused)."""
    folder.mkdir(parents=True, exist_ok=True)
    cmd = ["mount", *fstype, *(["-o", ",".join(options)] if options else []), source, str(folder)]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        pytest.skip(f"cannot mount ({' '.join(cmd)}): {proc.stderr.strip() or 'refused'}")
    try:
        yield folder
    finally:
        subprocess.run(["umount", "-l", str(folder)], capture_output=True)


# ------------------------------------------------------------------------------- signals


def test_sigterm_stops_one_rank_and_resume_continues(tmp_path):
    path, out = scene_file(tmp_path, 2.0, 0.3), tmp_path / "out"
    proc = start("run", path, "-o", out, "--no-progress")
    wait_for_restart(out, proc)
    proc.send_signal(signal.SIGTERM)
    code, err = finish(proc)
    assert code == 143 and len(err) == 1 and "interrupted at step" in err[0], err
    summary = json.loads((out / outputs.SUMMARY).read_text())
    step = summary["n_steps"]
    assert summary["status"].startswith(f"interrupted at step {step} of 2800")
    assert step % 14 == 0  # an output step
    state = outputs.read_progress(out)
    assert state["step"] == step == summary["resume_from"]["step"]
    assert outputs.restart_step(out / state["restart"]) == step
    assert_no_partial_files(out)
    proc = run_cli("run", path, "-o", out, "--resume", "--no-progress")
    assert proc.returncode == 0, proc.stderr
    assert_complete_profile(out, 2.0)
    assert output_steps(out) == list(range(14, 2801, 14))  # the wall forces: every interval


@pytest.mark.parametrize("np_", [1, pytest.param(2, marks=pytest.mark.mpi)])
def test_a_signal_stops_the_run_at_the_next_output_step(tmp_path, np_):
    """Chunks of 2100 steps (150 output intervals, seconds each): SIGTERM just after the
    output of step s stops every rank at step s + 14 or soon after (fix susp/stop polls at
    each output step), far from the chunk's end, with a restart file there."""
    path, out = scene_file(tmp_path, 300.0, 100.0), tmp_path / "out"
    assert chunk_length(420000, 14) == 2100
    proc = start("run", path, "-o", out, "--no-progress", "--np", np_)
    wait_for_outputs(out, proc, 1 if np_ == 1 else 4)
    seen = wait_for_output_step(out, proc, after=14 * 3)
    proc.send_signal(signal.SIGTERM)
    t0 = time.time()
    code, err = finish(proc, timeout=60)
    assert time.time() - t0 < 10
    assert code == 143 and len(err) == 1 and "interrupted at step" in err[0], err
    assert_none_left(out)
    summary = json.loads((out / outputs.SUMMARY).read_text())
    step = summary["n_steps"]
    assert step % 14 == 0 and seen < step <= seen + 14 * 10 and step < 2100, (seen, step)
    state = outputs.read_progress(out)
    assert state["step"] == step and outputs.restart_step(out / state["restart"]) == step
    assert output_steps(out)[-1] == step  # the outputs of that step are written
    assert_no_partial_files(out)


@pytest.mark.mpi
@pytest.mark.parametrize("sig,code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_signals_stop_two_ranks_at_the_same_step(tmp_path, sig, code):
    """Rank 0 polls for the signal and tells the others: they stop at one step, where they
    write a restart file together (a collective write: it exists only if both took part)."""
    path, out = scene_file(tmp_path, 2.0, 0.3), tmp_path / "out"
    proc = start("run", path, "-o", out, "--no-progress", "--np", "2")
    wait_for_restart(out, proc)
    proc.send_signal(sig)
    code_, err = finish(proc)
    assert code_ == code and len(err) == 1 and "interrupted at step" in err[0], err
    assert_none_left(out)
    summary = json.loads((out / outputs.SUMMARY).read_text())
    step = summary["n_steps"]
    assert summary["n_ranks"] == 2 and summary["status"].startswith(f"interrupted at step {step}")
    state = outputs.read_progress(out)
    assert state["step"] == step and outputs.restart_step(out / state["restart"]) == step
    assert_no_partial_files(out)
    if sig == signal.SIGINT:
        proc = run_cli("run", path, "-o", out, "--resume", "--no-progress", "--np", "2")
        assert proc.returncode == 0, proc.stderr
        assert_complete_profile(out, 2.0)
        assert output_steps(out) == list(range(14, 2801, 14))


def wait_for_outputs(out: Path, proc: subprocess.Popen, processes: int, timeout=120) -> None:
    """Until the run has written its first output and ``processes`` processes name its
    folder (the CLI; with several ranks also mpirun and each rank)."""
    deadline = time.time() + timeout
    while time.time() < deadline and proc.poll() is None:
        if (out / outputs.PROFILE_RAW).exists() and len(processes_naming(out)) >= processes:
            return
        time.sleep(0.02)
    proc.kill()
    raise AssertionError(f"the run in {out} did not start (exit {proc.returncode})")


@pytest.mark.parametrize("np_", [1, pytest.param(2, marks=pytest.mark.mpi)])
def test_a_second_signal_stops_at_once(tmp_path, np_):
    """Outputs every 1400 steps (seconds apart): the first SIGINT, just after an output,
    would stop the run at the next one; the second, 50 ms later, does not wait for it (one
    rank: LAMMPS stops within a step; several: the ranks are killed)."""
    path, out = scene_file(tmp_path, 300.0, 100.0, output_interval=1.0), tmp_path / "out"
    proc = start("run", path, "-o", out, "--no-progress", "--np", np_)
    wait_for_outputs(out, proc, 1 if np_ == 1 else 4)
    seen = wait_for_output_step(out, proc)
    proc.send_signal(signal.SIGINT)
    time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    t0 = time.time()
    code, err = finish(proc, timeout=30)
    assert time.time() - t0 < 3
    assert code == 130 and len(err) == 1 and "stopped at once" in err[0], err
    assert_none_left(out)
    state = outputs.read_progress(out) if (out / outputs.PROGRESS).exists() else None
    if state is None:
        assert "no restart file recorded: run it again with --overwrite" in err[0]
    else:  # a periodic restart file (none is written for the stop)
        assert f"(restart file {state['restart']}, step {state['step']})" in err[0]
    assert output_steps(out)[-1] == seen  # no later output: the next one was not reached
    if np_ == 1:
        summary = json.loads((out / outputs.SUMMARY).read_text())
        assert seen < summary["n_steps"] < seen + 1400  # between outputs
    assert_no_partial_files(out)


@pytest.mark.mpi
@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGUSR1, signal.SIGALRM])
def test_no_rank_outlives_the_command(tmp_path, sig):
    """Signals the CLI does not handle end it at once; mpirun dies with it
    (PR_SET_PDEATHSIG) and its proxies end the ranks."""
    path, out = scene_file(tmp_path, 2.0, 0.3), tmp_path / "out"
    proc = start("run", path, "-o", out, "--no-progress", "--np", "2")
    wait_for_outputs(out, proc, 4)  # the CLI, mpirun and two ranks
    proc.send_signal(sig)
    code, err = finish(proc)
    assert code == -sig and "Traceback" not in "\n".join(err)
    assert_none_left(out)
    assert not (out / outputs.SUMMARY).exists()  # the ranks did not run on


# ------------------------------------------------------------------------ full disk, writes


@pytest.mark.parametrize("np_", [1, pytest.param(2, marks=pytest.mark.mpi)])
def test_full_disk_stops_the_run_with_one_line_and_the_folder_resumes(tmp_path, np_):
    """A 900 kB tmpfs holds the first restart (step 420) and fills at the particle frame
    of step 560: LAMMPS's write error stops the run (with two ranks rank 0 ends the job);
    with room again --resume completes it."""
    path = scene_file(tmp_path, 0.6, 0.3, particles_interval=0.1)
    with mounted(tmp_path / "disk", "size=900k") as disk:
        out = disk / "out"
        proc = run_watched(out, "run", path, "-o", out, "--no-progress", "--np", np_)
        lines = proc.stderr.strip().splitlines()
        assert proc.returncode == 1 and len(lines) == 1, proc.stderr
        assert "No space left on device" in lines[0] and "Traceback" not in proc.stderr
        assert "--resume (restart file restart.a.lammps, step 420)" in lines[0]
        assert_none_left(out)
        assert_no_partial_files(out)
        assert outputs.resume_point(out)["step"] == 420
        subprocess.run(["mount", "-o", "remount,size=8m", str(disk)], check=True)
        proc = run_cli("run", path, "-o", out, "--resume", "--no-progress", "--np", np_)
        assert proc.returncode == 0, proc.stderr
        assert_complete_profile(out, 0.6)
        lines = (out / outputs.DUMP).read_text().splitlines()
        frames = [int(lines[k + 1]) for k, line in enumerate(lines) if line == "ITEM: TIMESTEP"]
        assert frames == list(range(0, 841, 140))


def test_read_only_folders_are_refused_before_anything_is_written(tmp_path):
    """A run into a read-only file system, and --resume of a run folder mounted read-only:
    one line, exit status 2, the folder as it was."""
    path = scene_file(tmp_path, 0.3, 0.1)
    with mounted(tmp_path / "ro", "ro", "size=1m") as ro:
        proc = run_cli("run", path, "-o", ro / "out")
        assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1
        assert "Read-only file system" in proc.stderr and not (ro / "out").exists()
    out = tmp_path / "out"
    proc = start("run", path, "-o", out, "--no-progress")
    wait_for_restart(out, proc)
    proc.send_signal(signal.SIGKILL)
    proc.communicate()
    before = digest(out)
    view = tmp_path / "view"
    with mounted(view, "bind", source=str(out), fstype=()):
        done = subprocess.run(
            ["mount", "-o", "remount,bind,ro", str(view)], capture_output=True, text=True
        )
        if done.returncode != 0:
            pytest.skip(f"cannot remount a bind mount read-only: {done.stderr.strip()}")
        proc = run_cli("run", path, "-o", view, "--resume", "--no-progress")
        assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1
        assert "cannot be written: it is on a read-only file system" in proc.stderr
    assert digest(out) == before


@pytest.mark.parametrize("np_", [1, pytest.param(2, marks=pytest.mark.mpi)])
def test_a_failed_write_of_progress_json_stops_every_rank(tmp_path, np_):
    """progress.json.tmp is a folder: writing progress.json after the first restart fails
    (EISDIR, from the file system) on rank 0, and all ranks stop at that chunk's end."""
    path, out = scene_file(tmp_path, 0.6, 0.1), tmp_path / "out"
    out.mkdir()
    (out / (outputs.PROGRESS + ".tmp")).mkdir()
    proc = run_cli("run", path, "-o", out, "--no-progress", "--overwrite", "--np", np_)
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 1 and len(lines) == 1, proc.stderr
    assert (
        "stopped at step 140 of 840" in lines[0]
        and "progress.json cannot be written: Is a directory" in lines[0]
        and "no restart file recorded" in lines[0]
    )
    summary = json.loads((out / outputs.SUMMARY).read_text())
    assert summary["n_steps"] == 140 and not (out / outputs.PROGRESS).exists()
    assert_none_left(out)
    (out / (outputs.PROGRESS + ".tmp")).rmdir()
    assert_no_partial_files(out)


@pytest.mark.parametrize("np_", [1, pytest.param(2, marks=pytest.mark.mpi)])
def test_a_summary_json_that_cannot_be_written_is_still_reported(tmp_path, np_):
    path, out = scene_file(tmp_path, 0.1, 0.05), tmp_path / "out"
    out.mkdir()
    (out / (outputs.SUMMARY + ".tmp")).mkdir()
    proc = run_cli("run", path, "-o", out, "--no-progress", "--overwrite", "--np", np_)
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 1 and len(lines) == 1, proc.stderr
    assert "the run completed, but summary.json cannot be written: Is a directory" in lines[0]
    assert not (out / outputs.SUMMARY).exists()
    assert_complete_profile(out, 0.1)


# ------------------------------------------------------------------------------- resume


@pytest.fixture(scope="module")
def killed(tmp_path_factory) -> Path:
    """A run killed (SIGKILL) after its third periodic restart: restart.a and restart.b
    both complete, at steps 280 and 420, and outputs beyond them."""
    folder = tmp_path_factory.mktemp("killed")
    path, out = scene_file(folder, 0.6, 0.1), folder / "out"
    proc = start("run", path, "-o", out, "--no-progress")
    wait_for_restart(out, proc, step=420)
    proc.send_signal(signal.SIGKILL)
    proc.communicate()
    assert not (out / outputs.SUMMARY).exists()
    return out


def copy_of(killed: Path, tmp_path: Path) -> tuple[Path, Path]:
    """A copy of the killed run's folder, and its scene (input.lmp names the scene's path)."""
    out = tmp_path / "out"
    shutil.copytree(killed, out)
    return out, killed.parent / "scene.toml"


def test_restart_files_are_checked_for_completeness(killed, tmp_path):
    state = outputs.read_progress(killed)
    newest = killed / state["restart"]
    assert state["restarts"][state["restart"]]["step"] == state["step"] == 420
    assert {v["step"] for v in state["restarts"].values()} == {280, 420}
    assert outputs.restart_step(newest) == state["step"]
    assert lammps_reads_restart(newest, 1792) is None
    data = newest.read_bytes()
    for size, message in (
        (len(data) - 1, "end-of-file marker is missing"),
        (len(data) // 2, "end-of-file marker is missing"),
        (30, "truncated (30 bytes)"),
        (0, "is empty"),
    ):
        copy = tmp_path / f"cut{size}.lammps"
        copy.write_bytes(data[:size])
        with pytest.raises(DamagedOutputError, match=re.escape(message)):
            outputs.restart_step(copy)
        if size:  # LAMMPS itself refuses them too
            assert "cannot be read by LAMMPS" in lammps_reads_restart(copy)
    junk = tmp_path / "junk.lammps"
    junk.write_bytes(b"x" * 100)
    with pytest.raises(DamagedOutputError, match="not a LAMMPS restart file"):
        outputs.restart_step(junk)


def test_resume_falls_back_to_the_older_restart_and_says_so(killed, tmp_path):
    out, path = copy_of(killed, tmp_path)
    state = outputs.read_progress(out)
    older = next(n for n in outputs.RESTARTS if n != state["restart"])
    older_step = state["restarts"][older]["step"]
    newest = out / state["restart"]
    newest.write_bytes(newest.read_bytes()[:5000])  # as a kill while writing it would
    proc = run_cli("run", path, "-o", out, "--resume", "--no-progress")
    assert proc.returncode == 0, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("lammps-susp: warning: ")
    assert f"{state['restart']} is truncated or damaged" in lines[0]
    assert f"resuming from the older {older} at step {older_step}" in lines[0]
    summary = json.loads((out / outputs.SUMMARY).read_text())
    assert summary["status"] == "ok" and "resuming from the older" in summary["resume_fallback"]
    assert_complete_profile(out, 0.6)


@pytest.mark.parametrize(
    "damage", ["both truncated", "older holds another step", "a damaged frame before the cut"]
)
def test_resume_refuses_with_the_outputs_untouched(killed, tmp_path, damage):
    out, path = copy_of(killed, tmp_path)
    state = outputs.read_progress(out)
    newest, older = (
        out / state["restart"],
        out / next(n for n in outputs.RESTARTS if n != state["restart"]),
    )
    if damage == "both truncated":
        for p in (newest, older):
            p.write_bytes(p.read_bytes()[:-100])
        message = "no restart file to resume from"
    elif damage == "older holds another step":
        shutil.copyfile(newest, older)  # complete, but not the step progress.json records
        newest.write_bytes(newest.read_bytes()[:-1])
        message = f"holds step {state['step']}, not step"
    else:
        dump = out / outputs.DUMP
        text = dump.read_text()
        second = text.index("ITEM: TIMESTEP", 10)
        dump.write_text(text[: second - 200] + text[second:])  # frame 0 loses rows
        message = "particles.lammpstrj is damaged at line 1: step 0 is incomplete"
    before = digest(out)
    proc = run_cli("run", path, "-o", out, "--resume", "--no-progress")
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 1 and len(lines) == 1, proc.stderr
    assert message in lines[0] and "Traceback" not in proc.stderr
    after = digest(out)
    if damage == "a damaged frame before the cut":  # LAMMPS has opened its log by then
        before.pop(outputs.LOG), after.pop(outputs.LOG)
    assert after == before


def test_cutting_back_keeps_complete_records_and_drops_a_cut_tail(tmp_path):
    dump = tmp_path / "d.lammpstrj"
    frame = (
        "ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS pp pp ff\n0 1\n"
        "0 1\n0 1\nITEM: ATOMS id x\n1 0.5\n2 0.25\n"
    )
    whole = frame.format(0) + frame.format(10) + frame.format(20)
    for tail in ("", frame.format(30)[:-3], frame.format(30)[:17], "ITEM: TIM"):
        dump.write_text(whole + tail)
        assert rawfiles.dump_cut(dump, 20) == len(frame.format(0) + frame.format(10))
        assert rawfiles.dump_cut(dump, 99) == (None if not tail else len(whole))
    chunks = tmp_path / "p.lammps"
    head = "# Chunk-averaged data for fix p\n# Timestep Number-of-chunks\n"
    block = "{} 2 10\n  1 0.1 5 0.5\n  2 0.2 5 0.25\n"
    chunks.write_text(head + block.format(0) + block.format(10) + block.format(20)[:-9])
    assert rawfiles.averages_cut(chunks, 10) == len(head + block.format(0) + block.format(10))
    assert rawfiles.averages_cut(chunks, 0) == len(head + block.format(0))
    rows = tmp_path / "r.lammps"
    rows.write_text("# Time-averaged data\n0 1.0 2.0\n10 1.5 2.5\n20 1.")
    assert rawfiles.averages_cut(rows, 10) == len("# Time-averaged data\n0 1.0 2.0\n10 1.5 2.5\n")


def test_overwrite_removes_derived_files_or_refuses(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    ours = [
        "summary.json",
        "profile.csv",
        "jeffery.json",
        "report.html",
        "particles.pvd",
        "field.gif",
        "profile.png",
        "profile.pdf",
        "field_xz_body1.svg",
        "field_xy_t0.25.png",
        "jeffery_angle_body2.png",
        "progress.json.tmp",
    ]
    mine = ["notes.txt", "my-figure.png", "profile.png.bak"]
    for name in ours + mine:
        (out / name).write_text("x")
    (out / "vtk").mkdir()
    (out / "vtk" / "particles_0000.vtu").write_text("x")
    (out / "vtk" / "mine.txt").write_text("x")
    with pytest.raises(
        OutputExistsError,
        match=r"vtk' holds 1 file\(s\) that lammps-susp "
        r"does not write \(mine.txt\)",
    ):
        outputs.prepare_folder(out, overwrite=True)
    assert sorted(p.name for p in out.iterdir()) == sorted(ours + mine + ["vtk"])
    (out / "vtk" / "mine.txt").unlink()
    outputs.prepare_folder(out, overwrite=True)
    assert sorted(p.name for p in out.iterdir()) == sorted(mine)


def test_thedefault_output_folder_stays_in_runs(tmp_path, monkeypatch):
    from lammps_susp.cli import default_output

    monkeypatch.chdir(tmp_path)
    for name in ("../up", "a/b", "/abs", "..", ".hidden"):
        with pytest.raises(SceneError, match="cannot name a folder in runs/"):
            default_output(name)
    (tmp_path / "runs").mkdir()
    (tmp_path / "runs" / "t-001").symlink_to(tmp_path / "elsewhere")  # dangling
    assert default_output("t") == Path("runs") / "t-002"
