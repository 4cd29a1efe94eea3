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
  viscous stress.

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
from collections.abc import Iterator
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

HERE = Path(__file__).resolve().parent
sys.path[:0] = [str(HERE.parent), str(HERE.parent / "benchmarks")]

import couette_speed as cs  # noqa: E402  (machine(): the machine's description)
from fixed_body_torque import launch, work_folder  # noqa: E402

from lammps_susp import theory  # noqa: E402
from lammps_susp.plan import prepare  # noqa: E402
from lammps_susp.render import render_input  # noqa: E402
from lammps_susp.scene import load_scene, scene_from_dict  # noqa: E402

DEFAULT_SCENE = HERE.parent / "examples" / "jeffery-accuracy-oblate.toml"
NEAR = 2.5  #: "near the body": within this many lattice spacings of a body's atom
FIELDS = "fix             sph_fields all pair "
DUMP = "dump            particles all custom "


def with_transport_force(text: str) -> str:
    """The rendered input with F~ (the pair style's transport_force) as three more columns of
    the particle dump."""
    k = text.index(FIELDS)
    end = text.index("\n", k)
    text = text[:end] + " transport_force 0" + text[end:]
    k = text.index(DUMP)
    end = text.index("\n", k)
    return text[:end] + " f_sph_fields[4] f_sph_fields[5] f_sph_fields[6]" + text[end:]


def frames(path: Path) -> Iterator[tuple[int, dict[str, int], np.ndarray]]:
    """(step, column index by name, rows) of each frame of a LAMMPS text dump."""
    with path.open() as f:
        while line := f.readline():
            if not line.startswith("ITEM: TIMESTEP"):
                continue
            step = int(f.readline())
            f.readline()
            n = int(f.readline())
            for _ in range(4):
                f.readline()
            names = f.readline().split()[2:]
            rows = np.loadtxt([f.readline() for _ in range(n)], ndmin=2)
            yield step, {name: i for i, name in enumerate(names)}, rows


def rms(values: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(values))))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("scene", nargs="?", default=str(DEFAULT_SCENE))
    parser.add_argument("--end-time", type=float, default=2.0, help="flow time [s]")
    parser.add_argument("--frame-interval", type=float, default=0.5, help="between frames [s]")
    parser.add_argument(
        "--transport-factor", type=float, help="p_b in units of rho0 c^2 (default: the scene's)"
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
        "A_over_mu_gamma"
    )
    with work_folder(args.keep, "transport-deviation-") as folder:
        out = Path(folder)
        (out / "input.lmp").write_text(with_transport_force(render_input(plan)))
        start = time.perf_counter()
        launch(out, args.np)
        mid = 0.5 * geo.height
        for step, col, rows in frames(out / "particles.lammpstrj"):
            if step == 0:
                continue
            kind = rows[:, col["type"]]
            fluid = rows[kind == 1]
            solid = rows[kind == 3]
            x = fluid[:, [col["x"], col["y"], col["z"]]]
            v = fluid[:, [col["vx"], col["vy"], col["vz"]]]
            force = fluid[:, [col[f"f_sph_fields[{k}]"] for k in (4, 5, 6)]]
            dv = np.linalg.norm(0.5 * num.dt * force / num.mass, axis=1)
            near = cKDTree(solid[:, [col["x"], col["y"], col["z"]]]).query(x)[0] < (
                NEAR * geo.spacing
            )
            disturbance = v.copy()
            disturbance[:, 0] -= shear * (x[:, 2] - mid) * np.sign(plan.scene.walls.top[0])
            extra = num.rest_density * np.linalg.norm(v, axis=1) * dv
            print(
                f"{step * num.dt:.4g} {rms(dv):.4g} {rms(dv[near]):.4g} "
                f"{rms(dv[near]) / scale:.4g} "
                f"{rms(np.linalg.norm(disturbance[near], axis=1)):.4g} "
                f"{rms(extra[near]) / (num.viscosity * shear):.4g}"
            )
        print(f"# {time.perf_counter() - start:.0f} s, {args.np} rank(s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
