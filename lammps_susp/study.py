"""Error against resolution and run time, or against the box size (``lammps-susp study``).

Runs one scene at several resolutions (particles across the channel; body sizes, flow and
times in metres and seconds stay), or at several box sizes (``box_scales``: the box and the
channel height scaled at a fixed lattice spacing, the shear rate kept; see
:func:`at_box_scale`), one after another or side by side, and compares each run with its
exact solution: a spheroid's Jeffery period (eq. 28) when the scene has one in shear, a
sphere's rotation rate against gamma_dot/2 when it has a sphere in shear, else the channel
flow's exact profile (the start-up series from rest, the steady Couette profile
for a run started with it, Poiseuille for a body force). Writes ``study.csv``,
``study.json`` (with the observed order of convergence, or the period error extrapolated to
an unbounded box) and log-log plots of the error against wall time and against resolution
(or against the box's inverse size cubed).
"""

from __future__ import annotations

import copy
import csv
import logging
import math
import subprocess
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Literal, TypedDict, cast
from collections.abc import Mapping, Sequence

import numpy as np

from . import environment, analysis, figures, outputs
from .errors import LammpsRunError, SuspError
from .check import assess, require_stable
from .plan import prepare
from .runner import run_checked
from .scene import Scene, load_scene, scene_from_dict

log = logging.getLogger(__name__)


class StudyRow(TypedDict):
    """One case of a study: a row of study.csv (COLUMNS, an empty cell for None) and of
    study.json's ``cases`` (measure)."""

    resolution: int  #: particles across the channel
    box_scale: float | None  #: the scale asked for in a box-size study, else None
    lx: float | None  #: [m]; None when summary.json has no box
    ly: float | None  #: [m]
    height: float  #: [m]
    n_particles: int
    n_body_particles: int | None  #: None without bodies
    dt: float  #: [s]
    n_steps: int
    wall_time_s: float
    # a spheroid in shear: its Jeffery period and rate fit (analysis.jeffery), else None
    period_measured: float | None  #: [s]
    period_analytic: float | None  #: [s]
    period_rel_error: float | None
    #: r_e of the body as its particles sample it, and the period's error against eq. 28
    #: for that r_e (analysis.jeffery); None for runs that do not record the sampled shape
    sampled_aspect_ratio: float | None
    period_rel_error_sampled: float | None
    n_half_periods: int | None
    mean_rate_ratio: float | None  #: kappa of the rate fit (analysis.rate_fit)
    strain_coefficient: float | None  #: lambda of the rate fit
    # a sphere in shear: its rotation (analysis.sphere_rotation), else None
    rotation_rate_ratio: float | None
    rotation_rel_error: float | None
    #: without bodies: the largest abs(v_x error) after the start over the reference velocity
    profile_max_error: float | None


#: study.csv's columns: StudyRow's keys, in their order
COLUMNS = list(StudyRow.__annotations__)


#: the error a study follows: the first of these its first case has
ErrorKey = Literal["period_rel_error", "rotation_rel_error", "profile_max_error"]


class BoxExtrapolation(TypedDict):
    """The error in an unbounded box (extrapolate_to_unbounded): study.json's
    ``box_extrapolation``."""

    model: str  #: the fitted form, "e(s) = e_inf + C s^-p"
    error_unbounded: float  #: e_inf
    coefficient: float  #: C
    standard_error: float | None  #: e_inf's, from the residuals; None with two points
    with_exponent_2: float  #: e_inf of the fit with p = 2
    points: int  #: the measured cases fitted


class _StudyResultRequired(TypedDict):
    scene: str
    error: ErrorKey  #: the StudyRow column compared
    axis: Literal["box", "resolution"]
    convergence_order: float | None  #: of a resolution study (convergence_order)
    cases: list[StudyRow]


class StudyResult(_StudyResultRequired, total=False):
    """study.json (study)."""

    #: only in a box-size study: None with fewer than two measured cases
    box_extrapolation: BoxExtrapolation | None
    #: only in a resolution study of a spheroid: the order of period_rel_error_sampled (the
    #: error against eq. 28 for the body as sampled at each resolution)
    convergence_order_sampled: float | None


#: exponent p of the box-size extrapolation e(s) = e_inf + C s^-p: a force-free body's
#: disturbance flow (a stresslet) decays as r^-2 and its velocity gradient as r^-3, so the
#: walls' and the periodic images' effect on the body's rotation as (a/H)^3 and (a/L)^3,
#: i.e. as s^-3 for a box scaled by s
BOX_EXPONENT = 3.0


