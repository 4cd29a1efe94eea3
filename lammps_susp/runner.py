"""Run a scene: prepare the output folder, render the input, drive LAMMPS on 1 or N ranks."""

from __future__ import annotations

import ctypes
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import IO, TYPE_CHECKING, cast

from . import environment, driver, outputs
from .check import Report, assess, require_stable
from .monitors import monitors
from .errors import (
    DamagedOutputError,
    LammpsRunError,
    OutputExistsError,
    RunInterrupted,
    SceneError,
    SetupError,
)
from .geometry import BodyGeometry, equivalent_ellipsoid
from .lammps_build import Build, find_build
from .plan import Plan, prepare
from .quoting import output_folder_value
from .render import render_input
from .scene import Scene

if TYPE_CHECKING:
    from types import FrameType

    import pandas as pd


@dataclass(frozen=True)
class RunResult:
    out: Path  #: the output folder
    summary: outputs.Summary  #: the content of summary.json

    @property
    def profile_path(self) -> Path:
        return self.out / outputs.PROFILE

    def profile(self) -> pd.DataFrame:
        """profile.csv as a pandas DataFrame (time, z, vx)."""
        import pandas as pd

        return pd.read_csv(self.profile_path)


def job_description(plan: Plan) -> outputs.JobDescription:
    """What the driver needs, and the derived parameters worth keeping in summary.json."""
    scene, geo, num = plan.scene, plan.geometry, plan.numerics
    counts = geo.counts
    return {
        "scene": scene.name,
        "scene_source": scene.source,
        "n_particles": {"total": geo.n_particles, **counts},
        "n_steps": num.n_steps,
        "dt": num.dt,
        "output_every": num.output_every,
        "output_interval": num.output_interval,
        "particles_every": num.particles_every,
        "particles_interval": num.particles_every * num.dt,
        "end_time_planned": num.end_time,
        "spacing": geo.spacing,
        "support": geo.support,
        "box": [list(b) for b in geo.box],
        "height": geo.height,
        "mass": num.mass,
        "rest_density": num.rest_density,
        "viscosity": num.viscosity,
        "sound_speed": num.sound_speed,
        "sound_speed_reason": num.sound_speed_reason,
        "background_pressure": num.background_pressure,
        "transport_pressure": num.transport_pressure,
        "transport_shift": num.transport_shift,
        "viscous_central_part": num.viscous_central_part,
        "reference_velocity": num.reference_velocity,
        "mach": num.mach,
        "dt_limits": num.dt_limits,
        "dt_limited_by": num.dt_limited_by,
        "wall_velocity": {"top": list(scene.walls.top), "bottom": list(scene.walls.bottom)},
        "body_force": list(scene.body_force),
        "initial_velocity": scene.initial_velocity,
        "bodies": [
            _body_record(bg, mass, scene.fluid.density, geo.lattice_number_density, geo.spacing)
            for bg, mass in zip(geo.bodies, num.body_mass)
        ],
        "contact": None if num.contact is None else dict(num.contact.__dict__),
        "comm_cutoff": num.comm_cutoff,
        "lammps_susp_version": _package_version(),
    }


def _body_record(
    bg: BodyGeometry, mass: float, fluid_density: float, number_density: float, dx: float
) -> outputs.BodyRecord:
    """A body's record in job.json and summary.json: the scene's entry and what the lattice
    made of it (its particles, their centre of mass, and the ellipsoid with their volume and
    second moments, each particle's cube counted)."""
    b = bg.body
    half, axes = equivalent_ellipsoid(bg.unwrapped, dx)
    return {
        "index": b.index,
        "shape": b.shape,
        "half_axes": list(b.half_axes),
        "center": list(b.center),
        "orientation": list(b.orientation),
        "density": b.density or fluid_density,
        "velocity": list(b.velocity),
        "points_file": b.points_file,
        "n_particles": bg.n_particles,
        "particle_mass": mass,
        "mass": mass * bg.n_particles,
        "volume": bg.n_particles / number_density,
        "center_of_mass": bg.center_of_mass.tolist(),
        "extent": bg.extent,
        "sampling": b.sampling if b.shape != "points" else None,
        "equivalent_half_axes": half.tolist(),
        "equivalent_axes": axes.T.tolist(),
    }


def _package_version() -> str:
    from . import __version__

    return __version__


def _whole(value: object, what: str) -> int:
    if not isinstance(value, int) or isinstance(value, bool) or value < 1:
        raise SceneError(f"number of {what} must be a whole number >= 1, got {value!r}")
    return value


