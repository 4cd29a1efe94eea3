"""Figures of a run (matplotlib, one style: lammps_susp.style), a movie of its velocity field,
and its particles as VTK for ParaView (pyevtk).

Reads only the output folder. ``lammps-susp plot OUT`` calls :func:`plot_all`; each figure is
written in each of the asked formats (png, pdf, svg):

* ``profile``: v_x(z) at several times against the channel's reference: the exact start-up
  from rest, the steady Couette profile for a run started with it, Poiseuille for a body
  force; with bodies the single-phase flow, named so (paper, Fig. 11);
* ``bodies_height``: centre-of-mass height z(t)/H of every body (Fig. 12);
* ``jeffery_rate_bodyN``, ``jeffery_angle_bodyN``: for spheroids in shear (Fig. 7);
* ``surface_point``: height of the tip of each body's a-axis, with and without the centre
  of mass's motion (Fig. 8);
* ``field_xz_bodyN`` (``field_xz`` without bodies) and ``field_xy``: the speed (or v_x) on
  the x-z plane through each body's centre (one figure for bodies on the same plane, named
  after the first) and on the x-y plane through the first body's
  (without bodies: y at the box centre, z at 3/4 H), interpolated from the particles with
  the model's kernel, continuous streamlines of the in-plane velocity over it, each body's
  cross-section filled, a colour bar with units, the time in the title (Figs. 9, 13-15);
  the last particle frame, or each frame asked for (``_tTIME`` added to the name);
* ``field.mp4`` (``field.gif`` without ffmpeg): the x-z field and the bodies over time;
* ``vtk/particles_NNNN.vtu`` + ``particles.pvd`` (only when asked): every particle with its
  velocity, density, pressure, type (and body) at every particle frame, a time series
  ParaView opens; frames are written side by side with ``jobs`` > 1.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Iterator, Sequence
from typing import TYPE_CHECKING, Any, Literal
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import analysis, kernel, outputs, style, theory
from .dump import Dump
from .errors import SuspError
from .orientation import rotation_matrix

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure
    from numpy.typing import ArrayLike, DTypeLike
    from tqdm import tqdm

    from .dump import FrameInfo
    from .study import BoxExtrapolation, ErrorKey, StudyRow

#: grid points per lattice spacing of the interpolated fields
FIELD_POINTS_PER_SPACING = 2
QUANTITIES = ("speed", "vx")


def _bar(total: int, desc: str, progress: bool) -> tqdm:
    from tqdm import tqdm

    return tqdm(
        total=total,
        desc=desc,
        unit="frame" if desc != "figures" else "fig",
        disable=not progress,
        file=sys.stderr,
        leave=True,
        dynamic_ncols=True,
    )


# ---------------------------------------------------------------------------- line figures


def plot_profile(out: Path, formats: Sequence[str] = ("png",), n_times: int = 6) -> list[Path]:
    """v_x(z) at up to ``n_times`` output times, simulation (points) against the channel's
    reference (lines, analysis.reference_label) and, for a start-up, its steady state."""
    s = analysis.summary(out)
    df = analysis.profile_vs_theory(out)
    height = s["height"]
    times = np.unique(df.time)
    picks = times[np.unique(np.linspace(0, len(times) - 1, n_times).round().astype(int))]
    vmax = max(float(np.abs(df.vx).max()), float(np.abs(df.vx_exact).max()), 1e-300)
    factor, unit = style.velocity_unit(vmax)
    with style.applied():
        plt = style.pyplot()
        fig, ax = style.figure(aspect=0.8)
        cmap = plt.get_cmap(style.SEQUENTIAL)
        handles = []
        z_fine = np.linspace(0.0, height, 201)
        for k, t in enumerate(picks):
            g = df[np.isclose(df.time, t)]
            colour = cmap(0.9 * k / max(1, len(picks) - 1))
            ax.plot(
                analysis.channel_theory(z_fine, float(t), s) * factor,
                z_fine / height,
                "-",
                color=colour,
                lw=0.9,
            )
            (h,) = ax.plot(
                g.vx * factor,
                g.z / height,
                "o",
                ms=2.5,
                color=colour,
                mfc="none",
                mew=0.7,
                label=f"t = {t:.3g} s",
            )
            handles.append(h)
        from matplotlib.lines import Line2D

        handles.append(
            Line2D(
                [], [], color="0.3", marker="o", ls="none", mfc="none", ms=2.5, label="simulation"
            )
        )
        handles.append(Line2D([], [], color="0.3", label=df.attrs["reference"]))
        if not analysis.reference_is_steady(s):
            z = np.linspace(0.0, height, 101)
            (h,) = ax.plot(
                analysis.channel_steady(z, s) * factor,
                z / height,
                "k--",
                lw=0.8,
                label="steady state",
            )
            handles.append(h)
        ax.set_xlabel(f"$v_x$ [{unit}]")
        ax.set_ylabel("$z/H$ [-]")
        ax.set_ylim(0.0, 1.0)
        ax.legend(handles=handles, fontsize=6, loc="best")
        return style.save(fig, out, "profile", formats)


def plot_jeffery(out: str | Path, body: int = 1, formats: Sequence[str] = ("png",)) -> list[Path]:
    """phi(t) and dphi/dt against phi over Jeffery's curves (paper, Fig. 7), the rate's also
    for the r_e of the body as its particles sample it (when the run records it):
    ``jeffery_angle_bodyN`` and ``jeffery_rate_bodyN`` in each of ``formats``."""
    out = Path(out)
    _, info, gamma, r_e, _, t, phi = analysis.orbit(out, body)
    sampled = analysis.sampled_aspect_ratio(info)

    def save(draw: Callable[[Axes], None], xlabel: str, ylabel: str, name: str) -> list[Path]:
        with style.applied():
            fig, ax = style.figure()
            draw(ax)
            ax.set_xlabel(xlabel)
            ax.set_ylabel(ylabel)
            ax.legend()
            return style.save(fig, out, f"{name}_body{body}", formats)

    def angle(ax: Axes) -> None:
        ax.plot(t, phi, "o-", ms=2.5, lw=0.8, label="simulation")
        # Jeffery's solution through the simulated start angle
        t_fine = np.linspace(0.0, t.max(), 400)
        shift = np.arctan(np.tan(phi[0]) / r_e) * (r_e + 1.0 / r_e) / gamma
        exact = theory.jeffery_angle(t_fine + shift, r_e, gamma)
        exact += phi[0] - theory.jeffery_angle(np.array([shift]), r_e, gamma)[0]
        ax.plot(t_fine, exact, "k--", label=f"Jeffery, $r_e$ = {r_e:.3g}")

    def rate(ax: Axes) -> None:
        ax.plot(np.mod(phi, np.pi), analysis.rotation_rate(t, phi), "o", ms=2.5, label="simulation")
        grid = np.linspace(0.0, np.pi, 200)
        ax.plot(grid, theory.jeffery_rate(grid, r_e, gamma), "k-", label="Jeffery, eq. 27")
        if sampled is not None:
            ax.plot(
                grid,
                theory.jeffery_rate(grid, sampled, gamma),
                "k:",
                label=f"eq. 27, $r_e$ = {sampled:.3g} (as sampled)",
            )

    return [
        *save(angle, "t [s]", r"$\varphi$ [rad]", "jeffery_angle"),
        *save(rate, r"$\varphi$ mod $\pi$ [rad]", r"d$\varphi$/dt [1/s]", "jeffery_rate"),
    ]


def plot_body_heights(out: Path, formats: Sequence[str] = ("png",)) -> list[Path]:
    """Centre-of-mass height z(t)/H of every body (paper, Fig. 12)."""
    s = analysis.summary(out)
    df = analysis.bodies(out)
    with style.applied():
        fig, ax = style.figure()
        for body, g in df.groupby("body"):
            ax.plot(g.time, g.z / s["height"], label=f"body {body}")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("$z_{com}/H$ [-]")
        ax.legend()
        return style.save(fig, out, "bodies_height", formats)


def plot_surface_points(out: Path, formats: Sequence[str] = ("png",)) -> list[Path]:
    """Height of the tip of each body's a-axis (body-frame point (a, 0, 0)), and the same
    without the centre of mass's motion (paper, Fig. 8)."""
    s = analysis.summary(out)
    with style.applied():
        fig, ax = style.figure()
        for k, b in enumerate(s["bodies"]):
            colour = style.PALETTE[k % len(style.PALETTE)]
            tip = analysis.surface_point(out, (b["half_axes"][0], 0.0, 0.0), b["index"])
            traj = analysis.body_trajectory(out, b["index"])
            ax.plot(tip.time, tip.z / s["height"], color=colour, label=f"body {b['index']}: tip")
            ax.plot(
                tip.time,
                (tip.z - traj.z + traj.z.iloc[0]) / s["height"],
                "--",
                color=colour,
                label=f"body {b['index']}: tip - centre motion",
            )
        ax.set_xlabel("t [s]")
        ax.set_ylabel("$z/H$ [-]")
        ax.legend(fontsize=6)
        return style.save(fig, out, "surface_point", formats)


