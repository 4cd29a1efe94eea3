"""Geometry: the particle lattice of a scene (NumPy).

The channel is a simple cubic lattice of spacing ``dx = height / resolution`` with sites at
``(i + 1/2) dx``. The fluid fills ``0 < z < height``; each wall is ``WALL_LAYERS`` lattice
layers thick (at least the kernel support) below ``z = 0`` and above ``z = height``. The
walls' fluid-side surfaces are the planes z = 0 and z = height, midway between the last wall
layer and the first fluid layer. Periodic along x and y; ``lx`` and ``ly`` are rounded to a
whole number of lattice spacings.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .errors import SceneError
from .kernel import SUPPORT_FACTOR, WALL_LAYERS, lattice_number_density
from .orientation import rotation_matrix
from .scene import Body, Scene, half_axes

#: fluid sites closer than this (in lattice spacings) to a body particle are removed: lattice
#: bodies sit on fluid sites (distance 0, the next site is 1 dx away); off-lattice point sets
#: remove every site within the half-diagonal of a lattice cell (0.87 dx) of a point
OVERLAP_LATTICE = 0.5
OVERLAP_POINTS = 0.9
#: bodies must start at least this many lattice spacings from walls and other bodies
#: (surface to surface: each particle stands for a cube of side dx)
MIN_GAP = 1.0
#: lattice sites (bodies) or candidate sites (fluid removal) handled at once: bounds the
#: memory of building a large body (about 150 bytes per site at a time)
CHUNK_SITES = 1 << 19
#: ``sampling = "moments"`` tries the body's centre at this many positions per axis within a
#: lattice cell: 2, on a lattice site or midway between two, keeps the mirror symmetries of a
#: body whose axes lie along the lattice's (finer steps make a sphere lopsided); the shift
#: from the scene's centre is at most dx/2 per axis
SAMPLING_STEPS = 2


@dataclass(frozen=True, eq=False)
class BodyGeometry:
    """The particles of one rigid body."""

    body: Body
    unwrapped: np.ndarray  #: (n, 3) positions [m], contiguous across periodic boundaries
    box: tuple  #: the box, for wrapping
    overlap_cutoff: float  #: fluid sites closer than this to a body particle are removed [m]

    @property
    def n_particles(self) -> int:
        return len(self.unwrapped)

    @property
    def images(self) -> np.ndarray:
        """(n, 3) periodic image of each particle (z always 0)."""
        lengths = np.array([self.box[0][1] - self.box[0][0], self.box[1][1] - self.box[1][0]])
        lo = np.array([self.box[0][0], self.box[1][0]])
        img = np.zeros((self.n_particles, 3), dtype=int)
        img[:, :2] = np.floor((self.unwrapped[:, :2] - lo) / lengths).astype(int)
        return img

    @property
    def positions(self) -> np.ndarray:
        """(n, 3) positions wrapped into the box [m]."""
        lengths = np.array([self.box[0][1] - self.box[0][0], self.box[1][1] - self.box[1][0], 0.0])
        return self.unwrapped - self.images * lengths

    @property
    def center_of_mass(self) -> np.ndarray:
        return self.unwrapped.mean(axis=0)

    @property
    def extent(self) -> float:
        """Largest distance of a particle from the centre of mass [m]."""
        return float(np.linalg.norm(self.unwrapped - self.center_of_mass, axis=1).max())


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
    bodies: tuple[BodyGeometry, ...] = ()
    n_fluid_removed: int = 0  #: fluid sites taken by bodies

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
        return self.nx * self.ny * self.n_layers_fluid - self.n_fluid_removed

    @property
    def n_wall_each(self) -> int:
        return self.nx * self.ny * self.n_layers_wall

    @property
    def counts(self) -> dict[str, int]:
        """Particles by kind."""
        counts = {
            "fluid": self.n_fluid,
            "wall_bottom": self.n_wall_each,
            "wall_top": self.n_wall_each,
        }
        if self.bodies:
            counts["bodies"] = sum(b.n_particles for b in self.bodies)
        return counts

    @property
    def n_particles(self) -> int:
        return self.n_fluid + 2 * self.n_wall_each + sum(b.n_particles for b in self.bodies)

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
    geo = Geometry(
        spacing=dx,
        support=support,
        nx=int(round(d.lx / dx)),
        ny=int(round(d.ly / dx)),
        n_layers_fluid=d.resolution,
        n_layers_wall=WALL_LAYERS,
        height=d.height,
        lattice_number_density=lattice_number_density(dx, support),
    )
    if not scene.bodies and not scene.populations:
        return geo
    bodies = tuple(body_particles(body, geo, scene.source) for body in scene.bodies)
    _check_clearances(bodies, geo, scene.source)
    if scene.populations:
        bodies = _place_populations(scene, geo, bodies)
    removed = _removed_fluid_sites(bodies, geo)
    return Geometry(**{**geo.__dict__, "bodies": bodies, "n_fluid_removed": removed})


def random_quaternion(rng: np.random.Generator) -> tuple[float, float, float, float]:
    """Uniformly distributed rotation (Shoemake 1992), as (w, x, y, z).

    Three uniform numbers per body, not scipy's Rotation.random (four normal ones): a seed
    keeps placing the bodies it placed before."""
    u1, u2, u3 = rng.random(3)
    a, b = np.sqrt(1.0 - u1), np.sqrt(u1)
    return (
        float(a * np.sin(2 * np.pi * u2)),
        float(a * np.cos(2 * np.pi * u2)),
        float(b * np.sin(2 * np.pi * u3)),
        float(b * np.cos(2 * np.pi * u3)),
    )


def _place_populations(
    scene: Scene, geo: Geometry, placed: tuple[BodyGeometry, ...]
) -> tuple[BodyGeometry, ...]:
    """Add the [[random_bodies]]: sizes, orientations and centres drawn from one seeded
    generator, each centre tried until the body keeps MIN_GAP from the walls and all bodies
    placed before it (the same clearance as for listed bodies)."""
    from dataclasses import replace

    from .scene import Body

    rng = np.random.default_rng(scene.placement.seed)
    dx = geo.spacing
    gap_volume = geo.lx * geo.ly * geo.height
    bodies = list(placed)
    index = len(placed)
    for pop in scene.populations:
        volume, n = 0.0, 0
        while (
            (n < pop.count)
            if pop.count is not None
            else (volume < (pop.volume_fraction or 0.0) * gap_volume)
        ):
            values = {k: spec.sample(rng) for k, spec in pop.sizes.items()}
            half = (
                tuple(values[k] for k in "abc")
                if pop.shape == "points"
                else half_axes(pop.shape, values)
            )
            q = pop.orientation if pop.orientation is not None else random_quaternion(rng)
            index += 1
            template = Body(
                index=index,
                shape=pop.shape,
                half_axes=half,
                center=(0.0, 0.0, 0.0),
                orientation=q,
                density=pop.density,
                points=pop.points,
                points_file=pop.points_file,
                sampling=pop.sampling,
            )
            reach = max(half) + 1.5 * dx
            if 2.0 * reach >= geo.height:
                raise SceneError(
                    f"{scene.source}: {pop.label}: a body of half-axes "
                    f"{', '.join(f'{h:.4g}' for h in half)} m does not fit in the "
                    f"channel of height {geo.height:.4g} m"
                )
            for attempt in range(scene.placement.max_attempts):
                centre = (
                    float(rng.uniform(0.0, geo.lx)),
                    float(rng.uniform(0.0, geo.ly)),
                    float(rng.uniform(reach, geo.height - reach)),
                )
                candidate = body_particles(replace(template, center=centre), geo, scene.source)
                if _clear(candidate, bodies, geo):
                    break
            else:
                raise SceneError(
                    f"{scene.source}: {pop.label}: could not place body {n + 1} of this "
                    f"population ({index} in all) within {scene.placement.max_attempts} random "
                    "tries without coming closer than one lattice spacing to a wall or another "
                    "body: ask for fewer or smaller bodies, or raise [placement] max_attempts"
                )
            bodies.append(candidate)
            volume += 4.0 / 3.0 * np.pi * half[0] * half[1] * half[2]
            n += 1
    return tuple(bodies)


def _clear(candidate: BodyGeometry, bodies: Sequence[BodyGeometry], geo: Geometry) -> bool:
    """Whether a body keeps MIN_GAP from the walls and from every body in ``bodies``."""
    dx = geo.spacing
    need = MIN_GAP * dx * (1 - 1e-9)
    z = candidate.unwrapped[:, 2]
    if z.min() - 0.5 * dx < need or geo.height - z.max() - 0.5 * dx < need:
        return False
    lengths = np.array([geo.lx, geo.ly, np.inf])
    return all(min_distance(candidate.unwrapped, b.unwrapped, lengths) - dx >= need for b in bodies)


def body_particles(body: Body, geo: Geometry, source: str) -> BodyGeometry:
    """Lattice sites inside the shape (or the given points), in unwrapped coordinates."""
    dx = geo.spacing
    rot = rotation_matrix(body.orientation)
    center = np.asarray(body.center)
    if body.shape == "points":
        positions = body.points @ rot.T + center
        cutoff = OVERLAP_POINTS * dx
    else:
        positions = _lattice_sites_inside(body, rot, *lattice_position(body, dx), dx)
        cutoff = OVERLAP_LATTICE * dx
    if len(positions) == 0:
        raise SceneError(
            f"{source}: [[bodies]] #{body.index}: {body.label} holds no lattice "
            "site: it is smaller than the lattice spacing"
        )
    for axis, length in ((0, geo.lx), (1, geo.ly)):
        span = positions[:, axis].max() - positions[:, axis].min() + dx
        if span + MIN_GAP * dx > length:
            raise SceneError(
                f"{source}: [[bodies]] #{body.index}: {body.label} spans "
                f"{span:.4g} m along {'xy'[axis]}, too much for the periodic box of "
                f"{length:.4g} m (it would touch its own image)"
            )
    return BodyGeometry(body=body, unwrapped=positions, box=geo.box, overlap_cutoff=cutoff)


def shape_second_moment(half_axes: Sequence[float], rot: np.ndarray) -> np.ndarray:
    """The ellipsoid's second moment of volume about its centre, the integral of r r^T over
    it [m^5]: V/5 R diag(a^2, b^2, c^2) R^T with V = 4/3 pi a b c."""
    half = np.asarray(half_axes, dtype=float)
    volume = 4.0 / 3.0 * np.pi * float(np.prod(half))
    return volume / 5.0 * (rot * half**2) @ rot.T


def lattice_second_moment(sites: np.ndarray, dx: float) -> np.ndarray:
    """The second moment of volume of lattice particles about their centroid [m^5], each
    particle a cube of side dx (its own moment dx^5/12 on the diagonal)."""
    d = sites - sites.mean(axis=0)
    return (d.T @ d + len(d) * dx**2 / 12.0 * np.eye(3)) * dx**3


def equivalent_ellipsoid(sites: np.ndarray, dx: float) -> tuple[np.ndarray, np.ndarray]:
    """The ellipsoid with the particles' volume (n dx^3) and second moment: its half-axes,
    ascending [m], and the (3, 3) rotation whose columns are their directions."""
    moment = lattice_second_moment(sites, dx)
    eigenvalues, vectors = np.linalg.eigh(moment)
    volume = len(sites) * dx**3
    return np.sqrt(5.0 * np.maximum(eigenvalues, 0.0) / volume), vectors


def sampling_mismatch(sites: np.ndarray, body: Body, dx: float) -> float:
    """How far lattice particles are from reproducing the shape: with S the shape's second
    moment and J the particles', the Frobenius norm of S^-1/2 J S^-1/2 - 1. Volume, size,
    aspect ratios and orientation count in one number, each half-axis by its relative error
    (a thin axis as much as a long one)."""
    target = shape_second_moment(body.half_axes, rotation_matrix(body.orientation))
    values, vectors = np.linalg.eigh(target)
    root = (vectors / np.sqrt(values)) @ vectors.T  # S^-1/2
    scaled = root @ lattice_second_moment(sites, dx) @ root
    return float(np.linalg.norm(scaled - np.eye(3)))


def lattice_position(body: Body, dx: float) -> tuple[np.ndarray, np.ndarray]:
    """Where a lattice body's centre lies in the lattice: the integer site (i, j, k) below it
    and the fraction of a spacing beyond that site along each axis, in [0, 1) (the centre
    is at (ijk + fraction + 1/2) dx). ``sampling = "centre"``: the scene's centre;
    ``"moments"``: the position within the centre's cell, among SAMPLING_STEPS per axis,
    whose lattice sites best reproduce the shape's second moment
    (:func:`sampling_mismatch`), and of equally good ones the nearest to the scene's centre
    (at most dx/2 from it along each axis)."""
    u = np.asarray(body.center, dtype=float) / dx - 0.5
    if body.sampling != "moments":
        cell = np.floor(u)
        return cell.astype(int), u - cell
    a, b, c = body.half_axes
    mismatch = _cell_mismatches((a / dx, b / dx, c / dx), body.orientation)
    steps = np.arange(SAMPLING_STEPS) / SAMPLING_STEPS
    fraction = u - np.floor(u)
    # the shift onto each candidate, in lattice spacings, within [-1/2, 1/2) along each axis
    per_axis = np.mod(steps[None, :] - fraction[:, None] + 0.5, 1.0) - 0.5
    shifts = np.stack(np.meshgrid(*per_axis, indexing="ij"), axis=-1).reshape(-1, 3)
    best = mismatch <= mismatch.min() * (1.0 + 1e-9) + 1e-12
    choice = int(np.argmin(np.where(best, np.linalg.norm(shifts, axis=1), np.inf)))
    chosen = np.array(np.unravel_index(choice, (SAMPLING_STEPS,) * 3)) / SAMPLING_STEPS
    cell = np.round(u + shifts[choice] - chosen).astype(int)
    return cell, chosen


@functools.lru_cache(maxsize=1024)
def _cell_mismatches(
    half_axes: tuple[float, float, float], orientation: tuple[float, float, float, float]
) -> np.ndarray:
    """sampling_mismatch of the shape (half-axes in lattice spacings) centred at each
    candidate position within a lattice cell ((i, j, k) / SAMPLING_STEPS beyond a site, in C
    order), in units of the spacing (the sites' pattern depends only on the centre's place
    in its cell and on the half-axes in spacings): kept per shape, so that bodies drawn
    alike are sampled alike."""
    dx = 1.0
    probe = Body(0, "ellipsoid", half_axes, (0.0, 0.0, 0.0), orientation)
    rot = rotation_matrix(orientation)
    steps = np.arange(SAMPLING_STEPS) / SAMPLING_STEPS
    offsets = np.stack(np.meshgrid(steps, steps, steps, indexing="ij"), axis=-1).reshape(-1, 3)
    values = np.full(len(offsets), np.inf)
    zero = np.zeros(3, dtype=int)
    for n, offset in enumerate(offsets):
        sites = _lattice_sites_inside(probe, rot, zero, offset, dx)
        if len(sites):
            values[n] = sampling_mismatch(sites, probe, dx)
    values.flags.writeable = False
    return values


def _lattice_sites_inside(
    body: Body, rot: np.ndarray, cell: np.ndarray, fraction: np.ndarray, dx: float
) -> np.ndarray:
    """Lattice sites inside an ellipsoid centred at (cell + fraction + 1/2) dx, in the order
    of their (i, j, k) indices. A site on the surface (to 1e-9 of it) is inside.

    The sites' offsets from the centre are taken in lattice units, (ijk - cell) - fraction,
    so that the same fraction gives the same sites wherever the cell is. Only the sites in
    the rotated ellipsoid's bounding box are tried (its half-widths along the lab axes are
    sqrt(sum_j (R_ij a_j)^2), one site of margin), a few x-layers at a time: the memory
    stays proportional to a layer, not to the cube of the longest axis."""
    half = np.asarray(body.half_axes) / dx
    width = np.minimum(np.sqrt(((rot * half) ** 2).sum(axis=1)), half.max())
    lo = np.floor(fraction - width).astype(int) - 1
    hi = np.ceil(fraction + width).astype(int) + 1
    ys, zs = np.arange(lo[1], hi[1] + 1), np.arange(lo[2], hi[2] + 1)
    layers = max(1, CHUNK_SITES // max(1, len(ys) * len(zs)))
    parts = []
    for first in range(lo[0], hi[0] + 1, layers):
        xs = np.arange(first, min(first + layers, hi[0] + 1))
        idx = np.stack(np.meshgrid(xs, ys, zs, indexing="ij"), axis=-1).reshape(-1, 3)
        local = (idx - fraction) @ rot  # body-frame coordinates, in lattice spacings
        parts.append(idx[np.sum((local / half) ** 2, axis=1) <= 1.0 + 1e-9])
    return (np.concatenate(parts) + cell + 0.5) * dx


def _check_clearances(bodies: Sequence[BodyGeometry], geo: Geometry, source: str) -> None:
    """Refuse bodies that overlap or come closer than MIN_GAP lattice spacings."""
    dx = geo.spacing
    need = MIN_GAP * dx

    def refuse_if_close(b: BodyGeometry, other: str, gap: float) -> None:
        if gap >= need * (1 - 1e-9):
            return
        what = "overlaps" if gap < -1e-9 * dx else "is too close to"
        raise SceneError(
            f"{source}: [[bodies]] #{b.body.index}: {b.body.label} {what} {other}: surface gap "
            f"{gap:.4g} m; bodies must start at least one lattice spacing ({need:.4g} m) from "
            f"walls and other bodies{_moved(b.body, dx)}"
        )

    for b in bodies:
        z = b.unwrapped[:, 2]
        refuse_if_close(b, "the bottom wall", z.min() - 0.5 * dx)
        refuse_if_close(b, "the top wall", geo.height - z.max() - 0.5 * dx)
    lengths = np.array([geo.lx, geo.ly, np.inf])
    for i, a in enumerate(bodies):
        for b in bodies[i + 1 :]:
            refuse_if_close(a, b.body.label, min_distance(a.unwrapped, b.unwrapped, lengths) - dx)


def _moved(body: Body, dx: float) -> str:
    """How far ``sampling = "moments"`` moved a body's centre, for a message ("" if not)."""
    if body.shape == "points" or body.sampling != "moments":
        return ""
    cell, fraction = lattice_position(body, dx)
    shift = (cell + fraction + 0.5) - np.asarray(body.center) / dx
    if np.allclose(shift, 0.0, atol=1e-9):
        return ""
    return (
        f' (sampling = "moments" moved its centre by {", ".join(f"{v:+.2g}" for v in shift)}'
        ' dx to sample its shape; sampling = "centre" keeps the given centre)'
    )