def at_resolution(scene: Scene, resolution: int) -> Scene:
    return scene.with_resolution(resolution, name=f"{scene.name}-res{resolution}")


def box_scale_label(scale: float) -> str:
    return f"{scale:g}"


def at_box_scale(scene: Scene, scale: float) -> Scene:
    """The scene in a box ``scale`` times as large along x, y and z at the same lattice
    spacing: each length rounded to a whole number of lattice spacings of the same parity
    as before (so a body at the box's centre keeps its lattice sites), the walls' velocities
    scaled with the height (the same shear rate), the bodies at the same offsets from the
    box's centre. The sound speed and the background pressure are fixed at the values
    lammps-susp derives for the scene itself (they would grow with the wall speed), and the
    viscosity is kept (not re-derived from a Reynolds number)."""
    if scene.populations:
        raise SuspError(
            f"{scene.source}: a box-size study needs bodies placed by their "
            "centres, not random ones ([[random_bodies]])"
        )
    if not scale > 0.0:
        raise SuspError(f"box scale {scale!r}: must be positive")
    numerics = prepare(scene).numerics
    data = copy.deepcopy(scene.data)
    dx = scene.domain.spacing

    def whole(length: float) -> float:
        n0 = round(length / dx)
        return (n0 + 2 * round((n0 * scale - n0) / 2)) * dx

    old = (scene.domain.lx, scene.domain.ly, scene.domain.height)
    new = tuple(whole(x) for x in old)
    if min(new) <= 0.0:
        raise SuspError(f"box scale {scale!r}: leaves no box")
    data["domain"].update(lx=new[0], ly=new[1], height=new[2], resolution=round(new[2] / dx))
    fluid = data["fluid"]
    fluid.pop("reynolds", None)
    fluid.update(
        viscosity=scene.fluid.viscosity,
        sound_speed=numerics.sound_speed,
        background_pressure=numerics.background_pressure,
    )
    ratio = new[2] / old[2]
    walls = data.get("walls", {})
    if "speed" in walls:
        walls["speed"] = walls["speed"] * ratio
    for key in ("top", "bottom"):
        if key in walls:
            walls[key] = [v * ratio for v in walls[key]]
    for body in data.get("bodies", []):
        body["center"] = [c + 0.5 * (n - o) for c, n, o in zip(body["center"], new, old)]
    data["scene"]["name"] = f"{scene.name}-box{box_scale_label(scale)}"
    return scene_from_dict(data, source=scene.source)


def _sphere_in_shear(summary: dict) -> int | None:
    if analysis.shear_rate(summary) == 0.0:
        return None
    return next((b["index"] for b in summary.get("bodies", []) if b["shape"] == "sphere"), None)


def _spheroid_in_shear(summary: dict) -> int | None:
    if analysis.shear_rate(summary) == 0.0:
        return None
    for b in summary.get("bodies", []):
        try:
            analysis.aspect_ratio(b)
        except SuspError:
            continue
        return b["index"]
    return None


def measure(out: Path) -> StudyRow:
    """The errors of one run against its exact solution."""
    s = analysis.summary(out)
    box = s.get("box")
    row: StudyRow = {
        "resolution": round(s["height"] / s["spacing"]),
        "box_scale": None,
        "lx": box[0][1] - box[0][0] if box else None,
        "ly": box[1][1] - box[1][0] if box else None,
        "height": s["height"],
        "n_particles": s["n_particles"]["total"],
        "n_body_particles": (sum(b.get("n_particles", 0) for b in s.get("bodies", [])) or None),
        "dt": s["dt"],
        "n_steps": s["n_steps"],
        "wall_time_s": s["wall_time_s"],
        "period_measured": None,
        "period_analytic": None,
        "period_rel_error": None,
        "sampled_aspect_ratio": None,
        "period_rel_error_sampled": None,
        "n_half_periods": None,
        "mean_rate_ratio": None,
        "strain_coefficient": None,
        "rotation_rate_ratio": None,
        "rotation_rel_error": None,
        "profile_max_error": None,
    }
    body = _spheroid_in_shear(s)
    sphere = _sphere_in_shear(s) if body is None else None
    if body is not None:
        j = analysis.jeffery(out, body)
        row.update(
            {
                "period_measured": j["period_measured"],
                "period_analytic": j["period_analytic"],
                "period_rel_error": j["period_rel_error"],
                "sampled_aspect_ratio": j["sampled_aspect_ratio"],
                "period_rel_error_sampled": j["period_rel_error_sampled"],
                "n_half_periods": j["n_half_periods"],
            }
        )
        if j["rate_fit"]:
            row.update(
                {
                    "mean_rate_ratio": j["rate_fit"]["mean_rate_ratio"],
                    "strain_coefficient": j["rate_fit"]["strain_coefficient"],
                }
            )
    elif sphere is not None:
        r = analysis.sphere_rotation(out, sphere)
        row.update(
            {"rotation_rate_ratio": r["rate_ratio"], "rotation_rel_error": r["rate_rel_error"]}
        )
    elif not s.get("bodies"):
        df = analysis.profile_vs_theory(out)
        df = df[df.time > 0]
        row["profile_max_error"] = float(np.abs(df.error).max() / s["reference_velocity"])
    return row