# ---------------------------------------------------------------------------- fields


@dataclass
class Section:
    """A body's cross-section with a plane: a closed polygon in the plane's coordinates [m]
    (analytic for spheres, spheroids and ellipsoids; particle squares for point bodies)."""

    body: int
    polygon: np.ndarray | None = None  #: (n, 2), or None for a body drawn by its particles
    squares: np.ndarray | None = None  #: (n, 2) centres of particle cells of side ``side``
    side: float = 0.0

    @property
    def area(self) -> float:
        if self.polygon is not None:
            x, y = self.polygon[:, 0], self.polygon[:, 1]
            return float(0.5 * abs(np.dot(x, np.roll(y, 1)) - np.dot(y, np.roll(x, 1))))
        assert self.squares is not None  # a section is a polygon or squares
        return float(len(self.squares) * self.side**2)

    @property
    def centre(self) -> np.ndarray:
        if self.polygon is not None:
            return self.polygon[:-1].mean(axis=0)  # closed: the last point is the first
        assert self.squares is not None
        return self.squares.mean(axis=0)


@dataclass
class Field:
    """The velocity on a plane of the box at one particle frame.

    ``plane`` "xz" (normal y) or "xy" (normal z) at ``offset`` [m]; grid point centres ``a``
    (x) and ``b`` (z or y) [m]; ``u``, ``v`` the in-plane components (v_x, and v_z or v_y),
    ``vx`` and ``speed`` (``|v|``, all three components) [m/s], shape (len(b), len(a)), masked
    where no particle is near; ``inside``: the grid points inside a body (the rigid motion
    there; streamlines stop at them); ``sections`` the bodies' cross-sections.
    """

    plane: str
    offset: float
    time: float
    a: np.ndarray
    b: np.ndarray
    u: np.ma.MaskedArray
    v: np.ma.MaskedArray
    vx: np.ma.MaskedArray
    speed: np.ma.MaskedArray
    inside: np.ndarray | None = None
    sections: list[Section] = field(default_factory=list)
    extent: tuple[float, float, float, float] = (0.0, 1.0, 0.0, 1.0)

    def value(self, quantity: str) -> np.ma.MaskedArray:
        return {"speed": self.speed, "vx": self.vx}[quantity]


