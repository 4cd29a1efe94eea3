"""The torque on a spheroid held fixed in the shear flow, at two orientations a quarter turn
apart: the strain coefficient of Jeffery's rate without the body's own rotation.

For a body turning at Omega in a shear flow of vorticity gamma_dot/2 and strain rate
gamma_dot/2, Stokes flow makes the torque linear: T = a gamma_dot/2 - b Omega + c gamma_dot/2
cos 2 phi. The torque-free body turns at dphi/dt = gamma_dot/2 kappa (1 + lambda cos 2 phi)
with kappa = a/b and lambda = c/a (eq. 27's form): lambda is a property of the torque on a
body that does not turn, which this script measures directly. Held fixed at phi_0 and at
phi_0 + pi/2 (the same lattice sites turned a quarter about y, when the body's centre is a
lattice cell's centre), T_1 - T_2 = 2 c gamma_dot/2 cos 2 phi_0 and T_1 + T_2 = 2 a gamma_dot/2:

    lambda_fixed = (T_1 - T_2) / ((T_1 + T_2) cos 2 phi_0)

to be compared with the rate fit of the free body (lammps-susp analyze) and with Jeffery's
(r_e^2 - 1)/(r_e^2 + 1). phi_0 here is the orientation of the body's particles (their
principal axis), which on the lattice differs from the scene's phi by a few degrees. The
scene's input is rendered by lammps-susp and changed here only to hold the body: no fix
rigid/small, the body's particles at rest, the torque about the body's centre of mass
summed over its particles (which sph/adami gives the fluid's force).

    python studies/fixed_body_torque.py                                   # the CI prolate
    python studies/fixed_body_torque.py examples/jeffery-accuracy-oblate.toml
    python studies/fixed_body_torque.py --viscous central --np 2
    python studies/fixed_body_torque.py --turn --in-shear --end-time 3.6 --split 23

With ``--split`` the atoms are written every that many steps and LAMMPS reruns those frames
(``rerun``) with the scene's viscosity and with none: the torque of the pressure terms alone,
and the viscous term's as the difference.

Runs 2 s of flow per orientation (the torque averaged over the last 0.5 s); what it found is
on the manual's Bodies page.
"""

from __future__ import annotations

import argparse
import contextlib
import copy
import math
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
# the checkout's lammps_susp before an installed copy (which may be older), and the
# benchmarks' helpers
sys.path[:0] = [str(HERE.parent), str(HERE.parent / "benchmarks")]

import couette_speed as cs  # noqa: E402  (machine(): the machine's description)

from lammps_susp import environment, theory  # noqa: E402
from lammps_susp.plan import prepare  # noqa: E402
from lammps_susp.render import render_input  # noqa: E402
from lammps_susp.scene import Scene, load_scene, scene_from_dict  # noqa: E402

#: the lines of the rendered input that move the bodies or record their rigid motion
RIGID_LINES = (
    "fix             rigid_bodies ",
    "compute         body_state ",
    "dump            bodies ",
    "dump_modify     bodies ",
)


def held_input(
    text: str, center: list[float], every: int, viscous: str, turn: float | None = None
) -> str:
    """The rendered input with the body held at rest (or turned about y at ``turn`` rad/s,
    by fix move) and its torque about ``center`` (about y, the vorticity axis) averaged and
    written every ``every`` steps to torque.dat."""
    kept = [line for line in text.splitlines() if not line.startswith(RIGID_LINES)]
    text = "\n".join(kept) + "\n"
    if viscous != "morris":
        marker = "pair_style      sph/adami "
        k = text.index(marker)
        end = text.index("\n", k)
        text = text[:end] + f" viscous {viscous}" + text[end:]
    xc, _, zc = center
    motion = "velocity        bodies set 0.0 0.0 0.0 units box\n"
    if turn is not None:
        motion += (
            f"fix             turn bodies move rotate {xc!r} {center[1]!r} {zc!r} 0 1 0 "
            f"{2 * math.pi / turn!r} units box\n"
        )
    hold = (
        "# the body held at rest or turned (study: fixed_body_torque.py)\n"
        + motion
        + f"variable        torque_y atom (z-{zc!r})*fx-(x-{xc!r})*fz\n"
        "compute         torque bodies reduce sum v_torque_y\n"
        f"fix             torque_out all ave/time 1 {every} {every} c_torque "
        "file ${out}/torque.dat\n\n# ---- output"
    )
    return text.replace("# ---- output", hold, 1)


