"""Reading a run's outputs and comparing them with theory (pandas, MDAnalysis).

Works on an output folder (see :mod:`lammps_susp.outputs`) and knows nothing of LAMMPS.
"""

from __future__ import annotations

from pathlib import Path
from collections.abc import Sequence
from typing import Any, TypedDict, cast

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike

from . import outputs, rawfiles, theory
from .orientation import rotate, rotation_matrix
from .errors import DamagedOutputError, SuspError
from .quoting import shown


def summary(out: str | Path) -> dict:
    """summary.json; a key it lacks is a DamagedOutputError naming the file and the key."""
    return outputs.read_summary(Path(out))


def read_table(path: Path, columns: Sequence[str]) -> pd.DataFrame:
    """A CSV file of the output folder with at least ``columns``, all numbers, every row
    complete; DamagedOutputError naming the file and what is wrong otherwise."""
    if not path.is_file():
        raise DamagedOutputError(f"{shown(path)} not found")
    try:
        df = pd.read_csv(path)
    except pd.errors.EmptyDataError:
        raise DamagedOutputError(f"{shown(path)} is empty") from None
    except (pd.errors.ParserError, UnicodeDecodeError, ValueError) as err:
        reason = str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__
        raise DamagedOutputError(f"{shown(path)} is damaged: {reason}") from None
    except OSError as err:
        raise DamagedOutputError(f"{shown(path)} cannot be read: {err.strerror}") from None
    missing = [c for c in columns if c not in df.columns]
    if missing:
        raise DamagedOutputError(
            f"{shown(path)} is damaged: no column {', '.join(missing)} "
            f"(columns: {', '.join(map(str, df.columns))})"
        )
    if df.empty:
        raise DamagedOutputError(f"{shown(path)} holds no rows")
    for c in columns:
        if not pd.api.types.is_numeric_dtype(df[c]):
            raise DamagedOutputError(
                f"{shown(path)} is damaged: column {c} holds values that are not numbers"
            )
    incomplete = df[list(columns)].isna().any(axis=1) | ~np.isfinite(
        df[list(columns)].to_numpy(dtype=float)
    ).all(axis=1)
    if incomplete.any():
        row = int(np.flatnonzero(incomplete.to_numpy())[0]) + 2  # the header is line 1
        raise DamagedOutputError(
            f"{shown(path)} is damaged at line {row}: a value is missing or not finite (truncated?)"
        )
    return df


def profile(out: str | Path) -> pd.DataFrame:
    """profile.csv: time [s], z [m] from the bottom wall's surface, vx [m/s]."""
    return read_table(Path(out) / outputs.PROFILE, ("time", "z", "vx"))


def _dump_columns(path: Path) -> list[str]:
    return rawfiles.check_dump(path)


def particles(out: str | Path) -> Any:
    """The particle dump as an MDAnalysis Universe.

    ``ts.time`` is the simulated time (MDAnalysis takes the step number times dt).
    Positions are LAMMPS's (z from the bottom wall's fluid-side surface): MDAnalysis moves
    the box to the origin, which is undone here. The extra per-atom columns of a frame
    (``density``, ``pressure``, and ``mol``, the body of each particle, 0 for fluid and walls,
    in scenes with bodies) are in ``u.trajectory.ts.data``. Masses are set from the run (the
    dump holds none).
    """
    import warnings

    import MDAnalysis as mda
    from MDAnalysis.transformations import translate

    out = Path(out)
    s = summary(out)
    dump = out / outputs.DUMP
    extra = [
        c for c in _dump_columns(dump) if c in ("mol", "density", "pressure", "solid_fraction")
    ]
    with warnings.catch_warnings():  # the dump has no masses: set below, not guessed
        warnings.filterwarnings("ignore", message="Guessed all Masses")
        try:
            u = mda.Universe(
                str(dump),
                format="LAMMPSDUMP",
                lammps_coordinate_convention="unscaled",
                additional_columns=extra,
                dt=s["dt"],
            )
        except (ValueError, IndexError, KeyError, EOFError, OSError) as err:
            raise DamagedOutputError(
                f"{shown(dump)} is damaged: {str(err).strip()[:120]}"
            ) from None
    masses = np.full(len(u.atoms), s["mass"])
    for b in s.get("bodies", []):
        first = 1 + sum(x["n_particles"] for x in s["bodies"] if x["index"] < b["index"])
        ids = u.atoms.ids
        masses[(ids >= first) & (ids < first + b["n_particles"])] = b["particle_mass"]
    u.atoms.masses = masses
    u.trajectory.add_transformations(translate([b[0] for b in s["box"]]))
    return u


