"""One self-contained HTML page per run folder (``lammps-susp report OUT``): OUT/report.html.

It opens offline, without external assets or scripts: the figures are embedded as data URIs,
the style sheet is inline, the links to the CSVs, the ParaView series and the movie are
relative to the run folder. The page (``templates/report/report.html.j2``, Jinja) shows:

* the run at a glance: status, particles, steps, time step, simulated and wall time, speed
  (atom-steps/s), MPI ranks and threads, LAMMPS;
* the stability monitors: each one's limit, the largest value the log shows (density
  deviation, Mach number, overlapping bodies; thermo output at every output step) and its
  verdict;
* the check of the scene (``lammps-susp check``), repeated when the scene file is at hand
  and still gives the input that ran, and the warnings given before the run;
* the profile against the channel's reference (exact, or single-phase with bodies), the
  Jeffery comparison of each spheroid in shear;
* every figure of the folder, the movie, links to the files and the scene file itself.
"""

from __future__ import annotations

import base64
import datetime
import math
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from . import analysis, outputs
from .errors import SuspError

if TYPE_CHECKING:
    import jinja2
    import pandas as pd

REPORT = "report.html"
#: figures in the order the page shows them (others follow by name), with captions
FIGURE_ORDER = [
    (
        "profile",
        "Velocity profile v_x(z) at several times: simulation (points) and the "
        "channel's reference (lines).",
    ),
    (
        "field_xz",
        "Speed on the x-z plane, streamlines of the in-plane velocity, bodies' cross-sections.",
    ),
    (
        "field_xy",
        "Speed on the x-y plane, streamlines of the in-plane velocity, bodies' cross-sections.",
    ),
    ("bodies_height", "Height of each body's centre of mass over time."),
    (
        "surface_point",
        "Height of the tip of each body's a-axis, with and without the centre of mass's motion.",
    ),
    ("jeffery_angle", "Orientation angle phi(t) against Jeffery's orbit."),
    ("jeffery_rate", "Rotation rate dphi/dt against phi, simulation and eq. 27."),
]
#: files of the run folder the page links to, with what they hold
LINKED_FILES = [
    (outputs.PROFILE, "velocity profiles (time, z, vx)"),
    (outputs.BODIES, "bodies over time (centre, velocity, orientation, force, angles)"),
    (outputs.RHEOLOGY, "wall shear stresses and the effective viscosity"),
    ("particles.pvd", "ParaView time series of every particle (vtk/)"),
    ("field.mp4", "movie of the velocity field"),
    ("field.gif", "movie of the velocity field"),
    (outputs.SUMMARY, "summary of the run"),
    ("jeffery.json", "Jeffery analysis (lammps-susp analyze)"),
    (outputs.SCENE_COPY, "the scene file"),
    (outputs.INPUT, "the LAMMPS input that ran"),
    (outputs.LOG, "LAMMPS's log"),
    (outputs.DUMP, "particle dump (LAMMPS text)"),
]


def _environment() -> jinja2.Environment:
    import jinja2

    from .render import templates_dir

    return jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(templates_dir() / "report")),
        autoescape=jinja2.select_autoescape(("html", "j2")),
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
    )


def thermo(out: Path) -> pd.DataFrame | None:
    """The thermo rows of log.lammps as a DataFrame (Step, Time, c_rho_min, ...), the step
    repeated where a run continues another once; None without a log or rows."""
    import pandas as pd

    path = Path(out) / outputs.LOG
    if not path.is_file():
        return None
    header, names, rows = None, None, []
    with open(path, encoding="utf-8", errors="replace") as handle:
        for line in handle:
            fields = line.split()
            if fields[:2] == ["Step", "Time"]:
                header = fields
                continue
            if header is None:
                continue
            if line.startswith("Loop time") or len(fields) != len(header):
                header = None if line.startswith("Loop time") else header
                continue
            try:
                values = [float(x) for x in fields]
            except ValueError:
                continue
            if names is not None and header != names:
                rows = []  # another thermo style: keep the last one's rows
            names = header
            rows.append(values)
    if not rows:
        return None
    df = pd.DataFrame(rows, columns=names)
    return df.drop_duplicates(subset="Step", keep="last").reset_index(drop=True)


