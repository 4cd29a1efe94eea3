"""Drive one LAMMPS run from a prepared output folder (``input.lmp`` + ``job.json``).

Runs on every MPI rank the same way (``python -m lammps_susp.driver OUT`` under mpirun, or
in-process for one rank). LAMMPS reads the folder's input as it was rendered (with ``-var
driver yes``, which leaves the run's steps, and for a resume the restart file, to this
driver); the driver runs the steps in chunks, so that progress can be shown and the
monitors checked (dumps and averages are keyed on the timestep: chunking changes no
result). When LAMMPS is closed, rank 0 has the outputs layer (:func:`lammps_susp.rawfiles.
finish`) make the CSV files and summary.json. SIGINT or SIGTERM end the run at the next
output step (StopRequests, fix susp/stop).

At the end of each chunk every rank learns whether to stop from rank 0: rank 0 reads one of
two package files (data/continue.lmp or data/stop.lmp) through LAMMPS's input reader, which
reads on rank 0 and broadcasts each line to all ranks, so all of them stop at the same step.
Rank 0 asks for a stop when it got a signal or could not write a file of the folder.
"""

from __future__ import annotations

import json
import os
import re
import signal
import socket
import sys
import threading
import time
from pathlib import Path
from types import FrameType
from collections.abc import Callable
from typing import Any

from . import environment, outputs, rawfiles
from .errors import DamagedOutputError, LammpsRunError, OutputWriteError, SetupError

#: about this many progress updates per run (chunks of steps; identical on every rank)
PROGRESS_UPDATES = 200


def chunk_length(n_steps: int, output_every: int) -> int:
    """Steps per chunk: a whole number of output intervals, about n_steps/PROGRESS_UPDATES,
    so every chunk ends on an output step, where the monitors are checked."""
    outputs_per_chunk = max(1, round(n_steps / PROGRESS_UPDATES / output_every))
    return outputs_per_chunk * output_every


def check_monitors(lmp: Any, monitors: list[dict]) -> tuple[dict, float] | None:
    """The first monitor whose value is not finite or above its limit, with the value.

    Collective: every rank evaluates every variable (they reduce over all atoms)."""
    failed = None
    for m in monitors:
        value = lmp.extract_variable(m["variable"])
        if failed is None and not (value <= m["limit"]):
            failed = (m, value)
    return failed


def kokkos_arguments(backend: str, threads: int, gpus: int) -> list[str]:
    """LAMMPS's command-line switches for a KOKKOS run: the /kk variant of every style that
    has one; full neighbour lists without Newton's third law across ranks (what the /kk pair
    styles use); on GPUs, ``gpus`` devices per node shared by the node's ranks, and MPI
    buffers on the host (the mpich wheel's MPI is not CUDA-aware)."""
    args = ["-k", "on", "t", str(threads)]
    if backend == "cuda":
        args += ["g", str(gpus)]
    args += ["-sf", "kk", "-pk", "kokkos", "newton", "off", "neigh", "full"]
    if backend == "cuda":
        args += ["gpu/aware", "off"]
    return args


class _Progress:
    """A progress bar of simulated time, steps/s and time left (rank 0, terminals only)."""

    def __init__(self, enabled: bool, name: str, n_steps: int, dt: float):
        self.bar = None
        self.name, self.dt, self.n_steps = name, dt, n_steps
        if enabled:
            from tqdm import tqdm

            self.bar = tqdm(
                total=n_steps,
                unit=" step",
                file=sys.stderr,
                dynamic_ncols=True,
                smoothing=0.3,
                bar_format="{desc} {percentage:3.0f}%|{bar:24}| "
                "[{elapsed}<{remaining}, {rate_fmt}]",
            )
            self.update(0)

    def update(self, steps_done: int) -> None:
        if self.bar is None:
            return
        self.bar.n = steps_done
        self.bar.set_description_str(
            f"{self.name}: t = {steps_done * self.dt:.4g}/{self.n_steps * self.dt:.4g} s",
            refresh=False,
        )
        self.bar.refresh()

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


#: set by the parent process of an MPI run when its terminal can show a progress bar
PROGRESS_ENV = "LAMMPS_SUSP_PROGRESS"


