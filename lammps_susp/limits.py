"""Size guard: the particles, memory and steps of a scene, estimated before anything is built.

:func:`estimate` counts from the scene alone (no lattice, no body is built): the fluid and
wall sites of the box, and each body's particles from its volume (a points body: its
points). :func:`lammps_susp.plan.prepare` refuses a scene whose memory exceeds what the
machine has before it builds the geometry; :func:`lammps_susp.check.assess` also refuses
a run whose estimated time is absurd (a tiny ``dt``). Both name the figures, and both give
way when the limits are ignored on purpose (``--ignore-limits``, :func:`ignored`).

The figures, with their reasons:

* LAMMPS needs about ``BYTES_PER_PARTICLE`` per particle: what LAMMPS counts and what the
  process's peak resident set grows by (the manual's Performance page), rounded up for
  ghosts of smaller boxes and the dump;
* building bodies in Python (their lattice sites, the fluid they displace, their lines in
  the input) costs about ``BUILD_BYTES_PER_BODY_PARTICLE`` per body particle;
* a process with Python, NumPy and LAMMPS loaded takes about ``BASE_BYTES``;
* LAMMPS runs at most 2**31 - 1 steps in one ``run`` command (src/run.cpp): more is
  refused always;
* a run estimated above ``MAX_RUN_SECONDS`` (30 days at the rate of
  :data:`lammps_susp.check.ATOM_STEPS_PER_S_PER_RANK`) is refused unless limits are ignored.
"""

from __future__ import annotations

import math
import os
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import dataclass
from pathlib import Path
from collections.abc import Iterator, Sequence
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .scene import Scene

from .errors import SceneError
from .kernel import WALL_LAYERS

BYTES_PER_PARTICLE = 1000
BUILD_BYTES_PER_BODY_PARTICLE = 1000
BASE_BYTES = 500e6
MAX_STEPS = 2**31 - 1
MAX_RUN_SECONDS = 30 * 86400.0

_IGNORE: ContextVar[bool] = ContextVar("lammps_susp_ignore_limits", default=False)


@contextmanager
def ignored() -> Iterator[None]:
    """Within this block, scenes above the memory and run-time limits are not refused."""
    token = _IGNORE.set(True)
    try:
        yield
    finally:
        _IGNORE.reset(token)


def are_ignored() -> bool:
    return _IGNORE.get()


@dataclass(frozen=True)
class Estimate:
    """Particles and memory of a scene, from its sizes alone (floats: they may be huge)."""

    fluid: float  #: fluid lattice sites (before bodies displace some)
    walls: float  #: wall sites, both walls
    bodies: float  #: body particles
    largest_body: float  #: particles of the largest body

    @property
    def particles(self) -> float:
        return self.fluid + self.walls + self.bodies

    @property
    def memory_bytes(self) -> float:
        return (
            BASE_BYTES
            + BYTES_PER_PARTICLE * self.particles
            + BUILD_BYTES_PER_BODY_PARTICLE * self.bodies
        )


def _ellipsoid_particles(half_axes: Sequence[float], dx: float) -> float:
    a, b, c = half_axes
    return 4.0 / 3.0 * math.pi * (a / dx) * (b / dx) * (c / dx)


def estimate(scene: Scene) -> Estimate:
    """The particle counts and memory of a scene, without building anything."""
    d = scene.domain
    dx = d.spacing
    nx, ny = max(1.0, round(d.lx / dx)), max(1.0, round(d.ly / dx))
    fluid = nx * ny * d.resolution
    walls = 2.0 * nx * ny * WALL_LAYERS
    counts = []
    for body in scene.bodies:
        counts.append(
            float(len(body.points))
            if body.shape == "points"
            else _ellipsoid_particles(body.half_axes, dx)
        )
    bodies = sum(counts)
    largest = max(counts, default=0.0)
    for pop in scene.populations:
        if pop.points is not None:
            each = float(len(pop.points))
        else:
            from .scene import half_axes

            mean = {k: spec.mean for k, spec in pop.sizes.items()}
            each = _ellipsoid_particles(half_axes(pop.shape, mean), dx)
        largest = max(largest, each)
        if pop.count is not None:
            bodies += pop.count * each
        else:  # bodies take the volume fraction of the fluid's sites (and one more body)
            bodies += (pop.volume_fraction or 0.0) * fluid + each
    return Estimate(fluid=fluid, walls=walls, bodies=bodies, largest_body=largest)


def machine_memory() -> float | None:
    """Bytes of memory this process may use: the physical memory, or a smaller limit of its
    control group (containers); None where unknown."""
    sizes = []
    try:
        sizes.append(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):
        pass
    for name in ("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"):
        try:
            text = Path(name).read_text().strip()
        except OSError:
            continue
        if text.isdigit() and int(text) < 2**60:
            sizes.append(int(text))
    return float(min(sizes)) if sizes else None


def gigabytes(n: float) -> str:
    return f"{n / 1e9:.3g} GB"


def check_size(scene: Scene) -> Estimate:
    """The estimate; SceneError when the memory exceeds the machine's (unless ignored)."""
    est = estimate(scene)
    machine = machine_memory()
    if machine is not None and est.memory_bytes > machine and not are_ignored():
        raise SceneError(
            f"{scene.source}: refused: the scene needs about {gigabytes(est.memory_bytes)} of "
            f"memory ({est.particles:.3g} particles: fluid {est.fluid:.3g}, walls "
            f"{est.walls:.3g}, bodies {est.bodies:.3g}; about {BYTES_PER_PARTICLE} bytes each), "
            f"more than this machine's {gigabytes(machine)}: lower [domain] resolution or the "
            "box, or pass --ignore-limits"
        )
    return est