def convergence_order(resolutions: Sequence[int], errors: Sequence[float | None]) -> float | None:
    """Slope of log|error| against log(1/resolution) by least squares (order p: e ~ dx^p)."""
    pairs = [(r, abs(e)) for r, e in zip(resolutions, errors) if e not in (None, 0.0)]
    if len(pairs) < 2:
        return None
    x = np.log([1.0 / r for r, _ in pairs])
    y = np.log([e for _, e in pairs])
    return float(np.polyfit(x, y, 1)[0])


def extrapolate_to_unbounded(
    scales: Sequence[float], errors: Sequence[float | None], exponent: float = BOX_EXPONENT
) -> BoxExtrapolation | None:
    """The error in an unbounded box from errors at box scales s: least squares of
    e(s) = e_inf + C s^-p. ``standard_error``: e_inf's from the residuals (None with two
    points, which the line passes through); ``with_exponent_2``: e_inf of the same fit with
    p = 2, a measure of how much the assumed decay matters. None with fewer than two
    measured points."""
    pairs = [(s, e) for s, e in zip(scales, errors) if e is not None]
    if len(pairs) < 2:
        return None
    s = np.array([p[0] for p in pairs], dtype=float)
    e = np.array([p[1] for p in pairs], dtype=float)

    def fit(p: float) -> tuple[np.ndarray, np.ndarray]:
        design = np.column_stack([np.ones_like(s), s**-p])
        coef, *_ = np.linalg.lstsq(design, e, rcond=None)
        return coef, design

    (e_inf, slope), design = fit(exponent)
    standard_error = None
    if len(s) > 2:
        residual = e - design @ np.array([e_inf, slope])
        variance = residual @ residual / (len(s) - 2)
        cov = variance * np.linalg.inv(design.T @ design)
        standard_error = float(math.sqrt(cov[0, 0]))
    return {
        "model": f"e(s) = e_inf + C s^-{exponent:g}",
        "error_unbounded": float(e_inf),
        "coefficient": float(slope),
        "standard_error": standard_error,
        "with_exponent_2": float(fit(2.0)[0][0]),
        "points": len(s),
    }


