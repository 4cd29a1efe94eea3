"""Speed of sph/adami against LAMMPS's built-in sph/taitwater/morris on the same Couette flow.

Both run through the environment's ``lmp`` (under the mpich wheel's mpirun for several ranks)
on a channel of ``--size`` lattice sites in x, y and across the gap, kernel support 3.4
lattice spacings, with the built-in's U/c = 0.05, U dt/dx = 0.005 and Re = 3; the built-in
at its skin of 0.3 lattice spacings, ours at the skin lammps-susp chooses. The figure of
merit is LAMMPS's own "Loop time": atom-steps/s = steps * atoms / loop time, best of
``--repeat`` runs.

    python benchmarks/couette_speed.py                 # 1 and 2 ranks, 30^3 lattice
    python benchmarks/couette_speed.py --ranks 1 2 4 --steps 400

The built-in input is benchmarks/in.couette-builtin (the project's baseline, shared/bench).
Our scene is rendered by lammps-susp itself (walls of 4 layers, the built-in has 3).
"""

from __future__ import annotations

import argparse
import os
import platform
import re
import subprocess
import sys
import tempfile
from pathlib import Path

import lammps_susp
from lammps_susp import environment, scene_from_dict
from lammps_susp.plan import prepare
from lammps_susp.render import render_input

HERE = Path(__file__).resolve().parent
LOOP = re.compile(r"Loop time of ([\d.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms")
NEIGHS = re.compile(r"Ave neighs/atom = ([\d.eE+-]+)")
MEMORY = re.compile(r"Per MPI rank memory allocation \(min/avg/max\) = ([\d.]+) \| ([\d.]+) \|")
SECTION = re.compile(r"^(Pair|Bond|Neigh|Comm|Output|Modify|Other)\s*\|(.*)$", re.M)


def machine() -> str:
    cpu = "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return (
        f"{cpu}, {os.cpu_count()} cores, {platform.system()} {platform.release()}, "
        f"Python {platform.python_version()}, LAMMPS wheel {environment.lammps_wheel_version()}, "
        f"lammps-susp {lammps_susp.__version__}"
    )


def lmp_command(ranks: int) -> list[str]:
    lmp = str(Path(sys.executable).parent / "lmp")
    if ranks == 1:
        return [lmp]
    return [str(environment.mpirun()), "-np", str(ranks), lmp]


def parse_log(text: str) -> dict:
    loops = LOOP.findall(text)
    if not loops:
        raise RuntimeError("no 'Loop time' line in the LAMMPS output:\n" + text[-3000:])
    seconds, procs, steps, atoms = loops[-1]
    neighs = NEIGHS.findall(text)
    return {
        "seconds": float(seconds),
        "steps": int(steps),
        "atoms": int(atoms),
        "neighs": float(neighs[-1]) if neighs else float("nan"),
        "rate": int(steps) * int(atoms) / float(seconds),
    }


def run_lmp(cmd: list[str], workdir: Path) -> dict:
    """One lmp run (one OpenMP thread unless -pk omp says otherwise): the parsed log, LAMMPS's
    timing shares (%) and memory count (MB per rank), and the peak resident memory (MB)."""
    env = dict(os.environ, OMP_NUM_THREADS="1")
    with open(workdir / "stdout.txt", "w") as out:
        proc = subprocess.Popen(cmd, cwd=workdir, env=env, stdout=out, stderr=subprocess.STDOUT)
        _, status, usage = os.wait4(proc.pid, 0)
    text = (workdir / "stdout.txt").read_text()
    if os.waitstatus_to_exitcode(status) != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed:\n{text[-3000:]}")
    result = parse_log(text)
    result["rss_mb"] = usage.ru_maxrss / 1024.0
    mem = MEMORY.findall(text)
    result["lammps_mb"] = float(mem[-1][1]) if mem else float("nan")
    result["shares"] = {
        name: float(row.split("|")[-1].strip() or 0.0) for name, row in SECTION.findall(text)
    }
    return result