def body_states(s: dict, bodies_df: pd.DataFrame, time: float) -> list[dict]:
    """Each body's shape, geometric centre (wrapped into the box) and orientation at the
    bodies.csv row nearest to ``time``. The centre follows the centre of mass and the
    rotation: c(t) = x_com(t) + R(t) R(0)^T (c(0) - x_com(0))."""
    states = []
    (x0, x1), (y0, y1), _ = s["box"]
    for b in s.get("bodies", []):
        rows = bodies_df[bodies_df.body == b["index"]]
        if rows.empty:
            continue
        row = rows.iloc[int(np.argmin(np.abs(rows.time.to_numpy() - time)))]
        rot = rotation_matrix(row[["qw", "qx", "qy", "qz"]].to_numpy(dtype=float))
        rot0 = rotation_matrix(b["orientation"])
        com0 = np.asarray(b.get("center_of_mass", b.get("center", [0, 0, 0])), dtype=float)
        offset = rot0.T @ (np.asarray(b.get("center", com0), dtype=float) - com0)
        centre = row[["x", "y", "z"]].to_numpy(dtype=float) + rot @ offset
        centre[0] = x0 + (centre[0] - x0) % (x1 - x0)
        centre[1] = y0 + (centre[1] - y0) % (y1 - y0)
        states.append(
            {
                "index": b["index"],
                "shape": b["shape"],
                "half_axes": np.asarray(b["half_axes"], dtype=float),
                "centre": centre,
                "rotation": rot,
            }
        )
    return states


def _plane_axes(plane: str) -> tuple[int, int, int]:
    """(first in-plane axis, second in-plane axis, normal axis) of a plane."""
    return {"xz": (0, 2, 1), "xy": (0, 1, 2)}[plane]


def _images(s: dict, plane: str) -> Iterator[np.ndarray]:
    """Periodic image shifts (3-vectors) that can bring a body onto the plane's window."""
    lx = s["box"][0][1] - s["box"][0][0]
    ly = s["box"][1][1] - s["box"][1][0]
    for i in (-1, 0, 1):
        for j in (-1, 0, 1):
            yield np.array([i * lx, j * ly, 0.0])


def _ellipsoid_matrix(state: dict) -> np.ndarray:
    rot = state["rotation"]
    return rot @ np.diag(1.0 / state["half_axes"] ** 2) @ rot.T


def ellipsoid_section(
    state: dict, plane: str, offset: float, shift: np.ndarray = np.zeros(3), n: int = 181
) -> np.ndarray | None:
    """The ellipse where an ellipsoid (r - c)^T A (r - c) <= 1 meets the plane, as a closed
    polygon of ``n`` points in the plane's coordinates, or None when they do not meet.

    With r_n fixed at the plane, the in-plane part is q = p^T M p + 2 b.p + A_nn d^2 (d the
    plane's distance from the centre, M and b the in-plane blocks of A): the ellipse is
    centred at -M^-1 b, with level 1 - A_nn d^2 + b^T M^-1 b."""
    i1, i2, nrm = _plane_axes(plane)
    a = _ellipsoid_matrix(state)
    centre = state["centre"] + shift
    d = offset - centre[nrm]
    m = a[np.ix_([i1, i2], [i1, i2])]
    bvec = a[[i1, i2], nrm] * d
    minv_b = np.linalg.solve(m, bvec)
    level = 1.0 - a[nrm, nrm] * d * d + bvec @ minv_b
    if level <= 0.0:
        return None
    values, vectors = np.linalg.eigh(m)
    t = np.linspace(0.0, 2.0 * np.pi, n)
    unit = np.stack([np.cos(t), np.sin(t)])
    points = (vectors @ (np.sqrt(level / values)[:, None] * unit)).T
    return points - minv_b + centre[[i1, i2]]


