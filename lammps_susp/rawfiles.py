"""LAMMPS's raw output files in a run's folder (see :mod:`lammps_susp.outputs`): reading
them, checked line by line (a damaged or cut-short file is a DamagedOutputError naming the
line), converting them to the CSV files after a run, and cutting them back for a resume.

Every CSV is written through :func:`lammps_susp.outputs.replacing` (a temporary file renamed
over the old one).
"""

from __future__ import annotations

import csv
import os
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path
from typing import IO, cast

import numpy as np

from .errors import DamagedOutputError, OutputWriteError
from .orientation import BodyOrientations, rotate
from . import outputs
from .outputs import BODY_COLUMNS, open_readable, replacing
from .quoting import shown
from .theory import shear_rate


#: what each frame of bodies.lammps must hold: bodies.csv's columns but the time (the
#: frame's step gives it) and the axis and angles (derived from the quaternion)
RAW_BODY_COLUMNS = tuple(BODY_COLUMNS[BODY_COLUMNS.index("body") : BODY_COLUMNS.index("ax")])


def _damaged(path: Path, number: int, what: str) -> DamagedOutputError:
    return DamagedOutputError(f"{shown(path)} is damaged at line {number}: {what}")


def _lines(path: Path) -> Iterator[tuple[int, str]]:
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
    """Blocks of a ``fix ave/chunk`` file: (timestep, rows of [chunk, coord, count, values...]).

    Read here rather than by ``lammps.formats.AvgChunkFile``, which takes the three header
    lines at the top only: a resumed run appends them again, and a file cut short or damaged
    is to be named with its line."""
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
            step_text, top_text, bottom_text = line.split()[:3]
            rows.append((int(step_text), float(top_text), float(bottom_text)))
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
            missing = [c for c in RAW_BODY_COLUMNS if c not in col]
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


def convert(out: Path, job: outputs.Job) -> tuple[int | None, dict[str, list[str]]]:
    """profile.csv, rheology.csv and bodies.csv from the raw files of the run in ``out``
    (those it wrote), with ``job`` its job record: the number of output times of the profile
    (None without one) and the files that could not be made, by why: a CSV whose raw file is
    damaged or cut short, or that cannot be written (a full disk), is left as it was."""
    dt = job["dt"]
    problems: dict[str, list[str]] = {}  # why -> the files it kept from being written
    n_outputs = None

    def derived(name: str, make: Callable[[], object]) -> None:
        try:
            make()
        except OutputWriteError as err:
            problems.setdefault(f"cannot be written: {getattr(err, 'reason', err)}", []).append(
                name
            )
        except DamagedOutputError as err:
            problems.setdefault(f"not made: {err}", []).append(name)

    raw = out / outputs.PROFILE_RAW
    if raw.exists():

        def profile() -> None:
            nonlocal n_outputs
            n_outputs = write_profile_csv(raw, out / outputs.PROFILE, dt)

        derived(outputs.PROFILE, profile)
    raw_rheology = out / outputs.RHEOLOGY_RAW
    if raw_rheology.exists():
        box, walls = job["box"], job["wall_velocity"]
        area = (box[0][1] - box[0][0]) * (box[1][1] - box[1][0])
        shear = shear_rate(walls["top"], walls["bottom"], job["height"])
        derived(
            outputs.RHEOLOGY,
            lambda: write_rheology_csv(
                raw_rheology, out / outputs.RHEOLOGY, dt, area, shear, job["viscosity"]
            ),
        )
    raw_bodies = out / outputs.BODIES_RAW
    if raw_bodies.exists() and job.get("bodies"):
        orientations = {b["index"]: b["orientation"] for b in job["bodies"]}
        derived(
            outputs.BODIES,
            lambda: write_bodies_csv(raw_bodies, out / outputs.BODIES, dt, orientations),
        )
    return n_outputs, problems


def summary_of(job: outputs.Job, run: outputs.RunRecord) -> outputs.Summary:
    """summary.json's content of a run: the job with what the run did (nothing written)."""
    dt = job["dt"]
    wall = run.wall_time_s
    summary = cast(
        outputs.Summary,
        {
            "scene": job["scene"],
            "status": run.status,
            "n_particles": job["n_particles"],
            "n_steps": run.n_steps,
            "n_steps_planned": job["n_steps"],
            "dt": dt,
            "end_time": run.n_steps * dt,
            "output_interval": job["output_interval"],
            "wall_time_s": wall,
            "atom_steps_per_s": run.n_atoms * run.n_steps / wall if wall > 0 else 0.0,
            "n_ranks": run.n_ranks,
            "lammps_version": run.lammps_version,
            "lammps_wheel": run.lammps_wheel,
            **{
                k: v
                for k, v in job.items()
                if k not in ("scene", "n_particles", "n_steps", "dt", "output_interval")
            },
        },
    )
    if run.resume_from is not None:
        summary["resume_from"] = run.resume_from
    if run.resume_fallback is not None:
        summary["resume_fallback"] = run.resume_fallback
    return summary


