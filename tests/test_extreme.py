"""Stiff and extreme cases: each runs with quiet monitors over the stated time, or is refused
before it starts with its reason. None may crash, hang or write NaN (issue 4, item 6).

All at resolution 20 across H = 0.01 m (dx = 0.5 mm) unless stated, 2 MPI ranks.
"""

import copy
import math

import numpy as np
import pandas as pd
import pytest

from lammps_susp import SceneError, run, scene_from_dict
from lammps_susp.check import assess
from lammps_susp.plan import prepare
from helpers import BASE

pytestmark = pytest.mark.validation
DX = 5e-4


def _base(**domain):
    data = copy.deepcopy(BASE)
    data["domain"].update(domain)
    return data


def reynolds(re):
    """Couette flow at Re = rho U H/mu (U = 0.01 m/s) with a sphere of radius 3 dx."""
    data = _base(lx=0.008, ly=0.008)
    data["fluid"] = {"density": 1000.0, "reynolds": re, "initial_velocity": "couette"}
    data["run"] = {
        "end_time": 0.01 if re < 1 else 0.2,
        "output_interval": 0.002 if re < 1 else 0.02,
    }
    data["bodies"] = [{"shape": "sphere", "radius": 3 * DX, "center": [0.004, 0.004, 0.006]}]
    return data


def aspect(r_e):
    """Spheroid of aspect ratio 10 (needle along the flow) or 0.1 (disc in the x-y plane),
    2 particles thick, 20 long, at resolution 40 (dx = 0.25 mm) in Couette flow."""
    dx = 0.01 / 40
    data = _base(lx=32 * dx, ly=(12 if r_e > 1 else 32) * dx, resolution=40)
    data["fluid"] = {"density": 1000.0, "viscosity": 0.1, "initial_velocity": "couette"}
    data["run"] = {"end_time": 0.01, "output_interval": 0.002}
    if r_e > 1:
        body = {
            "a": 10 * dx,
            "b": dx,
            "center": [16 * dx, 6 * dx, 0.005],
            "theta": math.pi / 2,
            "phi": math.pi / 2,
        }
    else:
        body = {
            "a": dx,
            "b": 10 * dx,
            "center": [16 * dx, 16 * dx, 0.005],
            "theta": math.pi / 2,
            "phi": 0.0,
        }
    data["bodies"] = [{"shape": "spheroid", **body}]
    return data


def collision(f0_factor=1.0):
    """Two spheres of radius 3 dx, surfaces one lattice spacing apart, started towards each
    other at 0.01 m/s each in fluid at rest. c = 1.5 m/s, as check advises: the fluid squeezed
    between them needs 1.34 m/s to stay within 1 % density (the default, 1 m/s from the
    bodies' start speed, lets it reach 12 %, and the density monitor stops the run)."""
    data = _base(lx=0.012, ly=0.006)
    data["walls"] = {}
    data["fluid"]["sound_speed"] = 1.5
    data["run"] = {"end_time": 0.04, "output_interval": 0.002}
    data["bodies"] = [
        {
            "shape": "sphere",
            "radius": 3 * DX,
            "center": [0.0025, 0.003, 0.005],
            "velocity": [0.01, 0.0, 0.0],
        },
        {
            "shape": "sphere",
            "radius": 3 * DX,
            "center": [0.0025 + 7 * DX, 0.003, 0.005],
            "velocity": [-0.01, 0.0, 0.0],
        },
    ]
    if f0_factor != 1.0:
        default = prepare(scene_from_dict(data)).numerics.contact.f0
        data["contact"] = {"f0": f0_factor * default}
    return data


def density(rho_b):
    """Sphere of radius 3 dx, 10 times heavier or lighter than the fluid, under gravity
    0.1 m/s^2 between walls at rest (c = 1 m/s, as in the settling test)."""
    data = _base(lx=0.008, ly=0.008)
    data["walls"] = {}
    data["fluid"]["sound_speed"] = 1.0
    data["body_force"] = {"acceleration": [0.0, 0.0, -0.1]}
    data["run"] = {"end_time": 0.05, "output_interval": 0.005}
    data["bodies"] = [
        {"shape": "sphere", "radius": 3 * DX, "center": [0.004, 0.004, 0.005], "density": rho_b}
    ]
    return data


STABLE = {
    "Re 0.1": (reynolds(0.1), 0.01),
    "Re 1000": (reynolds(1000.0), 0.2),
    "aspect ratio 10": (aspect(10.0), 0.01),
    "aspect ratio 0.1": (aspect(0.1), 0.01),
    "collision one spacing apart": (collision(), 0.04),
    "10x heavier": (density(10000.0), 0.05),
    "10x lighter": (density(100.0), 0.05),
}


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    """Each stable case, run once (by the first test that asks for it)."""
    done = {}

    def get(name):
        if name not in done:
            out = tmp_path_factory.mktemp("extreme") / "out"
            done[name] = run(scene_from_dict(STABLE[name][0]), out, np=2, progress=False)
        return done[name]

    return get


@pytest.mark.parametrize("name", list(STABLE))
def test_runs_with_quiet_monitors(results, name):
    stated = STABLE[name][1]
    result = results(name)
    s = result.summary
    assert s["status"] == "ok"  # no monitor fired at any output
    assert s["end_time"] >= stated * (1 - 1e-9)
    for csv in ("profile.csv", "bodies.csv", "rheology.csv"):
        values = pd.read_csv(result.out / csv).select_dtypes("number").to_numpy()
        assert np.isfinite(values[~np.isnan(values)]).all() and not np.isnan(values).all()
    bodies = pd.read_csv(result.out / "bodies.csv")
    assert np.isfinite(bodies.to_numpy(dtype=float)).all()


def test_collision_pushes_the_bodies_apart(results):
    df = pd.read_csv(results("collision one spacing apart").out / "bodies.csv")
    first = df[df.body == 1]
    # the contact force (and the squeezed fluid) turn the approach around
    assert first.vx.iloc[0] > 0.0 and first.vx.min() < 0.0
    gap = df[df.body == 2].x.to_numpy() - first.x.to_numpy()
    assert gap.min() > 6 * DX  # centres 7 dx apart at the start: no overlap


def test_a_thousand_times_the_contact_force_is_refused(tmp_path):
    data = collision(1000.0)
    report = assess(prepare(scene_from_dict(data)))
    assert report.refusals and "contact energy" in report.refusals[0]
    with pytest.raises(SceneError, match="contact energy between body 1 .* more than 0.5 c"):
        run(scene_from_dict(data), tmp_path / "out", progress=False)
    assert not (tmp_path / "out").exists()