def sections_and_mask(
    s: dict, states: list[dict], plane: str, offset: float, grid: np.ndarray, frame: dict | None
) -> tuple[list[Section], np.ndarray]:
    """Cross-sections of the bodies with the plane, and the grid points inside them."""
    i1, i2, nrm = _plane_axes(plane)
    inside = np.zeros(len(grid), dtype=bool)
    sections = []
    spacing = s["spacing"]
    for state in states:
        if state["shape"] in ("sphere", "spheroid", "ellipsoid"):
            a = _ellipsoid_matrix(state)
            for shift in _images(s, plane):
                poly = ellipsoid_section(state, plane, offset, shift)
                if poly is None or not _meets(poly, s, plane):
                    continue
                sections.append(Section(state["index"], polygon=poly))
                r = grid - (state["centre"] + shift)
                inside |= np.einsum("ij,jk,ik->i", r, a, r) <= 1.0
        elif frame is not None and "mol" in frame:
            # a point set: its particles within half a spacing of the plane, as cells
            mine = frame["mol"] == state["index"]
            pos = np.stack([frame["x"], frame["y"], frame["z"]], axis=1)[mine]
            d = _periodic_delta(pos[:, nrm] - offset, s, nrm)
            near = np.abs(d) <= 0.5 * spacing * (1 + 1e-9)
            if near.any():
                cells = pos[near][:, [i1, i2]]
                sections.append(Section(state["index"], squares=cells, side=spacing))
                from scipy.spatial import cKDTree

                dist, _ = cKDTree(cells).query(grid[:, [i1, i2]], p=np.inf)
                inside |= dist <= 0.5 * spacing
    return sections, inside


def _meets(poly: np.ndarray, s: dict, plane: str) -> bool:
    """Whether a polygon (plane coordinates) reaches into the box's window of the plane."""
    i1, i2, _ = _plane_axes(plane)
    (a0, a1), (b0, b1) = s["box"][i1], s["box"][i2]
    return bool(
        poly[:, 0].max() > a0
        and poly[:, 0].min() < a1
        and poly[:, 1].max() > b0
        and poly[:, 1].min() < b1
    )


def _periodic_delta(d: np.ndarray, s: dict, axis: int) -> np.ndarray:
    if axis == 2:
        return d
    length = s["box"][axis][1] - s["box"][axis][0]
    return (d + 0.5 * length) % length - 0.5 * length


def field_planes(s: dict, states: list[dict]) -> list[tuple[str, str, float]]:
    """(figure name, plane, offset) of the field figures: the x-z plane through each body's
    centre and the x-y plane through the first's; without bodies the x-z plane at the box's
    centre and the x-y plane at z = 3/4 H (where the Couette flow moves)."""
    if states:
        planes: list[tuple[str, str, float]] = []
        for b in states:  # bodies on one plane share its figure, named after the first
            y = float(b["centre"][1])
            if not any(
                abs(_periodic_delta(np.array([y - p[2]]), s, 1)[0]) < 0.5 * s["spacing"]
                for p in planes
            ):
                planes.append((f"field_xz_body{b['index']}", "xz", y))
        return planes + [("field_xy", "xy", float(states[0]["centre"][2]))]
    (_, _), (y0, y1), _ = s["box"]
    return [("field_xz", "xz", 0.5 * (y0 + y1)), ("field_xy", "xy", 0.75 * s["height"])]


def interpolate(frame: dict, s: dict, plane: str, offset: float, points: np.ndarray) -> np.ndarray:
    """Velocity at ``points`` (n, 3) on the plane from every particle (fluid, walls, bodies)
    within the kernel's support: the Shepard-normalised kernel sum sum_j v_j W_ij / sum_j
    W_ij with the model's Wendland C4 kernel (the particles have equal volumes on the
    lattice). Periodic along x and y. (n, 3) velocities; NaN where no particle is near."""
    from scipy.spatial import cKDTree

    support = s["support"]
    pos = np.stack([frame["x"], frame["y"], frame["z"]], axis=1)
    vel = np.stack([frame["vx"], frame["vy"], frame["vz"]], axis=1)
    _, _, nrm = _plane_axes(plane)
    d = _periodic_delta(pos[:, nrm] - offset, s, nrm)
    near = np.abs(d) < support
    pos, vel = pos[near].copy(), vel[near]
    pos[:, nrm] = offset + d[near]
    # periodic images within the support of the box's faces along x and y
    extra_pos, extra_vel = [pos], [vel]
    for axis in (0, 1):
        if axis == nrm:
            continue
        lo, hi = s["box"][axis]
        length = hi - lo
        for sign, mask in ((1.0, pos[:, axis] < lo + support), (-1.0, pos[:, axis] > hi - support)):
            p = pos[mask].copy()
            p[:, axis] += sign * length
            extra_pos.append(p)
            extra_vel.append(vel[mask])
        pos, vel = np.concatenate(extra_pos), np.concatenate(extra_vel)
        extra_pos, extra_vel = [pos], [vel]
    tree = cKDTree(pos)
    pairs = cKDTree(points).sparse_distance_matrix(tree, support, output_type="ndarray")
    w = kernel.w(pairs["v"], support)
    i = pairs["i"]
    wsum = np.bincount(i, w, minlength=len(points))
    result = np.full((len(points), 3), np.nan)
    good = wsum > 0
    for k in range(3):
        vsum = np.bincount(i, w * vel[pairs["j"], k], minlength=len(points))
        result[good, k] = vsum[good] / wsum[good]
    return result


