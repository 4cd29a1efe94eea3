"""Reading a run's outputs and comparing them with theory (pandas, MDAnalysis).

Works on an output folder (see :mod:`lammps_susp.outputs`) and knows nothing of LAMMPS.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from . import outputs, theory


def summary(out: str | Path) -> dict:
    return outputs.read_json(Path(out) / outputs.SUMMARY)


def profile(out: str | Path) -> pd.DataFrame:
    """profile.csv: time [s], z [m] from the bottom wall's surface, vx [m/s]."""
    return pd.read_csv(Path(out) / outputs.PROFILE)


def particles(out: str | Path):
    """The particle dump as an MDAnalysis Universe (density and pressure as extra columns).

    ``u.trajectory.ts.data['density']`` etc. hold the extra per-atom columns of a frame.
    """
    import warnings

    import MDAnalysis as mda

    out = Path(out)
    s = summary(out)
    with warnings.catch_warnings():  # the dump has no masses: set below, not guessed
        warnings.filterwarnings("ignore", message="Guessed all Masses")
        u = mda.Universe(str(out / outputs.DUMP), format="LAMMPSDUMP",
                         lammps_coordinate_convention="unscaled",
                         additional_columns=["density", "pressure"],
                         dt=s["dt"] * s["output_every"])
    u.atoms.masses = s["mass"]
    return u


def channel_theory(z, t: float, s: dict):
    """Exact x-velocity of the start-up flow of a channel run (Couette plus Poiseuille).

    The flow is linear in the wall speeds and the body force, so the start-up solutions add.
    Valid for walls moving along x and a body force along x (model.md, exact results).
    """
    nu = s["viscosity"] / s["rest_density"]
    height = s["height"]
    u = theory.couette_startup(z, t, height, nu, s["wall_velocity"]["bottom"][0],
                               s["wall_velocity"]["top"][0])
    g_x = s["body_force"][0]
    if g_x != 0.0:
        u = u + theory.poiseuille_startup(z, t, height, nu, g_x)
    return u


def profile_vs_theory(out: str | Path) -> pd.DataFrame:
    """profile.csv with the exact solution and the difference: time, z, vx, vx_exact, error."""
    s = summary(out)
    df = profile(out)
    exact = np.empty(len(df))
    for t, rows in df.groupby("time").groups.items():
        exact[np.asarray(rows)] = channel_theory(df.loc[rows, "z"].to_numpy(), t, s)
    return df.assign(vx_exact=exact, error=df["vx"] - exact)
