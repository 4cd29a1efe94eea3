"""The output folder of a run: its files, their formats, and the guard against overwriting.

Contract (documented in the manual, docs/outputs.md)::

    input.lmp                  the LAMMPS input that ran (runs unchanged with lmp)
    log.lammps                 LAMMPS's log
    particles.lammpstrj        dump: id type (mol) x y z vx vy vz density pressure solid_fraction,
                               every output (or every [run] particles_interval); atoms in
                               LAMMPS's order, not by id (saves memory)
    profile.lammps             LAMMPS's raw slab averages (fix ave/chunk)
    profile.csv                time, z, vx: mean fluid x-velocity in slabs of one lattice spacing,
                               z from the bottom wall's fluid-side surface
    rheology.lammps            LAMMPS's raw x-force on each wall, averaged over each interval
    rheology.csv               time, shear_stress_top, shear_stress_bottom, effective_viscosity,
                               relative_viscosity
    bodies.lammps              LAMMPS's raw per-body state (compute rigid/local, dump local)
    bodies.csv                 time, body, x, y, z, vx, vy, vz, wx, wy, wz, qw, qx, qy, qz,
                               fx, fy, fz, ax, ay, az, theta, phi: one row per body and output
    summary.json               the run: scene, particle counts, steps, dt, timing, status, ...
    job.json                   what the run layer needs to drive LAMMPS (written before the run)
    restart.lammps             LAMMPS restart file, written when a stability monitor stops a run
    restart.a/b.lammps         periodic restart files, written in turn (one is always complete)
    progress.json              the newest complete restart file, its step, and the run time so far;
                               restarts: each complete restart file with its step
    resume.lmp                 the input that continues the run from a restart file (--resume)

This module holds the folder's contract: the names, the guard against overwriting, the
JSON records and the restart files; :mod:`lammps_susp.rawfiles` reads LAMMPS's raw files and
writes the CSV files, :mod:`lammps_susp.orientation` the bodies' orientation in them.

Every file the package writes itself (JSON, CSV, trimmed raw files) is written to a
temporary file and renamed over the old one: a full disk or a failed write leaves the old
content (or no file), never a truncated one, and raises OutputWriteError naming the file.
"""

from __future__ import annotations

import json
import math
import os
import re
import struct
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from collections.abc import Callable, Iterator, Mapping
from typing import IO, Any, TextIO, TypedDict, cast

from .errors import DamagedOutputError, OutputExistsError, OutputPathError, OutputWriteError
from .quoting import output_folder_value, shown

INPUT = "input.lmp"
LOG = "log.lammps"
DUMP = "particles.lammpstrj"
PROFILE_RAW = "profile.lammps"
PROFILE = "profile.csv"
RHEOLOGY_RAW = "rheology.lammps"
RHEOLOGY = "rheology.csv"
BODIES_RAW = "bodies.lammps"
BODIES = "bodies.csv"
SUMMARY = "summary.json"
JOB = "job.json"
SCENE_COPY = "scene.toml"
RESTART = "restart.lammps"
RESUME_INPUT = "resume.lmp"
PROGRESS = "progress.json"
RESTARTS = ("restart.a.lammps", "restart.b.lammps")

RESULT_FILES = (
    INPUT,
    LOG,
    DUMP,
    PROFILE_RAW,
    PROFILE,
    RHEOLOGY_RAW,
    RHEOLOGY,
    BODIES_RAW,
    BODIES,
    SUMMARY,
    JOB,
    SCENE_COPY,
    RESTART,
    RESUME_INPUT,
    PROGRESS,
    *RESTARTS,
)
BODY_COLUMNS = [
    "time",
    "body",
    "x",
    "y",
    "z",
    "vx",
    "vy",
    "vz",
    "wx",
    "wy",
    "wz",
    "qw",
    "qx",
    "qy",
    "qz",
    "fx",
    "fy",
    "fz",
    "ax",
    "ay",
    "az",
    "theta",
    "phi",
]