def slice_field(
    s: dict, frame: dict, time: float, plane: str, offset: float, states: list[dict]
) -> Field:
    """The velocity on one plane of one particle frame (see Field)."""
    i1, i2, nrm = _plane_axes(plane)
    h = s["spacing"] / FIELD_POINTS_PER_SPACING
    lo_a, hi_a = s["box"][0]
    lo_b, hi_b = (0.0, s["height"]) if plane == "xz" else tuple(s["box"][1])
    na = max(2, int(round((hi_a - lo_a) / h)))
    nb = max(2, int(round((hi_b - lo_b) / h)))
    a = lo_a + (np.arange(na) + 0.5) * (hi_a - lo_a) / na
    b = lo_b + (np.arange(nb) + 0.5) * (hi_b - lo_b) / nb
    aa, bb = np.meshgrid(a, b)
    grid = np.zeros((aa.size, 3))
    grid[:, i1], grid[:, i2], grid[:, nrm] = aa.ravel(), bb.ravel(), offset
    vel = interpolate(frame, s, plane, offset, grid)
    sections, inside = sections_and_mask(s, states, plane, offset, grid, frame)
    mask = np.isnan(vel).any(axis=1).reshape(aa.shape)

    def grid_of(values: np.ndarray) -> np.ma.MaskedArray:
        return np.ma.masked_array(np.nan_to_num(values.reshape(aa.shape)), mask=mask)

    return Field(
        plane=plane,
        offset=offset,
        time=time,
        a=a,
        b=b,
        u=grid_of(vel[:, i1]),
        v=grid_of(vel[:, i2]),
        vx=grid_of(vel[:, 0]),
        speed=grid_of(np.linalg.norm(vel, axis=1)),
        inside=inside.reshape(aa.shape),
        sections=sections,
        extent=(lo_a, hi_a, lo_b, hi_b),
    )


def _colour_limits(quantity: str, values: np.ma.MaskedArray) -> tuple[float, float]:
    top = float(np.ma.max(np.ma.abs(values))) if np.ma.count(values) else 0.0
    top = top if top > 0.0 else 1.0
    return (0.0, top) if quantity == "speed" else (-top, top)


def _field_figure(s: dict, f: Field) -> tuple[Figure, Axes]:
    lo_a, hi_a, lo_b, hi_b = f.extent
    ratio = (hi_b - lo_b) / (hi_a - lo_a)
    width = style.COLUMN_WIDTH if ratio >= 0.45 else style.PAGE_WIDTH
    plot_width = width - 0.85  # the colour bar and the y labels
    return style.figure(
        "column" if width == style.COLUMN_WIDTH else "page",
        aspect=(plot_width * ratio + 0.7) / width,
    )