def finish(out: Path, job: outputs.Job, run: outputs.RunRecord) -> outputs.Summary:
    """After a run (its LAMMPS closed, so its files complete): the CSV files from its raw
    files (convert), then summary.json; called once, on rank 0.

    A CSV that cannot be made (its raw file cut short, a full disk) is left as it was and
    named in the status, which is then no longer "ok"; so is a summary.json that cannot be
    written (the summary is still returned, with summary_written false)."""
    summary = summary_of(job, run)
    n_outputs, problems = convert(out, job)
    if n_outputs is not None:
        summary["n_outputs"] = n_outputs
    if problems:
        text = "; ".join(f"{', '.join(names)} {why}" for why, names in problems.items())
        summary["status"] = _with_problem(summary["status"], text)
    try:
        outputs.write_json(out / outputs.SUMMARY, summary)
    except OutputWriteError as err:
        text = f"{outputs.SUMMARY} cannot be written: {getattr(err, 'reason', err)}"
        summary["status"] = _with_problem(summary["status"], text)
        summary["summary_written"] = False
    return summary


def _with_problem(status: str, text: str) -> str:
    """A run's status with a problem of its outputs added: an "ok" run completed, but."""
    return f"{status}; {text}" if status != "ok" else f"the run completed, but {text}"


# ---------------------------------------------------------------------------- cutting back
# A resumed run appends to the raw outputs from its restart step on, so what the interrupted
# run wrote after that step is cut off first. The outputs only grow (frames and rows in the
# order of their steps), so what is kept is a prefix of each file: it is found by reading
# the file, checked to be complete, and the file is then truncated there (no copy, nothing
# that a full disk could fail). A tail that stops in the middle of a frame, a block or a
# row (the run was killed, or its disk filled, while writing it) is cut too; damage before
# the cut is refused, so that nothing complete is ever removed.


#: what _dump_frames and _average_records give for each record of a file: (start offset,
#: step (None when it cannot be read), complete, line number, at end)
_FileRecord = tuple[int, "int | None", bool, int, bool]


class _Lines:
    """Binary lines of a file with their byte offsets and numbers."""

    def __init__(self, handle: IO[bytes]) -> None:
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


def _dump_frames(path: Path) -> Iterator[_FileRecord]:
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

            def broken(step: int | None = None) -> _FileRecord:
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


def _average_records(path: Path) -> Iterator[_FileRecord]:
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


def _cut_offset(
    path: Path, records: Iterable[_FileRecord], keep: Callable[[int], bool]
) -> int | None:
    """Where to truncate ``path`` so that it keeps its leading complete records for which
    ``keep(step)`` holds; None when it keeps everything. A damaged record that would be
    kept, or steps that go backwards, are a DamagedOutputError (nothing is cut)."""
    previous = None
    for start, step, complete, number, at_end in records:
        if not complete or step is None:  # incomplete (a complete record has its step)
            if at_end:  # the tail being written when the run stopped
                return start
            raise _damaged(
                path,
                number,
                ("a frame or row" if step is None else f"step {step}")
                + " is incomplete or not what it should be, and more follows: "
                "--resume cut nothing",
            )
        if not keep(step):
            return start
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


def cut_back(out: Path, step: int) -> None:
    """Cut the outputs written after the restart step ``step`` (rank 0), all checked first.

    The particle dump and the slab profile (fix ave/chunk, one sample per output) are cut
    before the restart step, which the resumed run writes again when it starts; the wall
    forces (fix ave/time, averaged over the interval that ends at an output) after it. The
    bodies' dump keeps the restart step, so that it holds that frame twice: the bodies are
    built anew, and the repeated frame lets bodies.csv carry their orientation across. A
    tail cut short by the interruption goes too; a damaged frame before the cut is refused
    (DamagedOutputError), with nothing cut."""
    cuts = [
        (out / outputs.DUMP, dump_cut(out / outputs.DUMP, step)),
        (out / outputs.BODIES_RAW, dump_cut(out / outputs.BODIES_RAW, step + 1)),
        (out / outputs.PROFILE_RAW, averages_cut(out / outputs.PROFILE_RAW, step - 1)),
        (out / outputs.RHEOLOGY_RAW, averages_cut(out / outputs.RHEOLOGY_RAW, step)),
    ]
    for path, offset in cuts:
        cut(path, offset)