def prepare_folder(out: Path, overwrite: bool) -> None:
    """Create ``out``; refuse a folder that holds anything unless ``overwrite`` is set.

    With ``overwrite`` only the files of an earlier run are removed (earlier_run_files: its
    results and what plot, report and analyze made of them), nothing else; a file of
    another name in a folder those write (vtk/) is refused before anything is removed. A folder
    that LAMMPS cannot name (quoting.output_folder_value), or that cannot be made or written
    (under a file, a read-only file system, /proc), is refused before anything is written.
    """
    out = Path(out)
    output_folder_value(out)
    try:
        if out.exists() and not out.is_dir():
            raise OutputExistsError(f"output path '{shown(out)}' exists and is not a folder")
        if out.is_dir():
            present = sorted(p.name for p in out.iterdir())
            if present and not overwrite:
                ours = [name for name in present if name in RESULT_FILES]
                what = (
                    f"results of an earlier run ({', '.join(ours[:3])})"
                    if ours
                    else f"{len(present)} other file(s)"
                )
                raise OutputExistsError(
                    f"output folder '{shown(out)}' already holds {what}: "
                    "choose another folder or pass --overwrite"
                )
            check_writable(out)
            if present:
                files, folders = earlier_run_files(out)
                for path in files:
                    path.unlink(missing_ok=True)
                for path in folders:
                    path.rmdir()
        else:
            blocker = _file_above(out)
            if blocker is not None:
                raise OutputPathError(
                    f"output folder '{shown(out)}' cannot be made: "
                    f"'{shown(blocker)}' is a file, not a folder"
                )
            out.mkdir(parents=True, exist_ok=True)
    except OutputExistsError:  # a FileExistsError, hence an OSError: its message stands
        raise
    except OSError as err:
        what = (
            f" ('{shown(err.filename)}')" if err.filename and str(err.filename) != str(out) else ""
        )
        raise OutputPathError(
            f"output folder '{shown(out)}' cannot be made: {err.strerror or err}{what}"
        ) from None


#: files that plot, report and analyze write into a run folder (lammps_susp.figures,
#: report, analysis): figures in each format, the movie, the VTK series, the page
DERIVED_FILES = ("jeffery.json", "report.html", "particles.pvd", "field.mp4", "field.gif")
FIGURE_NAME = re.compile(
    r"(profile|bodies_height|surface_point|jeffery_(angle|rate)_body\d+"
    r"|field_x[yz](_body\d+)?(_t[0-9.eE+-]+)?)\.(png|pdf|svg)"
)
VTK_FOLDER = "vtk"
VTK_FRAME = re.compile(r"particles_\d{4,}\.vtu")


def earlier_run_files(out: Path) -> tuple[list[Path], list[Path]]:
    """The files (and folders, emptied first) of an earlier run in ``out``: its results,
    the figures, movie, VTK series, report and Jeffery analysis made from them, and the
    temporary files of an interrupted write (NAME.tmp). OutputExistsError when vtk/ holds
    a file that lammps-susp does not write (nothing is removed then)."""
    out = Path(out)
    ours = set(RESULT_FILES) | set(DERIVED_FILES)
    files, folders = [], []
    for path in sorted(out.iterdir()):
        name = path.name
        base = name.removesuffix(".tmp")
        if (base in ours or FIGURE_NAME.fullmatch(base)) and not path.is_dir():
            files.append(path)
    vtk = out / VTK_FOLDER
    if vtk.is_dir() and not vtk.is_symlink():
        others = [
            p.name
            for p in sorted(vtk.iterdir())
            if not (VTK_FRAME.fullmatch(p.name) and p.is_file())
        ]
        if others:
            raise OutputExistsError(
                f"'{shown(vtk)}' holds {len(others)} file(s) that "
                f"lammps-susp does not write ({', '.join(others[:3])}): "
                "move them or choose another output folder"
            )
        files += sorted(vtk.iterdir())
        folders.append(vtk)
    return files, folders


def check_writable(out: Path) -> None:
    """OutputPathError unless files can be made in the folder ``out``."""
    if not os.access(out, os.W_OK | os.X_OK) or _read_only(out):
        raise OutputPathError(
            f"output folder '{shown(out)}' cannot be written: {_why_not_writable(out)}"
        )


def _read_only(path: Path) -> bool:
    try:
        return bool(os.statvfs(path).f_flag & os.ST_RDONLY)
    except OSError:
        return False


