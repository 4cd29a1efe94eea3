"""GPU speed of lammps-susp: the /kk styles on one GPU against the CPU styles of the same
machine, in one invocation sized for a short lease of a GPU machine.

Two steps. Here, on the machine that built LAMMPS for CUDA (``lammps-susp build-lammps
--kokkos cuda``), pack what the GPU machine needs into ``.gpu/`` (ignored by git, at most
64 MiB: the library, lmp, the plugin, LAMMPS's Python module, the mpich wheel)::

    python benchmarks/gpu.py bundle

There (the folder carried with the repository), run every case and print the table::

    python3 benchmarks/gpu.py run --bundle .gpu --out "$OUT" --budget 480

The cases, each a lammps-susp scene rendered for KOKKOS and run by the build's ``lmp`` (the
particle dump left out; LAMMPS's loop time over a fixed number of steps after a warm-up):

* ``couette-1M``, ``couette-4M``: Couette flow, 1.08 M and 4.14 M particles (H = 1 cm, 100 and
  158 particles across, a cubic box), ``-k on g 1``: atom-steps/s of the whole step;
* ``couette-1M-cpu``: the same 1.08 M particles on the CPU styles (sph/adami, AVX2 loops) on
  every core as MPI ranks, the comparison;
* ``spheres-1M``: four spheres in the sheared channel (1.06 M particles, 28 000 in bodies):
  the cost of bodies (fix rigid/small on the host) against ``couette-1M``;
* ``jeffery-c`` (when the budget leaves time): the paper's case (c) at its resolution
  (examples/jeffery-c.toml, 195 000 particles, 78 000 steps) through ``lammps_susp.run`` on
  the GPU, its Jeffery period against eq. 28 (lammps-susp analyze).

``run --build DIR --scale 0.05 --cpu-ranks 2`` runs the same cases, shrunk, on an OpenMP KOKKOS
build of this machine: the check that the script works before GPU time is spent.
Figures, with the machine, go to benchmarks/gpu-results.md and the docs' performance page.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import re
import shutil
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
BUNDLE = ROOT / ".gpu"
ARCHIVE = "lammps-kokkos.tar.xz"
LOOP = re.compile(r"Loop time of ([\d.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms")
MPICH = "mpich==5.0.2"
TARGET_RATE = 1e8  # atom-steps/s at 1M particles, single phase (the goal)


# ---------------------------------------------------------------- here: the bundle


def bundle(args) -> int:
    sys.path.insert(0, str(ROOT))
    from lammps_susp.lammps_build import find_build

    b = find_build(args.build, backend=None if args.build else "cuda")
    if BUNDLE.exists():
        shutil.rmtree(BUNDLE)
    BUNDLE.mkdir()
    record = b.to_json()
    members = {
        "build/lmp": b.lmp,
        "build/liblammps.so.0": b.folder / "build" / "liblammps.so.0",
        "plugin/suspkkplugin.so": b.plugin,
    }
    if b.gpu:  # the CUDA runtime the build linked, in case the GPU machine's loader lacks it
        cudart = _cudart()
        if cudart is not None:
            members[f"lib/{cudart.name}"] = cudart
    with tarfile.open(BUNDLE / ARCHIVE, "w:xz", preset=9) as tar:
        for name, path in members.items():
            tar.add(path.resolve(), arcname=name)
        tar.add(
            b.python_dir / "lammps",
            arcname="python/lammps",
            filter=lambda t: None if "__pycache__" in t.name or t.name.endswith(".so") else t,
        )
        data = json.dumps(record, indent=2).encode()
        info = tarfile.TarInfo("build.json")
        info.size = len(data)
        import io

        tar.addfile(info, io.BytesIO(data))
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "download",
            "--no-deps",
            "--only-binary=:all:",
            "--python-version",
            "3.12",
            "--implementation",
            "cp",
            "--platform",
            "manylinux_2_28_x86_64",
            "-d",
            str(BUNDLE),
            MPICH,
        ],
        check=True,
        capture_output=True,
    )
    total = sum(p.stat().st_size for p in BUNDLE.iterdir())
    for p in sorted(BUNDLE.iterdir()):
        print(f"{p.name}: {p.stat().st_size / 2**20:.1f} MiB")
    print(
        f"total {total / 2**20:.1f} MiB (limit 64 MiB per call with the repository); "
        f"carry it with the device call: carry=['.gpu']"
    )
    return 0 if total < 60 * 2**20 else 1


def _cudart() -> Path | None:
    """libcudart.so.N of the CUDA toolkit the build used."""
    from lammps_susp.lammps_build import cuda_root

    root = cuda_root()
    found = sorted((root / "lib64").glob("libcudart.so.[0-9]*")) if root else []
    return found[0].resolve() if found else None


# ---------------------------------------------------------------- there: setting up


def _unpack(bundle_dir: Path, dest: Path) -> Path:
    """The build from the bundle in dest, its build.json pointing there."""
    with tarfile.open(bundle_dir / ARCHIVE) as tar:
        tar.extractall(dest, filter="data")
    lib = dest / "build" / "liblammps.so.0"
    shutil.copy2(lib, dest / "python" / "lammps" / "liblammps.so")
    (dest / "build" / "liblammps.so").symlink_to("liblammps.so.0")
    record = json.loads((dest / "build.json").read_text())
    record.update(
        folder=str(dest),
        lmp=str(dest / "build" / "lmp"),
        library=str(dest / "python" / "lammps" / "liblammps.so"),
        python_dir=str(dest / "python"),
        plugin=str(dest / "plugin" / "suspkkplugin.so"),
    )
    (dest / "build.json").write_text(json.dumps(record, indent=2))
    return dest


def _venv_with_mpich(bundle_dir: Path, where: Path) -> Path:
    """A virtual environment on the machine's own Python packages with the carried mpich
    wheel installed (its libmpi and mpirun in the layout lammps_susp.environment expects)."""
    subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", str(where)], check=True)
    wheels = sorted(bundle_dir.glob("mpich-*.whl"))
    py = where / "bin" / "python"
    subprocess.run(
        [
            str(py),
            "-m",
            "pip",
            "install",
            "-q",
            "--no-index",
            "--no-deps",
            "--no-compile",
            *map(str, wheels),
        ],
        check=True,
    )
    return py


# ---------------------------------------------------------------- the cases


def machine() -> dict:
    cpu = "unknown CPU"
    try:
        cpu = next(
            line.split(":", 1)[1].strip()
            for line in Path("/proc/cpuinfo").read_text().splitlines()
            if line.startswith("model name")
        )
    except (OSError, StopIteration):
        pass
    gpu = None
    if shutil.which("nvidia-smi"):
        out = subprocess.run(
            ["nvidia-smi", "--query-gpu=name,memory.total,driver_version", "--format=csv,noheader"],
            capture_output=True,
            text=True,
        )
        gpu = out.stdout.strip() or None
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "gpu": gpu,
        "system": platform.platform(),
        "date": time.strftime("%Y-%m-%d"),
    }


def couette_scene(across: int, scale: float) -> dict:
    n = max(8, round(across * scale ** (1 / 3)))
    h = 0.01
    return {
        "scene": {"name": f"couette-{n}"},
        "domain": {"lx": h, "ly": h, "height": h, "resolution": n},
        "fluid": {
            "density": 1000.0,
            "viscosity": 0.1,
            "sound_speed": 0.1,
            "initial_velocity": "couette",
        },
        "walls": {"speed": 0.01},
        "run": {"end_time": 1.0, "output_interval": 1.0},
    }


def spheres_scene(scale: float) -> dict:
    """Four spheres of radius 0.15 H in the cubic channel of couette-1M, two above and two
    below the centre plane."""
    data = couette_scene(100, scale)
    data["scene"]["name"] = "spheres"
    h, r = 0.01, 0.0015
    data["bodies"] = [
        {"shape": "sphere", "radius": r, "center": c}
        for c in (
            [0.25 * h, 0.25 * h, 0.3 * h],
            [0.75 * h, 0.75 * h, 0.3 * h],
            [0.25 * h, 0.75 * h, 0.7 * h],
            [0.75 * h, 0.25 * h, 0.7 * h],
        )
    ]
    return data


def _input(data: dict, warmup: int, steps: int, kokkos: bool) -> tuple[str, int]:
    from lammps_susp import scene_from_dict
    from lammps_susp.plan import prepare
    from lammps_susp.render import render_input

    plan = prepare(scene_from_dict(data))
    text = render_input(plan, include_run=False, kokkos=kokkos)
    keep = [
        ln
        for ln in text.splitlines()
        if not ln.startswith(("dump            particles", "dump_modify     particles"))
    ]
    keep += [f"run {warmup}", f"run {steps}"]
    return "\n".join(keep) + "\n", plan.geometry.n_particles


def _lmp(build, input_text: str, args: list[str], ranks: int, env: dict, timeout: float) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / "in.lmp").write_text(input_text)
        cmd = [
            str(build["lmp"]),
            "-in",
            "in.lmp",
            "-var",
            "out",
            tmp,
            "-nocite",
            "-log",
            "log.lammps",
        ] + args
        if ranks > 1:
            cmd = [env["MPIRUN"], "-np", str(ranks)] + cmd
        t0 = time.perf_counter()
        proc = subprocess.run(
            cmd, cwd=tmp, env=env, capture_output=True, text=True, timeout=timeout
        )
        wall = time.perf_counter() - t0
        text = proc.stdout + proc.stderr
        loops = LOOP.findall(text)
        if proc.returncode != 0 or not loops:
            raise RuntimeError(f"lmp failed ({proc.returncode}): {text[-2500:]}")
        seconds, procs, steps, atoms = loops[-1]
        return {
            "loop_s": float(seconds),
            "steps": int(steps),
            "atoms": int(atoms),
            "ranks": int(procs),
            "wall_s": wall,
            "rate": int(steps) * int(atoms) / float(seconds),
            "breakdown": _breakdown(text),
        }


def _breakdown(text: str) -> dict:
    rows = re.findall(
        r"^(Pair|Bond|Neigh|Comm|Output|Modify|Other)\s*\|[^|]*\|[^|]*\|[^|]*\|"
        r"[^|]*\|\s*([\d.]+)",
        text,
        re.M,
    )
    return {name: float(pct) for name, pct in rows}


def run_cases(args) -> int:
    sys.path.insert(0, str(ROOT))
    from lammps_susp import environment
    from lammps_susp.driver import kokkos_arguments

    build = json.loads((Path(args.build) / "build.json").read_text())
    gpu = build["backend"] == "cuda"
    lib = environment.mpi_library()
    env = dict(
        os.environ,
        LAMMPS_PLUGIN_PATH=str(Path(build["plugin"]).parent),
        OMP_PROC_BIND=os.environ.get("OMP_PROC_BIND", "false"),
        MPIRUN=str(environment.mpirun() or "mpirun"),
    )
    carried = Path(build["folder"]) / "lib"  # the bundle's CUDA runtime, when carried
    env["LD_LIBRARY_PATH"] = os.pathsep.join(
        p
        for p in [
            str(Path(build["lmp"]).parent),
            str(lib.parent) if lib else "",
            os.environ.get("LD_LIBRARY_PATH", ""),
            str(carried) if carried.is_dir() else "",
        ]
        if p
    )
    threads = 1 if gpu else args.threads
    kk_args = kokkos_arguments(build["backend"], threads, 1)
    cpu_ranks = args.cpu_ranks or os.cpu_count() or 1
    start = time.perf_counter()
    results = {
        "machine": machine(),
        "build": {k: build.get(k) for k in ("backend", "arch", "lammps_version", "kokkos_devices")},
        "cases": {},
    }

    def left() -> float:
        return args.budget - (time.perf_counter() - start)

    def case(name: str, data: dict, steps: int, kokkos: bool, ranks: int = 1):
        if left() < 20:
            results["cases"][name] = {"skipped": "budget"}
            return
        text, n = _input(data, args.warmup, steps, kokkos)
        # the CPU styles one thread per rank (a KOKKOS build has no OPENMP package)
        extra = kk_args if kokkos else []
        try:
            r = _lmp(build, text, extra, ranks, env, timeout=max(30.0, left()))
        except (RuntimeError, subprocess.TimeoutExpired) as err:
            results["cases"][name] = {"error": str(err)[-1500:]}
            print(f"{name}: failed: {str(err)[-800:]}", flush=True)
            return
        r["particles"] = n
        results["cases"][name] = r
        print(
            f"{name}: {n} particles, {r['steps']} steps, {r['loop_s']:.2f} s, "
            f"{r['rate']:.3g} atom-steps/s ({r['ranks']} rank(s)); {r['breakdown']}",
            flush=True,
        )

    s = args.scale
    case("couette-1M", couette_scene(100, s), args.steps, kokkos=True)
    case("couette-4M", couette_scene(158, s), args.steps, kokkos=True)
    case(
        "couette-1M-cpu",
        couette_scene(100, s),
        max(5, args.steps // 10),
        kokkos=False,
        ranks=cpu_ranks,
    )
    case("spheres-1M", spheres_scene(s), args.steps, kokkos=True)
    if args.jeffery:
        try:
            jeffery_case(args, build, results, left)
        except Exception as err:  # a failed case is reported, the table still printed
            results["cases"]["jeffery-c"] = {"error": str(err)[-1500:]}
    _report(results, Path(args.out))
    return 0


def jeffery_case(args, build, results, left) -> None:
    """examples/jeffery-c.toml through lammps_susp.run on the build, when its run time,
    estimated from the rate measured with bodies (spheres-1M), fits the budget left with a
    margin of half; then its Jeffery period against eq. 28."""
    from lammps_susp import analysis, run
    from lammps_susp.plan import prepare

    if args.scale != 1.0:
        results["cases"]["jeffery-c"] = {"skipped": "only at the paper's resolution (scale 1)"}
        return
    scene = ROOT / "examples" / "jeffery-c.toml"
    plan = prepare(scene)
    rate = results["cases"].get("spheres-1M", {}).get("rate")
    work = plan.geometry.n_particles * plan.numerics.n_steps
    estimate = 1.5 * work / rate if rate else float("inf")
    if estimate > left() - 30:
        results["cases"]["jeffery-c"] = {
            "skipped": f"needs about {estimate:.0f} s ({work:.3g} atom-steps at the bodies' "
            f"rate), {left():.0f} s left"
        }
        print(f"jeffery-c: skipped, {results['cases']['jeffery-c']['skipped']}", flush=True)
        return
    out = Path(tempfile.mkdtemp()) / "jeffery-c"
    t0 = time.perf_counter()
    r = run(
        scene,
        out,
        progress=False,
        kokkos=build["folder"],
        gpus=1 if build["backend"] == "cuda" else None,
    )
    a = analysis.jeffery(out)
    results["cases"]["jeffery-c"] = {
        "wall_s": time.perf_counter() - t0,
        "rate": r.summary["atom_steps_per_s"],
        "steps": r.summary["n_steps"],
        "particles": plan.geometry.n_particles,
        "period_measured": a["period_measured"],
        "period_analytic": a["period_analytic"],
        "period_rel_error": a["period_rel_error"],
        "n_half_periods": a["n_half_periods"],
    }
    print(f"jeffery-c: {results['cases']['jeffery-c']}", flush=True)


def _report(results: dict, out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    (out / "gpu.json").write_text(json.dumps(results, indent=2))
    c = results["cases"]
    m = results["machine"]
    lines = [
        f"machine: {m['gpu'] or 'no GPU'}; {m['cpu']}, {m['cores']} cores; {m['date']}",
        f"build: {results['build']}",
        "",
        "| case | particles | steps | loop time (s) | atom-steps/s | ranks |",
        "|---|---|---|---|---|---|",
    ]
    for name, r in c.items():
        if "rate" in r and "loop_s" in r:
            lines.append(
                f"| {name} | {r['particles']} | {r['steps']} | {r['loop_s']:.2f} | "
                f"{r['rate']:.3g} | {r['ranks']} |"
            )
        else:
            lines.append(f"| {name} | {r} | | | | |")
    base, cpu, bodies = (
        c.get("couette-1M", {}),
        c.get("couette-1M-cpu", {}),
        c.get("spheres-1M", {}),
    )
    if "rate" in base:
        lines.append("")
        lines.append(
            f"single phase at 1M: {base['rate']:.3g} atom-steps/s, goal {TARGET_RATE:.0e}: "
            f"{'met' if base['rate'] >= TARGET_RATE else 'not met'}"
        )
        if "rate" in cpu:
            lines.append(
                f"GPU / CPU styles on {cpu['ranks']} ranks: {base['rate'] / cpu['rate']:.3g}x"
            )
        if "rate" in bodies:
            lines.append(
                f"with four bodies: {bodies['rate']:.3g} atom-steps/s = "
                f"{bodies['rate'] / base['rate']:.2f} of single phase (goal 0.5)"
            )
    text = "\n".join(lines)
    (out / "gpu.md").write_text(text + "\n")
    print(text)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="what", required=True)
    b = sub.add_parser("bundle", help="pack the CUDA build into .gpu/ (here)")
    b.add_argument("--build", help="a build folder (default: the newest CUDA build)")
    r = sub.add_parser("run", help="run the cases (on the GPU machine)")
    r.add_argument("--bundle", help="the carried .gpu folder (unpacked to /tmp)")
    r.add_argument("--build", help="a build folder on this machine instead of a bundle")
    r.add_argument("--out", default="gpu-results", help="folder for gpu.json and gpu.md")
    r.add_argument("--budget", type=float, default=480.0, help="seconds for all cases")
    r.add_argument("--steps", type=int, default=200, help="timed steps per GPU case")
    r.add_argument("--warmup", type=int, default=20, help="steps before the timed ones")
    r.add_argument(
        "--scale",
        type=float,
        default=1.0,
        help="particle counts times this (a check on a small machine)",
    )
    r.add_argument(
        "--cpu-ranks", type=int, default=0, help="MPI ranks of the CPU case (default: every core)"
    )
    r.add_argument("--threads", type=int, default=1, help="host threads of an OpenMP build")
    r.add_argument("--jeffery", action="store_true", help="also case (c), within the budget")
    args = p.parse_args(argv)
    if args.what == "bundle":
        return bundle(args)
    if args.bundle and not args.build:
        # unpack, then run again inside a venv that has the carried mpich wheel
        dest = Path(tempfile.mkdtemp(prefix="lammps-kokkos-"))
        _unpack(Path(args.bundle), dest)
        py = _venv_with_mpich(Path(args.bundle), dest / "venv")
        rest = [a for a in (argv or sys.argv[1:])]
        i = rest.index("--bundle")
        rest[i : i + 2] = ["--build", str(dest)]
        path = os.pathsep.join(p for p in [str(ROOT), os.environ.get("PYTHONPATH", "")] if p)
        return subprocess.call([str(py), __file__] + rest, env=dict(os.environ, PYTHONPATH=path))
    if not args.build:
        p.error("run needs --bundle or --build")
    return run_cases(args)


if __name__ == "__main__":
    sys.exit(main())
