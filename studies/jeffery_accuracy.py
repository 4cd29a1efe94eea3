"""Accuracy of a discretised spheroid's Jeffery orbit against eq. 28, and what it costs.

The prolate spheroid of the validation test (tests/test_validation_bodies.py): r_e = 1.5,
a = 2.25 mm, b = 1.5 mm, on the centre plane of a channel H = 15 mm high, box 12 x 8 mm
across (periodic), shear rate 2 1/s, nu = 2.67e-5 m^2/s (Re_p = gamma a^2/nu = 0.38), axis in
the flow-gradient plane from phi = -0.4 rad. Prints the half periods after the first passage
of phi = 0 against eq. 28, the rate fit of lammps_susp.analysis.jeffery (kappa: mean rotation
over gamma_dot/2; lambda: the strain's share, and the r_e it belongs to) and the wall time.

    python studies/jeffery_accuracy.py                       # resolution 30
    python studies/jeffery_accuracy.py --resolution 40 --end-time 8
    python studies/jeffery_accuracy.py --p0-factor 0 --box-scale 2
    python studies/jeffery_accuracy.py --viscosity-scale 2.3 --ly-scale 2 --end-time 8
    python studies/jeffery_accuracy.py --box-scale 2 --sound-speed-scale 0.5 --end-time 8
    python studies/jeffery_accuracy.py --lx-scale 1.6667 --ly-scale 2 --sound-speed-scale 0.5 \
        --dt 0.0025 --end-time 7.6
    python studies/jeffery_accuracy.py --box-scale 2 --sound-speed-scale 0.5 --phi0 -0.8
    python studies/jeffery_accuracy.py --lx-scale 1.6667 --ly-scale 2 --sound-speed-scale 0.5 \
        --dt 0.0025 --end-time 7.6 --p0-factor 0 --transport-factor 1

Resolution = lattice spacings across H (30: a = 4.5 dx, b = 3 dx). The fifth example is the
slow test's run (tests/test_validation_bodies.py), the sixth the CI test's; the start angle --phi0 decides which lattice sites the body takes, and the script
prints their second moments' aspect ratios. What the study found is in the manual (Bodies:
accuracy of discretised bodies).
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
# the checkout's lammps_susp before an installed copy (which may be older), and the
# benchmarks' helpers
sys.path[:0] = [str(HERE.parent), str(HERE.parent / "benchmarks")]

import couette_speed as cs  # noqa: E402  (machine(): the machine's description)

from lammps_susp import analysis, run, scene_from_dict, theory  # noqa: E402
from lammps_susp.geometry import build_geometry  # noqa: E402
from lammps_susp.numerics import sound_speed  # noqa: E402

HEIGHT, A, B, LX, LY = 0.015, 2.25e-3, 1.5e-3, 0.012, 0.008
SHEAR, NU, RHO = 2.0, 2.67e-5, 1000.0


def spheroid_scene(
    resolution: int,
    box_scale: float,
    height_scale: float,
    p0_factor: float | None,
    end_time: float,
    *,
    lx_scale: float | None = None,
    ly_scale: float | None = None,
    viscosity_scale: float = 1.0,
    sound_speed_scale: float = 1.0,
    phi0: float = -0.4,
    dt: float | None = None,
    transport_factor: float = 0.0,
) -> dict:
    """The scene; p0 = p0_factor rho0 c^2 with c the sound speed lammps-susp derives for it
    (times sound_speed_scale), or lammps-susp's default p0 when p0_factor is None.
    lx_scale, ly_scale: the box along x (flow), y (vorticity) times this, instead of
    box_scale; viscosity_scale: nu times this (Re_p divided by it); phi0: the axis's start
    angle (rad), which decides which lattice sites the body takes; dt: the time step (s), or
    lammps-susp's own; transport_factor: the transport velocity's background pressure p_b =
    factor rho0 c^2 ([fluid] transport_pressure; 0: off)."""
    h = HEIGHT * height_scale
    dx = HEIGHT / resolution
    # whole lattice spacings across the box, the centre on a lattice-cell corner
    lx = 2 * round(LX * (lx_scale or box_scale) / dx / 2) * dx
    ly = 2 * round(LY * (ly_scale or box_scale) / dx / 2) * dx
    fluid = {"density": RHO, "viscosity": RHO * NU * viscosity_scale, "initial_velocity": "couette"}
    data = {
        "scene": {"name": f"jeffery-accuracy-{resolution}"},
        "domain": {"lx": lx, "ly": ly, "height": h, "resolution": round(h / dx)},
        "fluid": fluid,
        "walls": {"speed": SHEAR * h / 2},
        # bodies and profiles every 0.02 s; the particle dump (not read) at start and end
        "run": {"end_time": end_time, "output_interval": 0.02, "particles_interval": end_time},
        "bodies": [
            {
                "shape": "spheroid",
                "a": A,
                "b": B,
                "center": [lx / 2, ly / 2, h / 2],
                "theta": math.pi / 2,
                "phi": phi0,
            }
        ],
    }
    if dt is not None:
        data["run"]["dt"] = dt
    c = sound_speed(scene_from_dict(data))[0] * sound_speed_scale
    if sound_speed_scale != 1.0:
        fluid["sound_speed"] = c
    if p0_factor is not None:
        fluid["background_pressure"] = p0_factor * RHO * c * c
    if transport_factor > 0.0:
        fluid["transport_pressure"] = transport_factor * RHO * c * c
    return data


def plane_shear(out: Path, height: float, shear: float, start: float) -> tuple[float, float]:
    """The fluid's mean x-velocity over planes (profile.csv), averaged from t = start on, as
    two shear rates over the walls' gamma_dot: the layer of bodies (the body and its periodic
    images; slopes within 2b/3 of the centre plane) and the fluid above and below it (from
    a + b/3 off the centre plane to b from the walls)."""
    p = analysis.profile(out)
    mean = p[p.time >= start].groupby("z").vx.mean()
    z, u = mean.index.to_numpy(), mean.to_numpy()
    off = np.abs(z - height / 2)
    layer = off <= 2 * B / 3
    outer = (off >= A + B / 3) & (off <= height / 2 - B)
    slope_layer = np.polyfit(z[layer], u[layer], 1)[0]
    # one slope per side: the mean velocity jumps across the layer
    sides = [outer & (z > height / 2), outer & (z < height / 2)]
    slope_outer = np.mean([np.polyfit(z[k], u[k], 1)[0] for k in sides])
    return slope_layer / shear, slope_outer / shear


def sampled_aspect_ratios(scene, phi0: float) -> tuple[float, float]:
    """Aspect ratios of the lattice body from its second moments, each particle's cell counted
    (a spheroid's are a^2/5 and b^2/5): the axis against the equatorial direction in the
    flow-gradient plane, and against the vorticity direction y."""
    dx = scene.domain.spacing
    x = build_geometry(scene).bodies[0].unwrapped
    x = x - x.mean(axis=0)
    axis = np.array([math.sin(phi0), 0.0, math.cos(phi0)])
    across = np.array([math.cos(phi0), 0.0, -math.sin(phi0)])
    moment = [np.mean((x @ e) ** 2) + dx * dx / 12 for e in (axis, across, np.eye(3)[1])]
    return math.sqrt(moment[0] / moment[1]), math.sqrt(moment[0] / moment[2])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--resolution", type=int, default=30, help="lattice spacings across H")
    parser.add_argument("--box-scale", type=float, default=1.0, help="box across x, y times this")
    parser.add_argument(
        "--lx-scale",
        type=float,
        default=None,
        help="box along x (flow) times this (default: --box-scale)",
    )
    parser.add_argument(
        "--ly-scale",
        type=float,
        default=None,
        help="box along y (vorticity) times this (default: --box-scale)",
    )
    parser.add_argument(
        "--viscosity-scale",
        type=float,
        default=1.0,
        help="viscosity times this (Re_p = 0.38 divided by it)",
    )
    parser.add_argument(
        "--sound-speed-scale",
        type=float,
        default=1.0,
        help="sound speed times the one lammps-susp derives (p0 follows c)",
    )
    parser.add_argument(
        "--height-scale",
        type=float,
        default=1.0,
        help="channel height times this (same shear rate)",
    )
    parser.add_argument(
        "--p0-factor",
        type=float,
        default=0.01,
        help="p0 = factor rho0 c^2 (default 0.01, as in the test; "
        "lammps-susp's own default is 0.05)",
    )
    parser.add_argument(
        "--transport-factor",
        type=float,
        default=0.0,
        help="the transport velocity's p_b = factor rho0 c^2 (default 0: off)",
    )
    parser.add_argument(
        "--phi0",
        type=float,
        default=-0.4,
        help="start angle of the axis, rad (default -0.4, as in the test)",
    )
    parser.add_argument(
        "--dt", type=float, default=None, help="time step, s (default: lammps-susp's)"
    )
    parser.add_argument("--end-time", type=float, default=4.4, help="s (4.4: one half period)")
    parser.add_argument("--np", type=int, default=2, help="MPI ranks")
    parser.add_argument("--out", type=Path, default=None, help="keep the run in this folder")
    args = parser.parse_args(argv)

    print(f"machine: {cs.machine()}")
    data = spheroid_scene(
        args.resolution,
        args.box_scale,
        args.height_scale,
        args.p0_factor,
        args.end_time,
        lx_scale=args.lx_scale,
        ly_scale=args.ly_scale,
        viscosity_scale=args.viscosity_scale,
        sound_speed_scale=args.sound_speed_scale,
        phi0=args.phi0,
        dt=args.dt,
        transport_factor=args.transport_factor,
    )
    in_plane, along_y = sampled_aspect_ratios(scene_from_dict(data), args.phi0)
    with tempfile.TemporaryDirectory() as tmp:
        out = args.out or Path(tmp) / "out"
        start = time.perf_counter()
        result = run(scene_from_dict(data), out, np=args.np, progress=False)
        wall = time.perf_counter() - start
        j = analysis.jeffery(out)
        start = j["passage_times"][0] if j["passage_times"] else 0.0
        layer, outer = plane_shear(out, data["domain"]["height"], SHEAR, start)
    s = result.summary
    half = theory.jeffery_period(A / B, SHEAR) / 2
    print(
        f"resolution {args.resolution}: a = {A / s['spacing']:.2f} dx, b = {B / s['spacing']:.2f} dx, "
        f"{s['bodies'][0]['n_particles']} body particles, {s['n_particles']['total']} in all, "
        f"box {data['domain']['lx'] * 1e3:.2f} x {data['domain']['ly'] * 1e3:.2f} x "
        f"{data['domain']['height'] * 1e3:.2f} mm, p0 = {s['background_pressure']:.4g} Pa, "
        f"c = {s['sound_speed']:.4g} m/s, Re_p = {SHEAR * A * A / (NU * args.viscosity_scale):.3g}, "
        f"{s['n_steps']} steps"
    )
    print(
        f"start angle {args.phi0:+.3f} rad: the lattice body's second moments give r_e = "
        f"{in_plane:.3f} in the flow-gradient plane, {along_y:.3f} against y (spheroid: "
        f"{A / B:.3f})"
    )
    times = j["passage_times"]
    for k in range(len(times) - 1):
        print(
            f"half period {k + 1}: {times[k + 1] - times[k]:.4f} s, eq. 28 {half:.4f} s, "
            f"{100 * ((times[k + 1] - times[k]) / half - 1):+.2f} %"
        )
    fit = j["rate_fit"]
    if fit:
        print(
            f"rate fit: kappa {fit['mean_rate_ratio']:.4f} (Jeffery 1), lambda "
            f"{fit['strain_coefficient']:.4f} (eq. 27: {theory.strain_coefficient(A / B):.4f}), "
            f"r_e of that lambda {fit['rate_aspect_ratio']:.3f}"
        )
    print(
        f"shear rate of the mean flow over planes, over gamma_dot: {layer:.3f} in the layer "
        f"of bodies, {outer:.3f} above and below it (from the first passage on)"
    )
    print(f"wall time {wall:.0f} s on {args.np} rank(s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
