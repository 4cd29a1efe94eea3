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

Every file the package writes itself (JSON, CSV, trimmed raw files) is written to a
temporary file and renamed over the old one: a full disk or a failed write leaves the old
content (or no file), never a truncated one, and raises OutputWriteError naming the file.
"""

from __future__ import annotations

import csv
import json
import math
import os
import re
import struct
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from .errors import DamagedOutputError, OutputExistsError, OutputPathError, OutputWriteError
from .orientation import BodyOrientations, rotate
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
def replacing(path: Path, newline: str | None = None):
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


def write_json(path: Path, data: dict) -> None:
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


def _is(value, kind: str) -> bool:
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


class Record(dict):
    """A JSON object read from a file: a missing key is a DamagedOutputError naming the file
    and the key, not a KeyError (nested objects alike)."""

    def __init__(self, data: dict, path: Path, where: str = ""):
        super().__init__({k: _record(v, path, f"{where}{k}") for k, v in data.items()})
        self.path, self.where = path, where

    def __getitem__(self, key):
        try:
            return dict.__getitem__(self, key)
        except KeyError:
            raise DamagedOutputError(
                f"{shown(self.path)} is damaged: key '{self.where}{key}' is missing"
            ) from None


def _record(value, path: Path, label: str):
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


def _short(value) -> str:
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


def read_job(out: Path) -> dict:
    """job.json of a prepared run, with the keys the driver needs checked."""
    path = Path(out) / JOB
    data = check_keys(path, read_json(path), JOB_KEYS)
    check_keys(path, data, JOB_OPTIONAL_KEYS, required=False)
    _check_box(path, data)
    _check_bodies(path, data)
    return data


def read_progress(out: Path) -> dict:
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
    return data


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


def resume_point(out: Path, names: list[str] | None = None, check=None) -> dict:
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


def _damaged(path: Path, number: int, what: str) -> DamagedOutputError:
    return DamagedOutputError(f"{shown(path)} is damaged at line {number}: {what}")


def open_readable(path: Path, binary: bool = False):
    """``path`` opened for reading (strict UTF-8 text, or bytes); DamagedOutputError naming
    it when it is missing or cannot be read."""
    try:
        return open(path, "rb") if binary else open(path, encoding="utf-8", errors="strict")
    except FileNotFoundError:
        raise DamagedOutputError(f"{shown(path)} not found") from None
    except OSError as err:
        raise DamagedOutputError(f"{shown(path)} cannot be read: {err.strerror}") from None


def _lines(path: Path):
    """(line number, line) of a text file; DamagedOutputError for bytes that are not text."""
    with open_readable(path) as handle:
        number = 0
        try:
            for number, line in enumerate(handle, 1):
                yield number, line
        except UnicodeDecodeError:
            raise _damaged(path, number + 1, "not text") from None


class _CheckedLines:
    """The lines of a text file for a reader that checks it as it goes: iterating gives the
    lines, ``number`` is the last one's; ``following(what)`` is the next line, or a
    DamagedOutputError saying the file ends before ``what``."""

    def __init__(self, path: Path):
        self.path, self.number, self._lines = path, 0, _lines(path)

    def __iter__(self) -> "_CheckedLines":
        return self

    def __next__(self) -> str:
        self.number, line = next(self._lines)
        return line

    def following(self, what: str) -> str:
        try:
            return next(self)
        except StopIteration:
            raise _damaged(self.path, self.number + 1, f"ends before {what} (truncated)") from None


def read_chunk_file(path: Path) -> list[tuple[int, list[list[float]]]]:
    """Blocks of a ``fix ave/chunk`` file: (timestep, rows of [chunk, coord, count, values...])."""
    blocks: list[tuple[int, list[list[float]]]] = []
    rows: list[list[float]] = []
    remaining = 0
    step = 0
    number = 0
    for number, line in _lines(path):
        if line.startswith("#") or not line.strip():
            continue
        fields = line.split()
        try:
            if remaining == 0:
                step, remaining = int(fields[0]), int(fields[1])
                if remaining < 0:
                    raise ValueError
                rows = []
                if remaining == 0:
                    blocks.append((step, rows))
                continue
            row = [float(x) for x in fields]
        except (ValueError, IndexError):
            raise _damaged(
                path,
                number,
                f"'{line.strip()[:40]}' is not a "
                f"{'block header (step, rows)' if remaining == 0 else 'row'}",
            ) from None
        if len(row) < 4:
            raise _damaged(path, number, f"a row of {len(row)} values, 4 or more expected")
        rows.append(row)
        remaining -= 1
        if remaining == 0:
            blocks.append((step, rows))
    if remaining:
        raise _damaged(
            path, number, f"the block of step {step} ends {remaining} row(s) early (truncated)"
        )
    return blocks


def write_profile_csv(raw: Path, out: Path, dt: float) -> int:
    """profile.lammps -> profile.csv (time, z, vx); returns the number of output times."""
    blocks = read_chunk_file(raw)
    with replacing(out, newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["time", "z", "vx"])
        for step, rows in blocks:
            time = step * dt
            for row in rows:
                writer.writerow([repr(time), repr(row[1]), repr(row[3])])
    return len(blocks)


def write_rheology_csv(
    raw: Path, out: Path, dt: float, area: float, shear_rate: float, viscosity: float
) -> int:
    """rheology.lammps -> rheology.csv; returns the number of rows.

    The fluid drags the top wall against its motion, so the shear stress the fluid carries is
    -F_x/A on the top wall and +F_x/A on the bottom one (A = lx ly, walls moving along x);
    the effective viscosity is their mean over the shear rate (U_top - U_bottom)/H, empty
    when the walls do not move relative to each other. Each row is the average over the
    output interval that ends at ``time``.
    """
    rows = []
    for number, line in _lines(raw):
        if line.startswith("#") or not line.strip():
            continue
        try:
            step, top, bottom = line.split()[:3]
            rows.append((int(step), float(top), float(bottom)))
        except ValueError:
            raise _damaged(
                raw, number, f"'{line.strip()[:40]}' is not a row of step and two forces"
            ) from None
    with replacing(out, newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(
            [
                "time",
                "shear_stress_top",
                "shear_stress_bottom",
                "effective_viscosity",
                "relative_viscosity",
            ]
        )
        for step, top, bottom in rows:
            tau_top, tau_bottom = -top / area, bottom / area
            if shear_rate != 0.0:
                mu_eff = 0.5 * (tau_top + tau_bottom) / shear_rate
                extra = [repr(mu_eff), repr(mu_eff / viscosity)]
            else:
                extra = ["", ""]
            writer.writerow([repr(step * dt), repr(tau_top), repr(tau_bottom)] + extra)
    return len(rows)


def read_dump_local(path: Path) -> list[tuple[int, list[str], np.ndarray]]:
    """Frames of a LAMMPS ``dump local`` file: (timestep, column names, rows)."""
    frames = []
    lines = _CheckedLines(path)
    following = lines.following
    for line in lines:
        if not line.startswith("ITEM: TIMESTEP"):
            continue
        try:
            step = int(following("the timestep"))
            following("ITEM: NUMBER OF ENTRIES")
            n = int(following("the number of entries"))
        except ValueError:
            raise _damaged(path, lines.number, "not a whole number") from None
        header = following("ITEM: ENTRIES")
        while not header.startswith("ITEM: ENTRIES"):
            header = following("ITEM: ENTRIES")
        columns = header.split()[2:]
        rows = [following(f"the {n} entries of step {step}").split() for _ in range(n)]
        try:
            data = np.array(rows, dtype=float).reshape(n, len(columns))
        except ValueError:
            raise _damaged(
                path,
                lines.number,
                f"the entries of step {step} are not {len(columns)} numbers each",
            ) from None
        frames.append((step, columns, data))
    return frames


def write_bodies_csv(raw: Path, out: Path, dt: float, orientations: dict[int, list]) -> int:
    """bodies.lammps -> bodies.csv; returns the number of output times. Each body's own
    orientation (q, its a-axis and the axis's angles) follows from LAMMPS's quaternions and
    the scene's ``orientations`` (:class:`lammps_susp.orientation.BodyOrientations`); a
    resumed run's repeated frame re-anchors them and is not written again.
    """
    frames = read_dump_local(raw)
    tracked = BodyOrientations(orientations)
    written, previous_step = 0, None
    with replacing(out, newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(BODY_COLUMNS)
        for step, columns, rows in frames:
            col = {name: k for k, name in enumerate(columns)}
            missing = [
                c
                for c in (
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
                )
                if c not in col
            ]
            if missing:
                raise DamagedOutputError(
                    f"{shown(raw)} is damaged: the frame of step {step} "
                    f"lacks the column(s) {', '.join(missing)}"
                )
            repeated = step == previous_step
            previous_step = step
            for row in sorted(rows, key=lambda r: r[col["body"]]):
                body = int(row[col["body"]])
                q = np.array([row[col[k]] for k in ("qw", "qx", "qy", "qz")])
                if repeated:  # a resumed run's new principal axes: re-anchor, write nothing
                    tracked.reanchor(body, q)
                    continue
                q_body = tracked.update(body, q)
                axis = rotate(q_body, np.array([1.0, 0.0, 0.0]))
                theta = float(np.arccos(np.clip(axis[1], -1.0, 1.0)))
                phi = float(np.arctan2(axis[0], axis[2]))
                values = (
                    [step * dt, body]
                    + [row[col[k]] for k in ("x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz")]
                    + list(q_body)
                    + [row[col[k]] for k in ("fx", "fy", "fz")]
                    + list(axis)
                    + [theta, phi]
                )
                writer.writerow(
                    [repr(float(v)) if k != 1 else str(int(v)) for k, v in enumerate(values)]
                )
            if not repeated:
                written += 1
    return written


# ---------------------------------------------------------------------------- cutting back
# A resumed run appends to the raw outputs from its restart step on, so what the interrupted
# run wrote after that step is cut off first. The outputs only grow (frames and rows in the
# order of their steps), so what is kept is a prefix of each file: it is found by reading
# the file, checked to be complete, and the file is then truncated there (no copy, nothing
# that a full disk could fail). A tail that stops in the middle of a frame, a block or a
# row (the run was killed, or its disk filled, while writing it) is cut too; damage before
# the cut is refused, so that nothing complete is ever removed.


class _Lines:
    """Binary lines of a file with their byte offsets and numbers."""

    def __init__(self, handle):
        self.handle, self.offset, self.number, self.start = handle, 0, 0, 0

    def next(self) -> bytes | None:
        line = self.handle.readline()
        if not line:
            return None
        self.start = self.offset
        self.offset += len(line)
        self.number += 1
        return line

    def at_end(self) -> bool:
        """Nothing follows the line read last."""
        return not self.handle.read(1)


def _whole_line_int(line: bytes | None) -> int | None:
    if line is None or not line.endswith(b"\n"):
        return None
    try:
        return int(line)
    except ValueError:
        return None


def _dump_frames(path: Path):
    """(start offset, step, complete, line number, at end) of each frame of a LAMMPS text
    dump (custom or local). A frame is complete when its header, its count and as many rows
    as it announces are there, each row a whole line; ``at end``: an incomplete frame that
    nothing follows (cut short while it was written). Stops after the first incomplete
    frame."""
    with open(path, "rb") as handle:
        lines = _Lines(handle)
        line = lines.next()
        while line is not None:
            start, number = lines.start, lines.number

            def broken(step=None):
                return start, step, False, number, lines.at_end()

            if not line.startswith(b"ITEM: TIMESTEP"):
                yield broken()
                return
            step = _whole_line_int(lines.next())
            header = lines.next()
            n = (
                _whole_line_int(lines.next())
                if header and header.startswith(b"ITEM: NUMBER OF")
                else None
            )
            if step is None or n is None or n < 0:
                yield broken(step)
                return
            for _ in range(5):  # the box bounds (3 lines), then the rows' header
                line = lines.next()
                if line is None or line.startswith((b"ITEM: ATOMS", b"ITEM: ENTRIES")):
                    break
            if line is None or not line.startswith((b"ITEM: ATOMS", b"ITEM: ENTRIES")):
                yield broken(step)
                return
            columns = len(line.split()) - 2
            for k in range(n):
                row = lines.next()
                if (
                    row is None
                    or not row.endswith(b"\n")
                    or row.startswith(b"ITEM:")
                    or (k in (0, n - 1) and len(row.split()) != columns)
                ):
                    yield broken(step)
                    return
            yield start, step, True, number, False
            line = lines.next()


def _average_records(path: Path):
    """(start offset, step, complete, line number, at end) of each row of a fix ave/time
    file, or block (header and rows) of a fix ave/chunk file; comment lines are skipped.
    Stops after the first incomplete record."""
    with open(path, "rb") as handle:
        lines = _Lines(handle)
        chunked = False
        line = lines.next()
        while line is not None:
            if line.startswith(b"#") or not line.strip():
                chunked = chunked or line.startswith(b"# Chunk")
                line = lines.next()
                continue
            start, number = lines.start, lines.number
            fields = line.split()
            step = _whole_line_int(fields[0] + b"\n") if fields else None
            complete = line.endswith(b"\n") and step is not None
            if complete and chunked:
                rows = _whole_line_int(fields[1] + b"\n") if len(fields) > 1 else None
                complete = rows is not None
                for _ in range(rows or 0):
                    row = lines.next()
                    if row is None or not row.endswith(b"\n") or not row.startswith(b" "):
                        complete = False
                        break
            if not complete:
                yield start, step, False, number, lines.at_end()
                return
            yield start, step, True, number, False
            line = lines.next()


def _cut_offset(path: Path, records, keep) -> int | None:
    """Where to truncate ``path`` so that it keeps its leading complete records for which
    ``keep(step)`` holds; None when it keeps everything. A damaged record that would be
    kept, or steps that go backwards, are a DamagedOutputError (nothing is cut)."""
    previous = None
    for start, step, complete, number, at_end in records:
        if complete and not keep(step):
            return start
        if not complete:
            if at_end:  # the tail being written when the run stopped
                return start
            raise _damaged(
                path,
                number,
                ("a frame or row" if step is None else f"step {step}")
                + " is incomplete or not what it should be, and more follows: "
                "--resume cut nothing",
            )
        if previous is not None and step < previous:
            raise _damaged(
                path, number, f"step {step} follows step {previous}: --resume cut nothing"
            )
        previous = step
    return None


def dump_cut(path: Path, before_step: int) -> int | None:
    """The offset that keeps the complete frames of a dump with timestep < before_step."""
    if not Path(path).exists():
        return None
    return _cut_offset(path, _dump_frames(path), lambda step: step < before_step)


def averages_cut(path: Path, upto_step: int) -> int | None:
    """The offset that keeps the complete rows/blocks of a fix ave/time or ave/chunk file
    (and its comment lines) whose timestep is <= upto_step."""
    if not Path(path).exists():
        return None
    return _cut_offset(path, _average_records(path), lambda step: step <= upto_step)


def cut(path: Path, offset: int | None) -> None:
    """Truncate ``path`` at ``offset`` (None: leave it)."""
    if offset is None:
        return
    try:
        os.truncate(path, offset)
    except OSError as err:
        raise OutputWriteError(
            f"{shown(path)} cannot be cut back for the resumed run: {err.strerror or err}"
        ) from None


def trim_dump(path: Path, before_step: int) -> None:
    """Keep the frames of a LAMMPS dump (custom or local) with timestep < before_step."""
    cut(path, dump_cut(path, before_step))


def trim_averages(path: Path, upto_step: int) -> None:
    """Keep the comment lines and the blocks/rows of a fix ave/chunk or ave/time file whose
    timestep is <= upto_step."""
    cut(path, averages_cut(path, upto_step))


def _replace(path: Path, lines: list[str]) -> None:
    with replacing(path) as handle:
        handle.write("".join(lines))


def check_dump(path: Path) -> list[str]:
    """The columns of a particle dump (``dump custom``), after checking that every frame is
    complete: its header, its box and as many atom rows as it announces, the first and last
    with a value per column. DamagedOutputError names the line where it is not."""
    lines = _CheckedLines(path)
    following = lines.following
    columns: list[str] | None = None
    frames = 0

    def expect(prefix: str) -> str:
        line = following(prefix)
        if not line.startswith(prefix):
            raise _damaged(path, lines.number, f"'{line.strip()[:40]}' where {prefix} belongs")
        return line

    def whole(what: str) -> int:
        line = following(what)
        try:
            value = int(line)
        except ValueError:
            raise _damaged(path, lines.number, f"'{line.strip()[:40]}' is not {what}") from None
        if value < 0:
            raise _damaged(path, lines.number, f"{value} is not {what}")
        return value

    for line in lines:
        if not line.strip():
            continue
        if not line.startswith("ITEM: TIMESTEP"):
            raise _damaged(
                path, lines.number, f"'{line.strip()[:40]}' where a frame (ITEM: TIMESTEP) belongs"
            )
        step = whole("a timestep")
        expect("ITEM: NUMBER OF ATOMS")
        n = whole("a number of atoms")
        expect("ITEM: BOX BOUNDS")
        for _ in range(3):
            following("the box bounds")
        names = expect("ITEM: ATOMS").split()[2:]
        if columns is None:
            columns = names
        for k in range(n):
            row = following(f"the {n} atoms of step {step}")
            if (k == 0 or k == n - 1) and len(row.split()) != len(names):
                raise _damaged(
                    path,
                    lines.number,
                    f"an atom row of step {step} with "
                    f"{len(row.split())} value(s), {len(names)} expected "
                    "(truncated?)",
                )
        frames += 1
    if columns is None:
        raise DamagedOutputError(f"{shown(path)} holds no particle frame")
    return columns