def starts_with_couette(s: dict) -> bool:
    """Whether the run's fluid started with the steady wall profile (``[fluid]
    initial_velocity = "couette"``); summaries without the key started from rest."""
    return s.get("initial_velocity", "rest") == "couette"


def channel_theory(z: ArrayLike, t: float, s: dict) -> np.ndarray:
    """Exact x-velocity of the channel flow of a run at time ``t`` (Couette plus Poiseuille).

    The flow is linear in the wall speeds and the body force, so the solutions add. The wall
    part follows the start of the run: the steady Couette profile at every time when the
    fluid started with it (``initial_velocity = "couette"``: the ramp of the wall speeds),
    the start-up series from rest otherwise. The body force always starts from rest (the
    initial ramp holds only the walls' profile). With bodies it is the single-phase flow
    the bodies disturb, not an exact solution of the run (see ``reference_label``). Valid
    for walls moving along x and a body force along x (the manual's Model page, exact results).
    """
    nu = s["viscosity"] / s["rest_density"]
    height = s["height"]
    u_bottom, u_top = s["wall_velocity"]["bottom"][0], s["wall_velocity"]["top"][0]
    if starts_with_couette(s):
        u = theory.couette_steady(z, height, u_bottom, u_top)
    else:
        u = theory.couette_startup(z, t, height, nu, u_bottom, u_top)
    g_x = s["body_force"][0]
    if g_x != 0.0:
        u = u + theory.poiseuille_startup(z, t, height, nu, g_x)
    return u


def channel_steady(z: ArrayLike, s: dict) -> np.ndarray:
    """The steady state the channel flow of a run tends to (Couette plus Poiseuille) [m/s]."""
    nu = s["viscosity"] / s["rest_density"]
    u = theory.couette_steady(
        z, s["height"], s["wall_velocity"]["bottom"][0], s["wall_velocity"]["top"][0]
    )
    g_x = s["body_force"][0]
    if g_x != 0.0:
        u = u + theory.poiseuille_steady(z, s["height"], nu, g_x)
    return u


def reference_is_steady(s: dict) -> bool:
    """Whether channel_theory is the same at every time (no start-up part)."""
    walls = s["wall_velocity"]["bottom"][0] != 0.0 or s["wall_velocity"]["top"][0] != 0.0
    return s["body_force"][0] == 0.0 and (starts_with_couette(s) or not walls)


def reference_label(s: dict) -> str:
    """What channel_theory is for this run, as figures and reports name it: 'exact steady
    Couette', 'exact Couette start-up', 'exact Poiseuille start-up', their sum, ...; with
    bodies 'single-phase ...' (the flow without the bodies, which is not the run's)."""
    parts = []
    w = s["wall_velocity"]
    if w["bottom"][0] != 0.0 or w["top"][0] != 0.0:
        parts.append("steady Couette" if starts_with_couette(s) else "Couette start-up")
    if s["body_force"][0] != 0.0:
        parts.append("Poiseuille start-up")
    what = " + ".join(parts) or "fluid at rest"
    if s.get("bodies"):
        return f"single-phase {what} (without the bodies)"
    return f"exact {what}"


def profile_vs_theory(out: str | Path) -> pd.DataFrame:
    """profile.csv with the channel's reference solution and the difference: time, z, vx,
    vx_exact, error.

    ``vx_exact`` is channel_theory: the exact solution of a channel without bodies, the
    single-phase flow with them; ``df.attrs["reference"]`` names it (reference_label) and
    ``df.attrs["exact"]`` is False with bodies.
    """
    s = summary(out)
    df = profile(out)
    exact = np.empty(len(df))
    for t, rows in df.groupby("time").groups.items():
        exact[np.asarray(rows)] = channel_theory(df.loc[rows, "z"].to_numpy(), cast(float, t), s)
    df = df.assign(vx_exact=exact, error=df["vx"] - exact)
    df.attrs["reference"] = reference_label(s)
    df.attrs["exact"] = not s.get("bodies")
    return df


# ---------------------------------------------------------------------------- bodies