def draw_field(
    fig: Any,
    ax: Any,
    s: dict,
    f: Field,
    quantity: str,
    limits: tuple[float, float] | None = None,
    colourbar: bool = True,
    streamlines: bool = True,
) -> Any:
    """The field's colour map, streamlines and bodies on ``ax``; returns the image."""
    from matplotlib.patches import Rectangle

    lo_a, hi_a, lo_b, hi_b = f.extent
    length, lunit = style.length_unit(max(hi_a - lo_a, hi_b - lo_b))
    values = f.value(quantity)
    vmin, vmax = limits or _colour_limits(quantity, values)
    vfactor, vunit = style.velocity_unit(max(abs(vmin), abs(vmax)))
    cmap = style.SEQUENTIAL if quantity == "speed" else style.DIVERGING
    extent = [lo_a * length, hi_a * length, lo_b * length, hi_b * length]
    image = ax.imshow(
        values * vfactor,
        origin="lower",
        extent=extent,
        cmap=cmap,
        vmin=vmin * vfactor,
        vmax=vmax * vfactor,
        interpolation="bilinear",
        aspect="equal",
    )
    assert f.inside is not None  # slice_field gives every field its mask
    u = np.ma.masked_array(f.u, mask=np.ma.getmaskarray(f.u) | f.inside)
    v = np.ma.masked_array(f.v, mask=u.mask)
    if streamlines and np.ma.count(u) and float(np.ma.max(np.hypot(u, v))) > 0.0:
        ax.streamplot(
            f.a * length,
            f.b * length,
            u,
            v,
            density=1.1,
            linewidth=0.5,
            arrowsize=0.5,
            color="white" if quantity == "speed" else "black",
            broken_streamlines=False,
            zorder=2,
        )
    for sec in f.sections:
        if sec.polygon is not None:
            ax.fill(
                sec.polygon[:, 0] * length,
                sec.polygon[:, 1] * length,
                facecolor="0.6",
                edgecolor="black",
                lw=0.6,
                zorder=3,
            )
        else:
            assert sec.squares is not None
            for c in sec.squares:
                ax.add_patch(
                    Rectangle(
                        ((c[0] - 0.5 * sec.side) * length, (c[1] - 0.5 * sec.side) * length),
                        sec.side * length,
                        sec.side * length,
                        facecolor="0.6",
                        edgecolor="none",
                        zorder=3,
                    )
                )
        centre = sec.centre * length
        if extent[0] <= centre[0] <= extent[1] and extent[2] <= centre[1] <= extent[3]:
            ax.text(
                centre[0],
                centre[1],
                str(sec.body),
                ha="center",
                va="center",
                fontsize=6,
                color="black",
                zorder=4,
                clip_on=True,
            )
    ax.set_xlim(extent[0], extent[1])
    ax.set_ylim(extent[2], extent[3])
    second = "z" if f.plane == "xz" else "y"
    normal = "y" if f.plane == "xz" else "z"
    ax.set_xlabel(f"x [{lunit}]")
    ax.set_ylabel(f"{second} [{lunit}]")
    ax.set_title(
        f"t = {f.time:.4g} s, {f.plane[0]}-{f.plane[1]} plane at {normal} = "
        f"{f.offset * length:.3g} {lunit}"
    )
    if colourbar:
        label = "$|v|$" if quantity == "speed" else "$v_x$"
        fig.colorbar(image, ax=ax, label=f"{label} [{vunit}]", shrink=0.9, pad=0.02)
    return image


def select_frames(times: np.ndarray, wanted: str | Sequence[float] | None) -> list[int]:
    """Frame indices for ``wanted``: None or "last" (the last frame), "all", or times [s]
    (the nearest frame to each; SuspError for a time outside the run)."""
    if wanted is None or wanted == "last":
        return [len(times) - 1]
    if wanted == "all":
        return list(range(len(times)))
    step = float(np.min(np.diff(times))) if len(times) > 1 else 0.0
    picks = []
    for t in wanted:
        if t < times[0] - 0.5 * step - 1e-12 or t > times[-1] + 0.5 * step + 1e-12:
            raise SuspError(
                f"--times {t:g} s is outside the run's particle frames "
                f"({times[0]:g} to {times[-1]:g} s)"
            )
        picks.append(int(np.argmin(np.abs(times - t))))
    return list(dict.fromkeys(picks))


def parse_times(text: str | None) -> str | list[float] | None:
    """'last', 'all' or comma-separated times in seconds, for select_frames."""
    if text is None or text.strip() in ("", "last"):
        return None
    if text.strip() == "all":
        return "all"
    try:
        values = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise SuspError(
            f"--times must be 'last', 'all' or comma-separated times in seconds, got {text!r}"
        ) from None
    if not values:
        raise SuspError(f"--times must name at least one time, got {text!r}")
    return values


def _frames(out: Path) -> tuple[dict, Dump, np.ndarray, pd.DataFrame | None]:
    """(summary, dump, frame times, bodies.csv or None)."""
    s = analysis.summary(out)
    dump = Dump(out / outputs.DUMP)
    times = dump.steps * s["dt"]
    bodies_df = analysis.bodies(out) if s.get("bodies") else None
    return s, dump, times, bodies_df


def plot_fields(
    out: Path,
    formats: Sequence[str] = ("png",),
    times: str | Sequence[float] | None = None,
    quantity: str = "speed",
    progress: bool = False,
) -> list[Path]:
    """The field figures (field_planes) of each frame select_frames picks."""
    if quantity not in QUANTITIES:
        raise SuspError(f"field quantity {quantity!r} is not one of {', '.join(QUANTITIES)}")
    s, dump, frame_times, bodies_df = _frames(out)
    picks = select_frames(frame_times, times)
    paths = []
    bar = _bar(len(picks), "fields", progress)
    for k in picks:
        frame = dump.frame(k)
        t = float(frame_times[k])
        states = body_states(s, bodies_df, t) if bodies_df is not None else []
        suffix = "" if times is None or times == "last" else f"_t{t:.6g}"
        for name, plane, offset in field_planes(s, states):
            f = slice_field(s, frame, t, plane, offset, states)
            with style.applied():
                fig, ax = _field_figure(s, f)
                draw_field(fig, ax, s, f, quantity)
                paths += style.save(fig, out, name + suffix, formats)
        bar.update(1)
    bar.close()
    return paths


# ---------------------------------------------------------------------------- movie