def kokkos_job(build: Build, gpus: int | None) -> outputs.KokkosRecord:
    """What job.json records of a KOKKOS build for the driver."""
    return {
        "build": str(build.folder),
        "backend": build.backend,
        "arch": build.arch,
        "lammps_version": build.lammps_version,
        "python_dir": str(build.python_dir),
        "plugin": str(build.plugin),
        "gpus": gpus if build.gpu else None,
    }


def run(
    scene: Scene | str | Path,
    out: str | Path,
    *,
    np: int = 1,
    threads: int = 1,
    overwrite: bool = False,
    progress: bool = True,
    resume: bool = False,
    kokkos: bool | str | Path = False,
    gpus: int | None = None,
    warn: Callable[[str], None] | None = None,
) -> RunResult:
    """Simulate a scene into the folder ``out`` with ``np`` MPI ranks of ``threads`` OpenMP
    threads each (threads > 1: the /omp styles, LAMMPS's -sf omp -pk omp N).

    ``kokkos``: run on a KOKKOS build of LAMMPS (``lammps-susp build-lammps``): True for the
    newest build in the cache, or a build's folder; the /kk styles then run on the build's
    device (``threads`` host threads of the OpenMP backend, or ``gpus`` GPUs per node for a
    CUDA build, shared by the ``np`` ranks).

    Raises SceneError for a bad scene or one that cannot be stable (lammps_susp.check),
    OutputExistsError when ``out`` holds an earlier run (unless ``overwrite``), SetupError
    when the KOKKOS build is missing, LammpsRunError when LAMMPS fails or a file cannot be
    written (summary.json says why), RunInterrupted when SIGINT or SIGTERM stopped the run
    (its folder then resumes). The check's warnings go into summary.json; ``warn(text)``
    gets what the caller should be told (a resume from the older restart file; default:
    warnings.warn).
    """
    build, gpus = _resources(np, threads, kokkos, gpus)
    plan = prepare(scene)
    report = assess(plan, np)
    require_stable(plan, report)
    return _launch(plan, report, out, build, gpus, np, threads, overwrite, progress, resume, warn)


def run_checked(
    plan: Plan,
    report: Report,
    out: str | Path,
    *,
    np: int = 1,
    threads: int = 1,
    overwrite: bool = False,
    progress: bool = True,
    resume: bool = False,
    kokkos: bool | str | Path = False,
    gpus: int | None = None,
    warn: Callable[[str], None] | None = None,
) -> RunResult:
    """:func:`run` of a plan the caller has checked already (``report = assess(plan, np)``,
    then ``require_stable(plan, report)``), so that a command that shows the check's
    warnings itself checks once; the same arguments and errors as :func:`run`."""
    build, gpus = _resources(np, threads, kokkos, gpus)
    return _launch(plan, report, out, build, gpus, np, threads, overwrite, progress, resume, warn)


def _resources(
    np: int, threads: int, kokkos: bool | str | Path, gpus: int | None
) -> tuple[Build | None, int | None]:
    """The counts checked, and the KOKKOS build to run on (None: the wheel's LAMMPS) with
    the GPUs per node it uses."""
    _whole(np, "MPI ranks")
    _whole(threads, "OpenMP threads")
    build = None
    if gpus is not None:
        _whole(gpus, "GPUs")
    if kokkos or gpus is not None:
        build = find_build(
            None if kokkos is True or not kokkos else kokkos,
            backend="cuda" if gpus is not None else None,
        )
        if gpus is not None and not build.gpu:
            raise SetupError(
                f"--gpus needs a CUDA build of LAMMPS; {build.folder} is a {build.backend} build"
            )
        if build.gpu and gpus is None:
            gpus = 1
    return build, gpus


