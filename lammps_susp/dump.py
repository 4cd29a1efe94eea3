"""A fast reader of the particle dump (``particles.lammpstrj``) for figures, movies and VTK.

One pass finds where each frame starts (a byte search, not a line-by-line read); a frame is
then read on its own with pandas' C parser, its atoms sorted by id (LAMMPS writes them in its
own order, which changes between frames). Coordinates are LAMMPS's: z from the bottom wall's
fluid-side surface. :func:`lammps_susp.analysis.particles` gives the same data as an
MDAnalysis Universe; this reader is several times faster per frame and can be shared by
processes (``Dump.index`` pickles, ``Dump.from_index`` reopens).
"""

from __future__ import annotations

import io
import mmap
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import DamagedOutputError
from .outputs import open_readable
from .quoting import shown

_TIMESTEP = b"ITEM: TIMESTEP"


@dataclass(frozen=True)
class FrameInfo:
    offset: int  #: byte offset of the frame's first line
    end: int  #: byte offset after its last line
    step: int
    n_atoms: int
    columns: tuple[str, ...]
    box: tuple[tuple[float, ...], ...]  #: (lo, hi) along x, y, z
    header_lines: int


class Dump:
    """The frames of a LAMMPS ``dump custom`` file."""

    def __init__(self, path: str | Path, frames: list[FrameInfo] | None = None):
        self.path = Path(path)
        self.frames = frames if frames is not None else _scan(self.path)
        if not self.frames:
            raise DamagedOutputError(f"{shown(self.path)} holds no particle frame")

    @property
    def index(self) -> tuple[str, list[FrameInfo]]:
        return str(self.path), self.frames

    @classmethod
    def from_index(cls, index: tuple[str, list[FrameInfo]]) -> "Dump":
        return cls(index[0], index[1])

    def __len__(self) -> int:
        return len(self.frames)

    @property
    def steps(self) -> np.ndarray:
        return np.array([f.step for f in self.frames])

    def frame(self, k: int) -> dict[str, np.ndarray]:
        """The columns of frame ``k`` (negative counts from the end), atoms sorted by id;
        ``x``, ``y``, ``z`` and ``vx``, ``vy``, ``vz`` as float64, ``id``, ``type``, ``mol``
        as int64."""
        import pandas as pd

        info = self.frames[k]
        with open(self.path, "rb") as handle:
            handle.seek(info.offset)
            data = handle.read(info.end - info.offset)
        body = data.split(b"\n", info.header_lines)[-1]
        try:
            table = pd.read_csv(
                io.BytesIO(body),
                sep=" ",
                header=None,
                nrows=info.n_atoms,
                names=list(info.columns),
                usecols=range(len(info.columns)),
                engine="c",
                dtype=np.float64,
            )
        except (ValueError, pd.errors.ParserError) as err:
            raise DamagedOutputError(
                f"{shown(self.path)} is damaged in the frame of step "
                f"{info.step}: {str(err).strip()[:80]}"
            ) from None
        complete = int((~table.isna().any(axis=1)).sum())
        if complete != info.n_atoms:
            raise DamagedOutputError(
                f"{shown(self.path)} is damaged: the frame of step "
                f"{info.step} holds {complete} complete atom row(s) "
                f"of {info.n_atoms} (truncated?)"
            )
        order = np.argsort(table["id"].to_numpy(), kind="stable")
        out = {}
        for name in info.columns:
            values = table[name].to_numpy()[order]
            out[name] = values.astype(np.int64) if name in ("id", "type", "mol") else values
        return out


def _scan(path: Path) -> list[FrameInfo]:
    with open_readable(path, binary=True) as handle:
        size = handle.seek(0, 2)
        if size == 0:
            raise DamagedOutputError(f"{shown(path)} is empty")
        with mmap.mmap(handle.fileno(), 0, access=mmap.ACCESS_READ) as data:
            starts = []
            position = data.find(_TIMESTEP)
            while position >= 0:
                if position == 0 or data[position - 1] == 10:  # at the start of a line
                    starts.append(position)
                position = data.find(_TIMESTEP, position + len(_TIMESTEP))
            frames = []
            for k, start in enumerate(starts):
                end = starts[k + 1] if k + 1 < len(starts) else size
                frames.append(_header(path, data, start, end))
    return frames


def _header(path: Path, data: mmap.mmap, start: int, end: int) -> FrameInfo:
    head = bytes(data[start : min(end, start + 4096)]).split(b"\n", 9)
    try:
        step = int(head[1])
        if not head[2].startswith(b"ITEM: NUMBER OF ATOMS"):
            raise ValueError
        n_atoms = int(head[3])
        if not head[4].startswith(b"ITEM: BOX BOUNDS"):
            raise ValueError
        box = tuple(tuple(float(v) for v in head[5 + i].split()[:2]) for i in range(3))
        if not head[8].startswith(b"ITEM: ATOMS"):
            raise ValueError
        columns = tuple(head[8].decode("ascii").split()[2:])
    except (ValueError, IndexError, UnicodeDecodeError):
        raise DamagedOutputError(
            f"{shown(path)} is damaged: the frame header at byte {start} "
            "is not a LAMMPS dump header (truncated?)"
        ) from None
    return FrameInfo(
        offset=start, end=end, step=step, n_atoms=n_atoms, columns=columns, box=box, header_lines=9
    )