def movie_writer(fmt: str | None = None) -> tuple[Any, str]:
    """(writer class, suffix): ffmpeg's MP4 where ffmpeg is installed, else Pillow's GIF;
    ``fmt`` "mp4" or "gif" insists on one."""
    from matplotlib import animation

    ffmpeg = animation.writers.is_available("ffmpeg")
    if fmt == "mp4" and not ffmpeg:
        raise SuspError(
            "an MP4 movie needs ffmpeg (not found on PATH); leave the format out for a GIF"
        )
    if fmt == "mp4" or (fmt is None and ffmpeg):
        return animation.FFMpegWriter, "mp4"
    return animation.PillowWriter, "gif"


def write_movie(
    out: str | Path,
    quantity: str = "speed",
    fmt: str | None = None,
    fps: float = 10.0,
    progress: bool = False,
    streamlines: bool = True,
) -> Path:
    """``field.mp4`` (or ``field.gif``): the x-z field through the first body (the box's
    centre without bodies) at every particle frame, with the bodies, one colour scale for
    all frames."""
    out = Path(out)
    writer_class, suffix = movie_writer(fmt)
    s, dump, frame_times, bodies_df = _frames(out)
    fields = []
    with _bar(len(dump), "movie: fields", progress) as bar:
        for k in range(len(dump)):
            frame = dump.frame(k)
            t = float(frame_times[k])
            states = body_states(s, bodies_df, t) if bodies_df is not None else []
            _, plane, offset = field_planes(s, states)[0]
            fields.append(slice_field(s, frame, t, plane, offset, states))
            bar.update(1)
    limits = _colour_limits(
        quantity, np.ma.concatenate([f.value(quantity).ravel() for f in fields])
    )
    path = out / f"field.{suffix}"
    dpi = 150 if suffix == "mp4" else 100
    with style.applied():
        plt = style.pyplot()
        fig, ax = _field_figure(s, fields[0])
        # an even number of pixels each way (H.264 needs it)
        w, h = fig.get_size_inches()
        fig.set_size_inches(2 * round(w * dpi / 2) / dpi, 2 * round(h * dpi / 2) / dpi)
        writer = writer_class(fps=fps, metadata={"title": f"{s['scene']}: velocity field"})
        with (
            writer.saving(fig, str(path), dpi),
            _bar(len(fields), "movie: frames", progress) as bar,
        ):
            for k, f in enumerate(fields):
                ax.clear()
                draw_field(
                    fig,
                    ax,
                    s,
                    f,
                    quantity,
                    limits=limits,
                    colourbar=k == 0,
                    streamlines=streamlines,
                )
                writer.grab_frame()
                bar.update(1)
        plt.close(fig)
    return path


# ---------------------------------------------------------------------------- VTK


def _vtk_frame(task: tuple[tuple[str, list[FrameInfo]], int, str]) -> str:
    from pyevtk.hl import pointsToVTK

    index, k, folder = task
    frame = Dump.from_index(index).frame(k)

    def c(values: ArrayLike, dtype: DTypeLike = np.float64) -> np.ndarray:
        return np.ascontiguousarray(values, dtype=dtype)

    data = {
        "velocity": (c(frame["vx"]), c(frame["vy"]), c(frame["vz"])),
        "type": c(frame["type"], np.int32),
        "id": c(frame["id"], np.int64),
    }
    for name in ("density", "pressure", "solid_fraction"):
        if name in frame:
            data[name] = c(frame[name])
    if "mol" in frame:
        data["mol"] = c(frame["mol"], np.int32)
    name = f"particles_{k:04d}"
    pointsToVTK(str(Path(folder) / name), c(frame["x"]), c(frame["y"]), c(frame["z"]), data=data)
    return name