def monitor_rows(s: dict, log: pd.DataFrame | None) -> list[dict]:
    """Each monitor with its limit, the largest value the log shows and its verdict."""
    status = str(s.get("status", ""))
    rows = []
    rho0 = s["rest_density"]
    for m in s.get("monitors", []):
        largest = None
        if log is not None:
            if m["variable"] == "monitor_density" and {"c_rho_min", "c_rho_max"} <= set(log):
                largest = float(
                    max((log.c_rho_max / rho0 - 1.0).max(), (1.0 - log.c_rho_min / rho0).max())
                )
            elif "v_" + m["variable"] in log:
                largest = float(log["v_" + m["variable"]].max())
        stopped = f"by the {m['name']} monitor" in status
        if stopped:
            verdict = "stopped the run"
        elif status == "ok":
            verdict = "passed at every output"
        else:
            verdict = "passed until the run stopped"
        rows.append(
            {
                "name": m["name"],
                "what": m["what"],
                "limit": f"{m['limit']:g}",
                "largest": "not in the log" if largest is None else f"{largest:.4g}",
                "verdict": verdict,
                "bad": stopped,
            }
        )
    return rows


def _without_comments(text: str) -> str:
    return "\n".join(line for line in text.splitlines() if not line.lstrip().startswith("#"))


def check_table(out: Path, s: dict) -> dict:
    """``lammps-susp check`` of the run's scene, repeated: rows, warnings, refusals, and a
    note. Only a scene that renders the very input that ran counts (the scene file as it
    was given, else the copy in the folder; at the resolution of the run)."""
    from . import limits
    from .plan import prepare
    from .render import render_input
    from .scene import load_scene
    from .check import assess
    from .study import at_resolution

    ran = out / outputs.INPUT
    candidates = []
    source = s.get("scene_source")
    if source and Path(source).is_file():
        candidates.append(Path(source))
    if (out / outputs.SCENE_COPY).is_file():
        candidates.append(out / outputs.SCENE_COPY)
    if not candidates or not ran.is_file():
        return {
            "rows": [],
            "warnings": [],
            "refusals": [],
            "note": "the scene was not a file (or its copy and input.lmp are missing): "
            "the check is not repeated",
        }
    expected = _without_comments(ran.read_text(errors="replace"))
    resolution = round(s["height"] / s["spacing"])
    reasons = []
    for path in candidates:
        try:
            with limits.ignored():
                scene = load_scene(path)
                if scene.name != s["scene"]:
                    scene = at_resolution(scene, resolution)
                plan = prepare(scene)
                if _without_comments(render_input(plan, kokkos=bool(s.get("kokkos")))) != expected:
                    reasons.append(f"{path.name} no longer gives the input that ran")
                    continue
                report = assess(plan, int(s.get("n_ranks", 1)))
        except (SuspError, OSError) as err:
            reasons.append(f"{path.name}: {err}")
            continue
        return {
            "rows": report.rows,
            "warnings": report.warnings,
            "refusals": report.refusals,
            "note": f"repeated from {path}",
        }
    return {
        "rows": [],
        "warnings": [],
        "refusals": [],
        "note": "the check is not repeated: " + "; ".join(reasons),
    }


def _facts(s: dict) -> list[tuple[str, str]]:
    counts = s["n_particles"]
    parts = ", ".join(f"{k.replace('_', ' ')} {v}" for k, v in counts.items() if k != "total")
    kokkos = s.get("kokkos")
    backend = (
        "CPU styles"
        if not kokkos
        else f"KOKKOS {kokkos.get('backend')}"
        + (f", {kokkos['gpus']} GPU(s) per node" if kokkos.get("gpus") else "")
    )
    facts = [
        ("status", str(s.get("status", "unknown"))),
        ("particles", f"{counts['total']} ({parts})"),
        (
            "steps",
            f"{s['n_steps']} of {s['dt']:.4g} s"
            + (
                f" ({s['n_steps_planned']} planned)"
                if s.get("n_steps_planned", s["n_steps"]) != s["n_steps"]
                else ""
            ),
        ),
        (
            "simulated time",
            f"{s.get('end_time', s['n_steps'] * s['dt']):.4g} s, output every "
            f"{s.get('output_interval', float('nan')):.4g} s",
        ),
        ("wall time", f"{s['wall_time_s']:.1f} s"),
        ("speed", f"{s.get('atom_steps_per_s', 0.0) / 1e6:.3f} M atom-steps/s"),
        (
            "ranks",
            f"{s.get('n_ranks', 1)} MPI rank(s) x {s.get('threads', 1)} thread(s), {backend}",
        ),
        ("LAMMPS", str(s.get("lammps_version", "?"))),
        (
            "lattice",
            f"dx = {s['spacing']:.4g} m, {round(s['height'] / s['spacing'])} "
            f"across H = {s['height']:.4g} m",
        ),
        (
            "fluid",
            f"rho0 = {s['rest_density']:.4g} kg/m^3, mu = {s['viscosity']:.4g} Pa s, "
            f"c = {s.get('sound_speed', float('nan')):.4g} m/s, start: "
            f"{s.get('initial_velocity', 'rest')}",
        ),
    ]
    return facts


