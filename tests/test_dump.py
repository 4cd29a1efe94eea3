"""The fast particle-dump reader of the figures, movies and VTK series (lammps_susp.dump):
frames read on their own, atoms sorted by id, damaged files named with what is wrong."""

import numpy as np
import pytest

from lammps_susp.dump import Dump
from lammps_susp.errors import DamagedOutputError


def frame(step, rows):
    head = (
        f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{len(rows)}\nITEM: BOX BOUNDS pp "
        "pp ff\n0 1\n0 1\n-0.5 1.5\nITEM: ATOMS id type mol x y z vx vy vz density\n"
    )
    return head + "".join(" ".join(map(str, r)) + " \n" for r in rows)


ROWS = [
    (3, 3, 1, 0.5, 0.5, 0.5, 0.0, 0.0, 0.0, 1000.0),
    (1, 1, 0, 0.1, 0.2, 0.3, 1e-3, -2e-3, 3e-3, 999.5),
    (2, 2, 0, 0.4, 0.5, -0.25, 0.01, 0.0, 0.0, 1001.25),
]


def test_frames_sorted_by_id(tmp_path):
    path = tmp_path / "particles.lammpstrj"
    path.write_text(frame(0, ROWS) + frame(40, ROWS[::-1]))
    dump = Dump(path)
    assert len(dump) == 2 and dump.steps.tolist() == [0, 40]
    for k in (0, 1, -1):
        f = dump.frame(k)
        assert f["id"].tolist() == [1, 2, 3] and f["type"].dtype == np.int64
        np.testing.assert_array_equal(f["z"], [0.3, -0.25, 0.5])
        np.testing.assert_array_equal(f["vy"], [-2e-3, 0.0, 0.0])
        np.testing.assert_array_equal(f["density"], [999.5, 1001.25, 1000.0])
    assert dump.frames[1].box == ((0.0, 1.0), (0.0, 1.0), (-0.5, 1.5))
    again = Dump.from_index(dump.index)  # as a worker process reopens it
    np.testing.assert_array_equal(again.frame(1)["x"], dump.frame(1)["x"])


@pytest.mark.parametrize(
    "text,message",
    [
        ("", "particles.lammpstrj is empty"),
        ("nothing here\n", "particles.lammpstrj holds no particle frame"),
        (
            frame(0, ROWS) + frame(10, ROWS)[:-30],
            "the frame of step 10 holds 2 complete atom row(s) of 3 (truncated?)",
        ),
        (
            frame(0, ROWS).replace("\n3\nITEM: BOX", "\nmany\nITEM: BOX"),
            "the frame header at byte 0 is not a LAMMPS dump header",
        ),
    ],
)
def test_damaged_dumps_are_named(tmp_path, text, message):
    path = tmp_path / "particles.lammpstrj"
    path.write_text(text)
    with pytest.raises(DamagedOutputError) as info:
        Dump(path).frame(-1)
    assert message in str(info.value)