#: set by the runner for the ranks it starts under mpirun: rank 0 prints its final status
#: (and every rank its process id) as marked lines on stdout, which the runner reads
STATUS_ENV = "LAMMPS_SUSP_STATUS"
STATUS_MARKER = "lammps-susp-status: "
RANK_MARKER = "lammps-susp-rank: "

#: the variable that tells each rank at the end of a chunk whether to stop, and the files
#: rank 0 reads to set it on every rank
STOP_VARIABLE = "lammps_susp_stop"
_DATA = Path(__file__).resolve().parent / "data"
STOP_FILES = {False: _DATA / "continue.lmp", True: _DATA / "stop.lmp"}
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)
#: the fix that ends a run of LAMMPS at the next output step after a signal
STOP_FIX = "lammps_susp_stop_fix"


def catch_stop_signals(handler: Callable[[int, Any], None]) -> dict:
    """``handler`` for SIGINT and SIGTERM, in the main thread only and not for a signal that
    is ignored (nohup, SIGINT of a background job); the handlers it replaced, for
    restore_signals."""
    old = {}
    if threading.current_thread() is threading.main_thread():
        for s in STOP_SIGNALS:
            if signal.getsignal(s) is not signal.SIG_IGN:
                old[s] = signal.signal(s, handler)
    return old


def restore_signals(old: dict) -> None:
    for s, handler in old.items():
        signal.signal(s, handler)


class StopRequests:
    """SIGINT and SIGTERM during a run, taken as requests to stop it cleanly.

    The first signal stops the run at the next output step, on every rank at the same step,
    with a restart file written there. LAMMPS holds the main thread during a run, so a
    thread woken by the signal (signal.set_wakeup_fd) makes a pipe readable; fix susp/stop
    polls it on rank 0 at every output step and broadcasts what it found (output steps: the
    time averages are complete there, so --resume continues them). Between runs of LAMMPS
    the driver asks at its own checks (agree_to_stop). With one rank a second signal stops
    it at once (LAMMPS's force_timeout), without writing a restart file (the newest periodic
    one is where --resume continues); with several ranks the runner kills them instead
    (runner._run_mpi).

    Handlers are installed in the main thread only, and not for a signal that is ignored
    (nohup, SIGINT of a background job); the previous ones come back on exit.
    """

    def __init__(self) -> None:
        self.signum: int | None = None  #: the first signal
        self.count = 0
        self.immediate = False  #: a second signal (one rank): stop at once
        self._lmp = None
        self._at_once = False
        self._old: dict = {}
        self._wakeup: tuple[int, int] | None = None
        self._stop_pipe: tuple[int, int] | None = None
        self._old_fd = -1
        self._thread: threading.Thread | None = None

    def __enter__(self) -> "StopRequests":
        self._old = catch_stop_signals(self._handler)
        return self

    def __exit__(self, *exc: object) -> None:
        restore_signals(self._old)
        self._old = {}
        if self._wakeup is not None:
            signal.set_wakeup_fd(self._old_fd)
            r, w = self._wakeup
            os.close(w)  # the thread reads the end of the pipe and returns
            if self._thread is not None:
                self._thread.join(timeout=5)
            os.close(r)
            self._wakeup = self._thread = None
        if self._stop_pipe is not None:
            for fd in self._stop_pipe:
                os.close(fd)
            self._stop_pipe = None
        self._lmp = None

    @property
    def stop_fd(self) -> int:
        """The descriptor that becomes readable at the first signal (-1: none, the handlers
        are not installed)."""
        return self._stop_pipe[0] if self._stop_pipe is not None else -1

    def attach(self, lmp: Any, at_once: bool) -> None:
        """The LAMMPS instance of the run; ``at_once``: a second signal stops it within a
        step (one rank only)."""
        self._lmp, self._at_once = lmp, at_once
        if self._old and self._wakeup is None:
            self._stop_pipe = os.pipe()
            r, w = os.pipe()
            os.set_blocking(w, False)
            self._old_fd = signal.set_wakeup_fd(w, warn_on_full_buffer=False)
            self._wakeup = (r, w)
            self._thread = threading.Thread(
                target=self._watch, args=(r,), daemon=True, name="lammps-susp-signals"
            )
            self._thread.start()
            if self.signum is not None:  # a signal before the pipe existed
                os.write(self._stop_pipe[1], b"s")

    def _handler(self, signum: int, frame: FrameType | None) -> None:
        if self._thread is None:
            self._note(signum)
        elif self.signum is None:  # the thread counts; it may not have run yet
            self.signum = signum

    def _watch(self, fd: int) -> None:
        while True:
            try:
                data = os.read(fd, 64)
            except OSError:
                return
            if not data:
                return
            for signum in data:
                if signum in STOP_SIGNALS:
                    self._note(signum)

    def _note(self, signum: int) -> None:
        self.count += 1
        if self.signum is None:
            self.signum = signum
        if self.count == 1 and self._stop_pipe is not None:
            os.write(self._stop_pipe[1], b"s")  # fix susp/stop ends the run
        if self.count >= 2 and self._at_once and not self.immediate:
            self.immediate = True
            if self._lmp is not None:
                self._lmp.force_timeout()


