"""The output folder of a run: its files, their formats, and the guard against overwriting.

Contract (documented in the README):

``input.lmp``              the LAMMPS input that ran (runs unchanged with ``lmp``)
``log.lammps``             LAMMPS's log
``particles.lammpstrj``    dump: id type (mol) x y z vx vy vz density pressure solid_fraction,
                           every output (or every [run] particles_interval); atoms in
                           LAMMPS's order, not by id (saves memory)
``profile.lammps``         LAMMPS's raw slab averages (fix ave/chunk)
``profile.csv``            time, z, vx: mean fluid x-velocity in slabs of one lattice spacing,
                           z from the bottom wall's fluid-side surface
``rheology.lammps``        LAMMPS's raw x-force on each wall, averaged over each interval
``rheology.csv``           time, shear_stress_top, shear_stress_bottom, effective_viscosity,
                           relative_viscosity
``bodies.lammps``          LAMMPS's raw per-body state (compute rigid/local, dump local)
``bodies.csv``             time, body, x, y, z, vx, vy, vz, wx, wy, wz, qw, qx, qy, qz,
                           fx, fy, fz, ax, ay, az, theta, phi: one row per body and output
``summary.json``           the run: scene, particle counts, steps, dt, timing, status, ...
``job.json``               what the run layer needs to drive LAMMPS (written before the run)
``restart.lammps``         LAMMPS restart file, written when a stability monitor stops a run
``restart.a/b.lammps``     periodic restart files, written in turn (one is always complete)
``progress.json``          the newest complete restart file, its step, and the run time so far
``resume.lmp``             the input that continues the run from a restart file (--resume)
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

from .errors import OutputExistsError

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

RESULT_FILES = (INPUT, LOG, DUMP, PROFILE_RAW, PROFILE, RHEOLOGY_RAW, RHEOLOGY, BODIES_RAW,
                BODIES, SUMMARY, JOB, SCENE_COPY, RESTART, RESUME_INPUT, PROGRESS, *RESTARTS)
BODY_COLUMNS = ["time", "body", "x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz",
                "qw", "qx", "qy", "qz", "fx", "fy", "fz", "ax", "ay", "az", "theta", "phi"]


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


def write_rheology_csv(raw: Path, out: Path, dt: float, area: float, shear_rate: float,
                       viscosity: float) -> int:
    """rheology.lammps -> rheology.csv; returns the number of rows.

    The fluid drags the top wall against its motion, so the shear stress the fluid carries is
    -F_x/A on the top wall and +F_x/A on the bottom one (A = lx ly, walls moving along x);
    the effective viscosity is their mean over the shear rate (U_top - U_bottom)/H, empty
    when the walls do not move relative to each other. Each row is the average over the
    output interval that ends at ``time``.
    """
    rows = []
    with open(raw) as handle:
        for line in handle:
            if line.startswith("#") or not line.strip():
                continue
            step, top, bottom = line.split()[:3]
            rows.append((int(step), float(top), float(bottom)))
    with open(out, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["time", "shear_stress_top", "shear_stress_bottom",
                         "effective_viscosity", "relative_viscosity"])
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
    with open(path) as handle:
        lines = iter(handle)
        for line in lines:
            if not line.startswith("ITEM: TIMESTEP"):
                continue
            step = int(next(lines))
            next(lines)  # ITEM: NUMBER OF ENTRIES
            n = int(next(lines))
            header = next(lines)
            while not header.startswith("ITEM: ENTRIES"):
                header = next(lines)
            columns = header.split()[2:]
            rows = [next(lines).split() for _ in range(n)]
            frames.append((step, columns, np.array(rows, dtype=float).reshape(n, len(columns))))
    return frames


def quaternion_multiply(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Hamilton product of quaternions (w, x, y, z), broadcasting over leading axes."""
    w1, x1, y1, z1 = np.moveaxis(p, -1, 0)
    w2, x2, y2, z2 = np.moveaxis(q, -1, 0)
    return np.stack([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2],
                    axis=-1)


def rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate vector v by unit quaternion q (w, x, y, z)."""
    qv = np.concatenate([np.zeros(v.shape[:-1] + (1,)), v], axis=-1)
    conj = q * np.array([1.0, -1.0, -1.0, -1.0])
    return quaternion_multiply(quaternion_multiply(q, qv), conj)[..., 1:]


def write_bodies_csv(raw: Path, out: Path, dt: float, orientations: dict[int, list]) -> int:
    """bodies.lammps -> bodies.csv; returns the number of output times.

    LAMMPS's quaternion turns the principal axes of a body's inertia into the lab frame; the
    scene's orientation turns the body's own axes (a, b, c) into it. The body's orientation
    at time t is q_lammps(t) q_lammps(t0)^-1 q_body(t0): the rotation since an anchor time
    t0 applied to the body's orientation then, first the start and the scene's orientation.
    A resumed run builds its bodies anew and may pick other principal axes; it writes the
    restart step's frame once more, and that repeated frame becomes the new anchor.
    """
    frames = read_dump_local(raw)
    conj = np.array([1.0, -1.0, -1.0, -1.0])
    anchor_lammps: dict[int, np.ndarray] = {}
    anchor_body = {k: np.asarray(q, dtype=float) for k, q in orientations.items()}
    current: dict[int, np.ndarray] = {}
    written, previous_step = 0, None
    with open(out, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(BODY_COLUMNS)
        for step, columns, rows in frames:
            col = {name: k for k, name in enumerate(columns)}
            repeated = step == previous_step
            previous_step = step
            for row in sorted(rows, key=lambda r: r[col["body"]]):
                body = int(row[col["body"]])
                q = np.array([row[col[k]] for k in ("qw", "qx", "qy", "qz")])
                if repeated:  # a resumed run's new principal axes: re-anchor, write nothing
                    anchor_lammps[body], anchor_body[body] = q, current[body]
                    continue
                q0 = anchor_lammps.setdefault(body, q)
                q_body = quaternion_multiply(quaternion_multiply(q, q0 * conj), anchor_body[body])
                q_body /= np.linalg.norm(q_body)
                if q_body[0] < 0.0:
                    q_body = -q_body
                current[body] = q_body
                axis = rotate(q_body, np.array([1.0, 0.0, 0.0]))
                theta = float(np.arccos(np.clip(axis[1], -1.0, 1.0)))
                phi = float(np.arctan2(axis[0], axis[2]))
                values = [step * dt, body] + [row[col[k]] for k in (
                    "x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz")] + list(q_body) + [
                    row[col[k]] for k in ("fx", "fy", "fz")] + list(axis) + [theta, phi]
                writer.writerow([repr(float(v)) if k != 1 else str(int(v))
                                 for k, v in enumerate(values)])
            if not repeated:
                written += 1
    return written


def trim_dump(path: Path, before_step: int) -> None:
    """Keep the frames of a LAMMPS dump (custom or local) with timestep < before_step."""
    if not path.exists():
        return
    kept, frame, step = [], [], None
    with open(path) as handle:
        for line in handle:
            if line.startswith("ITEM: TIMESTEP"):
                if frame and step is not None and step < before_step:
                    kept.extend(frame)
                frame, step = [line], None
                continue
            if step is None and frame and frame[-1].startswith("ITEM: TIMESTEP"):
                step = int(line)
            frame.append(line)
    if frame and step is not None and step < before_step:
        kept.extend(frame)
    _replace(path, kept)


def trim_averages(path: Path, upto_step: int) -> None:
    """Keep the comment lines and the blocks/rows of a fix ave/chunk or ave/time file whose
    timestep is <= upto_step."""
    if not path.exists():
        return
    kept, keep = [], True
    with open(path) as handle:
        lines = handle.readlines()
    chunked = any(line.startswith("# Chunk") for line in lines[:4])
    for line in lines:
        if line.startswith("#") or not line.strip():
            kept.append(line)
            continue
        fields = line.split()
        if not chunked or not line.startswith(" "):  # a row (ave/time) or a block header
            keep = int(fields[0]) <= upto_step
        if keep:
            kept.append(line)
    _replace(path, kept)


def _replace(path: Path, lines: list[str]) -> None:
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text("".join(lines))
    tmp.replace(path)