def omp_args(threads: int) -> list[str]:
    return ["-sf", "omp", "-pk", "omp", str(threads)] if threads else []


def builtin(ranks: int, size: int, steps: int, workdir: Path, threads: int = 0) -> dict:
    variables = {
        "L": size,
        "H": size,
        "R": 0,
        "vest": 0,
        "wallmode": "sph",
        "nrun": steps,
        "thermo": steps,
    }
    args = [x for k, v in variables.items() for x in ("-var", k, str(v))]
    return run_lmp(
        lmp_command(ranks)
        + ["-in", str(HERE / "in.couette-builtin"), "-nocite", "-log", "none"]
        + args
        + omp_args(threads),
        workdir,
    )


def couette_scene(
    size: int, steps: int, skin: float | None = None, bulk_viscosity_ratio: float | None = None
) -> str:
    """Our Couette input with the built-in's dimensionless numbers (see the module doc);
    ``bulk_viscosity_ratio``: the scene key [fluid] bulk_viscosity_ratio (the viscous form)."""
    dx, dt, c = 1.0e-3, 1.0e-4, 1.0
    u = 0.05 * c  # U/c = 0.05, U dt/dx = 0.005 as in in.couette-builtin
    height = size * dx
    nu = u * height / 3.0  # Re = U H / nu = 3 as in the built-in (0.5 * 30 / 5)
    scene = scene_from_dict(
        {
            "scene": {"name": "bench"},
            "domain": {"lx": size * dx, "ly": size * dx, "height": height, "resolution": size},
            "fluid": {
                "density": 1000.0,
                "viscosity": 1000.0 * nu,
                "sound_speed": c,
                "initial_velocity": "couette",
                **(
                    {"bulk_viscosity_ratio": bulk_viscosity_ratio}
                    if bulk_viscosity_ratio is not None
                    else {}
                ),
            },
            "walls": {"speed": u},
            "run": {"end_time": steps * dt, "dt": dt, "output_interval": steps * dt},
        }
    )
    text = render_input(prepare(scene))
    if skin is not None:
        text = re.sub(
            r"^neighbor\s+\S+ bin", f"neighbor        {skin * dx!r} bin", text, flags=re.M
        )
    return text


def ours(
    ranks: int, size: int, steps: int, workdir: Path, threads: int = 0, skin: float | None = None
) -> dict:
    (workdir / "in.ours").write_text(couette_scene(size, steps, skin))
    return run_lmp(
        lmp_command(ranks) + ["-in", "in.ours", "-nocite", "-log", "none"] + omp_args(threads),
        workdir,
    )


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=30, help="lattice sites along x, y, gap")
    parser.add_argument("--steps", type=int, default=200)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--ranks", type=int, nargs="+", default=[1, 2])
    args = parser.parse_args(argv)

    print(f"machine: {machine()}")
    print(
        f"Couette channel {args.size}^3 lattice sites, {args.steps} steps, best of {args.repeat}\n"
    )
    print(f"{'ranks':>5} {'style':<22} {'atoms':>7} {'neigh/atom':>10} {'M atom-steps/s':>15}")
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        for ranks in args.ranks:
            results = {}
            for name, fn in (("sph/taitwater/morris", builtin), ("sph/adami", ours)):
                best = max(
                    (fn(ranks, args.size, args.steps, work) for _ in range(args.repeat)),
                    key=lambda r: r["rate"],
                )
                results[name] = best
                print(
                    f"{ranks:>5} {name:<22} {best['atoms']:>7} {best['neighs']:>10.1f} "
                    f"{best['rate'] / 1e6:>15.3f}"
                )
            ratio = results["sph/adami"]["rate"] / results["sph/taitwater/morris"]["rate"]
            print(f"{ranks:>5} {'ratio adami/builtin':<22} {'':>7} {'':>10} {ratio:>15.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