def agree_to_stop(lmp: Any, me: int, stop: bool) -> bool:
    """Rank 0's ``stop``, on every rank (collective: every rank calls it at the same point).

    LAMMPS reads an input file on rank 0 only and broadcasts its lines, so the file rank 0
    names sets the variable on all ranks; the others' file names are not read."""
    lmp.file(str(STOP_FILES[bool(stop) and me == 0]))
    return lmp.extract_variable(STOP_VARIABLE) != 0


class _Restarts:
    """The two periodic restart files in turn, and progress.json naming the newest complete
    one and what each complete one holds (written by rank 0). Before a file is written
    again its entry is dropped, so that progress.json never vouches for a file being
    written."""

    def __init__(self, out: Path, me: int, resumed: dict | None):
        self.out, self.me = out, me
        self.known: dict[str, dict] = {}
        self.newest: str | None = None
        #: what progress.json names (as far as rank 0 wrote it; the others assume so)
        self.recorded: dict | None = None
        self.next = outputs.RESTARTS[0]
        if resumed is not None:
            name = resumed["restart"]
            self.known[name] = {"step": resumed["step"], "wall_time_s": resumed["wall_time_s"]}
            self.newest = name
            self.recorded = {"restart": name, "step": resumed["step"]}
            self.next = outputs.RESTARTS[1 - outputs.RESTARTS.index(name)]

    def write(self, lmp: Any, step: int, wall_time_s: float) -> str | None:
        """write_restart into the next file (collective); returns, on rank 0, why
        progress.json could not be written (None when it was)."""
        name = self.next
        failure = None
        if name in self.known:
            del self.known[name]
            failure = self._progress()
        lmp.command(f"write_restart ${{out}}/{name}")
        self.known[name] = {"step": step, "wall_time_s": wall_time_s}
        self.newest, self.next = name, outputs.RESTARTS[1 - outputs.RESTARTS.index(name)]
        return self._progress() or failure

    def _progress(self) -> str | None:
        if self.newest is not None and self.newest not in self.known:
            # the newest is being written again: name the other one
            self.newest = (
                max(self.known, key=lambda n: self.known[n]["step"]) if self.known else None
            )
        if self.newest is None:
            self.recorded = None
            return None
        entry = self.known[self.newest]
        if self.me != 0:
            self.recorded = {"restart": self.newest, "step": entry["step"]}
            return None
        try:
            outputs.write_json(
                self.out / outputs.PROGRESS,
                {
                    "step": entry["step"],
                    "restart": self.newest,
                    "wall_time_s": entry["wall_time_s"],
                    "restarts": dict(self.known),
                },
            )
        except OutputWriteError as err:
            if self.recorded and self.recorded["restart"] not in self.known:
                self.recorded = None  # the file it names is being written again
            return str(err)
        self.recorded = {"restart": self.newest, "step": entry["step"]}
        return None

    def resume_hint(self) -> str:
        if self.recorded is None:
            return "no restart file recorded: run it again with --overwrite"
        return (
            f"resume with --resume (restart file {self.recorded['restart']}, step "
            f"{self.recorded['step']})"
        )

    def point(self) -> dict | None:
        return dict(self.recorded) if self.recorded else None