def _file_above(path: Path) -> Path | None:
    """The nearest existing ancestor of ``path`` when it is not a folder."""
    for parent in path.absolute().parents:
        if parent.exists():
            return None if parent.is_dir() else parent
        if parent.is_symlink():  # a dangling link
            return parent
    return None


def _why_not_writable(path: Path) -> str:
    try:
        if os.statvfs(path).f_flag & os.ST_RDONLY:
            return "it is on a read-only file system"
    except OSError:
        pass
    return "permission denied"


def _tmp(path: Path) -> Path:
    return path.with_name(path.name + ".tmp")


@contextmanager
def replacing(path: Path, newline: str | None = None) -> Iterator[TextIO]:
    """A text handle on a temporary file that replaces ``path`` once the block has written
    it whole. An OSError (no space left, read-only file system, ...) removes the temporary
    file, leaves ``path`` as it was and raises OutputWriteError naming ``path``."""
    path = Path(path)
    tmp = _tmp(path)
    try:
        with open(tmp, "w", encoding="utf-8", newline=newline) as handle:
            yield handle
        tmp.replace(path)
    except OSError as err:
        try:
            tmp.unlink(missing_ok=True)
        except OSError:
            pass
        failure = OutputWriteError(f"{shown(path)} cannot be written: {err.strerror or err}")
        failure.path, failure.reason = path, str(err.strerror or err)
        raise failure from None
    except BaseException:
        try:
            tmp.unlink(missing_ok=True)
        except OSError:
            pass
        raise


def write_json(path: Path, data: Mapping[str, Any]) -> None:
    """``data`` as JSON in ``path``, replacing it whole (see replacing)."""
    with replacing(path) as handle:
        handle.write(json.dumps(data, indent=2, sort_keys=False) + "\n")


def read_json(path: Path) -> dict:
    """A JSON object from ``path``; DamagedOutputError naming the file when it is missing,
    unreadable, not JSON (e.g. truncated) or not an object."""
    path = Path(path)
    try:
        text = path.read_bytes().decode("utf-8")
    except FileNotFoundError:
        raise DamagedOutputError(f"{shown(path)} not found") from None
    except OSError as err:
        raise DamagedOutputError(f"{shown(path)} cannot be read: {err.strerror}") from None
    except UnicodeDecodeError:
        raise DamagedOutputError(f"{shown(path)} is damaged: not UTF-8 text") from None
    if not text.strip():
        raise DamagedOutputError(f"{shown(path)} is empty")
    try:
        data = json.loads(text)
    except (json.JSONDecodeError, RecursionError) as err:
        where = (
            f"{err.msg.removesuffix(' at')} at line {err.lineno}, column {err.colno}"
            if isinstance(err, json.JSONDecodeError)
            else "nested too deeply"
        )
        raise DamagedOutputError(f"{shown(path)} is damaged: not valid JSON ({where})") from None
    if not isinstance(data, dict):
        raise DamagedOutputError(
            f"{shown(path)} is damaged: a JSON object was expected, found {type(data).__name__}"
        )
    return data


# ---------------------------------------------------------------------------- the records
# The JSON records of a run folder as types (what runner, driver and analysis exchange); the
# checks below (JOB_KEYS, SUMMARY_KEYS, ...) are what a file read back must hold of them.


class WallVelocity(TypedDict):
    top: list[float]  #: [m/s]
    bottom: list[float]


class BodyRecord(TypedDict):
    """One body of job.json and summary.json."""

    index: int
    shape: str
    half_axes: list[float]  #: [m]
    center: list[float]  #: [m]
    orientation: list[float]  #: the scene's unit quaternion (w, x, y, z)
    density: float  #: [kg/m^3]
    velocity: list[float]  #: at the start [m/s]
    points_file: str | None
    n_particles: int
    particle_mass: float  #: [kg]
    mass: float  #: [kg]
    volume: float  #: [m^3]
    center_of_mass: list[float]  #: [m]
    extent: float  #: largest distance of a particle from the centre of mass [m]
    sampling: str | None  #: moments or centre (the scene's); None for a points body
    #: the ellipsoid with the particles' volume and second moments: its half-axes, ascending
    #: [m], and their directions (unit vectors, one row each, in the lab frame at the start)
    equivalent_half_axes: list[float]
    equivalent_axes: list[list[float]]