RUN_LINE = 'if              "${driver} == no" then "run '
#: the viscosity the pressure-only rerun gives the pair style (it takes only mu > 0)
NO_VISCOSITY = 1e-30


def launch(out: Path, np_ranks: int, name: str = "input.lmp") -> None:
    """Run LAMMPS on ``out/name`` in ``out``."""
    environment.prepare()
    lmp = Path(sys.executable).parent / "lmp"
    launcher = environment.mpirun()
    log = Path(name).stem + ".log"
    cmd = [str(lmp), "-in", name, "-var", "out", str(out), "-nocite", "-log", log]
    if np_ranks > 1 and launcher is not None:
        cmd = [str(launcher), "-np", str(np_ranks), *cmd]
    proc = subprocess.run(cmd, cwd=out, capture_output=True, text=True)
    if proc.returncode != 0:
        raise SystemExit(f"LAMMPS failed in {out}: {proc.stdout[-800:]}{proc.stderr[-800:]}")


def rerun_input(text: str, mu: float | None, name: str) -> str:
    """The held input re-evaluating the frames of frames.lammpstrj (rerun) with the pair
    style's viscosity ``mu`` (None: the scene's), writing each frame's torque to ``name``
    and the forces on the body's atoms to NAME_atoms.lammpstrj."""
    kept = [
        line
        for line in text.splitlines()
        if not line.startswith(
            (RUN_LINE, "fix             torque_out ", "dump            ", "dump_modify ")
        )
    ]
    text = "\n".join(kept) + "\n"
    if mu is not None:
        start = text.index(" mu ", text.index("pair_style      sph/adami ")) + 4
        end = text.index(" ", start)
        text = text[:start] + repr(mu) + text[end:]
    stem = Path(name).stem
    return text + (
        f'fix             torque_print all print 1 "$(step) $(c_torque:%.12g)" file '
        f"${{out}}/{name} screen no\n"
        f"dump            body_forces bodies custom 1 ${{out}}/{stem}_atoms.lammpstrj "
        "id x y z fx fy fz\n"
        "dump_modify     body_forces format float %.17g sort id\n"
        "rerun           ${out}/frames.lammpstrj dump x y z vx vy vz\n"
    )


def run_held(
    data: dict,
    out: Path,
    np_ranks: int,
    viscous: str,
    turn: float | None = None,
    split_every: int | None = None,
) -> tuple[np.ndarray, np.ndarray, int, np.ndarray | None]:
    """Run the scene ``data`` with its body held (or turned at ``turn`` rad/s); the times
    and torques of torque.dat and the body's particle count. With ``split_every`` the atoms
    are also written every that many steps, and two reruns of those frames give the torque
    with the scene's viscosity and with none (the pressure's part): rows of time, torque,
    pressure's torque (else None)."""
    scene = scene_from_dict(data)
    plan = prepare(scene)
    body = plan.geometry.bodies[0]
    text = held_input(
        render_input(plan),
        body.center_of_mass.tolist(),
        plan.numerics.output_every,
        viscous,
        turn,
    )
    run_text = text
    if split_every is not None:
        k = text.index(RUN_LINE)
        frames_dump = (
            f"dump            frames all custom {split_every} ${{out}}/frames.lammpstrj "
            "id type x y z vx vy vz\ndump_modify     frames format float %.17g\n"
        )
        run_text = text[:k] + frames_dump + text[k:]
    out.mkdir(parents=True, exist_ok=True)
    (out / "input.lmp").write_text(run_text)
    launch(out, np_ranks)
    rows = np.loadtxt(out / "torque.dat", comments="#")
    t, torque = rows[:, 0] * plan.numerics.dt, rows[:, 1]
    if split_every is None:
        return t, torque, body.n_particles, None
    parts = []
    for mu, name in ((None, "torque_full.dat"), (NO_VISCOSITY, "torque_pressure.dat")):
        (out / f"rerun_{name[:-4]}.lmp").write_text(rerun_input(text, mu, name))
        launch(out, np_ranks, f"rerun_{name[:-4]}.lmp")
        parts.append(np.loadtxt(out / name, comments="#", ndmin=2))
    full, pressure = parts
    split = np.column_stack([full[:, 0] * plan.numerics.dt, full[:, 1], pressure[:, 1]])
    return t, torque, body.n_particles, split