#: LAMMPS errors that come from a file that could not be written: the folder can be resumed
_WRITE_ERROR = re.compile(r"writ|I/O|space left|read-only|quota", re.I)


def execute(
    out: str | Path,
    progress: bool = True,
    finalize_mpi: bool = False,
    resume: bool = False,
    resume_from: str | None = None,
    stop: StopRequests | None = None,
) -> outputs.Summary:
    """Run the job prepared in ``out``; returns the summary (also in summary.json).

    ``progress``: show a bar on stderr (rank 0 only). ``finalize_mpi``: end MPI when done
    (an mpirun rank): every rank waits there until rank 0 has written the outputs; a rank
    that left without it would make mpirun kill the others. ``resume``: continue from the
    newest complete restart file of ``progress.json`` (outputs.resume_point), or from
    ``resume_from`` when given. ``stop``: the signal handling of the caller (a
    StopRequests it has entered); by default this call installs its own.

    A stop by a signal, a failed write or a LAMMPS error ends the run with a status (in the
    summary) rather than an exception; a folder that cannot be resumed, a missing plugin or
    a summary that no rank could write are exceptions (SuspError).
    """
    if stop is None:
        with StopRequests() as own:
            return _execute(Path(out).resolve(), progress, finalize_mpi, resume, resume_from, own)
    return _execute(Path(out).resolve(), progress, finalize_mpi, resume, resume_from, stop)


def _execute(
    out: Path,
    progress: bool,
    finalize_mpi: bool,
    resume: bool,
    resume_from: str | None,
    stop: StopRequests,
) -> outputs.Summary:
    job = outputs.read_job(out)

    kokkos = job.get("kokkos")
    if kokkos:
        if not Path(kokkos["plugin"]).exists():
            raise SetupError(
                f"the KOKKOS build's plugin {kokkos['plugin']} is missing: run "
                f"'lammps-susp build-lammps --kokkos {kokkos['backend']}'"
            )
        environment.prepare(kokkos_python=kokkos["python_dir"], kokkos_plugin=kokkos["plugin"])
    else:
        environment.prepare()
        if not environment.plugin_available():
            raise SetupError(
                f"plugin {environment.PLUGIN_FILE} is missing: {environment.PLUGIN_ADVICE}"
            )
    from lammps import lammps

    # driver yes: the input leaves the restart file and the steps to this driver
    args = ["-nocite", "-screen", "none", "-log", "none", "-var", "out", str(out)]
    args += ["-var", "driver", "yes"]
    threads = int(job.get("threads", 1))
    if kokkos:
        args += kokkos_arguments(kokkos["backend"], threads, kokkos.get("gpus") or 1)
    elif threads > 1:
        # the /omp variants of every style that has one (ours and LAMMPS's), N threads each
        args += ["-sf", "omp", "-pk", "omp", str(threads)]
    state = None
    if resume:
        # complete and holding its recorded step, else the older one; before anything is cut
        state = outputs.resume_point(out, names=[resume_from] if resume_from else None)
        args += ["-var", "restart", str(out / state["restart"])]
    report = finalize_mpi and os.environ.get(STATUS_ENV) == "1"
    try:
        with lammps(cmdargs=args) as lmp:
            run, aborting = _run(lmp, out, job, state, stop, progress, report)
            if aborting:
                # an error on some ranks only (LAMMPS's MPIAbortException): the others wait
                # in a collective call that this rank will not make, so the job must end;
                # mpirun sees this rank leave without MPI_Finalize and ends the others
                try:
                    _finish(out, job, run, report, aborting=True)
                finally:
                    sys.stdout.flush()
                    sys.stderr.flush()
                    os._exit(1)
    except (DamagedOutputError, OutputWriteError):  # the outputs could not be cut back
        if finalize_mpi:
            lmp.finalize()
        raise
    try:
        summary = _finish(out, job, run, report)  # LAMMPS is closed: its files are complete
    finally:
        if finalize_mpi:
            # every rank waits here until rank 0 has written the outputs: a rank that left
            # before would make mpirun kill the others
            lmp.finalize()
    return summary