def bodies(out: str | Path) -> pd.DataFrame:
    """bodies.csv: one row per body and output time (see lammps_susp.outputs)."""
    path = Path(out) / outputs.BODIES
    if not path.exists():
        raise SuspError(f"'{out}' has no {outputs.BODIES}: the run had no bodies")
    return read_table(path, outputs.BODY_COLUMNS)


def body_trajectory(out: str | Path, body: int = 1) -> pd.DataFrame:
    """Centre of mass, velocity and orientation of one body over time."""
    df = bodies(out)
    if body not in set(df.body):
        raise SuspError(f"'{out}' has no body {body} (bodies: {sorted(set(df.body))})")
    return df[df.body == body].reset_index(drop=True)


def surface_point(out: str | Path, point: ArrayLike, body: int = 1) -> pd.DataFrame:
    """Trajectory of a point fixed in a body: x(t) = X(t) + R(q(t)) p, p in the body frame [m].

    E.g. ``point = (0, 0, c)`` is the tip of an ellipsoid's c-axis (paper, Fig. 8).
    """
    traj = body_trajectory(out, body)
    q = traj[["qw", "qx", "qy", "qz"]].to_numpy()
    p = np.broadcast_to(np.asarray(point, dtype=float), (len(traj), 3))
    x = traj[["x", "y", "z"]].to_numpy() + rotate(q, p)
    return pd.DataFrame({"time": traj.time, "x": x[:, 0], "y": x[:, 1], "z": x[:, 2]})


def shear_rate(s: dict) -> float:
    """The shear rate of a run's walls (:func:`lammps_susp.theory.shear_rate`) from its
    summary (or job record): wall_velocity and height."""
    w = s["wall_velocity"]
    return theory.shear_rate(w["top"], w["bottom"], s["height"])


def unwrapped_angle(phi: ArrayLike) -> np.ndarray:
    """phi(t) made continuous; the axis has no head or tail, so phi is taken modulo pi."""
    return np.unwrap(2.0 * np.asarray(phi, dtype=float)) / 2.0


def rotation_rate(t: ArrayLike, phi: ArrayLike) -> np.ndarray:
    """dphi/dt by central differences (one-sided at the ends) [1/s]."""
    return np.gradient(np.asarray(phi, dtype=float), np.asarray(t, dtype=float))


def passages(t: np.ndarray, phi: np.ndarray, angle: float) -> np.ndarray:
    """Times at which the unwrapped angle passes angle + n pi (linear interpolation)."""
    t = np.asarray(t, dtype=float)
    k = np.floor((np.asarray(phi, dtype=float) - angle) / np.pi)
    crossing = np.flatnonzero(np.diff(k) != 0)
    times = []
    for i in crossing:
        level = angle + np.pi * max(k[i], k[i + 1])
        frac = (level - phi[i]) / (phi[i + 1] - phi[i])
        times.append(t[i] + frac * (t[i + 1] - t[i]))
    return np.array(times)


def aspect_ratio(body: dict) -> float:
    """r_e = a/b of a spheroid (or of an ellipsoid with b = c)."""
    a, b, c = body["half_axes"]
    if body["shape"] not in ("spheroid", "ellipsoid") or not np.isclose(b, c):
        raise SuspError(
            f"body {body['index']} ({body['shape']}) is not a spheroid: Jeffery's "
            "period needs one (a along the symmetry axis, b = c)"
        )
    return a / b


def sampled_aspect_ratio(body: dict) -> float | None:
    """r_e of the body as its particles sample it: of the ellipsoid with their volume and
    second moments (summary.json's ``equivalent_half_axes`` and ``equivalent_axes``), its
    half-axis nearest the spheroid's symmetry axis over the one across it in the plane of
    that axis and the flow (x), or over the mean of the other two when the axis starts out of
    the flow-gradient plane. None for a run that does not record them."""
    if "equivalent_half_axes" not in body:
        return None
    half = np.asarray(body["equivalent_half_axes"], dtype=float)
    axes = np.asarray(body["equivalent_axes"], dtype=float)
    symmetry = rotation_matrix(tuple(body["orientation"]))[:, 0]
    along = int(np.argmax(np.abs(axes @ symmetry)))
    others = [k for k in range(3) if k != along]
    if abs(symmetry[1]) < 0.1:  # in the flow-gradient plane: the partner across it there
        partner = half[min(others, key=lambda k: abs(axes[k, 1]))]
    else:
        partner = float(np.mean(half[others]))
    return float(half[along] / partner)


