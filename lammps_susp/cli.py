"""The ``lammps-susp`` command.

Exit status: 0 success, 1 the run failed (LAMMPS error, a file that could not be written),
2 bad input (scene, arguments, output folder), 130 interrupted by Ctrl-C (SIGINT), 143 by
SIGTERM (the run stops cleanly and resumes). Errors are one line, never a traceback.
"""

from __future__ import annotations

import argparse
import logging
import os
import sys
from collections.abc import Callable
from contextlib import AbstractContextManager
from pathlib import Path
from typing import NoReturn, TypeVar

from .errors import (
    LammpsRunError,
    OutputExistsError,
    RunInterrupted,
    SceneError,
    SetupError,
    SuspError,
)

BUILTIN_SCENE = Path(__file__).resolve().parent / "data" / "couette.toml"

EPILOG = {
    "run": """examples:
  lammps-susp run                               small built-in Couette flow, a few seconds
  lammps-susp run scene.toml -o out/couette     run a scene into out/couette
  lammps-susp run scene.toml -o out/c --np 2    the same on 2 MPI ranks
  lammps-susp run scene.toml -o out/c --threads 2  on 2 OpenMP threads (/omp styles)
  lammps-susp run scene.toml -o out/c --resume  continue it after Ctrl-C or a crash
  lammps-susp run scene.toml -o out/c --kokkos --threads 2   on the KOKKOS build (/kk styles)
  lammps-susp run scene.toml -o out/c --gpus 1  on one GPU (a CUDA build of build-lammps)
""",
    "build-lammps": """examples:
  lammps-susp build-lammps --kokkos openmp                 LAMMPS + KOKKOS on the host's threads
  lammps-susp build-lammps --kokkos cuda --arch HOPPER90   for H100/H200 GPUs
  lammps-susp build-lammps --kokkos openmp --lammps-source ~/src/lammps --jobs 8
""",
    "render": """examples:
  lammps-susp render scene.toml > in.lmp && lmp -in in.lmp
""",
    "schema": """examples:
  lammps-susp schema > scene.schema.json    # for an editor: docs/scenes.md says how
""",
    "info": """examples:
  lammps-susp info
""",
    "check": """examples:
  lammps-susp check examples/jeffery-c.toml           time step, Mach, Re, resolution, run time
  lammps-susp check scene.toml --np 4 --json
""",
    "study": """examples:
  lammps-susp study examples/jeffery-c-quick.toml --resolutions 15,20,25 -o out/study
  lammps-susp study scene.toml --resolutions 20,30,40 --parallel 2     cases side by side
  lammps-susp study scene.toml --box-scales 1,1.27,1.53     box and walls further off
""",
    "plot": """examples:
  lammps-susp plot out/couette            profile, velocity fields (+ bodies' figures), PNG
  lammps-susp plot out/couette --format png,pdf,svg --times 0.1,0.5   vector files, two frames
  lammps-susp plot out/couette --field vx --times all    v_x on the planes at every frame
  lammps-susp plot out/couette --vtk --jobs 2     also the ParaView series, 2 processes
  lammps-susp plot out/couette --movie            field.mp4 (field.gif without ffmpeg)
""",
    "report": """examples:
  lammps-susp report out/couette          figures, then out/couette/report.html
  lammps-susp report out/couette --no-plot   the page from the figures already there
""",
    "analyze": """examples:
  lammps-susp analyze out/jeffery-c            Jeffery orbit of body 1 -> jeffery.json, PNGs
  lammps-susp analyze out/jeffery-c --body 2
""",
}


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:  # one line, exit status 2
        print(f"{self.prog}: error: {message} (see {self.prog} --help)", file=sys.stderr)
        raise SystemExit(2)


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a whole number >= 1, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be a whole number >= 1, got {text!r}")
    return value


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="lammps-susp",
        description="Fully resolved SPH suspensions on LAMMPS.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="run 'lammps-susp COMMAND --help' for a command's options",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    def command(name: str, summary: str, description: str | None = None) -> _Parser:
        return sub.add_parser(
            name,
            help=summary,
            description=description or summary,
            epilog=EPILOG[name],
            formatter_class=argparse.RawDescriptionHelpFormatter,
        )

    scene_help = "scene file (default: built-in Couette scene)"
    p = command(
        "run",
        "simulate a scene",
        "Simulate a scene file (TOML). Without a scene, runs a small built-in Couette flow.",
    )
    p.add_argument("scene", nargs="?", help=scene_help)
    p.add_argument("-o", "--output", help="output folder (default: a new runs/NAME-NNN)")
    p.add_argument("--np", type=_positive_int, default=1, help="MPI ranks (default 1)")
    p.add_argument(
        "--threads",
        type=_positive_int,
        default=1,
        help="OpenMP threads per rank (default 1): the /omp styles, or the "
        "KOKKOS host threads with --kokkos",
    )
    p.add_argument(
        "--kokkos",
        nargs="?",
        const=True,
        default=False,
        metavar="BUILD",
        help="run on a KOKKOS build of LAMMPS (build-lammps): the newest one in "
        "the cache, or the build folder BUILD",
    )
    p.add_argument(
        "--gpus",
        type=_positive_int,
        default=None,
        help="GPUs per node for a CUDA build (implies --kokkos; ranks share them)",
    )
    p.add_argument(
        "--overwrite",
        action="store_true",
        help="replace the results of an earlier run in the output folder",
    )
    p.add_argument(
        "--resume",
        action="store_true",
        help="continue an interrupted run in the output folder from its newest restart file",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument(
        "--resolution",
        type=_positive_int,
        help="particles across the height, instead of the scene's",
    )
    p.add_argument(
        "--box-scale",
        type=_positive_float,
        default=None,
        help="the box and the channel this many times as large at the same "
        "lattice spacing and shear rate (as study --box-scales makes them)",
    )
    p.add_argument(
        "--ignore-limits",
        action="store_true",
        help="run a scene even when its estimated memory exceeds the machine's or "
        "its estimated run time is above 30 days",
    )

    p = command(
        "study",
        "run a scene at several resolutions or box sizes: error vs run time",
        "Run a scene at several resolutions and compare each run with its exact "
        "solution (a spheroid's Jeffery period, or the channel's exact profile): "
        "study.csv, study.json with the observed order of convergence, and log-log "
        "plots. With --box-scales, at several box sizes instead (box and channel "
        "scaled at the same lattice spacing and shear rate), with the period error "
        "extrapolated to an unbounded box.",
    )
    p.add_argument("scene", help="scene file")
    p.add_argument(
        "--resolutions",
        type=_resolutions,
        default=None,
        help="comma-separated particles across the height, e.g. 20,30,40 (with "
        "--box-scales: one, or none for the scene's)",
    )
    p.add_argument(
        "--box-scales",
        type=_box_scales,
        default=None,
        help="comma-separated box scales, e.g. 1,1.27,1.53: the box along x, y and "
        "the channel height times each, at the same lattice spacing; the "
        "walls' speeds follow the height, the sound speed and background "
        "pressure stay the scene's",
    )
    p.add_argument("-o", "--output", help="output folder (default: a new runs/study-NAME-NNN)")
    p.add_argument("--np", type=_positive_int, default=1, help="MPI ranks per case")
    p.add_argument(
        "--parallel",
        type=_positive_int,
        default=1,
        help="cases run side by side (default 1: one after another)",
    )
    p.add_argument(
        "--overwrite",
        action="store_true",
        help="replace the results of an earlier study in the output folder",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bars")

    p = command(
        "render",
        "print the LAMMPS input of a scene",
        "Print the LAMMPS input of a "
        "scene; it runs unchanged with lmp and writes its outputs into the current "
        "folder.",
    )
    p.add_argument("scene", nargs="?", help=scene_help)

    p = command(
        "check",
        "check a scene's stability and resolution before a run",
        "Report the time step and the limit that sets it, the Mach and Reynolds "
        "numbers, the resolution of each body, the expected density variation, the "
        "steps and the run time; exit status 2 when the settings cannot be stable.",
    )
    p.add_argument("scene", nargs="?", help=scene_help)
    p.add_argument("--np", type=_positive_int, default=1, help="MPI ranks for the run time")
    p.add_argument("--json", action="store_true", help="print the values as JSON")
    p.add_argument(
        "--kokkos",
        choices=["openmp", "cuda"],
        help="also say what runs where on a KOKKOS build of this backend",
    )
    p.add_argument(
        "--ignore-limits",
        action="store_true",
        help="check a scene even when its estimated memory exceeds the machine's "
        "(it is then built) or its estimated run time is above 30 days",
    )

    p = command(
        "plot",
        "figures, a movie and the VTK series of a run",
        "Write the figures of a run (velocity profiles against the channel's "
        "reference, velocity fields on planes through the bodies, the bodies' "
        "motion, Jeffery orbits) in one style, as PNG and/or vector files; with "
        "--movie a movie of the field, with --vtk its particles as a VTK time "
        "series (particles.pvd) for ParaView.",
    )
    p.add_argument("output", help="output folder of a run")
    p.add_argument(
        "--format",
        default="png",
        metavar="LIST",
        help="comma-separated figure formats: png, pdf, svg (default png)",
    )
    p.add_argument(
        "--times",
        default=None,
        metavar="T1,T2|all|last",
        help="particle frames of the field figures: times in s (the nearest "
        "frame), all, or last (default)",
    )
    p.add_argument(
        "--field",
        choices=["speed", "vx"],
        default="speed",
        help="colour of the field figures: the speed |v| (default) or v_x",
    )
    p.add_argument(
        "--vtk",
        action="store_true",
        help="also write the particles as a VTK series (particles.pvd, vtk/)",
    )
    p.add_argument("--no-vtk", action="store_true", help=argparse.SUPPRESS)  # the default now
    p.add_argument(
        "--jobs",
        type=_positive_int,
        default=1,
        help="processes writing the VTK frames side by side (default 1)",
    )
    p.add_argument(
        "--movie",
        action="store_true",
        help="also a movie of the x-z field and the bodies: field.mp4 with ffmpeg, else field.gif",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bars")

    p = command(
        "report",
        "one HTML page of a run: figures, check, monitors, Jeffery",
        "Write OUT/report.html: a self-contained page (opens offline) with the run "
        "at a glance, the monitors' verdict, the scene's check, the profile against "
        "its reference, the Jeffery comparison, every figure (made first unless "
        "--no-plot) and links to the CSVs and the ParaView series.",
    )
    p.add_argument("output", help="output folder of a run")
    p.add_argument(
        "--no-plot",
        action="store_true",
        help="do not make the figures first: show those in the folder",
    )
    p.add_argument("--movie", action="store_true", help="also make and show the movie")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")

    p = command(
        "analyze",
        "compare a body's rotation with Jeffery's orbit",
        "Measure the Jeffery period of a spheroid in a sheared run and compare it with "
        "eq. 28; writes OUT/jeffery.json and PNG plots of phi(t) and dphi/dt against "
        "phi.",
    )
    p.add_argument("output", help="output folder of a run")
    p.add_argument("--body", type=_positive_int, default=1, help="body index (default 1)")

    command(
        "schema",
        "print the JSON Schema of a scene file",
        "Print the JSON Schema of a scene file (generated from the schema that validates "
        "scenes), for editors that check TOML against one.",
    )
    command("info", "show the installation (LAMMPS, plugin, mpirun)")

    p = command(
        "build-lammps",
        "build LAMMPS with KOKKOS and the project's styles",
        "Build LAMMPS with the KOKKOS package (OpenMP or CUDA), RIGID, MOLECULE and "
        "PLUGIN, and the project's styles with their KOKKOS twins, into a cache "
        "folder ($LAMMPS_SUSP_CACHE or ~/.cache/lammps-susp). A build with the same "
        "inputs is found there and not redone. Default sources: the archives in "
        "$LAMMPS_SUSP_SOURCES or ../shared/sources.",
    )
    p.add_argument(
        "--kokkos",
        required=True,
        choices=["openmp", "cuda"],
        help="the KOKKOS backend: host threads (openmp) or NVIDIA GPUs (cuda)",
    )
    p.add_argument(
        "--arch", help="Kokkos GPU architecture for cuda (default HOPPER90; e.g. AMPERE80, ADA89)"
    )
    p.add_argument(
        "--lammps-source",
        metavar="DIR|ARCHIVE",
        help="a LAMMPS source tree or .tar.* archive with the KOKKOS package",
    )
    p.add_argument(
        "--kokkos-source",
        metavar="DIR|ARCHIVE",
        help="a Kokkos source tree or archive (default: the shared archive, or the "
        "LAMMPS tree's lib/kokkos)",
    )
    p.add_argument("--jobs", type=_positive_int, help="parallel compile jobs (default: CPUs)")
    p.add_argument(
        "--all-styles",
        action="store_true",
        help="keep every KOKKOS style of the source (default: only what the scenes "
        "use, which halves a CUDA build)",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress display")
    return parser


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None
    if not (value > 0.0 and value < float("inf")):
        raise argparse.ArgumentTypeError(f"must be a positive number, got {text!r}")
    return value


_T = TypeVar("_T")


def _number_list(
    convert: Callable[[str], _T], kind: str, valid_kind: str, valid: Callable[[_T], bool]
) -> Callable[[str], list[_T]]:
    """An argparse type: comma-separated values of ``convert`` (``kind``), each ``valid``
    (``valid_kind``)."""

    def parse(text: str) -> list[_T]:
        try:
            values = [convert(x) for x in text.split(",") if x.strip()]
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"must be comma-separated {kind}, got {text!r}"
            ) from None
        if not values or not all(valid(v) for v in values):
            raise argparse.ArgumentTypeError(f"must be comma-separated {valid_kind}, got {text!r}")
        return values

    return parse


_box_scales = _number_list(float, "numbers", "positive numbers", lambda v: 0.0 < v < float("inf"))
_resolutions = _number_list(int, "whole numbers", "whole numbers >= 1", lambda v: v >= 1)


def default_output(name: str) -> Path:
    """runs/NAME-NNN, the first that does not exist (not even as a dangling link); a name
    that would put it anywhere but directly in runs/ is refused."""
    from .scene import NAME_PATTERN

    base = Path("runs")
    if not NAME_PATTERN.fullmatch(name) or Path(name).name != name:
        raise SceneError(f"scene name {name!r} cannot name a folder in {base}/: pass -o")
    for k in range(1, 10000):
        candidate = base / f"{name}-{k:03d}"
        if not os.path.lexists(candidate):
            return candidate
    raise OutputExistsError(f"no free output folder {base}/{name}-NNN: pass -o")


def _limits(args: argparse.Namespace) -> AbstractContextManager[None]:
    """The context of a command: with --ignore-limits, the size guard gives way."""
    from contextlib import nullcontext

    from . import limits

    return limits.ignored() if getattr(args, "ignore_limits", False) else nullcontext()


def _cmd_check(args: argparse.Namespace) -> int:
    with _limits(args):
        return _check(args)


def _check(args: argparse.Namespace) -> int:
    import json

    from .check import assess
    from .plan import prepare

    plan = prepare(args.scene or BUILTIN_SCENE)
    report = assess(plan, args.np, kokkos=args.kokkos)
    if args.json:
        print(
            json.dumps(
                {**report.values, "warnings": report.warnings, "refusals": report.refusals},
                indent=2,
            )
        )
    else:
        print(report.format())
    return 2 if report.refusals else 0


def _cmd_run(args: argparse.Namespace) -> int:
    with _limits(args):
        return _run(args)


def _run(args: argparse.Namespace) -> int:
    from .check import assess, require_stable
    from .plan import prepare
    from .quoting import output_folder_value
    from .runner import run_checked
    from .scene import load_scene

    scene = load_scene(args.scene or BUILTIN_SCENE)
    if args.resolution is not None:
        from .study import at_resolution

        scene = at_resolution(scene, args.resolution)
    if args.box_scale is not None:
        from .study import at_box_scale

        scene = at_box_scale(scene, args.box_scale)
    plan = prepare(scene)
    report = assess(plan, args.np)
    require_stable(plan, report)
    for warning in report.warnings:
        print(f"lammps-susp: warning: {warning}", file=sys.stderr)
    if args.resume and not args.output:
        raise SceneError("--resume needs the output folder of the run: -o FOLDER")
    if args.resume and args.overwrite:
        raise SceneError("--resume and --overwrite contradict each other: choose one")
    out = Path(args.output) if args.output else default_output(plan.scene.name)
    output_folder_value(out)  # a folder LAMMPS cannot name is refused before anything is written
    result = run_checked(
        plan,
        report,
        out,
        np=args.np,
        threads=args.threads,
        overwrite=args.overwrite,
        progress=not args.no_progress,
        resume=args.resume,
        kokkos=args.kokkos,
        gpus=args.gpus,
        warn=lambda text: print(f"lammps-susp: warning: {_one_line(text)}", file=sys.stderr),
    )
    s = result.summary
    kk = s.get("kokkos")
    on = (
        ""
        if not kk
        else (
            f" on KOKKOS {kk['backend']}"
            + (f", {kk['gpus']} GPU(s) per node" if kk.get("gpus") else "")
        )
    )
    print(
        f"{s['scene']}: {s['n_steps']} steps of {s['dt']:.4g} s, {s['n_particles']['total']} "
        f"particles, {s['n_ranks']} rank(s) x {s.get('threads', 1)} thread(s){on}, "
        f"{s['wall_time_s']:.1f} s, "
        f"{s['atom_steps_per_s'] / 1e6:.3f} M atom-steps/s -> {out}"
    )
    for b in s.get("bodies", []):
        print(
            f"  body {b['index']} ({b['shape']}): {b['n_particles']} particles, "
            f"mass {b['mass']:.4g} kg"
        )
    return 0


def _cmd_render(args: argparse.Namespace) -> int:
    from .plan import prepare
    from .render import render_input

    sys.stdout.write(render_input(prepare(args.scene or BUILTIN_SCENE)))
    return 0


def _cmd_analyze(args: argparse.Namespace) -> int:

    from . import analysis, figures, outputs

    out = Path(args.output)
    if not (out / outputs.SUMMARY).exists():
        raise SceneError(f"'{out}' is not the output folder of a run (no {outputs.SUMMARY})")
    result = analysis.jeffery(out, args.body)
    outputs.write_json(out / "jeffery.json", result)
    plots = figures.plot_jeffery(out, args.body)
    error = result["period_rel_error"]  # None exactly when period_measured is
    if error is None:
        print(
            f"body {args.body}: no complete half period yet (analytic period "
            f"{result['period_analytic']:.4g} s); see {plots[0]}"
        )
    else:
        print(
            f"body {args.body}: r_e = {result['aspect_ratio']:.3g}, period "
            f"{result['period_measured']:.4g} s measured over {result['n_half_periods']} half "
            f"period(s), {result['period_analytic']:.4g} s analytic (eq. 28), error "
            f"{100 * error:+.2f} % -> {out / 'jeffery.json'}"
        )
        sampled = result["period_rel_error_sampled"]
        if sampled is not None:
            print(
                f"  against eq. 28 for the body as its particles sample it (r_e = "
                f"{result['sampled_aspect_ratio']:.4g}): {100 * sampled:+.2f} %"
            )
    fit = result["rate_fit"]
    if fit is not None:
        shape = (
            f", as for r_e = {fit['rate_aspect_ratio']:.3g}"
            if fit["rate_aspect_ratio"] is not None
            else ""
        )
        print(
            f"  rate fit (eq. 27's form): mean rotation {fit['mean_rate_ratio']:.4f} x "
            f"gamma_dot/2, strain share {fit['strain_coefficient']:.4f}{shape}"
        )
    return 0


def _cmd_study(args: argparse.Namespace) -> int:
    from .scene import load_scene
    from .study import format_result, study

    scene = load_scene(args.scene)
    out = Path(args.output) if args.output else default_output(f"study-{scene.name}")
    if not args.resolutions and not args.box_scales:
        raise SceneError("study needs --resolutions or --box-scales")
    result = study(
        scene,
        args.resolutions,
        out,
        box_scales=args.box_scales,
        np_per_case=args.np,
        parallel=args.parallel,
        overwrite=args.overwrite,
        progress=not args.no_progress,
    )
    print(format_result(result))
    print(f"-> {out / 'study.csv'}")
    return 0


def _cmd_plot(args: argparse.Namespace) -> int:
    from . import outputs
    from .figures import parse_times, plot_all

    if not (Path(args.output) / outputs.SUMMARY).exists():
        raise SceneError(
            f"'{args.output}' is not the output folder of a run (no {outputs.SUMMARY})"
        )
    for path in plot_all(
        args.output,
        vtk=args.vtk,
        formats=args.format,
        times=parse_times(args.times),
        quantity=args.field,
        jobs=args.jobs,
        movie=args.movie,
        progress=False if args.no_progress else None,
    ):
        print(path)
    return 0


def _cmd_report(args: argparse.Namespace) -> int:
    from . import outputs
    from .report import build_report

    if not (Path(args.output) / outputs.SUMMARY).exists():
        raise SceneError(
            f"'{args.output}' is not the output folder of a run (no {outputs.SUMMARY})"
        )
    print(
        build_report(
            args.output,
            plot=not args.no_plot,
            movie=args.movie,
            progress=False if args.no_progress else None,
        )
    )
    return 0


def _cmd_build_lammps(args: argparse.Namespace) -> int:
    import time

    from .lammps_build import build

    start = time.perf_counter()
    b = build(
        args.kokkos,
        arch=args.arch,
        lammps_source=args.lammps_source,
        kokkos_source=args.kokkos_source,
        jobs=args.jobs,
        prune=not args.all_styles,
        progress=not args.no_progress,
    )
    took = sum(b.seconds.values())
    how = (
        f"built in {took / 60:.1f} min"
        if time.perf_counter() - start > 0.5 * took
        else f"found in the cache, built {b.inputs.get('date', '')} in {took / 60:.1f} min"
    )
    print(
        f"LAMMPS {b.lammps_version} with KOKKOS ({b.kokkos_devices}"
        f"{', ' + b.arch if b.arch else ''}) in {b.folder} ({how})"
    )
    print(
        f"  lmp: {b.lmp}\n  plugin: {b.plugin}\n  run with: lammps-susp run SCENE "
        f"{'--gpus 1' if b.gpu else '--kokkos --threads N'}"
    )
    return 0


def _cmd_schema(_args: argparse.Namespace) -> int:
    from .scene_schema import json_schema_text

    sys.stdout.write(json_schema_text())
    return 0


def _cmd_info(_args: argparse.Namespace) -> int:
    from . import __version__, environment

    environment.prepare()
    from lammps import lammps

    with lammps(cmdargs=["-nocite", "-log", "none", "-screen", "none"]) as lmp:
        styles = [s for s in lmp.available_styles("pair") if s.startswith("sph/adami")]
        print(f"lammps-susp {__version__}")
        print(
            f"LAMMPS {lmp.version()} (wheel {environment.lammps_wheel_version()}), "
            f"OPENMP {'yes' if lmp.has_package('OPENMP') else 'no'}"
        )
        print(
            f"plugin: {environment.PLUGIN_FILE} ({'loaded: ' + ', '.join(styles) if styles else 'NOT loaded'})"
        )
        print(f"mpirun: {environment.mpirun()}")
        return 0 if styles else 1


def _one_line(err: object) -> str:
    """An error message as one printable line: line breaks and other control characters
    (from a file name, say) escaped, bytes that are not UTF-8 shown as escapes."""
    text = str(err)
    text = text.encode("utf-8", "backslashreplace").decode("utf-8")
    return "".join(ch if ch.isprintable() else ascii(ch)[1:-1] for ch in text)


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    # the library's messages (logging): progress and notes, one plain line each on stderr
    logging.basicConfig(level=logging.INFO, format="%(message)s", stream=sys.stderr)
    if args.command is None:
        parser.print_help()
        return 2
    handler = {
        "run": _cmd_run,
        "render": _cmd_render,
        "info": _cmd_info,
        "schema": _cmd_schema,
        "analyze": _cmd_analyze,
        "check": _cmd_check,
        "plot": _cmd_plot,
        "report": _cmd_report,
        "study": _cmd_study,
        "build-lammps": _cmd_build_lammps,
    }[args.command]
    try:
        status = handler(args)
        sys.stdout.flush()  # a reader gone away (| head) shows here, not at exit
        return status
    except BrokenPipeError:
        # nobody reads the output any more: stop without a traceback (Python's advice:
        # point stdout at devnull so that the flush at exit does not fail again)
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    except RunInterrupted as err:  # stopped cleanly: the folder resumes
        print(f"lammps-susp: {_one_line(err)}", file=sys.stderr)
        return 128 + err.signum
    except (SceneError, OutputExistsError) as err:
        print(f"lammps-susp: error: {_one_line(err)}", file=sys.stderr)
        return 2
    except (LammpsRunError, SetupError) as err:  # also DamagedOutputError: a damaged file
        print(f"lammps-susp: error: {_one_line(err)}", file=sys.stderr)
        return 1
    except SuspError as err:  # e.g. analysis of a folder that lacks what it needs
        print(f"lammps-susp: error: {_one_line(err)}", file=sys.stderr)
        return 2
    except OSError as err:  # a file of a command other than run (plot on a full disk, ...)
        where = f": '{_one_line(err.filename)}'" if getattr(err, "filename", None) else ""
        print(f"lammps-susp: error: {_one_line(err.strerror or err)}{where}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("lammps-susp: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