class KokkosRecord(TypedDict):
    """The KOKKOS build a run uses (job.json's ``kokkos``)."""

    build: str
    backend: str
    arch: str | None
    lammps_version: str | None
    python_dir: str
    plugin: str
    gpus: int | None


class JobDescription(TypedDict):
    """What the driver needs of a plan, and the derived parameters summary.json keeps."""

    scene: str
    scene_source: str
    n_particles: dict[str, int]  #: "total" and by kind
    n_steps: int
    dt: float  #: [s]
    output_every: int
    output_interval: float  #: [s]
    particles_every: int
    particles_interval: float  #: [s]
    end_time_planned: float  #: [s]
    spacing: float  #: [m]
    support: float  #: [m]
    box: list[list[float]]  #: [lo, hi] along x, y, z [m]
    height: float  #: [m]
    mass: float  #: of a fluid particle [kg]
    rest_density: float
    viscosity: float
    sound_speed: float
    sound_speed_reason: str
    background_pressure: float  #: p0 [Pa]
    transport_pressure: float  #: p_b of the transport velocity [Pa]; 0: off
    transport_shift: float  #: its shift number p_b dt^2/(rho0 h^2) (numerics.transport_shift)
    #: beta of the viscous term, 1 - beta Morris + beta central (numerics.viscous_central_part)
    viscous_central_part: float
    reference_velocity: float
    mach: float
    dt_limits: dict[str, float]
    dt_limited_by: str
    wall_velocity: WallVelocity
    body_force: list[float]
    initial_velocity: str
    bodies: list[BodyRecord]
    contact: dict[str, Any] | None
    comm_cutoff: float | None  #: ghost cutoff when bodies need more than the pair's [m]
    lammps_susp_version: str


class Job(JobDescription, total=False):
    """job.json: the plan's description and how to run it (written before the run)."""

    warnings: list[str]
    monitors: list[dict[str, Any]]
    restart_every: int
    threads: int
    kokkos: KokkosRecord | None


class Summary(Job, total=False):
    """summary.json: the job and what the run did (rawfiles.finish, after the run)."""

    status: str  #: "ok", or why the run stopped
    n_steps_planned: int
    end_time: float  #: [s]
    wall_time_s: float
    atom_steps_per_s: float
    n_ranks: int
    lammps_version: str
    lammps_wheel: str | None
    n_outputs: int
    resume_from: dict[str, Any]
    resume_fallback: str
    summary_written: bool


@dataclass(frozen=True)
class RunRecord:
    """What one run of LAMMPS did, as the driver saw it on one rank: with the job, what
    summary.json is made of (rawfiles.finish)."""

    status: str  #: "ok", or why the run stopped
    n_steps: int  #: the steps done (the step LAMMPS stopped at)
    n_atoms: int  #: the particles LAMMPS created (0 when it failed before)
    wall_time_s: float  #: the run's wall time, its earlier parts' included when resumed
    n_ranks: int
    rank: int  #: this rank
    lammps_version: str
    lammps_wheel: str | None  #: the PyPI wheel's version (None: a KOKKOS build)
    resume_from: dict[str, Any] | None = None  #: the restart point to resume from (not "ok")
    resume_fallback: str | None = None  #: why the newest restart file was not used


class _ProgressRequired(TypedDict):
    step: int
    restart: str  #: one of RESTARTS
    wall_time_s: float


class Progress(_ProgressRequired, total=False):
    """progress.json: the newest complete restart file, its step and the run time so far."""

    restarts: dict[str, dict[str, Any]]  #: each complete restart file: step, wall_time_s


# ---------------------------------------------------------------------------- checked JSON
#: kinds of values in the JSON files, for read_checked
NUMBER, POSITIVE, COUNT, TEXT, VECTOR, LIST, OBJECT = (
    "a number",
    "a positive number",
    "a whole number >= 0",
    "a string",
    "a list of 3 numbers",
    "a list",
    "an object",
)