def _finish(
    out: Path, job: outputs.Job, run: outputs.RunRecord, report: bool, aborting: bool = False
) -> outputs.Summary:
    """The outputs layer after the run (rank 0: the CSV files, then summary.json), and the
    status for the runner (an aborting rank's error is the news)."""
    if run.rank == 0:
        summary = rawfiles.finish(out, job, run)
    else:
        summary = rawfiles.summary_of(job, run)
    if report and (run.rank == 0 or aborting):
        _mark(STATUS_MARKER, {"status": summary["status"]})
    return summary


def _run(
    lmp: Any,
    out: Path,
    job: outputs.Job,
    state: dict[str, Any] | None,
    stop: StopRequests,
    progress: bool,
    report: bool,
) -> tuple[outputs.RunRecord, bool]:
    """Set the run up from the folder's input (input.lmp, or the restart file and
    resume.lmp) and run its steps in chunks; what it did, and whether this rank must leave
    without the others. A stop by a signal, a failed write or a LAMMPS error end it with a
    status, not an exception."""
    me = lmp.extract_setting("world_rank")
    ranks = lmp.extract_setting("world_size")
    if report:
        _mark(
            RANK_MARKER,
            {"rank": me, "pid": os.getpid(), "host": socket.gethostname(), "start": _start_time()},
        )
    stop.attach(lmp, at_once=ranks == 1)
    if state is not None:
        done, wall_before = state["step"], state["wall_time_s"]
        lmp.command(f"log ${{out}}/{outputs.LOG} append")
    else:
        done, wall_before = 0, 0.0
        lmp.command(f"log ${{out}}/{outputs.LOG}")
    n_steps, dt = job["n_steps"], job["dt"]
    status, natoms, aborting = "ok", 0, False
    restarts = _Restarts(out, me, state)
    bar = _Progress(progress and me == 0, job["scene"], n_steps, dt)
    bar.update(done)
    start = time.perf_counter()

    def wall() -> float:
        return wall_before + time.perf_counter() - start

    try:
        if "sph/adami" not in lmp.available_styles("pair"):
            raise SetupError(
                "LAMMPS did not load pair style sph/adami from "
                f"{environment.PLUGIN_DIR}: {environment.PLUGIN_ADVICE}"
            )
        if state is not None:
            # the restart file reads: only now cut the outputs back to its step, before
            # resume.lmp opens them
            lmp.command("read_restart ${restart}")
            failure = None
            if me == 0:
                try:
                    rawfiles.cut_back(out, state["step"])
                except (DamagedOutputError, OutputWriteError) as err:
                    failure = err
            if agree_to_stop(lmp, me, failure is not None):
                raise failure or LammpsRunError("rank 0 could not cut the outputs back")
            lmp.file(str(out / outputs.RESUME_INPUT))
        else:
            lmp.file(str(out / outputs.INPUT))
        natoms = int(lmp.get_natoms())
        if natoms != job["n_particles"]["total"]:
            raise LammpsRunError(
                f"LAMMPS created {natoms} particles, the geometry has {job['n_particles']['total']}"
            )
        # the first SIGINT/SIGTERM ends a run of LAMMPS at the next output step (StopRequests)
        lmp.command(
            f"fix {STOP_FIX} all susp/stop {stop.stop_fd if me == 0 else -1} {job['output_every']}"
        )
        chunk = chunk_length(n_steps, job["output_every"])
        monitors = job.get("monitors", [])
        restart_every = job.get("restart_every", n_steps)
        last_restart, first, write_failure = done, True, None
        stopping = agree_to_stop(lmp, me, stop.signum is not None)  # a signal during setup
        while done < n_steps and not stopping:
            n = min(chunk, n_steps - done)
            last = done + n == n_steps
            lmp.command(f"run {n} pre {'yes' if first else 'no'} post {'yes' if last else 'no'}")
            done = int(lmp.extract_global("ntimestep"))
            first = False
            bar.update(done)
            if stop.immediate:  # one rank, a second signal: stopped within the chunk
                status = (
                    f"interrupted at step {done} of {n_steps} (stopped at once); "
                    f"{restarts.resume_hint()}"
                )
                break
            failed = check_monitors(lmp, monitors)
            if failed is not None:
                m, value = failed
                lmp.command(f"write_restart ${{out}}/{outputs.RESTART}")
                status = (
                    f"stopped by the {m['name']} monitor at step {done} (t = "
                    f"{done * dt:.6g} s): {m['what']} = {value:.6g}, limit {m['limit']:g}; "
                    f"restart file {outputs.RESTART}"
                )
                break
            if not last and done - last_restart >= restart_every:
                write_failure = restarts.write(lmp, done, wall()) or write_failure
                last_restart = done
                # write_restart re-initialises LAMMPS (neighbour lists among others), which
                # only the setup of a run ("pre yes") completes again
                first = True
            stopping = agree_to_stop(lmp, me, stop.signum is not None or write_failure is not None)
        if stopping and status == "ok":
            status = _stopped(lmp, restarts, done, n_steps, last_restart, write_failure, wall())
    except (SetupError, DamagedOutputError, OutputWriteError):
        raise
    except Exception as err:  # LAMMPS errors arrive as plain exceptions
        done = int(lmp.extract_global("ntimestep"))
        status = f"LAMMPS error at step {done}: {str(err).strip().strip(chr(39))}"
        if _WRITE_ERROR.search(str(err)):
            status += f"; {restarts.resume_hint()}"
        aborting = type(err).__name__ == "MPIAbortException" and ranks > 1
    finally:
        bar.close()
    record = outputs.RunRecord(
        status=status,
        n_steps=done,
        n_atoms=natoms,
        wall_time_s=wall(),
        n_ranks=ranks,
        rank=me,
        lammps_version=str(lmp.version()),
        lammps_wheel=None if job.get("kokkos") else environment.lammps_wheel_version(),
        resume_from=restarts.point() if status != "ok" else None,
        resume_fallback=state.get("fallback") if state else None,
    )
    return record, aborting


