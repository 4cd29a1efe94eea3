"""Helpers the test modules share: paths, the CLI launcher, the base scene and a synthetic run.
pytest's hooks and fixtures stay in conftest.py; test modules import these from here, never
from conftest or from another test module."""

from __future__ import annotations

import copy
import json
import math
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from lammps_susp import environment, outputs, theory

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"


def cli_command() -> list[str]:
    """The installed lammps-susp console script (next to this Python), or the module."""
    script = Path(sys.executable).parent / "lammps-susp"
    return (
        [str(script)] if script.exists() else environment.python_module_command("lammps_susp.cli")
    )


def run_cli(*args, cwd=None, timeout=300) -> subprocess.CompletedProcess:
    return subprocess.run(
        cli_command() + [str(a) for a in args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def mpirun_command(np: int) -> list[str]:
    launcher = environment.mpirun()
    if launcher is None:
        pytest.skip("mpirun of the mpich wheel not installed")
    return [str(launcher), "-np", str(np)]


def lmp_executable() -> str:
    exe = shutil.which("lmp", path=str(Path(sys.executable).parent)) or shutil.which("lmp")
    if exe is None:
        pytest.skip("lmp console script not found")
    return exe


BASE = {
    "scene": {"name": "t"},
    "domain": {"lx": 0.004, "ly": 0.004, "height": 0.01, "resolution": 20},
    "fluid": {"density": 1000.0, "viscosity": 0.1},
    "walls": {"speed": 0.01},
    "run": {"end_time": 0.1},
}


def modified(path: str, value):
    """BASE with one key set (value given) or removed (value is ...)."""
    data = copy.deepcopy(BASE)
    *tables, key = path.split(".")
    node = data
    for t in tables:
        node = node.setdefault(t, {})
    if value is ...:
        del node[key]
    else:
        node[key] = value
    return data


# the spheroid of the synthetic run: aspect ratio and shear rate
R_E, SHEAR = 2.0, 0.5


def synthetic_run(folder, r_e=R_E, shear=SHEAR, t_end=60.0, phi0=-0.3, orbit=None):
    """summary.json and bodies.csv of a spheroid turning exactly as eq. 27 says; with orbit =
    (r, gamma), as eq. 27 says for aspect ratio r at shear rate gamma instead."""
    folder.mkdir()
    t = np.arange(0.0, t_end, 0.05)
    r_orbit, shear_orbit = orbit or (r_e, shear)
    # start phi0: shift time so that Jeffery's solution passes through it at t = 0
    t0 = math.atan(math.tan(phi0) / r_orbit) * (r_orbit + 1 / r_orbit) / shear_orbit
    phi = theory.jeffery_angle(t + t0, r_orbit, shear_orbit)
    axis = np.stack([np.sin(phi), np.zeros_like(phi), np.cos(phi)], axis=1)
    wrapped = np.arctan2(axis[:, 0], axis[:, 2])
    rows = pd.DataFrame({c: 0.0 for c in outputs.BODY_COLUMNS}, index=range(len(t)))
    rows["time"], rows["body"], rows["theta"], rows["phi"] = t, 1, math.pi / 2, wrapped
    rows[["ax", "ay", "az"]] = axis
    rows["qw"] = 1.0
    rows.to_csv(folder / outputs.BODIES, index=False)
    summary = {
        "wall_velocity": {"top": [shear * 0.005, 0, 0], "bottom": [-shear * 0.005, 0, 0]},
        "height": 0.01,
        "rest_density": 1000.0,
        "viscosity": 0.1,
        "bodies": [{"index": 1, "shape": "spheroid", "half_axes": [r_e * 1e-3, 1e-3, 1e-3]}],
    }
    (folder / outputs.SUMMARY).write_text(json.dumps(summary))
    return folder