def study(
    scene: Scene | str | Path,
    resolutions: list[int] | None,
    out: str | Path,
    *,
    box_scales: list[float] | None = None,
    np_per_case: int = 1,
    parallel: int = 1,
    overwrite: bool = False,
    progress: bool = True,
) -> StudyResult:
    """Run ``scene`` at each resolution into ``out/res_R``, or, with ``box_scales``, at each
    box scale (:func:`at_box_scale`, at the one resolution given or the scene's own) into
    ``out/box_S``; returns study.json's content."""
    if not isinstance(scene, Scene):
        scene = load_scene(scene)
    resolutions = list(resolutions or [])
    if box_scales:
        if len(resolutions) > 1:
            raise SuspError("a box-size study runs at one resolution: give one or none")
        base = at_resolution(scene, resolutions[0]) if resolutions else scene
        cases = [at_box_scale(base, s) for s in box_scales]
        labels = [f"box scale {box_scale_label(s)}" for s in box_scales]
        folders = [Path(out) / f"box_{box_scale_label(s)}" for s in box_scales]
        resolution_of = [base.domain.resolution] * len(cases)
    else:
        if len(resolutions) < 1:
            raise SuspError("a study needs at least one resolution")
        cases = [at_resolution(scene, r) for r in resolutions]
        labels = [f"resolution {r}" for r in resolutions]
        folders = [Path(out) / f"res_{r}" for r in resolutions]
        resolution_of = resolutions
    # refuse bad or unstable resolutions or boxes before running anything
    plans = [prepare(case) for case in cases]
    reports = [assess(plan, np_per_case) for plan in plans]
    for plan, report in zip(plans, reports):
        require_stable(plan, report)
    out = Path(out)
    outputs.prepare_folder(out, overwrite)

    def one(k: int) -> None:
        if progress:
            log.info("study: case %d/%d, %s", k + 1, len(cases), labels[k])
        if parallel > 1:  # side by side: each case in its own process
            _run_in_subprocess(
                scene,
                resolution_of[k],
                folders[k],
                np_per_case,
                box_scales[k] if box_scales else None,
            )
        else:
            run_checked(plans[k], reports[k], folders[k], np=np_per_case, progress=progress)

    if parallel > 1:
        with ThreadPoolExecutor(max_workers=parallel) as pool:
            list(pool.map(one, range(len(cases))))
    else:
        for k in range(len(cases)):
            one(k)

    rows = [measure(folder) for folder in folders]
    if box_scales:
        for row, s in zip(rows, box_scales):
            row["box_scale"] = s
    measured: tuple[ErrorKey, ...] = ("period_rel_error", "rotation_rel_error")
    key: ErrorKey = next((k for k in measured if rows[0][k] is not None), "profile_max_error")
    with open(out / "study.csv", "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=COLUMNS)
        writer.writeheader()
        for row in rows:
            cells: Mapping[str, object] = row  # COLUMNS are its keys
            writer.writerow({k: ("" if cells[k] is None else cells[k]) for k in COLUMNS})
    result: StudyResult = {
        "scene": scene.name,
        "error": key,
        "axis": "box" if box_scales else "resolution",
        "convergence_order": None,
        "cases": rows,
    }
    if box_scales:
        # s: the channel height over the base scene's (the lengths are rounded to lattice
        # spacings, so the actual ratio, not the nominal scale)
        scales = [r["height"] / base.domain.height for r in rows]
        result["box_extrapolation"] = extrapolate_to_unbounded(scales, [r[key] for r in rows])
        figures.plot_study_box(out, rows, scales, key, result["box_extrapolation"])
    else:
        order = convergence_order([r["resolution"] for r in rows], [r[key] for r in rows])
        result["convergence_order"] = order
        if key == "period_rel_error":
            result["convergence_order_sampled"] = convergence_order(
                [r["resolution"] for r in rows], [r["period_rel_error_sampled"] for r in rows]
            )
        figures.plot_study_resolution(out, rows, key, order)
    outputs.write_json(out / "study.json", result)
    return result


def _run_in_subprocess(
    scene: Scene, resolution: int, folder: Path, np_per_case: int, box_scale: float | None = None
) -> None:
    source = Path(scene.source)
    if not source.is_file():
        raise SuspError("running cases side by side needs the scene as a file")
    cmd = [
        *environment.python_module_command("lammps_susp.cli"),
        "run",
        str(source),
        "-o",
        str(folder),
        "--np",
        str(np_per_case),
        "--no-progress",
        "--resolution",
        str(resolution),
    ]
    if box_scale is not None:
        cmd += ["--box-scale", repr(box_scale)]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        raise LammpsRunError(
            f"case at resolution {resolution} failed: "
            f"{proc.stderr.strip().splitlines()[-1] if proc.stderr else ''}"
        )


def format_result(result: StudyResult) -> str:
    box = result.get("axis") == "box"
    first = "box" if box else "res"
    lines = [f"{first:>5} {'particles':>10} {'steps':>7} {'wall s':>8} {result['error']:>18}"]
    for r in result["cases"]:
        e = r[result["error"]]
        # a box study's cases have their scale
        label = box_scale_label(cast(float, r["box_scale"])) if box else r["resolution"]
        lines.append(
            f"{label:>5} {r['n_particles']:>10} {r['n_steps']:>7} "
            f"{r['wall_time_s']:>8.1f} {'' if e is None else f'{e:.4g}':>18}"
        )
    if box:
        fit = result.get("box_extrapolation")
        if fit is None:
            lines.append("unbounded box: - (fewer than two measured cases)")
        else:
            se = fit["standard_error"]
            lines.append(
                f"unbounded box ({fit['model']}): {fit['error_unbounded']:.4g}"
                + ("" if se is None else f" +- {se:.2g}")
                + f" (with s^-2: {fit['with_exponent_2']:.4g})"
            )
        return "\n".join(lines)
    order = result["convergence_order"]
    lines.append("observed order of convergence: " + ("-" if order is None else f"{order:.2f}"))
    if "convergence_order_sampled" in result:
        sampled = [r["period_rel_error_sampled"] for r in result["cases"]]
        order = result["convergence_order_sampled"]
        lines.append(
            "against eq. 28 for the body as sampled: "
            + ", ".join("-" if e is None else f"{e:.4g}" for e in sampled)
            + "; observed order "
            + ("-" if order is None else f"{order:.2f}")
        )
    return "\n".join(lines)