def _is(value: Any, kind: str) -> bool:
    number = isinstance(value, (int, float)) and not isinstance(value, bool)
    if kind == NUMBER:
        return number and math.isfinite(value)
    if kind == POSITIVE:
        return number and math.isfinite(value) and value > 0
    if kind == COUNT:
        return isinstance(value, int) and not isinstance(value, bool) and value >= 0
    if kind == TEXT:
        return isinstance(value, str)
    if kind == VECTOR:
        return isinstance(value, list) and len(value) == 3 and all(_is(x, NUMBER) for x in value)
    if kind == LIST:
        return isinstance(value, list)
    return isinstance(value, dict)


class Record(dict[str, Any]):
    """A JSON object read from a file: a missing key is a DamagedOutputError naming the file
    and the key, not a KeyError (nested objects alike)."""

    def __init__(self, data: dict, path: Path, where: str = ""):
        super().__init__({k: _record(v, path, f"{where}{k}") for k, v in data.items()})
        self.path, self.where = path, where

    def __getitem__(self, key: str) -> Any:
        try:
            return dict.__getitem__(self, key)
        except KeyError:
            raise DamagedOutputError(
                f"{shown(self.path)} is damaged: key '{self.where}{key}' is missing"
            ) from None


def _record(value: Any, path: Path, label: str) -> Any:
    if isinstance(value, dict):
        return Record(value, path, f"{label}.")
    if isinstance(value, list):
        return [_record(v, path, f"{label}[{k}]") for k, v in enumerate(value)]
    return value


def check_keys(path: Path, data: dict, spec: dict, where: str = "", required: bool = True) -> dict:
    """DamagedOutputError naming the file and key unless each key of ``spec`` is in ``data``
    (``required``; else only the keys present are checked) with a value of its kind (a kind,
    or for nested objects a spec of their own)."""
    for key, kind in spec.items():
        label = f"{where}{key}"
        if key not in data:
            if not required:
                continue
            raise DamagedOutputError(f"{shown(path)} is damaged: key '{label}' is missing")
        value = dict.__getitem__(data, key)
        if isinstance(kind, dict):
            if not isinstance(value, dict):
                raise DamagedOutputError(
                    f"{shown(path)} is damaged: '{label}' must be an object, found {_short(value)}"
                )
            check_keys(path, value, kind, f"{label}.", required)
        elif not _is(value, kind):
            raise DamagedOutputError(
                f"{shown(path)} is damaged: '{label}' must be {kind}, found {_short(value)}"
            )
    return data


def _short(value: object) -> str:
    text = json.dumps(value)
    return text if len(text) <= 40 else text[:30] + " ..."


#: what the analysis reads from summary.json (and job.json, which it extends)
SUMMARY_KEYS = {
    "scene": TEXT,
    "dt": POSITIVE,
    "n_steps": COUNT,
    "height": POSITIVE,
    "spacing": POSITIVE,
    "viscosity": POSITIVE,
    "rest_density": POSITIVE,
    "mass": POSITIVE,
    "reference_velocity": NUMBER,
    "body_force": VECTOR,
    "wall_velocity": {"top": VECTOR, "bottom": VECTOR},
    "box": LIST,
    "n_particles": {"total": COUNT},
    "wall_time_s": NUMBER,
}
BODY_KEYS = {
    "index": COUNT,
    "shape": TEXT,
    "half_axes": VECTOR,
    "n_particles": COUNT,
    "particle_mass": POSITIVE,
    "orientation": LIST,
}
#: what the driver reads from job.json (besides what summary.json repeats)
JOB_KEYS = {
    "scene": TEXT,
    "n_steps": COUNT,
    "dt": POSITIVE,
    "output_every": COUNT,
    "output_interval": POSITIVE,
    "n_particles": {"total": COUNT},
    "box": LIST,
    "height": POSITIVE,
    "viscosity": POSITIVE,
    "wall_velocity": {"top": VECTOR, "bottom": VECTOR},
    "bodies": LIST,
}
JOB_OPTIONAL_KEYS = {"monitors": LIST, "restart_every": COUNT, "threads": COUNT}
PROGRESS_KEYS = {"step": COUNT, "restart": TEXT, "wall_time_s": NUMBER}


