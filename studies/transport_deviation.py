"""How far the transport velocity departs from the fluid's velocity next to a body, and how
large the extra stress that lammps-susp leaves out of the momentum equation is there.

With ``transport p_b`` a fluid atom moves with v~ = v + dt/2 F~/m (F~ the force of the
background pressure alone; pair_style sph/adami, fix sph/adami/transport). Adami, Hu and
Adams (2013) keep the momentum flux of that difference, the extra stress A = rho v (v~ - v),
in the momentum equation; sph/adami leaves it out. This script runs the scene (the
rendered input, with F~ added to the particle dump), and for each particle frame after the
first prints, over all fluid atoms and over those within 2.5 lattice spacings of a body's
atom:

* the rms of |v~ - v| = dt/2 |F~|/m, also over gamma_dot b (the shear rate times the body's
  largest half-axis, the velocity scale of its disturbance flow);
* the rms of the disturbance velocity |v - v_couette| near the body, for comparison;
* the rms of rho |v| |v~ - v| near the body over mu gamma_dot: the extra stress against the
  viscous stress;
* the torque about y (the vorticity axis) that the extra stress, were it kept, would put on
  the body directly: each fluid atom i next to a body atom j pushes it by
  -(1/n_i^2 + 1/n_j^2) 1/2 A_i . e_ij dW/dr (Adami et al.'s term; A_j = 0 for a solid
  atom), with the body's orientation phi from its atoms' principal axis. At the end the
  torques from --fit-from on are fitted as T0 + T2 cos 2phi + T2' sin 2phi: T2 against the
  strain torque c gamma_dot/2 of the body (fixed_body_torque.py) is the share of lambda that
  the term would move directly (its effect through the flow it changes is not in it).

    python studies/transport_deviation.py                       # the oblate accuracy scene
    python studies/transport_deviation.py examples/jeffery-accuracy-prolate.toml --end-time 2
    python studies/transport_deviation.py SCENE --transport-factor 16

What it found is on the manual's Bodies page ("The transport velocity's strength").
"""

from __future__ import annotations

import argparse
import copy
import sys
import time
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

HERE = Path(__file__).resolve().parent
sys.path[:0] = [str(HERE.parent), str(HERE.parent / "benchmarks")]

import couette_speed as cs  # noqa: E402  (machine(): the machine's description)
from fixed_body_torque import fit_two_phi, launch, sampled_phi, work_folder  # noqa: E402

from lammps_susp import kernel, theory  # noqa: E402
from lammps_susp.dump import Dump  # noqa: E402
from lammps_susp.plan import prepare  # noqa: E402
from lammps_susp.render import render_input  # noqa: E402
from lammps_susp.scene import load_scene, scene_from_dict  # noqa: E402

DEFAULT_SCENE = HERE.parent / "examples" / "jeffery-accuracy-oblate.toml"
NEAR = 2.5  #: "near the body": within this many lattice spacings of a body's atom
FIELDS = "fix             sph_fields all pair "
DUMP = "dump            particles all custom "
#: the dump's columns of F~: the fields' 4th-6th (density, pressure, solid_fraction first)
TRANSPORT_FORCE = tuple(f"f_sph_fields[{k}]" for k in (4, 5, 6))


def with_transport_force(text: str) -> str:
    """The rendered input with F~ (the pair style's transport_force) as three more columns of
    the particle dump."""
    k = text.index(FIELDS)
    end = text.index("\n", k)
    text = text[:end] + " transport_force 0" + text[end:]
    k = text.index(DUMP)
    end = text.index("\n", k)
    return text[:end] + " " + " ".join(TRANSPORT_FORCE) + text[end:]


def columns(frame: dict[str, np.ndarray], names: tuple[str, ...], rows: np.ndarray) -> np.ndarray:
    """The named columns of a dump frame (lammps_susp.dump.Dump.frame) for the chosen rows."""
    return np.column_stack([frame[name][rows] for name in names])


def rms(values: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(values))))