def _launch(
    plan: Plan,
    report: Report,
    out: str | Path,
    build: Build | None,
    gpus: int | None,
    np: int,
    threads: int,
    overwrite: bool,
    progress: bool,
    resume: bool,
    warn: Callable[[str], None] | None,
) -> RunResult:
    """Write the run's folder (or check the one to resume) and run LAMMPS on it."""
    out = Path(out)
    output_folder_value(out)  # a folder LAMMPS cannot name: refused before anything is written
    on_kokkos = build is not None
    resume_from = None
    if resume:
        point = _check_resumable(plan, out, on_kokkos)
        resume_from = point["restart"]
        if point["fallback"]:
            (warn or (lambda text: warnings.warn(text, stacklevel=2)))(point["fallback"])
    else:
        outputs.prepare_folder(out, overwrite)
        (out / outputs.INPUT).write_text(render_input(plan, kokkos=on_kokkos))
        (out / outputs.RESUME_INPUT).write_text(render_input(plan, resume=True, kokkos=on_kokkos))
        source = Path(plan.scene.source)
        if source.is_file():
            shutil.copyfile(source, out / outputs.SCENE_COPY)
        outputs.write_json(
            out / outputs.JOB,
            {
                **job_description(plan),
                "warnings": report.warnings,
                "monitors": monitors(plan),
                "restart_every": plan.numerics.restart_every,
                "threads": threads,
                "kokkos": kokkos_job(build, gpus) if build else None,
            },
        )

    progress = progress and sys.stderr.isatty()
    if on_kokkos:
        # in a child process: this one may hold the wheel's LAMMPS already
        summary, signum = _run_mpi(out, np, progress, resume_from, threads=threads)
    elif np == 1:
        with driver.StopRequests() as stop:
            summary = driver.execute(
                out, progress=progress, resume=resume, resume_from=resume_from, stop=stop
            )
        signum = stop.signum
    else:
        summary, signum = _run_mpi(out, np, progress, resume_from)
    status = summary["status"]
    if status.startswith("interrupted"):
        raise RunInterrupted(f"run in '{out}' {status}", signum or signal.SIGTERM)
    if status != "ok":
        raise LammpsRunError(f"run in '{out}' stopped: {status}")
    return RunResult(out=out, summary=summary)


def _check_resumable(plan: Plan, out: Path, kokkos: bool = False) -> dict:
    """The restart file to resume from (outputs.resume_point), after refusing a folder that
    holds no interrupted run of this very scene on the same kind of LAMMPS, or that cannot
    be written. On the CPU LAMMPS the file is also read by a LAMMPS instance of its own."""
    if not (out / outputs.JOB).exists() or not (out / outputs.INPUT).exists():
        raise OutputExistsError(f"'{out}' holds no run to resume (no {outputs.JOB})")
    if not (out / outputs.PROGRESS).exists():
        raise OutputExistsError(
            f"'{out}' has no restart file to resume from (no "
            f"{outputs.PROGRESS}): run it again with --overwrite"
        )
    job = outputs.read_json(out / outputs.JOB)
    was_kokkos = bool(job.get("kokkos"))
    if was_kokkos != kokkos:
        started = "a KOKKOS build (--kokkos)" if was_kokkos else "the CPU styles (no --kokkos)"
        raise SceneError(f"the run in '{out}' started on {started}: resume it the same way")
    if (out / outputs.INPUT).read_text() != render_input(plan, kokkos=kokkos):
        raise SceneError(
            f"{plan.scene.source}: the scene differs from the one the run in "
            f"'{out}' started with: resume with the same scene"
        )
    summary = out / outputs.SUMMARY
    if summary.exists() and outputs.read_json(summary).get("status") == "ok":
        raise OutputExistsError(f"the run in '{out}' is complete: nothing to resume")
    outputs.check_writable(out)
    natoms = job.get("n_particles", {}).get("total")
    threads = int(job.get("threads") or 1)
    check = None if kokkos else (lambda path: lammps_reads_restart(path, natoms, threads))
    # a damaged progress file, damaged restart files: one line, nothing changed
    return outputs.resume_point(out, check=check)


def lammps_reads_restart(path: Path, natoms: int | None = None, threads: int = 1) -> str | None:
    """Why LAMMPS (the wheel's, with the plugin) cannot read the restart file ``path``, or
    None when a throwaway instance reads it, with ``natoms`` particles when given."""
    environment.prepare()
    from lammps import lammps

    args = ["-nocite", "-screen", "none", "-log", "none", "-var", "restart", str(path)]
    if threads > 1:
        args += ["-sf", "omp", "-pk", "omp", "1"]
    with lammps(cmdargs=args) as lmp:
        try:
            lmp.command("read_restart ${restart}")
            found = int(lmp.get_natoms())
        except Exception as err:  # LAMMPS's errors are plain exceptions
            text = str(err).strip().removeprefix("ERROR: ")
            first = text.splitlines()[0] if text else type(err).__name__
            return f"cannot be read by LAMMPS: {first}"
    if natoms is not None and found != natoms:
        return f"holds {found} particles, the run has {natoms}"
    return None


#: how long the ranks get after mpirun has ended before they are killed
RANK_GRACE_S = 5.0
#: how long the ranks get to end after rank 0 has reported its status
FINISH_GRACE_S = 20.0