@contextlib.contextmanager
def work_folder(keep: str | None, prefix: str) -> Iterator[str]:
    """The runs' folder: ``keep`` (made, refused if it holds files), else a temporary one."""
    if keep is None:
        with tempfile.TemporaryDirectory(prefix=prefix) as tmp:
            yield tmp
        return
    folder = Path(keep)
    if folder.exists() and any(folder.iterdir()):
        raise SystemExit(f"--keep {keep}: the folder holds files already; give an empty one")
    folder.mkdir(parents=True, exist_ok=True)
    yield str(folder)


def sampled_phi(positions: np.ndarray, nominal: float, r_e: float) -> float:
    """The orientation phi of the body's axis as its particles have it: the principal axis
    of their second moments in the flow-gradient plane (x, z; the axis is (sin phi, 0,
    cos phi)), the largest moment's for a prolate body, the smallest's for an oblate one,
    taken within pi/2 of ``nominal``. On a lattice it differs from the scene's phi by a few
    degrees, which turns part of a cos 2phi torque into a sin 2phi one if not accounted for."""
    d = positions - positions.mean(axis=0)
    w, v = np.linalg.eigh(d.T @ d)
    axis = v[:, -1] if r_e >= 1.0 else v[:, 0]
    phi = math.atan2(axis[0], axis[2])
    return phi + math.pi * round((nominal - phi) / math.pi)


def last_quarter(t: np.ndarray, torque: np.ndarray) -> tuple[float, float]:
    last = t >= 0.75 * t[-1]
    return float(torque[last].mean()), float(torque[last].std())


def fit_two_phi(phi: np.ndarray, torque: np.ndarray) -> np.ndarray:
    """T = c0 + c1 cos 2phi + c2 sin 2phi by least squares: the coefficients and the
    residual's standard deviation."""
    design = np.column_stack([np.ones_like(phi), np.cos(2 * phi), np.sin(2 * phi)])
    coef, *_ = np.linalg.lstsq(design, torque, rcond=None)
    residual = torque - design @ coef
    return np.append(coef, residual.std())


def fit_orientation(t: np.ndarray, torque: np.ndarray, phi0: float, omega: float) -> np.ndarray:
    """fit_two_phi after the first 0.5 s, phi = phi0 + omega t."""
    keep = t >= 0.5
    return fit_two_phi(phi0 + omega * t[keep], torque[keep])


def coef_text(coef: np.ndarray) -> str:
    return (
        f"{coef[0]:.6g} + {coef[1]:.6g} cos 2phi + {coef[2]:.6g} sin 2phi N m "
        f"(residual sd {coef[3]:.2g} N m)"
    )