def _min_image(d: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    finite = np.isfinite(lengths)
    d = d.copy()
    d[..., finite] -= lengths[finite] * np.round(d[..., finite] / lengths[finite])
    return d


def min_distance(p: np.ndarray, q: np.ndarray, lengths: np.ndarray) -> float:
    """Smallest periodic distance between two point sets (a k-d tree of one, queried with
    the points of the other that can be the closest)."""
    from scipy.spatial import cKDTree  # scipy comes with MDAnalysis

    cp, cq = p.mean(axis=0), q.mean(axis=0)
    rp = np.linalg.norm(p - cp, axis=1).max()
    rq = np.linalg.norm(q - cq, axis=1).max()
    shift = _min_image(cq - cp, lengths)
    q = q - (cq - cp) + shift  # bring q next to p
    centre_distance = np.linalg.norm(shift)
    # only points near the other body's bounding sphere can be the closest pair
    margin = centre_distance - rp - rq
    if margin > 0:
        p = p[np.linalg.norm(p - (cp + shift), axis=1) <= rq + margin + 1e-12 + rp]
    if len(p) == 0:
        return float("inf")
    distances, _ = cKDTree(q).query(p, k=1)
    return float(np.min(distances))


def _removed_fluid_sites(bodies: Sequence[BodyGeometry], geo: Geometry) -> int:
    """Number of fluid lattice sites within a body's overlap cutoff of one of its particles
    (each site counted once), a chunk of particles at a time."""
    dx = geo.spacing
    offsets = np.stack(np.meshgrid(*(np.arange(-1, 3),) * 3, indexing="ij"), axis=-1).reshape(-1, 3)
    found = []
    per_chunk = max(1, CHUNK_SITES // len(offsets))
    for b in bodies:
        for start in range(0, b.n_particles, per_chunk):
            points = b.unwrapped[start : start + per_chunk]
            base = np.floor(points / dx - 0.5).astype(int)
            cand = base[:, None, :] + offsets[None, :, :]
            dist = np.linalg.norm((cand + 0.5) * dx - points[:, None, :], axis=-1)
            near = cand[dist < b.overlap_cutoff]
            near = near[(near[:, 2] >= 0) & (near[:, 2] < geo.n_layers_fluid)]
            i, j = near[:, 0] % geo.nx, near[:, 1] % geo.ny
            found.append((i * geo.ny + j) * geo.n_layers_fluid + near[:, 2])
    return int(len(np.unique(np.concatenate(found)))) if found else 0