def _profile_rows(out: Path, s: dict) -> dict | None:
    try:
        df = analysis.profile_vs_theory(out)
    except SuspError:
        return None
    scale = abs(s["reference_velocity"]) or 1.0
    rows = [
        {
            "time": f"{t:.4g}",
            "error": f"{np.abs(g.error).max() / scale:.3g}",
            "rms": f"{math.sqrt(float(np.mean(g.error**2))) / scale:.3g}",
        }
        for t, g in df.groupby("time")
    ]
    return {
        "reference": df.attrs["reference"],
        "exact": df.attrs["exact"],
        "rows": rows,
        "scale": f"{scale:.4g}",
    }


def _jeffery_rows(out: Path, s: dict) -> list[dict]:
    if not s.get("bodies") or analysis.shear_rate(s) == 0.0:
        return []
    rows = []
    for b in s["bodies"]:
        try:
            analysis.aspect_ratio(b)
            j = analysis.jeffery(out, b["index"])
        except SuspError:
            continue

        def number(value: float | None, fmt: str = "{:.4g}") -> str:
            return "-" if value is None else fmt.format(value)

        fit = j["rate_fit"]
        rows.append(
            {
                "body": b["index"],
                "aspect_ratio": number(j["aspect_ratio"], "{:.3g}"),
                "shear_rate": number(j["shear_rate"]),
                "re_p": number(j["reynolds_particle"], "{:.3g}"),
                "analytic": number(j["period_analytic"]),
                "measured": number(j["period_measured"]),
                "half_periods": j["n_half_periods"],
                "error": number(
                    None if j["period_rel_error"] is None else 100 * j["period_rel_error"],
                    "{:+.2f} %",
                ),
                "kappa": number(fit["mean_rate_ratio"] if fit else None),
                "lambda": number(fit["strain_coefficient"] if fit else None),
            }
        )
    return rows


def _order(name: str) -> tuple[int, str]:
    for k, (prefix, _) in enumerate(FIGURE_ORDER):
        if name.startswith(prefix):
            return k, name
    return len(FIGURE_ORDER), name


def _caption(name: str) -> str:
    for prefix, caption in FIGURE_ORDER:
        if name.startswith(prefix):
            return caption
    return ""


def _data_uri(path: Path, mime: str) -> str:
    return f"data:{mime};base64," + base64.b64encode(path.read_bytes()).decode("ascii")


def _size(n: float) -> str:
    for unit in ("B", "kB", "MB", "GB"):
        if n < 1000 or unit == "GB":
            return f"{n:.0f} {unit}" if unit == "B" else f"{n:.1f} {unit}"
        n /= 1000.0
    return f"{n} B"


def build_report(
    out: str | Path, plot: bool = True, progress: bool | None = None, movie: bool = False
) -> Path:
    """OUT/report.html; with ``plot`` the figures (PNG) are made first (figures.plot_all),
    with ``movie`` also the movie."""
    from . import __version__

    out = Path(out)
    if not (out / outputs.SUMMARY).exists():
        raise SuspError(f"'{out}' is not the output folder of a run (no {outputs.SUMMARY})")
    s = analysis.summary(out)
    if plot:
        from .figures import plot_all

        plot_all(out, formats=("png",), progress=progress, movie=movie)
    figures = [
        {"name": p.stem, "caption": _caption(p.stem), "src": _data_uri(p, "image/png")}
        for p in sorted(out.glob("*.png"), key=lambda p: _order(p.stem))
    ]
    movie_file = next((out / n for n in ("field.mp4", "field.gif") if (out / n).is_file()), None)
    scene_copy = out / outputs.SCENE_COPY
    context = {
        "scene": s["scene"],
        "version": __version__,
        "generated": datetime.datetime.now().strftime("%Y-%m-%d %H:%M"),
        "folder": str(out.resolve()),
        "ok": s.get("status") == "ok",
        "facts": _facts(s),
        "monitors": monitor_rows(s, thermo(out)),
        "check": check_table(out, s),
        "run_warnings": list(s.get("warnings", [])),
        "profile": _profile_rows(out, s),
        "jeffery": _jeffery_rows(out, s),
        "figures": figures,
        "movie": None
        if movie_file is None
        else {
            "name": movie_file.name,
            "gif": movie_file.suffix == ".gif",
            "src": _data_uri(movie_file, "image/gif")
            if movie_file.suffix == ".gif"
            else movie_file.name,
        },
        "files": [
            {"href": name, "what": what, "size": _size((out / name).stat().st_size)}
            for name, what in LINKED_FILES
            if (out / name).is_file()
        ],
        "vtk": (out / "particles.pvd").is_file(),
        "scene_text": scene_copy.read_text(errors="replace") if scene_copy.is_file() else None,
    }
    text = _environment().get_template("report.html.j2").render(context)
    path = out / REPORT
    tmp = path.with_suffix(".html.tmp")
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(path)
    return path