def _run_mpi(
    out: Path, np: int, progress: bool, resume_from: str | None = None, threads: int | None = None
) -> tuple[outputs.Summary, int | None]:
    """Run the driver on ``np`` ranks under the mpich wheel's mpirun; returns the summary
    and the signal that stopped the run (None).

    mpirun runs in a session of its own, so that a terminal's Ctrl-C reaches this process
    only, and dies with it (PR_SET_PDEATHSIG; its proxies then end the ranks). SIGINT or
    SIGTERM here is passed on as one SIGTERM (mpirun forwards that to every rank without
    a message; the ranks stop together at the next output step); a second one kills mpirun,
    and with it the ranks, at once. The ranks print their status and process id on stdout
    (driver.STATUS_ENV), which this process reads: a rank still alive after mpirun has
    ended is killed, and a status that summary.json could not hold is still reported
    (then the summary may hold that status only)."""
    launcher = environment.mpirun()
    if launcher is None:
        raise SetupError("mpirun of the mpich wheel not found: install lammps[mpi]")
    environment.prepare()  # LD_LIBRARY_PATH for the ranks
    cmd = [
        str(launcher),
        "-np",
        str(np),
        *environment.python_module_command("lammps_susp.driver"),
        str(out),
    ]
    if resume_from:
        cmd += ["--resume", resume_from]
    env = dict(
        os.environ, **{driver.PROGRESS_ENV: "1" if progress else "0", driver.STATUS_ENV: "1"}
    )
    if threads is not None:
        # Kokkos's OpenMP threads: as many as asked, bound to cores when one rank has the
        # machine (Kokkos warns when the binding is left unset)
        env["OMP_NUM_THREADS"] = str(threads)
        env.setdefault("OMP_PROC_BIND", "spread" if np == 1 else "false")
        if env["OMP_PROC_BIND"] == "spread":
            env.setdefault("OMP_PLACES", "threads")
    summary_path = out / outputs.SUMMARY
    earlier = _stamp(summary_path)  # an interrupted run's summary.json, when resuming
    reader = _RankOutput()
    with _Forwarder() as forwarder:
        proc = subprocess.Popen(
            cmd,
            env=env,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            start_new_session=True,
            preexec_fn=_die_with_parent(),
        )
        forwarder.start(proc)
        reader.start(cast("IO[bytes]", proc.stdout))  # stdout=PIPE: never None
        try:
            returncode = _wait(proc, reader)
        finally:
            if proc.poll() is None:  # an exception here (none expected): no rank outlives us
                proc.kill()
                proc.wait()
            reader.join()
            _end_ranks(reader.ranks)
    signum = forwarder.signum
    summary = None
    if summary_path.exists() and _stamp(summary_path) != earlier:
        try:
            summary = outputs.read_json(summary_path)
        except DamagedOutputError:
            summary = None
    stopped = summary is not None and summary.get("status", "").startswith("interrupted")
    if signum is not None and not stopped and reader.status is None:
        # killed by a second signal, or by the first before the ranks could take it
        point = _newest_restart(out)
        hint = (
            f"resume with --resume (restart file {point['restart']}, step {point['step']})"
            if point
            else "no restart file recorded: run it again with --overwrite"
        )
        stopped_at_once = {"status": f"interrupted (the {np} ranks were stopped at once); {hint}"}
        return cast(outputs.Summary, stopped_at_once), signum
    if reader.error is not None:
        raise LammpsRunError(f"the {np}-rank run in '{out}' could not run: {reader.error}")
    if reader.status is not None and (summary is None or summary.get("status") != reader.status):
        # summary.json could not be written (or is an earlier one): rank 0's word
        return cast(outputs.Summary, {**(summary or {}), "status": reader.status}), signum
    if summary is None:
        why = f"exit status {returncode}" + (
            f", {reader.exit_string}" if reader.exit_string else ""
        )
        raise LammpsRunError(
            f"the {np}-rank run in '{out}' ended ({why}) without writing "
            f"{outputs.SUMMARY}; see {out / outputs.LOG}"
        )
    return cast(outputs.Summary, summary), signum


def _stamp(path: Path) -> tuple | None:
    try:
        st = path.stat()
    except OSError:
        return None
    return st.st_ino, st.st_mtime_ns, st.st_size


def _newest_restart(out: Path) -> dict | None:
    try:
        return outputs.resume_point(out)
    except LammpsRunError:
        return None


def _wait(proc: subprocess.Popen, reader: "_RankOutput") -> int:
    """mpirun's exit status; the signal handlers run while this waits.

    Rank 0 reports its status as its last act before MPI_Finalize (or before it leaves
    without it, on an error of its own). Ranks still running FINISH_GRACE_S later are
    waiting for a rank that will not come back (a collective call it will not make): mpirun
    is killed (its ranks then are too, by _end_ranks), and the status stands."""
    while True:
        try:
            return proc.wait(timeout=0.2)
        except subprocess.TimeoutExpired:
            if (
                reader.status_at is not None
                and time.monotonic() - reader.status_at > FINISH_GRACE_S
            ):
                reader.exit_string = reader.exit_string or (
                    f"ranks still running {FINISH_GRACE_S:g} s after rank 0 had finished, killed"
                )
                proc.kill()
                return proc.wait()