def extra_stress_torque(
    fluid: dict[str, np.ndarray], solid: dict[str, np.ndarray], support: float
) -> float:
    """The torque about y on the body's centre of mass of the extra stress rho v (v~ - v) of
    the fluid atoms on the body's atoms (arrays x, v, dv (v~ - v), rho, n)."""
    offsets = solid["x"] - solid["x"].mean(axis=0)
    tree = cKDTree(fluid["x"])
    force = np.zeros_like(solid["x"])
    for j, neighbours in enumerate(tree.query_ball_point(solid["x"], support)):
        if not neighbours:
            continue
        i = np.asarray(neighbours)
        d = fluid["x"][i] - solid["x"][j]
        r = np.linalg.norm(d, axis=1)
        keep = r > 0.0
        i, d, r = i[keep], d[keep], r[keep]
        e = d / r[:, None]
        rho = fluid["rho"][i]
        a_dot_e = rho[:, None] * fluid["v"][i] * np.sum(fluid["dv"][i] * e, axis=1)[:, None]
        weight = (1.0 / fluid["n"][i] ** 2 + 1.0 / solid["n"][j] ** 2) * kernel.dw(r, support)
        force[j] = -np.sum(0.5 * a_dot_e * weight[:, None], axis=0)
    return float(np.sum(offsets[:, 2] * force[:, 0] - offsets[:, 0] * force[:, 2]))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("scene", nargs="?", default=str(DEFAULT_SCENE))
    parser.add_argument("--end-time", type=float, default=2.0, help="flow time [s]")
    parser.add_argument("--frame-interval", type=float, default=0.5, help="between frames [s]")
    parser.add_argument(
        "--transport-factor", type=float, help="p_b in units of rho0 c^2 (default: the scene's)"
    )
    parser.add_argument(
        "--fit-from", type=float, default=0.5, help="the torque fit's first time [s]"
    )
    parser.add_argument("--np", type=int, default=1, help="MPI ranks")
    parser.add_argument("--keep", help="folder for the run (default: a temporary one)")
    args = parser.parse_args(argv)

    data = copy.deepcopy(load_scene(args.scene).data)
    data["run"].update(end_time=args.end_time, particles_interval=args.frame_interval)
    if args.transport_factor is not None:
        c = prepare(scene_from_dict(data)).numerics.sound_speed
        rho0 = data["fluid"]["density"]
        data["fluid"]["transport_pressure"] = args.transport_factor * rho0 * c * c
    plan = prepare(scene_from_dict(data))
    num, geo = plan.numerics, plan.geometry
    if num.transport_pressure <= 0.0:
        raise SystemExit(f"{args.scene}: the scene has no transport velocity")
    shear = abs(theory.shear_rate(plan.scene.walls.top, plan.scene.walls.bottom, geo.height))
    half_axis = max(max(b.body.half_axes) for b in geo.bodies)
    scale = shear * half_axis
    print(f"# {cs.machine()}")
    print(
        f"# {args.scene}: p_b {num.transport_pressure:.4g} Pa "
        f"({num.transport_pressure / (num.rest_density * num.sound_speed**2):.3g} rho0 c^2), "
        f"dt {num.dt:.4g} s, gamma_dot b = {scale:.4g} m/s, mu gamma_dot = "
        f"{num.viscosity * shear:.4g} Pa"
    )
    print(
        "time_s rms_dv_all rms_dv_near rms_dv_near_over_gamma_b rms_disturbance_near "
        "A_over_mu_gamma torque_A_y phi"
    )
    fits = []
    with work_folder(args.keep, "transport-deviation-") as folder:
        out = Path(folder)
        (out / "input.lmp").write_text(with_transport_force(render_input(plan)))
        start = time.perf_counter()
        launch(out, args.np)
        mid = 0.5 * geo.height
        dump = Dump(out / "particles.lammpstrj")
        a, b = geo.bodies[0].body.half_axes[:2]
        for k, step in enumerate(dump.steps):
            if step == 0:
                continue
            frame = dump.frame(k)
            fluid, solid = frame["type"] == 1, frame["type"] == 3
            x = columns(frame, ("x", "y", "z"), fluid)
            v = columns(frame, ("vx", "vy", "vz"), fluid)
            x_solid = columns(frame, ("x", "y", "z"), solid)
            force = columns(frame, TRANSPORT_FORCE, fluid)
            dv_vector = 0.5 * num.dt * force / num.mass
            dv = np.linalg.norm(dv_vector, axis=1)
            near = cKDTree(x_solid).query(x)[0] < NEAR * geo.spacing
            disturbance = v.copy()
            disturbance[:, 0] -= shear * (x[:, 2] - mid) * np.sign(plan.scene.walls.top[0])
            extra = num.rest_density * np.linalg.norm(v, axis=1) * dv
            rho = frame["density"][fluid]
            torque = extra_stress_torque(
                {"x": x, "v": v, "dv": dv_vector, "rho": rho, "n": rho / num.mass},
                {"x": x_solid, "n": frame["density"][solid] / num.mass},
                geo.support,
            )
            phi = sampled_phi(x_solid, 0.0, a / b)
            t = step * num.dt
            fits.append((t, torque, phi))
            print(
                f"{t:.4g} {rms(dv):.4g} {rms(dv[near]):.4g} "
                f"{rms(dv[near]) / scale:.4g} "
                f"{rms(np.linalg.norm(disturbance[near], axis=1)):.4g} "
                f"{rms(extra[near]) / (num.viscosity * shear):.4g} {torque:.4g} {phi:.4f}"
            )
        print(f"# {time.perf_counter() - start:.0f} s, {args.np} rank(s)")
    late = np.array([row for row in fits if row[0] >= args.fit_from * (1 - 1e-9)])
    if len(late) >= 3:
        coef = fit_two_phi(late[:, 2], late[:, 1])
        print(
            f"# extra stress's torque on the body from t = {args.fit_from:g} s: T0 "
            f"{coef[0]:.4g}, T2 {coef[1]:.4g} (cos 2phi), T2' {coef[2]:.4g} (sin 2phi) N m"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