def _check_box(path: Path, data: dict) -> None:
    if "box" not in data:
        return
    box = dict.__getitem__(data, "box")
    if not (
        len(box) == 3
        and all(
            isinstance(b, list) and len(b) == 2 and all(_is(x, NUMBER) for x in b) and b[1] > b[0]
            for b in box
        )
    ):
        raise DamagedOutputError(
            f"{shown(path)} is damaged: 'box' must be three [lo, hi] pairs, found {_short(box)}"
        )


def read_summary(out: Path) -> Record:
    """summary.json of a run: the values the analysis reads checked where present, and a
    missing one a DamagedOutputError when it is used."""
    path = Path(out) / SUMMARY
    data = check_keys(path, read_json(path), SUMMARY_KEYS, required=False)
    _check_box(path, data)
    _check_bodies(path, data, required=False)
    return Record(data, path)


def read_job(out: Path) -> Job:
    """job.json of a prepared run, with the keys the driver needs checked."""
    path = Path(out) / JOB
    data = check_keys(path, read_json(path), JOB_KEYS)
    check_keys(path, data, JOB_OPTIONAL_KEYS, required=False)
    _check_box(path, data)
    _check_bodies(path, data)
    return cast(Job, data)


def read_progress(out: Path) -> Progress:
    """progress.json of an interrupted run: the step and the restart file to resume from,
    its keys checked (resume_point checks the restart files)."""
    path = Path(out) / PROGRESS
    data = check_keys(path, read_json(path), PROGRESS_KEYS)
    if data["restart"] not in RESTARTS:
        raise DamagedOutputError(
            f"{shown(path)} is damaged: 'restart' must be one of "
            f"{', '.join(RESTARTS)}, found {_short(data['restart'])}"
        )
    known = data.get("restarts", {})
    if not isinstance(known, dict) or not all(
        name in RESTARTS
        and isinstance(v, dict)
        and _is(v.get("step"), COUNT)
        and _is(v.get("wall_time_s"), NUMBER)
        for name, v in known.items()
    ):
        raise DamagedOutputError(
            f"{shown(path)} is damaged: 'restarts' must map restart "
            "files to their step and wall_time_s"
        )
    return cast(Progress, data)


# ---------------------------------------------------------------------------- restart files
#: what LAMMPS writes at the start and at the end of a restart file (lmprestart.h)
RESTART_MAGIC = b"LammpS RestartT\0"
#: header records before the time step (lmprestart.h): strings, ints, the step (a bigint)
_R_STRINGS, _R_INTS, _R_NTIMESTEP, _R_BIGINT = (0, 4), (1, 2, 3, 48), 5, 3


def restart_step(path: Path) -> int:
    """The time step a LAMMPS restart file holds, after checking that the file is complete
    the way LAMMPS's read_restart checks it (the marker at its start and its end, the byte
    order, a format with the end marker) and that its header reads up to the step.
    DamagedOutputError says what is wrong."""
    path = Path(path)
    n = len(RESTART_MAGIC)
    with open_readable(path, binary=True) as handle:
        size = os.fstat(handle.fileno()).st_size
        if size == 0:
            raise DamagedOutputError(f"{shown(path)} is empty")
        head = handle.read(min(size, 4096))
        if not head.startswith(RESTART_MAGIC[: min(size, n)]):
            raise DamagedOutputError(f"{shown(path)} is not a LAMMPS restart file")
        if size < 2 * n + 8:
            raise DamagedOutputError(f"{shown(path)} is truncated ({size} bytes)")
        endian, revision = struct.unpack_from("=ii", head, n)
        if endian != 1:
            raise DamagedOutputError(f"{shown(path)} is damaged: byte order {endian:#x}")
        if revision < 1:
            raise DamagedOutputError(
                f"{shown(path)}: restart format {revision} has no end marker to check"
            )
        handle.seek(size - n)
        if handle.read(n) != RESTART_MAGIC:
            raise DamagedOutputError(
                f"{shown(path)} is truncated or damaged: LAMMPS's end-of-file marker is missing"
            )
    offset, bigint = n + 8, 8
    try:
        for _ in range(8):
            (flag,) = struct.unpack_from("=i", head, offset)
            offset += 4
            if flag in _R_STRINGS:
                (length,) = struct.unpack_from("=i", head, offset)
                offset += 4 + length
            elif flag in _R_INTS:
                (value,) = struct.unpack_from("=i", head, offset)
                offset += 4
                bigint = value if flag == _R_BIGINT else bigint
            elif flag == _R_NTIMESTEP and bigint in (4, 8):
                (step,) = struct.unpack_from("=i" if bigint == 4 else "=q", head, offset)
                if step < 0:
                    break
                return step
            else:
                break
    except struct.error:
        pass
    raise DamagedOutputError(
        f"{shown(path)} is damaged: its header does not read up to the time step"
    )


