"""Geometry: the particle lattice of a scene (NumPy).

The channel is a simple cubic lattice of spacing ``dx = height / resolution`` with sites at
``(i + 1/2) dx``. The fluid fills ``0 < z < height``; each wall is ``WALL_LAYERS`` lattice
layers thick (at least the kernel support) below ``z = 0`` and above ``z = height``. The
walls' fluid-side surfaces are the planes z = 0 and z = height, midway between the last wall
layer and the first fluid layer. Periodic along x and y; ``lx`` and ``ly`` are rounded to a
whole number of lattice spacings.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .kernel import SUPPORT_FACTOR, WALL_LAYERS, lattice_number_density
from .scene import Scene


@dataclass(frozen=True)
class Geometry:
    spacing: float  #: lattice spacing dx [m]
    support: float  #: kernel support radius R = 3.4 dx [m]
    nx: int  #: lattice sites along x
    ny: int  #: lattice sites along y
    n_layers_fluid: int  #: fluid layers across the height (= resolution)
    n_layers_wall: int  #: layers of each wall
    height: float  #: channel height [m]
    lattice_number_density: float  #: n0 = sum_j W on the full lattice [1/m^3]

    @property
    def lx(self) -> float:
        return self.nx * self.spacing

    @property
    def ly(self) -> float:
        return self.ny * self.spacing

    @property
    def smoothing_length(self) -> float:
        """h = R/2 (the paper's kappa = 2)."""
        return 0.5 * self.support

    @property
    def wall_thickness(self) -> float:
        return self.n_layers_wall * self.spacing

    @property
    def box(self) -> tuple[tuple[float, float], tuple[float, float], tuple[float, float]]:
        t = self.wall_thickness
        return (0.0, self.lx), (0.0, self.ly), (-t, self.height + t)

    @property
    def n_fluid(self) -> int:
        return self.nx * self.ny * self.n_layers_fluid

    @property
    def n_wall_each(self) -> int:
        return self.nx * self.ny * self.n_layers_wall

    @property
    def counts(self) -> dict[str, int]:
        """Particles by kind."""
        return {"fluid": self.n_fluid, "wall_bottom": self.n_wall_each,
                "wall_top": self.n_wall_each}

    @property
    def n_particles(self) -> int:
        return sum(self.counts.values())

    def layer_heights(self, kind: str = "fluid") -> np.ndarray:
        """z of the lattice layers of the fluid or of a wall [m]."""
        dx, nw = self.spacing, self.n_layers_wall
        if kind == "fluid":
            k = np.arange(self.n_layers_fluid)
        elif kind == "wall_bottom":
            k = np.arange(-nw, 0)
        elif kind == "wall_top":
            k = np.arange(self.n_layers_fluid, self.n_layers_fluid + nw)
        else:
            raise ValueError(f"unknown kind {kind!r}")
        return (k + 0.5) * dx

    def positions(self, kind: str = "fluid") -> np.ndarray:
        """Lattice sites of one kind, shape (n, 3) [m]."""
        dx = self.spacing
        xs = (np.arange(self.nx) + 0.5) * dx
        ys = (np.arange(self.ny) + 0.5) * dx
        grid = np.meshgrid(xs, ys, self.layer_heights(kind), indexing="ij")
        return np.stack(grid, axis=-1).reshape(-1, 3)


def build_geometry(scene: Scene) -> Geometry:
    d = scene.domain
    dx = d.spacing
    support = SUPPORT_FACTOR * dx
    return Geometry(
        spacing=dx,
        support=support,
        nx=int(round(d.lx / dx)),
        ny=int(round(d.ly / dx)),
        n_layers_fluid=d.resolution,
        n_layers_wall=WALL_LAYERS,
        height=d.height,
        lattice_number_density=lattice_number_density(dx, support),
    )
