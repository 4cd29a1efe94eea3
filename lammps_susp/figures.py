"""Figures of a run (matplotlib, PNG) and the velocity field as VTK for ParaView (pyevtk).

Reads only the output folder. ``lammps-susp plot OUT`` calls :func:`plot_all`.

* ``profile.png``: v_x(z) at several times against the exact start-up solution and the
  steady Couette line (paper, Fig. 11);
* ``bodies_height.png``: centre-of-mass height z(t)/H of every body (Fig. 12);
* ``jeffery_rate_bodyN.png``, ``jeffery_angle_bodyN.png``: for spheroids in shear (Fig. 7);
* ``surface_point.png``: height of the tip of each body's a-axis, with and without the
  centre of mass's motion (Fig. 8);
* ``streamlines.png``: streamlines of the fluid velocity on the x-z slice through the first
  body (or the box centre), from the last frame (Figs. 9, 13-15);
* ``vtk/particles_NNNN.vtu`` + ``particles.pvd``: every particle with its velocity, density,
  pressure, type (and body) at every output, a time series ParaView opens.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from . import analysis, outputs
from .errors import SuspError


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    _pyplot().close(fig)
    return path


def plot_profile(out: Path, n_times: int = 6) -> Path:
    """v_x(z) at up to ``n_times`` output times, simulation against theory."""
    plt = _pyplot()
    s = analysis.summary(out)
    df = analysis.profile_vs_theory(out)
    times = np.unique(df.time)
    picks = times[np.unique(np.linspace(0, len(times) - 1, n_times).round().astype(int))]
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for k, t in enumerate(picks):
        g = df[np.isclose(df.time, t)]
        color = plt.cm.viridis(k / max(1, len(picks) - 1))
        ax.plot(g.vx, g.z / s["height"], "o", ms=3, color=color, label=f"t = {t:.3g} s")
        ax.plot(g.vx_exact, g.z / s["height"], "-", lw=1, color=color)
    w = s["wall_velocity"]
    ax.plot([w["bottom"][0], w["top"][0]], [0, 1], "k--", lw=1, label="steady Couette")
    ax.set_xlabel("v_x [m/s]")
    ax.set_ylabel("z / H")
    ax.set_title("velocity profile: points simulation, lines exact start-up")
    ax.legend(fontsize=7)
    return _save(fig, out / "profile.png")


def plot_body_heights(out: Path) -> Path:
    plt = _pyplot()
    s = analysis.summary(out)
    df = analysis.bodies(out)
    fig, ax = plt.subplots(figsize=(6, 4))
    for body, g in df.groupby("body"):
        ax.plot(g.time, g.z / s["height"], label=f"body {body}")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("z_com / H")
    ax.legend(fontsize=8)
    return _save(fig, out / "bodies_height.png")


def plot_surface_points(out: Path) -> Path:
    """Height of the tip of each body's a-axis (body-frame point (a, 0, 0))."""
    plt = _pyplot()
    s = analysis.summary(out)
    fig, ax = plt.subplots(figsize=(6, 4))
    for b in s["bodies"]:
        tip = analysis.surface_point(out, (b["half_axes"][0], 0.0, 0.0), b["index"])
        traj = analysis.body_trajectory(out, b["index"])
        ax.plot(tip.time, tip.z / s["height"], label=f"body {b['index']}: tip")
        ax.plot(tip.time, (tip.z - traj.z + traj.z.iloc[0]) / s["height"], "--",
                label=f"body {b['index']}: tip - centre motion")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("z / H")
    ax.legend(fontsize=7)
    return _save(fig, out / "surface_point.png")


