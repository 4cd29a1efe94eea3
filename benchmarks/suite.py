"""Benchmark suite of lammps-susp: every speed and memory figure of the manual, in one invocation.

    python benchmarks/suite.py              # parts 1-3 about 7 minutes on a 2-core machine, part 4 about 1.5
    python benchmarks/suite.py --parts 4    # only the parts named
    python benchmarks/suite.py --quick      # smaller sizes and fewer steps, a smoke test

1. Speed against LAMMPS's built-in sph/taitwater/morris on the same Couette scene and cores
   (30^3 lattice sites, support 3.4 lattice spacings, the built-in's U/c = 0.05 and
   U dt/dx = 0.005): atom-steps/s of each and their ratio on 1 and 2 MPI ranks and on 1 and
   2 OpenMP threads (-sf omp -pk omp N; the built-in has no /omp variant, so only its
   neighbour build is threaded). Ours runs with the skin lammps-susp chooses and, for
   reference, with the built-in's 0.3 lattice spacings.
1b. 2 OpenMP threads against 1 from pairs of runs made one right after the other (a shared
   machine's load moves the two-thread runs by several per cent): median and range.
2. Cost per atom-step of sph/adami (1 rank) at about 10k, 30k, 100k and 300k atoms, with the
   peak memory (resident set of the process, and LAMMPS's own count) per particle.
3. The paper's four-sphere suspension (Table 2, examples/suspension-4-spheres.toml) at a
   reduced resolution with 0, 1 and 4 bodies: cost per atom-step and the shares of pair,
   neighbour, communication and fix (rigid-body) time in LAMMPS's timing breakdown.
4. The viscous term's forms on the Couette scene of part 1 (1 rank, the same time step):
   the Morris term on the AVX2 rows and on the scalar ones (simd no), and with a bulk
   viscosity ([fluid] bulk_viscosity_ratio 1/3 and 5/3: a third and all of it the central
   form, scalar rows only).

All figures are LAMMPS's own "Loop time" (setup excluded); the machine is printed first.
The latest results are on the manual's Performance page (docs/performance.md): update it
from this script's output.
"""

from __future__ import annotations

import argparse
import copy
import re
import statistics
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import couette_speed as cs  # noqa: E402  (the shared helpers)

from lammps_susp import scene_from_dict  # noqa: E402
from lammps_susp.plan import prepare  # noqa: E402
from lammps_susp.render import render_input  # noqa: E402

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

EXAMPLE = HERE.parent / "examples" / "suspension-4-spheres.toml"


def best(fn, repeat: int):
    return max((fn() for _ in range(repeat)), key=lambda r: r["rate"])


def part_speed(work: Path, size: int, steps: int, repeat: int) -> None:
    print(f"## 1. Couette {size}^3 lattice sites, {steps} steps, best of {repeat}\n")
    print(f"{'cores':<16} {'style':<34} {'atoms':>7} {'neigh/atom':>10} {'M atom-steps/s':>15}")
    cases = [
        ("1 rank", {"ranks": 1}),
        ("2 ranks", {"ranks": 2}),
        ("1 rank 1 thread", {"threads": 1}),
        ("1 rank 2 threads", {"threads": 2}),
    ]
    rates, runs, refs = {}, {}, {}
    for label, kw in cases:
        ranks, threads = kw.get("ranks", 1), kw.get("threads", 0)
        ref = best(lambda: cs.builtin(ranks, size, steps, work, threads), repeat)
        own = best(lambda: cs.ours(ranks, size, steps, work, threads), repeat)
        name = "sph/adami" + ("/omp" if kw.get("threads") else "")
        for style, r in (("sph/taitwater/morris", ref), (name, own)):
            print(
                f"{label:<16} {style:<34} {r['atoms']:>7} {r['neighs']:>10.1f} "
                f"{r['rate'] / 1e6:>15.3f}"
            )
        print(
            f"{label:<16} {'ratio ours/built-in':<34} {'':>7} {'':>10} "
            f"{own['rate'] / ref['rate']:>15.2f}"
        )
        rates[label], runs[label], refs[label] = own["rate"], own, ref
    for ranks, label in ((1, "1 rank"), (2, "2 ranks")):
        same_skin = best(lambda: cs.ours(ranks, size, steps, work, skin=0.3), repeat)
        print(
            f"{label:<16} {'sph/adami, skin 0.3 dx (built-in)':<34} {same_skin['atoms']:>7} "
            f"{same_skin['neighs']:>10.1f} {same_skin['rate'] / 1e6:>15.3f}"
        )
        print(
            f"{label:<16} {'ratio at equal list entries':<34} {'':>7} {'':>10} "
            f"{same_skin['rate'] / refs[label]['rate']:>15.2f}"
        )

    one, two = runs["1 rank 1 thread"], runs["1 rank 2 threads"]
    print(
        f"\n2 threads / 1 thread (sph/adami/omp): "
        f"{rates['1 rank 2 threads'] / rates['1 rank 1 thread']:.2f} for the run, "
        f"{pair_seconds(one) / pair_seconds(two):.2f} for the pair style (LAMMPS's Pair time)\n"
    )