def _body_info(out: str | Path, s: dict, body: int) -> dict:
    """The summary's record of body ``body``; SuspError when the run has none."""
    info = next((b for b in s.get("bodies", []) if b["index"] == body), None)
    if info is None:
        raise SuspError(f"'{out}' has no body {body}")
    return info


def _shear(out: str | Path, s: dict) -> float:
    """The run's shear rate; SuspError when its walls do not shear the fluid."""
    gamma = shear_rate(s)
    if gamma == 0.0:
        raise SuspError(f"'{out}' has no shear: the walls do not move relative to each other")
    return gamma


# ---------------------------------------------------------------------------- the results
# What the analyses of a body return: jeffery's result is jeffery.json (lammps-susp analyze),
# and study.py's rows take their errors from it and from sphere_rotation's.


class RateFit(TypedDict):
    """eq. 27's form fitted to dphi/dt (rate_fit); jeffery.json's ``rate_fit``."""

    mean_rate_ratio: float  #: kappa: the mean rotation over gamma_dot/2 (Jeffery: 1)
    strain_coefficient: float  #: lambda: the strain's share (Jeffery: (r_e^2 - 1)/(r_e^2 + 1))
    rate_aspect_ratio: float | None  #: the r_e of the fitted lambda; None unless -1 < lambda < 1


class JefferyResult(TypedDict):
    """A spheroid's Jeffery orbit against eqs. 27-28 (jeffery): jeffery.json."""

    body: int
    aspect_ratio: float  #: r_e = a/b
    shear_rate: float  #: the walls' gamma_dot, with its sign [1/s]
    reynolds_particle: float  #: abs(gamma_dot) a^2 rho/mu, a the largest half-axis
    period_analytic: float  #: eq. 28 [s]
    n_half_periods: int  #: between the passages
    passage_times: list[float]  #: the axis's passages through where it turns fastest [s]
    period_measured: float | None  #: twice the mean half period [s]; None before two passages
    period_rel_error: float | None  #: (measured - analytic)/analytic
    #: r_e of the body as its particles sample it (sampled_aspect_ratio); None for a run
    #: that does not record it
    sampled_aspect_ratio: float | None
    period_analytic_sampled: float | None  #: eq. 28 for sampled_aspect_ratio [s]
    #: (measured - period_analytic_sampled)/period_analytic_sampled: the error of the flow
    #: around the body as sampled, without what the sampling changed of its shape
    period_rel_error_sampled: float | None
    #: the r_e whose eq. 28 period is the measured one (< 1 for an oblate spheroid); None
    #: without a measured period or for one shorter than a sphere's (4 pi/gamma_dot)
    equivalent_aspect_ratio: float | None
    theta_mean: float  #: the axis's mean angle theta to the vorticity axis [rad]
    rate_fit: RateFit | None  #: None with too little of the orbit to fit (rate_fit)


class SphereRotation(TypedDict):
    """A sphere's rotation in shear against gamma_dot/2 (sphere_rotation)."""

    body: int
    shear_rate: float  #: the walls' gamma_dot [1/s]
    window: list[float]  #: [first, last] time of the average [s]
    rate_ratio: float  #: mean omega_y over gamma_dot/2 (a torque-free sphere: 1)
    rate_rel_error: float  #: rate_ratio - 1


class SurfaceStandoff(TypedDict):
    """How far the fluid stands off a spheroid's surface (surface_standoff), in lattice
    spacings."""

    axis: float | None  #: near the axis, averaged over the frames; None: no frame has fluid there
    equator: float | None  #: near the equatorial plane, likewise
    frames: int  #: particle frames used
    cone_deg: float  #: half-angle of the cones and of the band [degrees]
    frames_table: list[list[float | None]]  #: each frame's [time [s], axis, equator]


def orbit(
    out: str | Path, body: int
) -> tuple[dict, dict, float, float, pd.DataFrame, np.ndarray, np.ndarray]:
    """What a Jeffery analysis needs: summary, body info, shear rate, r_e, time, phi(t)."""
    s = summary(out)
    info = _body_info(out, s, body)
    gamma = _shear(out, s)
    traj = body_trajectory(out, body)
    # phi increases for a positive shear rate (eq. 27): flip it for a negative one
    phi = unwrapped_angle(traj.phi.to_numpy()) * np.sign(gamma)
    return s, info, abs(gamma), aspect_ratio(info), traj, traj.time.to_numpy(), phi