def _stopped(
    lmp: Any,
    restarts: _Restarts,
    done: int,
    n_steps: int,
    last_restart: int,
    write_failure: str | None,
    wall_time_s: float,
) -> str:
    """The status of a run that all ranks agreed to stop at step ``done``: interrupted (a
    restart file written there, unless one just was) or a file that rank 0 could not write
    (no further file written)."""
    if write_failure is not None:
        return f"stopped at step {done} of {n_steps}: {write_failure}; {restarts.resume_hint()}"
    note = ""
    if done > last_restart:
        try:
            failure = restarts.write(lmp, done, wall_time_s)
        except Exception as err:  # e.g. LAMMPS's I/O error on a full disk
            failure = str(err).strip()
        if failure:
            note = f"; the restart file could not be written ({failure})"
    return f"interrupted at step {done} of {n_steps}{note}; {restarts.resume_hint()}"


def _mark(marker: str, data: dict) -> None:
    """A marked line on stdout for the runner (mpirun passes the ranks' stdout to it)."""
    print(marker + json.dumps(data), flush=True)


def _start_time() -> int | None:
    """This process's start time in clock ticks since boot (/proc), which tells it apart
    from a later process that reuses its id."""
    try:
        return int(Path("/proc/self/stat").read_text().rsplit(")", 1)[1].split()[19])
    except (OSError, IndexError, ValueError):
        return None


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    usage = "usage: python -m lammps_susp.driver OUTPUT_FOLDER [--resume [RESTART_FILE]]"
    resume, resume_from = False, None
    if "--resume" in argv:
        k = argv.index("--resume")
        resume = True
        if k + 1 < len(argv) and argv[k + 1] in outputs.RESTARTS:
            resume_from = argv.pop(k + 1)
        argv = argv[:k] + argv[k + 1 :]
    if len(argv) != 1:
        print(usage, file=sys.stderr)
        return 2
    try:
        summary = execute(
            argv[0],
            progress=os.environ.get(PROGRESS_ENV) == "1",
            finalize_mpi=True,
            resume=resume,
            resume_from=resume_from,
        )
    except (SetupError, LammpsRunError) as err:
        if os.environ.get(STATUS_ENV) == "1":  # the runner prints it, as one line
            _mark(STATUS_MARKER, {"error": str(err)})
        else:
            print(f"lammps-susp: {err}", file=sys.stderr)
        return 1
    return 0 if summary["status"] == "ok" else 1


if __name__ == "__main__":
    sys.exit(main())