def section_seconds(r: dict, name: str) -> float:
    """Seconds of one section of LAMMPS's timing breakdown (Pair, Output, ...)."""
    return r["seconds"] * r["shares"].get(name, 0.0) / 100.0


def pair_seconds(r: dict) -> float:
    return section_seconds(r, "Pair")


def seconds_without_output(r: dict) -> float:
    """The loop time less LAMMPS's Output section (the final dump of all atoms)."""
    return r["seconds"] - section_seconds(r, "Output")


def part_threads(work: Path, size: int, steps: int, pairs: int) -> None:
    """2 threads against 1, from pairs of runs made one right after the other: the load of a
    shared machine changes over minutes, so the two runs of a pair see about the same; the
    median and range of the pairs' ratios are printed."""
    print(
        f"## 1b. sph/adami/omp, 2 threads against 1: {pairs} pairs of runs one after the "
        f"other ({size}^3, {steps} steps)\n"
    )
    ratios = {"the run": [], "the run without its final dump": [], "the pair style": []}
    seconds = {1: [], 2: []}
    for _ in range(pairs):
        one = cs.ours(1, size, steps, work, threads=1)
        two = cs.ours(1, size, steps, work, threads=2)
        seconds[1].append(one["seconds"])
        seconds[2].append(two["seconds"])
        ratios["the run"].append(one["seconds"] / two["seconds"])
        ratios["the run without its final dump"].append(
            seconds_without_output(one) / seconds_without_output(two)
        )
        ratios["the pair style"].append(pair_seconds(one) / pair_seconds(two))
        print(
            f"pair: 1 thread {one['seconds']:.2f} s, 2 threads {two['seconds']:.2f} s, "
            f"ratio {ratios['the run'][-1]:.3f}"
        )
    print()
    for name, values in ratios.items():
        print(
            f"2 threads / 1 thread, {name:<32} median {statistics.median(values):.2f} "
            f"(range {min(values):.2f}-{max(values):.2f})"
        )
    print(
        f"(the final dump of all atoms is serial output, the same in both runs of a pair; "
        f"the fastest 1-thread run over the fastest 2-thread run: "
        f"{min(seconds[1]) / min(seconds[2]):.2f})\n"
    )


def part_scaling(work: Path, sizes: list[int], budget: float) -> None:
    print("## 2. Cost per atom-step and memory against size (sph/adami, 1 rank)\n")
    print(
        f"{'lattice':>8} {'atoms':>8} {'steps':>6} {'us/atom-step':>13} {'rel. to 2nd':>11} "
        f"{'peak RSS MB':>12} {'LAMMPS MB':>10}"
    )
    rows = []
    for size in sizes:
        atoms = size * size * (size + 8)
        steps = max(20, int(budget / atoms))
        r = cs.ours(1, size, steps, work)
        rows.append((size, r, steps))
    ref = 1e6 / rows[1][1]["rate"] if len(rows) > 1 else 1e6 / rows[0][1]["rate"]
    for size, r, steps in rows:
        cost = 1e6 / r["rate"]
        print(
            f"{size:>6}^3 {r['atoms']:>8} {steps:>6} {cost:>13.3f} {cost / ref:>11.2f} "
            f"{r['rss_mb']:>12.1f} {r['lammps_mb']:>10.1f}"
        )
    r0, r1 = rows[0][1], rows[-1][1]
    slope = (r1["rss_mb"] - r0["rss_mb"]) * 1024 * 1024 / (r1["atoms"] - r0["atoms"])
    own = r1["lammps_mb"] * 1024 * 1024 / r1["atoms"]
    print(
        f"\nmemory per particle: {slope:.0f} B (growth of the peak resident set from "
        f"{r0['atoms']} to {r1['atoms']} atoms); {own:.0f} B (LAMMPS's count at "
        f"{r1['atoms']} atoms, ghosts included)\n"
    )