def velocity_slice(out: Path, frame: int = -1):
    """Fluid velocity binned on an x-z grid of one lattice spacing in the slab 1.5 spacings
    thick through the first body's centre (or the box centre): (x, z, vx, vz, body points,
    time); cells without fluid are masked."""
    s = analysis.summary(out)
    u = analysis.particles(out)
    ts = u.trajectory[frame]
    pos, vel = ts.positions, ts.velocities
    types = u.atoms.types.astype(int)
    (x0, x1), (y0, y1), _ = s["box"]
    if s.get("bodies"):
        traj = analysis.body_trajectory(out, s["bodies"][0]["index"])
        y_slice = traj.y.iloc[frame] % (y1 - y0)
    else:
        y_slice = 0.5 * (y0 + y1)
    dy = np.abs(pos[:, 1] - y_slice)
    dy = np.minimum(dy, (y1 - y0) - dy)
    slab = dy < 0.75 * s["spacing"]
    fluid = slab & (types == 1)
    nx = max(2, int(round((x1 - x0) / s["spacing"])))
    nz = max(2, int(round(s["height"] / s["spacing"])))
    xe = np.linspace(x0, x1, nx + 1)
    ze = np.linspace(0.0, s["height"], nz + 1)
    count, _, _ = np.histogram2d(pos[fluid, 0], pos[fluid, 2], bins=(xe, ze))
    sum_vx, _, _ = np.histogram2d(pos[fluid, 0], pos[fluid, 2], bins=(xe, ze),
                                  weights=vel[fluid, 0])
    sum_vz, _, _ = np.histogram2d(pos[fluid, 0], pos[fluid, 2], bins=(xe, ze),
                                  weights=vel[fluid, 2])
    with np.errstate(invalid="ignore", divide="ignore"):
        vx, vz = sum_vx / count, sum_vz / count
    solid = slab & (types >= 3)
    xc, zc = 0.5 * (xe[1:] + xe[:-1]), 0.5 * (ze[1:] + ze[:-1])
    return (xc, zc, np.ma.masked_invalid(vx.T), np.ma.masked_invalid(vz.T),
            pos[solid][:, [0, 2]], ts.time)


def plot_streamlines(out: Path) -> Path:
    plt = _pyplot()
    s = analysis.summary(out)
    x, z, vx, vz, solid, time = velocity_slice(out)
    length = s["box"][0][1] - s["box"][0][0]
    fig, ax = plt.subplots(figsize=(7, 7 * s["height"] / length + 1))
    speed = np.hypot(vx, vz)
    ax.streamplot(x, z, vx, vz, color=speed, cmap="viridis", density=1.2, linewidth=0.8)
    if len(solid):
        ax.plot(solid[:, 0], solid[:, 1], "k.", ms=2)
    ax.set_xlim(s["box"][0][0], s["box"][0][1])
    ax.set_ylim(0.0, s["height"])
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m]")
    ax.set_title(f"fluid velocity on the x-z slice, t = {time:.4g} s")
    ax.set_aspect("equal")
    return _save(fig, out / "streamlines.png")


def write_vtk(out: Path) -> Path:
    """Every dump frame as a .vtu point cloud, and particles.pvd listing them with times."""
    from pyevtk.hl import pointsToVTK
    from pyevtk.vtk import VtkGroup

    u = analysis.particles(out)
    folder = out / "vtk"
    folder.mkdir(exist_ok=True)
    group = VtkGroup(str((out / "particles").resolve()))
    types = np.ascontiguousarray(u.atoms.types.astype(np.int32))
    ids = np.ascontiguousarray(u.atoms.ids.astype(np.int64))
    for k, ts in enumerate(u.trajectory):
        pos = np.ascontiguousarray(ts.positions, dtype=np.float64)
        vel = np.ascontiguousarray(ts.velocities, dtype=np.float64)
        data = {"velocity": (np.ascontiguousarray(vel[:, 0]), np.ascontiguousarray(vel[:, 1]),
                             np.ascontiguousarray(vel[:, 2])),
                "type": types, "id": ids}
        for name in ("density", "pressure", "solid_fraction", "mol"):
            if name in ts.data:
                data[name] = np.ascontiguousarray(ts.data[name], dtype=np.float64)
        name = f"particles_{k:04d}"
        pointsToVTK(str(folder / name), np.ascontiguousarray(pos[:, 0]),
                    np.ascontiguousarray(pos[:, 1]), np.ascontiguousarray(pos[:, 2]), data=data)
        # pyevtk stores the path relative to the .pvd, so that the folder can be moved
        group.addFile(filepath=str((folder / f"{name}.vtu").resolve()), sim_time=float(ts.time))
    group.save()
    return out / "particles.pvd"


def plot_all(out: str | Path, vtk: bool = True) -> list[Path]:
    """Every figure the run's outputs allow, and the VTK series."""
    out = Path(out)
    if not (out / outputs.SUMMARY).exists():
        raise SuspError(f"'{out}' is not the output folder of a run (no {outputs.SUMMARY})")
    s = analysis.summary(out)
    paths = [plot_profile(out), plot_streamlines(out)]
    if s.get("bodies"):
        paths += [plot_body_heights(out), plot_surface_points(out)]
        if analysis.shear_rate(s) != 0.0:
            for b in s["bodies"]:
                try:
                    analysis.aspect_ratio(b)
                except SuspError:
                    continue  # Jeffery's orbit is for spheroids
                paths += analysis.plot_jeffery(out, b["index"])
    if vtk:
        paths.append(write_vtk(out))
    return paths
