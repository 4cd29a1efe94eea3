"""Body orientation: unit quaternions (w, x, y, z), scalar first as LAMMPS and the scene
files write them, turned into rotations by :class:`scipy.spatial.transform.Rotation`.

The scene's orientation turns a body's own axes (a, b, c) into the lab frame; LAMMPS's
quaternion turns the principal axes of the body's inertia into it. :class:`BodyOrientations`
follows each body's own orientation through a run from LAMMPS's quaternions.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial.transform import Rotation


def rotation(q: ArrayLike) -> Rotation:
    """The rotation of the quaternion(s) ``q`` = (w, x, y, z) (normalised), shape (4,) or
    (n, 4); a copy, as scipy reads only writable arrays (not a broadcast view)."""
    return Rotation.from_quat(np.array(q, dtype=float), scalar_first=True)


def rotation_matrix(q: ArrayLike) -> np.ndarray:
    """Rotation matrix of the unit quaternion (w, x, y, z): its columns are the body's axes
    in the lab frame."""
    return rotation(q).as_matrix()


def rotate(q: ArrayLike, v: ArrayLike) -> np.ndarray:
    """Vector(s) ``v`` turned by the unit quaternion(s) ``q`` (w, x, y, z), broadcasting one
    quaternion over many vectors or one vector over many quaternions."""
    return rotation(q).apply(np.array(v, dtype=float))


def quaternion(r: Rotation) -> np.ndarray:
    """The unit quaternion (w, x, y, z) of a rotation, with w >= 0."""
    q = r.as_quat(scalar_first=True)
    return -q if q[0] < 0.0 else q


class BodyOrientations:
    """Each body's own orientation from LAMMPS's quaternions, frame after frame.

    The body's orientation at time t is q_lammps(t) q_lammps(t0)^-1 q_body(t0): the rotation
    since an anchor time t0 applied to the body's orientation then, first the start and the
    scene's orientation. A resumed run builds its bodies anew and may pick other principal
    axes; :meth:`reanchor` at the frame it repeats makes that frame the new anchor.
    """

    def __init__(self, start: dict[int, list]):
        self._anchor_body = {k: rotation(q) for k, q in start.items()}
        self._anchor_lammps: dict[int, Rotation] = {}
        self._current: dict[int, Rotation] = {}

    def update(self, body: int, q_lammps: ArrayLike) -> np.ndarray:
        """The body's orientation (w, x, y, z; w >= 0) at LAMMPS's quaternion ``q_lammps``."""
        r = rotation(q_lammps)
        r0 = self._anchor_lammps.setdefault(body, r)
        current = Rotation.from_quat(
            quaternion(r * r0.inv() * self._anchor_body[body]), scalar_first=True
        )
        self._current[body] = current
        return current.as_quat(scalar_first=True)

    def reanchor(self, body: int, q_lammps: ArrayLike) -> None:
        """LAMMPS's new quaternion for the body's last orientation (a resumed run)."""
        self._anchor_lammps[body] = rotation(q_lammps)
        self._anchor_body[body] = self._current[body]