def jeffery(out: str | Path, body: int = 1) -> JefferyResult:
    """Jeffery orbit of a spheroid turning in the flow-gradient plane, against eqs. 27-28.

    The period is measured from successive passages of the axis through the angle where it
    turns fastest (phi = 0 for a prolate, pi/2 for an oblate spheroid): each passage to the
    next is half a period.

    ``rate_fit`` splits a period error in two: dphi/dt from the first passage on, fitted by
    least squares to eq. 27's form gamma_dot/2 (kappa + kappa lambda cos 2 phi). Jeffery has
    kappa = 1 (the body turns on average with the fluid's rotation) and lambda =
    (r_e^2 - 1)/(r_e^2 + 1) (the strain's share); T = 4 pi/(gamma_dot kappa sqrt(1 -
    lambda^2)). ``rate_aspect_ratio`` is the r_e whose lambda was fitted.
    """
    s, info, gamma, r_e, traj, t, phi = orbit(out, body)
    reference = 0.0 if r_e >= 1.0 else 0.5 * np.pi
    times = passages(t, phi, reference)
    half = np.diff(times)
    analytic = float(theory.jeffery_period(r_e, gamma))
    sampled = sampled_aspect_ratio(info)
    analytic_sampled = None if sampled is None else float(theory.jeffery_period(sampled, gamma))
    result: JefferyResult = {
        "body": body,
        "aspect_ratio": r_e,
        "shear_rate": shear_rate(s),
        "reynolds_particle": gamma
        * max(info["half_axes"]) ** 2
        * s["rest_density"]
        / s["viscosity"],
        "period_analytic": analytic,
        "n_half_periods": int(len(half)),
        "passage_times": times.tolist(),
        "period_measured": None,
        "period_rel_error": None,
        "sampled_aspect_ratio": sampled,
        "period_analytic_sampled": analytic_sampled,
        "period_rel_error_sampled": None,
        "equivalent_aspect_ratio": None,
        "theta_mean": float(traj.theta.mean()),
        "rate_fit": rate_fit(t, phi, gamma, times[0] if len(times) else t[0]),
    }
    if len(half):
        measured = float(2.0 * half.mean())
        result["period_measured"] = measured
        result["period_rel_error"] = (measured - analytic) / analytic
        if analytic_sampled is not None:
            result["period_rel_error_sampled"] = (measured - analytic_sampled) / analytic_sampled
        if gamma * measured / (2.0 * np.pi) >= 2.0:
            r_eq = theory.equivalent_aspect_ratio(measured, gamma)
            result["equivalent_aspect_ratio"] = float(r_eq if r_e >= 1.0 else 1.0 / r_eq)
    return result


def sphere_rotation(out: str | Path, body: int = 1, window: float = 0.25) -> SphereRotation:
    """A sphere's rotation in shear against gamma_dot/2 (a torque-free sphere turns with the
    fluid's rotation, Jeffery's r_e = 1): its angular velocity about the vorticity axis y,
    averaged over the last ``window`` of the run's duration (after the start, when the
    fluid's disturbance has spread), over gamma_dot/2."""
    s = summary(out)
    info = _body_info(out, s, body)
    if info["shape"] != "sphere":
        raise SuspError(f"body {body} ({info['shape']}) is not a sphere")
    gamma = _shear(out, s)
    traj = body_trajectory(out, body)
    t = traj.time.to_numpy()
    late = t >= t[-1] - window * (t[-1] - t[0])
    ratio = float(traj.wy[late].mean() / (0.5 * gamma))
    return {
        "body": body,
        "shear_rate": gamma,
        "window": [float(t[late][0]), float(t[-1])],
        "rate_ratio": ratio,
        "rate_rel_error": ratio - 1.0,
    }