def turning(scene: Scene, base: dict, phi0: float, omega: float, args: argparse.Namespace) -> int:
    """The body turned about y at ``omega`` in fluid at rest between walls at rest (or, with
    --in-shear, in the scene's shear flow): the torque against the orientation phi = phi0 +
    omega t, fitted (after the first 0.5 s) by T = T0 (1 + beta cos 2 phi + beta' sin 2 phi).
    At rest T0 = -b0 omega; in Stokes flow and an unbounded fluid b does not depend on phi
    (beta = 0), and a beta turns the free body's strain coefficient from c/a into about
    c/a - beta. In the shear flow, superposition makes T = a gamma_dot/2 - b0 omega +
    c gamma_dot/2 cos 2 phi (the held body's a and c)."""
    data = copy.deepcopy(base)
    if not args.in_shear:
        data["walls"] = {"speed": 0.0}
        data["fluid"].pop("initial_velocity", None)
    data["run"]["end_time"] = args.end_time
    where = "in the shear flow" if args.in_shear else "in fluid at rest"
    print(
        f"# {scene.name}: turned at {omega:g} rad/s from phi_0 = {phi0:g} {where}, "
        f"viscous {args.viscous}, {args.end_time:g} s, {args.np} rank(s); {cs.machine()}"
    )
    with work_folder(args.keep, "turned-body-") as tmp:
        start = time.perf_counter()
        t, torque, n, split = run_held(
            data, Path(tmp) / "turn", args.np, args.viscous, turn=omega, split_every=args.split
        )
        wall = time.perf_counter() - start
    coef = fit_orientation(t, torque, phi0, omega)
    print(f"{n} particles, {wall:.0f} s: T = {coef_text(coef)}")
    if split is not None:
        parts = {
            "rerun, all": split[:, 1],
            "pressure": split[:, 2],
            "viscous": split[:, 1] - split[:, 2],
        }
        for label, values in parts.items():
            print(f"  {label}: T = {coef_text(fit_orientation(split[:, 0], values, phi0, omega))}")
    if not args.in_shear:
        print(
            f"b0 = {-coef[0] / omega:.6g} N m s, beta = {coef[1] / coef[0]:.4f}, "
            f"beta' = {coef[2] / coef[0]:.4f}"
        )
    return 0


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument(
        "scene", nargs="?", default=str(HERE.parent / "examples/jeffery-accuracy-prolate.toml")
    )
    p.add_argument("--end-time", type=float, default=2.0, help="seconds of flow per orientation")
    p.add_argument("--np", type=int, default=2, help="MPI ranks")
    p.add_argument(
        "--viscous",
        choices=("morris", "central"),
        default="morris",
        help="the pair style's viscous term (central: at a third of the time step)",
    )
    p.add_argument(
        "--turn",
        action="store_true",
        help="instead: the body turned at gamma_dot/2 in fluid at rest (walls at rest), the "
        "torque against the orientation",
    )
    p.add_argument(
        "--in-shear",
        action="store_true",
        help="with --turn: turned in the scene's shear flow instead of fluid at rest",
    )
    p.add_argument(
        "--split",
        type=int,
        metavar="STEPS",
        help="also write the atoms every STEPS steps and rerun those frames with the scene's "
        "viscosity and with none: the torque's pressure and viscous parts",
    )
    p.add_argument(
        "--keep",
        metavar="FOLDER",
        help="run in FOLDER (new or empty) and keep the inputs, logs, torques and frames",
    )
    args = p.parse_args(argv)

    scene = load_scene(args.scene)
    base = copy.deepcopy(scene.data)
    body = base["bodies"][0]
    nominal = float(body.get("phi", 0.0))
    r_e = body["a"] / body["b"]
    phi0 = sampled_phi(prepare(scene).geometry.bodies[0].unwrapped, nominal, r_e)
    print(
        f"# the body's particles put its axis at phi = {phi0:.4f} (the scene's phi: {nominal:g}); "
        "the fits use the particles'"
    )
    base["run"] = {
        **base.get("run", {}),
        "end_time": args.end_time,
        "particles_interval": args.end_time,
    }
    if args.viscous == "central":
        base["run"]["dt"] = prepare(scene).numerics.dt / 3.0
    shear = theory.shear_rate(scene.walls.top, scene.walls.bottom, scene.domain.height)
    if args.turn:
        return turning(scene, base, phi0, shear / 2, args)
    print(
        f"# {scene.name}: r_e = {r_e:g}, phi_0 = {phi0:g}, viscous {args.viscous}, "
        f"{args.end_time:g} s of flow per orientation, {args.np} rank(s); {cs.machine()}"
    )
    torques: list[float] = []
    pressure_torques: list[float] = []
    viscous_torques: list[float] = []
    with work_folder(args.keep, "fixed-body-") as tmp:
        for k, phi in enumerate((nominal, nominal + math.pi / 2)):
            data = copy.deepcopy(base)
            data["bodies"][0]["phi"] = phi
            start = time.perf_counter()
            times, torque, n, split = run_held(
                data, Path(tmp) / f"phi{k}", args.np, args.viscous, split_every=args.split
            )
            mean, std = last_quarter(times, torque)
            wall = time.perf_counter() - start
            torques.append(mean)
            print(
                f"phi = {phi:+.4f}: {n} particles, torque {mean:.6g} N m (sd {std:.2g} over "
                f"the last quarter), {wall:.0f} s"
            )
            if split is not None:
                full, _ = last_quarter(split[:, 0], split[:, 1])
                pressure, _ = last_quarter(split[:, 0], split[:, 2])
                pressure_torques.append(pressure)
                viscous_torques.append(full - pressure)
                print(
                    f"  rerun frames: torque {full:.6g} N m, the pressure's {pressure:.6g}, "
                    f"the viscous term's {full - pressure:.6g}"
                )
    jeffery = (r_e**2 - 1) / (r_e**2 + 1)
    cos2 = math.cos(2 * phi0)
    t1, t2 = torques
    print(
        f"lambda held fixed: {(t1 - t2) / ((t1 + t2) * cos2):.4f} (Jeffery {jeffery:.4f}); "
        f"rotation torque a gamma_dot/2 = {(t1 + t2) / 2:.6g} N m at gamma_dot {shear:g} 1/s"
    )
    if args.split is None:
        return 0
    for label, (p1, p2) in (("pressure", pressure_torques), ("viscous", viscous_torques)):
        print(
            f"  the {label} part: a gamma_dot/2 = {(p1 + p2) / 2:.6g} N m, c gamma_dot/2 = "
            f"{(p1 - p2) / (2 * cos2):.6g} N m"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