def write_vtk(out: str | Path, jobs: int = 1, progress: bool = False) -> Path:
    """Every particle frame as a .vtu point cloud, and particles.pvd listing them with their
    times; ``jobs`` > 1 writes frames in that many processes side by side."""
    from pyevtk.vtk import VtkGroup

    out = Path(out)
    s = analysis.summary(out)
    dump = Dump(out / outputs.DUMP)
    folder = out / "vtk"
    folder.mkdir(exist_ok=True)
    tasks = [(dump.index, k, str(folder)) for k in range(len(dump))]
    with _bar(len(tasks), "VTK", progress) as bar:
        if jobs > 1 and len(tasks) > 1:
            from concurrent.futures import ProcessPoolExecutor

            with ProcessPoolExecutor(max_workers=jobs) as pool:
                names = []
                for name in pool.map(_vtk_frame, tasks, chunksize=max(1, len(tasks) // (8 * jobs))):
                    names.append(name)
                    bar.update(1)
        else:
            names = []
            for task in tasks:
                names.append(_vtk_frame(task))
                bar.update(1)
    group = VtkGroup(str((out / "particles").resolve()))
    for name, step in zip(names, dump.steps):
        # pyevtk stores the path relative to the .pvd, so that the folder can be moved
        group.addFile(
            filepath=str((folder / f"{name}.vtu").resolve()), sim_time=float(step * s["dt"])
        )
    group.save()
    return out / "particles.pvd"


# ---------------------------------------------------------------------------- all


def plot_all(
    out: str | Path,
    vtk: bool = False,
    *,
    formats: str | Sequence[str] = ("png",),
    times: str | Sequence[float] | None = None,
    quantity: str = "speed",
    jobs: int = 1,
    movie: bool = False,
    movie_format: str | None = None,
    progress: bool | None = None,
) -> list[Path]:
    """Every figure the run's outputs allow in each of ``formats``; the VTK series with
    ``vtk``; the movie with ``movie``. ``progress``: bars on stderr (None: when it is a
    terminal)."""
    out = Path(out)
    if not (out / outputs.SUMMARY).exists():
        raise SuspError(f"'{out}' is not the output folder of a run (no {outputs.SUMMARY})")
    formats = style.parse_formats(formats)
    if progress is None:
        progress = sys.stderr.isatty()
    s = analysis.summary(out)
    line_figures: list[Callable[[Path, tuple[str, ...]], list[Path]]] = [plot_profile]
    jeffery_bodies = []
    if s.get("bodies"):
        line_figures += [plot_body_heights, plot_surface_points]
        if analysis.shear_rate(s) != 0.0:
            for b in s["bodies"]:
                try:
                    analysis.aspect_ratio(b)
                except SuspError:
                    continue  # Jeffery's orbit is for spheroids
                jeffery_bodies.append(b["index"])
    paths: list[Path] = []
    with _bar(len(line_figures) + 2 * len(jeffery_bodies), "figures", progress) as bar:
        for draw in line_figures:
            paths += draw(out, formats)
            bar.update(1)
        for index in jeffery_bodies:
            paths += plot_jeffery(out, index, formats=formats)
            bar.update(2)
    paths += plot_fields(out, formats, times, quantity, progress=progress)
    if movie:
        paths.append(write_movie(out, quantity, movie_format, progress=progress))
    if vtk:
        paths.append(write_vtk(out, jobs=jobs, progress=progress))
    return paths


def plot_study_resolution(
    out: Path, rows: list[StudyRow], key: ErrorKey, order: float | None
) -> None:
    """A resolution study's error against wall time and against resolution (log-log):
    ``study_error_vs_time`` and ``study_error_vs_resolution``."""
    good = [(r, e) for r in rows if (e := r[key]) is not None]
    if not good:
        return
    label = {
        "period_rel_error": "|period error| [-]",
        "rotation_rel_error": r"|$\omega_y/(\dot\gamma/2) - 1$| [-]",
    }.get(key, "max $|v_x$ error$|/U$ [-]")
    along: tuple[tuple[Literal["wall_time_s", "resolution"], str, str], ...] = (
        ("wall_time_s", "study_error_vs_time", "wall time [s]"),
        ("resolution", "study_error_vs_resolution", "particles across H [-]"),
    )
    for x_key, name, xlabel in along:
        with style.applied():
            fig, ax = style.figure()
            x = [r[x_key] for r, _ in good]
            y = [abs(e) for _, e in good]
            ax.loglog(x, y, "o-")
            for (r, _), xi, yi in zip(good, x, y):
                ax.annotate(
                    str(r["resolution"]),
                    (xi, yi),
                    textcoords="offset points",
                    xytext=(4, 4),
                    fontsize=7,
                )
            ax.set_xlabel(xlabel)
            ax.set_ylabel(label)
            if order is not None:
                ax.set_title(f"observed order {order:.2f}")
            style.save(fig, out, name, ("png",))


def plot_study_box(
    out: Path,
    rows: list[StudyRow],
    scales: list[float],
    key: ErrorKey,
    fit: BoxExtrapolation | None,
) -> None:
    """A box study's error against (H/H0)^-BOX_EXPONENT with its extrapolation to an
    unbounded box: ``study_error_vs_box``."""
    from .study import BOX_EXPONENT

    good = [(s, e) for s, r in zip(scales, rows) if (e := r[key]) is not None]
    if not good:
        return
    with style.applied():
        fig, ax = style.figure()
        x = [s**-BOX_EXPONENT for s, _ in good]
        y = [100.0 * e for _, e in good]
        ax.plot(x, y, "o", label="runs")
        if fit is not None:
            grid = np.linspace(0.0, max(x), 50)
            ax.plot(
                grid,
                100.0 * (fit["error_unbounded"] + fit["coefficient"] * grid),
                "k--",
                label=f"fit, unbounded {100.0 * fit['error_unbounded']:+.2f} %",
            )
        ax.set_xlabel(f"(H/H$_0$)$^{{-{BOX_EXPONENT:g}}}$ [-]")
        ax.set_ylabel(
            {
                "period_rel_error": "period error [%]",
                "rotation_rel_error": "rotation rate error [%]",
            }.get(key, "error [%]")
        )
        ax.legend()
        style.save(fig, out, "study_error_vs_box", ("png",))