def suspension_input(resolution: int, bodies: int, steps: int) -> str:
    data = tomllib.loads(EXAMPLE.read_text())
    data["domain"]["resolution"] = resolution
    data["bodies"] = copy.deepcopy(data.get("bodies", []))[:bodies]
    if not data["bodies"]:
        del data["bodies"]
    dt = prepare(scene_from_dict(data)).numerics.dt
    data["run"] = {"end_time": steps * dt, "dt": dt, "output_interval": steps * dt}
    return render_input(prepare(scene_from_dict(data)))


def part_bodies(work: Path, resolution: int, steps: int) -> None:
    print(
        f"## 3. Four-sphere suspension (paper Table 2) at resolution {resolution}, "
        f"{steps} steps, 1 rank\n"
    )
    names = ("Pair", "Neigh", "Comm", "Modify", "Output", "Other")
    print(
        f"{'bodies':>6} {'atoms':>8} {'us/atom-step':>13} {'no output':>10} {'vs 0':>6} "
        + " ".join(f"{n + ' %':>8}" for n in names)
    )
    base = None
    for n in (0, 1, 4):
        (work / "in.susp").write_text(suspension_input(resolution, n, steps))
        r = cs.run_lmp(
            cs.lmp_command(1)
            + ["-in", "in.susp", "-nocite", "-log", "none", "-var", "out", str(work)],
            work,
        )
        cost = 1e6 / r["rate"]
        # the one dump at the end is the same for all three: compared without it
        bare = 1e6 * seconds_without_output(r) / (r["steps"] * r["atoms"])
        base = base or bare
        print(
            f"{n:>6} {r['atoms']:>8} {cost:>13.3f} {bare:>10.3f} {bare / base:>6.2f} "
            + " ".join(f"{r['shares'].get(k, 0.0):>8.1f}" for k in names)
        )
    print(
        "\n('no output': without the Output share, the final dump of all atoms; 'vs 0' compares"
        " that;\n Modify holds fix rigid/small, the wall motion and the output averages)\n"
    )


def part_viscous(work: Path, size: int, steps: int, repeat: int) -> None:
    print(
        f"## 4. The viscous term's forms, Couette {size}^3, {steps} steps, 1 rank, best of {repeat}\n"
    )
    print(f"{'form':<40} {'atoms':>7} {'us/atom-step':>13} {'vs Morris':>10}")
    cases = [
        ("Morris (AVX2 rows)", None, False),
        ("Morris, simd no (scalar rows)", None, True),
        ("bulk_viscosity_ratio 1/3 (mixed 1/3)", 1.0 / 3.0, False),
        ("bulk_viscosity_ratio 5/3 (central)", 5.0 / 3.0, False),
    ]
    base = None
    for label, ratio, scalar in cases:
        text = cs.couette_scene(size, steps, bulk_viscosity_ratio=ratio)
        if scalar:
            text = re.sub(r"^(pair_style\s+sph/adami .*)$", r"\1 simd no", text, flags=re.M)
        (work / "in.visc").write_text(text)
        r = best(
            lambda: cs.run_lmp(
                cs.lmp_command(1) + ["-in", "in.visc", "-nocite", "-log", "none"], work
            ),
            repeat,
        )
        cost = 1e6 / r["rate"]
        base = base or cost
        print(f"{label:<40} {r['atoms']:>7} {cost:>13.3f} {cost / base:>10.2f}")
    print()


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="small sizes, a smoke test")
    parser.add_argument("--repeat", type=int, default=2, help="best of N in part 1")
    parser.add_argument(
        "--pairs", type=int, default=5, help="pairs of 1- and 2-thread runs in part 1b"
    )
    parser.add_argument(
        "--parts", default="1,1b,2,3,4", help="the parts to run, comma-separated (default all)"
    )
    args = parser.parse_args(argv)
    parts = set(args.parts.split(","))
    print(f"machine: {cs.machine()}\n")
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        # the Couette cases' lattice size, steps and repeats
        size, steps, repeat = (16, 20, 1) if args.quick else (30, 200, args.repeat)
        if "1" in parts:
            part_speed(work, size, steps, repeat)
        if "1b" in parts:
            part_threads(work, size, steps, 1 if args.quick else args.pairs)
        if "2" in parts:
            part_scaling(work, *(([12, 16, 20], 2e5) if args.quick else ([20, 30, 45, 65], 4e6)))
        if "3" in parts:
            part_bodies(work, *((20, 10) if args.quick else (30, 100)))
        if "4" in parts:
            part_viscous(work, size, steps, repeat)
    return 0


if __name__ == "__main__":
    sys.exit(main())