def rate_fit(t: ArrayLike, phi: ArrayLike, shear: float, start: float) -> RateFit | None:
    """dphi/dt = shear/2 (kappa + kappa lambda cos 2 phi) fitted to the samples at t >= start;
    None with fewer than 8 samples or no quarter turn (too little of the orbit to fit)."""
    t, phi = np.asarray(t, dtype=float), np.asarray(phi, dtype=float)
    rate = rotation_rate(t, phi)
    keep = t >= start
    if keep.sum() < 8 or np.ptp(phi[keep]) < 0.5 * np.pi:
        return None
    design = np.column_stack([np.ones(keep.sum()), np.cos(2.0 * phi[keep])])
    (mean, amplitude), *_ = np.linalg.lstsq(design, rate[keep], rcond=None)
    kappa, lam = mean / (0.5 * shear), amplitude / mean
    fit: RateFit = {
        "mean_rate_ratio": float(kappa),
        "strain_coefficient": float(lam),
        "rate_aspect_ratio": None,
    }
    if -1.0 < lam < 1.0:
        fit["rate_aspect_ratio"] = theory.aspect_ratio_from_strain_coefficient(lam)
    return fit


def surface_standoff(
    out: str | Path, body: int = 1, cone_deg: float = 20.0, start: float = 0.0
) -> SurfaceStandoff:
    """How far the fluid stands off a spheroid's surface, near its axis and near its equator.

    For each particle-dump frame at t >= ``start``, each fluid particle is taken into the
    body's frame (the nearest periodic image), and its distance beyond the spheroid's surface
    is measured along the ray from the centre, ``d = |p| (1 - 1/s)`` with ``s = sqrt((p_a/a)^2
    + (p_r/b)^2)`` (p_a along the axis, p_r across it; s = 1 on the surface). Returns, in lattice
    spacings, the nearest fluid particle's d (the smallest over the sector, averaged over the
    frames) in the two cones within ``cone_deg`` of the axis (the tips of a prolate spheroid,
    the faces of an oblate one) and in the band within ``cone_deg`` of the equatorial plane
    (its sides; an oblate spheroid's rim), with the number of frames used and the values
    of each frame (``frames_table``: time, axis, equator)."""
    s = summary(out)
    info = _body_info(out, s, body)
    a, b, c = info["half_axes"]
    if info["shape"] not in ("spheroid", "ellipsoid") or not np.isclose(b, c):
        raise SuspError(f"body {body} ({info['shape']}) is not a spheroid")
    dx = s["spacing"]
    traj = body_trajectory(out, body)
    u = particles(out)
    fluid = u.atoms.types == "1"
    lengths = np.array([s["box"][0][1] - s["box"][0][0], s["box"][1][1] - s["box"][1][0]])
    cos_cone = np.cos(np.radians(cone_deg))
    sin_band = np.sin(np.radians(cone_deg))
    axis_d: list[float] = []
    equator_d: list[float] = []
    table: list[list[float | None]] = []
    for ts in u.trajectory:
        if ts.time < start - 1e-9:
            continue
        k = int(np.argmin(np.abs(traj.time.to_numpy() - ts.time)))
        row = traj.iloc[k]
        centre = row[["x", "y", "z"]].to_numpy(dtype=float)
        q = row[["qw", "qx", "qy", "qz"]].to_numpy(dtype=float)
        d = ts.positions[fluid].astype(float) - centre
        d[:, :2] -= lengths * np.round(d[:, :2] / lengths)
        near = np.linalg.norm(d, axis=1) < a + b + 3 * dx
        conj = q * np.array([1.0, -1.0, -1.0, -1.0])
        p_body = rotate(np.broadcast_to(conj, (near.sum(), 4)), d[near])
        r = np.linalg.norm(p_body, axis=1)
        p_a = np.abs(p_body[:, 0])
        p_r = np.hypot(p_body[:, 1], p_body[:, 2])
        scale = np.hypot(p_a / a, p_r / b)
        beyond = r * (1.0 - 1.0 / scale) / dx
        cos_axis = p_a / np.maximum(r, 1e-300)
        frame_row: list[float | None] = [float(ts.time)]
        for mask, store in ((cos_axis >= cos_cone, axis_d), (cos_axis <= sin_band, equator_d)):
            value = float(beyond[mask].min()) if mask.any() else None
            if value is not None:
                store.append(value)
            frame_row.append(value)
        table.append(frame_row)
    return {
        "axis": float(np.mean(axis_d)) if axis_d else None,
        "equator": float(np.mean(equator_d)) if equator_d else None,
        "frames": len(table),
        "cone_deg": cone_deg,
        "frames_table": table,
    }
