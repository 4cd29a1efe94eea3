"""The output folder of a run: its files, their formats, and the guard against overwriting.

Contract (documented in the README):

``input.lmp``              the LAMMPS input that ran (runs unchanged with ``lmp``)
``log.lammps``             LAMMPS's log
``particles.lammpstrj``    dump: id type x y z vx vy vz density pressure, every output
``profile.lammps``         LAMMPS's raw slab averages (fix ave/chunk)
``profile.csv``            time, z, vx: mean fluid x-velocity in slabs of one lattice spacing,
                           z from the bottom wall's fluid-side surface
``summary.json``           the run: scene, particle counts, steps, dt, timing, status, ...
``job.json``               what the run layer needs to drive LAMMPS (written before the run)
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

from .errors import OutputExistsError

INPUT = "input.lmp"
LOG = "log.lammps"
DUMP = "particles.lammpstrj"
PROFILE_RAW = "profile.lammps"
PROFILE = "profile.csv"
SUMMARY = "summary.json"
JOB = "job.json"
SCENE_COPY = "scene.toml"

RESULT_FILES = (INPUT, LOG, DUMP, PROFILE_RAW, PROFILE, SUMMARY, JOB, SCENE_COPY)


def prepare_folder(out: Path, overwrite: bool) -> None:
    """Create ``out``; refuse a folder that holds anything unless ``overwrite`` is set.

    With ``overwrite`` only the files of an earlier run are removed, nothing else.
    """
    if out.exists() and not out.is_dir():
        raise OutputExistsError(f"output path '{out}' exists and is not a folder")
    if out.is_dir():
        present = sorted(p.name for p in out.iterdir())
        if present and not overwrite:
            ours = [name for name in present if name in RESULT_FILES]
            what = (f"results of an earlier run ({', '.join(ours[:3])})" if ours
                    else f"{len(present)} other file(s)")
            raise OutputExistsError(f"output folder '{out}' already holds {what}: choose "
                                    "another folder or pass --overwrite")
        for name in RESULT_FILES:
            (out / name).unlink(missing_ok=True)
    out.mkdir(parents=True, exist_ok=True)


def write_json(path: Path, data: dict) -> None:
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(json.dumps(data, indent=2, sort_keys=False) + "\n")
    tmp.replace(path)


def read_json(path: Path) -> dict:
    return json.loads(Path(path).read_text())


def read_chunk_file(path: Path) -> list[tuple[int, list[list[float]]]]:
    """Blocks of a ``fix ave/chunk`` file: (timestep, rows of [chunk, coord, count, values...])."""
    blocks: list[tuple[int, list[list[float]]]] = []
    rows: list[list[float]] = []
    remaining = 0
    step = 0
    with open(path) as handle:
        for line in handle:
            if line.startswith("#") or not line.strip():
                continue
            fields = line.split()
            if remaining == 0:
                step, remaining = int(fields[0]), int(fields[1])
                rows = []
                if remaining == 0:
                    blocks.append((step, rows))
                continue
            rows.append([float(x) for x in fields])
            remaining -= 1
            if remaining == 0:
                blocks.append((step, rows))
    return blocks


def write_profile_csv(raw: Path, out: Path, dt: float) -> int:
    """profile.lammps -> profile.csv (time, z, vx); returns the number of output times."""
    blocks = read_chunk_file(raw)
    with open(out, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["time", "z", "vx"])
        for step, rows in blocks:
            time = step * dt
            for row in rows:
                writer.writerow([repr(time), repr(row[1]), repr(row[3])])
    return len(blocks)
