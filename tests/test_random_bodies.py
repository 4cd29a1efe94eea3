"""Many-body suspensions: bodies drawn at random (seeded) without overlap."""

import copy
import math

import numpy as np
import pytest

from lammps_susp import SceneError, run, scene_from_dict
from lammps_susp.geometry import MIN_GAP, min_distance
from lammps_susp.plan import prepare
from helpers import BASE

DX = 5e-4


def scene(populations, seed=3, **extra):
    data = copy.deepcopy(BASE)
    data["domain"].update(lx=0.016, ly=0.016)
    data["run"]["end_time"] = 0.004
    data["random_bodies"] = populations
    data["placement"] = {"seed": seed, **extra}
    return scene_from_dict(data)


SPHERES = {
    "shape": "sphere",
    "radius": {"distribution": "uniform", "min": 0.001, "max": 0.0015},
    "volume_fraction": 0.05,
}
SPHEROIDS = {
    "shape": "spheroid",
    "a": 0.002,
    "b": {"distribution": "normal", "mean": 0.001, "std": 0.0001},
    "count": 3,
}


def test_placement_is_reproducible_and_seeded():
    a = prepare(scene([SPHERES, SPHEROIDS])).geometry.bodies
    b = prepare(scene([SPHERES, SPHEROIDS])).geometry.bodies
    c = prepare(scene([SPHERES, SPHEROIDS], seed=4)).geometry.bodies
    centres = lambda bodies: np.array([x.body.center for x in bodies])  # noqa: E731
    assert np.array_equal(centres(a), centres(b))
    assert centres(a).shape != centres(c).shape or not np.allclose(centres(a), centres(c))


def test_count_volume_fraction_and_sizes():
    bodies = prepare(scene([SPHERES, SPHEROIDS])).geometry.bodies
    spheres = [b for b in bodies if b.body.shape == "sphere"]
    spheroids = [b for b in bodies if b.body.shape == "spheroid"]
    assert len(spheroids) == 3
    volumes = [4 / 3 * math.pi * b.body.half_axes[0] ** 3 for b in spheres]
    target = 0.05 * 0.016 * 0.016 * 0.01
    assert sum(volumes) >= target > sum(volumes[:-1])  # reached with the last body, not before
    radii = np.array([b.body.half_axes[0] for b in spheres])
    assert np.all((radii >= 0.001) & (radii <= 0.0015))
    equatorial = np.array([b.body.half_axes[1] for b in spheroids])
    assert np.all(np.abs(equatorial - 0.001) <= 3e-4)
    for b in bodies:  # random orientations are unit quaternions, all different
        assert np.linalg.norm(b.body.orientation) == pytest.approx(1.0)
    assert len({b.body.orientation for b in bodies}) == len(bodies)
    assert [b.body.index for b in bodies] == list(range(1, len(bodies) + 1))


def test_no_body_closer_than_one_lattice_spacing():
    geo = prepare(scene([SPHERES, SPHEROIDS])).geometry
    lengths = np.array([geo.lx, geo.ly, np.inf])
    for i, a in enumerate(geo.bodies):
        z = a.unwrapped[:, 2]
        assert z.min() - 0.5 * DX >= MIN_GAP * DX * (1 - 1e-9)
        assert geo.height - z.max() - 0.5 * DX >= MIN_GAP * DX * (1 - 1e-9)
        for b in geo.bodies[i + 1 :]:
            assert min_distance(a.unwrapped, b.unwrapped, lengths) - DX >= DX * (1 - 1e-9)


def test_fixed_orientation_and_listed_bodies_come_first():
    data = copy.deepcopy(BASE)
    data["domain"].update(lx=0.016, ly=0.016)
    data["bodies"] = [{"shape": "sphere", "radius": 0.0015, "center": [0.008, 0.008, 0.005]}]
    data["random_bodies"] = [
        {
            "shape": "spheroid",
            "a": 0.0015,
            "b": 0.001,
            "count": 4,
            "orientation": "fixed",
            "theta": 0.0,
        }
    ]
    bodies = prepare(scene_from_dict(data)).geometry.bodies
    assert bodies[0].body.center == (0.008, 0.008, 0.005) and len(bodies) == 5
    assert len({b.body.orientation for b in bodies[1:]}) == 1


@pytest.mark.parametrize(
    "population,message",
    [
        ({"shape": "sphere", "radius": 0.001}, "give either count or volume_fraction"),
        (
            {"shape": "sphere", "radius": 0.001, "count": 2, "volume_fraction": 0.1},
            "give either count or volume_fraction",
        ),
        ({"shape": "sphere", "radius": 0.001, "volume_fraction": 0.6}, "must be below 0.5"),
        ({"shape": "sphere", "radius": 0.001, "count": 0}, "count = 0: must be at least 1"),
        (
            {
                "shape": "sphere",
                "radius": {"distribution": "uniform", "min": 0.002, "max": 0.001},
                "count": 1,
            },
            "max = 0.001 must exceed min = 0.002",
        ),
        (
            {"shape": "sphere", "radius": {"distribution": "gamma", "mean": 0.002}, "count": 1},
            "distribution = 'gamma': must be uniform or normal",
        ),
        (
            {
                "shape": "sphere",
                "radius": {"distribution": "normal", "mean": 0.001, "std": 0.0004},
                "count": 1,
            },
            "leave mean - 3 std > 0",
        ),
        (
            {
                "shape": "sphere",
                "radius": {"distribution": "uniform", "min": 0.0002, "max": 0.001},
                "count": 1,
            },
            "too thin to resolve: its thinnest axis (smallest drawn)",
        ),
        (
            {"shape": "sphere", "radius": 0.001, "count": 2, "theta": 1.0},
            'theta needs orientation = "fixed"',
        ),
    ],
)
def test_bad_populations(population, message):
    with pytest.raises(SceneError) as info:
        scene([population])
    assert message in str(info.value) and "[[random_bodies]] #1" in str(info.value)


def test_too_many_bodies_are_refused():
    crowd = {"shape": "sphere", "radius": 0.0015, "count": 60}
    with pytest.raises(SceneError, match="could not place body .* within 50 random tries"):
        prepare(scene([crowd], max_attempts=50))


def test_a_random_suspension_runs(tmp_path):
    result = run(scene([SPHEROIDS]), tmp_path / "out", progress=False)
    assert [b["index"] for b in result.summary["bodies"]] == [1, 2, 3]
    assert (tmp_path / "out" / "bodies.csv").read_text().count("\n") == 1 + 3 * result.summary[
        "n_outputs"
    ]