class _Forwarder:
    """SIGINT and SIGTERM of this process while mpirun runs: the first becomes one SIGTERM
    to mpirun (a clean stop of every rank at the next output step), the second a SIGKILL.
    Installed in the main thread only, and not for an ignored signal."""

    def __init__(self) -> None:
        self.proc: subprocess.Popen | None = None
        self.signum: int | None = None
        self.killed = False
        self._old: dict = {}

    def __enter__(self) -> "_Forwarder":
        self._old = driver.catch_stop_signals(self._handler)
        return self

    def __exit__(self, *exc: object) -> None:
        driver.restore_signals(self._old)

    def start(self, proc: subprocess.Popen) -> None:
        """mpirun has started; a signal that came before goes to it now."""
        self.proc = proc
        if self.signum is not None:
            proc.send_signal(signal.SIGTERM)

    def _handler(self, signum: int, frame: FrameType | None) -> None:
        first = self.signum is None
        self.signum = self.signum or signum
        if self.proc is None:
            return
        if first:
            self.proc.send_signal(signal.SIGTERM)
        elif not self.killed:
            self.killed = True
            self.proc.kill()


class _RankOutput:
    """Reads the ranks' stdout (through mpirun): their marked lines (driver.RANK_MARKER,
    STATUS_MARKER); mpirun's own report of a rank that died is kept as one line."""

    def __init__(self) -> None:
        self.ranks: list[dict] = []
        self.status: str | None = None
        self.error: str | None = None
        self.exit_string: str | None = None
        #: when rank 0's status arrived (time.monotonic)
        self.status_at: float | None = None
        self._thread: threading.Thread | None = None

    def start(self, stream: IO[bytes]) -> None:
        self._thread = threading.Thread(target=self._read, args=(stream,), daemon=True)
        self._thread.start()

    def join(self) -> None:
        if self._thread is not None:
            self._thread.join(timeout=30)

    def _read(self, stream: IO[bytes]) -> None:
        for raw in stream:
            line = raw.decode("utf-8", "replace").rstrip("\n")
            for marker, field in ((driver.RANK_MARKER, None), (driver.STATUS_MARKER, "s")):
                if line.startswith(marker):
                    try:
                        data = json.loads(line[len(marker) :])
                    except json.JSONDecodeError:
                        break
                    if field is None:
                        self.ranks.append(data)
                    elif "error" in data:
                        self.error = self.error or data["error"]
                    else:
                        self.status = data.get("status")
                        self.status_at = time.monotonic()
                    break
            else:
                if "EXIT STRING:" in line:  # mpirun: "... EXIT STRING: Killed (signal 9)"
                    self.exit_string = line.split("EXIT STRING:", 1)[1].strip()
        stream.close()


def _end_ranks(ranks: list[dict]) -> None:
    """Kill the ranks on this machine that outlive mpirun (each known by its process id and
    start time, so that a process that reuses an id is left alone)."""
    host = socket.gethostname()
    mine = [r for r in ranks if r.get("host") == host and isinstance(r.get("pid"), int)]
    deadline = time.monotonic() + RANK_GRACE_S
    while True:
        alive = [r for r in mine if _same_process(r["pid"], r.get("start"))]
        if not alive or time.monotonic() > deadline:
            break
        time.sleep(0.05)
    for r in alive:
        try:
            os.kill(r["pid"], signal.SIGKILL)
        except OSError:
            pass


def _same_process(pid: int, start: int | None) -> bool:
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    fields = stat.rsplit(")", 1)[1].split()
    if fields[0] == "Z":  # a zombie waiting for its parent: no longer running
        return False
    return start is None or fields[19] == str(start)


def _die_with_parent() -> Callable[[], None] | None:
    """A preexec_fn that makes the child (mpirun) receive SIGKILL when this process dies,
    whatever the signal (Linux's PR_SET_PDEATHSIG); None where that does not exist."""
    if not sys.platform.startswith("linux"):
        return None
    try:
        prctl = ctypes.CDLL(None, use_errno=True).prctl
    except (OSError, AttributeError):
        return None
    parent = os.getpid()

    def preexec() -> None:
        prctl(1, signal.SIGKILL, 0, 0, 0)  # PR_SET_PDEATHSIG
        if os.getppid() != parent:  # the parent died before the line above
            os._exit(1)

    return preexec