def resume_point(
    out: Path,
    names: list[str] | None = None,
    check: Callable[[Path], str | None] | None = None,
) -> dict[str, Any]:
    """The restart file to resume from: the newest one of progress.json if it is complete
    and holds the step recorded for it, else the other one (with ``fallback`` saying why);
    ``names`` limits the choice, ``check(path) -> reason or None`` adds a test (e.g. reading
    it with LAMMPS). Returns {"step", "restart", "wall_time_s", "fallback"}.

    DamagedOutputError when none can be used, naming each file and its fault; nothing in
    the folder is changed."""
    out = Path(out)
    state = read_progress(out)
    newest = state["restart"]
    known = dict(state.get("restarts", {}))
    known.setdefault(newest, {"step": state["step"], "wall_time_s": state["wall_time_s"]})
    candidates = [newest] + [name for name in RESTARTS if name != newest]
    if names is not None:
        candidates = [name for name in candidates if name in names]
    faults = []
    for name in candidates:
        path = out / name
        if name != newest and name not in known and not path.exists():
            continue
        try:
            step = restart_step(path)
        except DamagedOutputError as err:
            faults.append(f"{name} {str(err).removeprefix(shown(path)).strip()}")
            continue
        recorded = known.get(name)
        if recorded is not None and recorded["step"] != step:
            faults.append(
                f"{name} holds step {step}, not step {recorded['step']} as {PROGRESS} records"
            )
            continue
        reason = check(path) if check is not None else None
        if reason:
            faults.append(f"{name} {reason}")
            continue
        if recorded is None:  # a file of an older progress.json: its run time estimated
            wall = state["wall_time_s"] * step / state["step"] if state["step"] else 0.0
            recorded = {"step": step, "wall_time_s": wall}
        fallback = None
        if faults or name != newest:
            why = "; ".join(faults) or f"{newest} was passed over"
            fallback = f"{why}: resuming from the older {name} at step {step}"
        return {
            "step": step,
            "restart": name,
            "wall_time_s": recorded["wall_time_s"],
            "fallback": fallback,
        }
    if not faults:
        faults.append(f"{newest} not found")
    raise DamagedOutputError(
        f"no restart file to resume from in '{shown(out)}' "
        f"({'; '.join(faults)}); nothing was changed: run it again with "
        "--overwrite"
    )


def _check_bodies(path: Path, data: dict, required: bool = True) -> None:
    bodies = data.get("bodies") or []
    if not isinstance(bodies, list):
        raise DamagedOutputError(
            f"{shown(path)} is damaged: 'bodies' must be a list, found {_short(bodies)}"
        )
    for k, body in enumerate(bodies):
        if not isinstance(body, dict):
            raise DamagedOutputError(
                f"{shown(path)} is damaged: 'bodies[{k}]' must be an object, found {_short(body)}"
            )
        check_keys(path, body, BODY_KEYS, f"bodies[{k}].", required)


def open_readable(path: Path, binary: bool = False) -> IO[Any]:
    """``path`` opened for reading (strict UTF-8 text, or bytes); DamagedOutputError naming
    it when it is missing or cannot be read."""
    try:
        return open(path, "rb") if binary else open(path, encoding="utf-8", errors="strict")
    except FileNotFoundError:
        raise DamagedOutputError(f"{shown(path)} not found") from None
    except OSError as err:
        raise DamagedOutputError(f"{shown(path)} cannot be read: {err.strerror}") from None
