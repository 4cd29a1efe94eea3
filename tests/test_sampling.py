"""How a body's shape becomes lattice particles: the second moments against their formulas,
the ``sampling`` rule (moments or centre) and what ``check`` and ``analyze`` report of it."""

import copy
import itertools
import re

import numpy as np
import pytest

from lammps_susp import SceneError, analysis, scene_from_dict
from lammps_susp.check import assess
from lammps_susp.geometry import (
    SAMPLING_STEPS,
    _lattice_sites_inside,
    equivalent_ellipsoid,
    lattice_position,
    lattice_second_moment,
    sampling_mismatch,
    shape_second_moment,
)
from lammps_susp.orientation import rotation_matrix
from lammps_susp.plan import prepare
from lammps_susp.scene import Body, quaternion_from_angles
from helpers import BASE

DX = 5e-4
SCENE = copy.deepcopy(BASE)
SCENE["domain"].update(lx=0.010, ly=0.008)
SCENE["run"]["end_time"] = 0.01
#: the accuracy study's prolate spheroid (examples/jeffery-accuracy-prolate.toml) at
#: resolution 20 across the base scene's 10 mm: a = 4.5 dx, b = 3 dx, axis at phi = -0.4
PROLATE = {
    "shape": "spheroid",
    "a": 0.00225,
    "b": 0.0015,
    "center": [0.005, 0.004, 0.005],
    "theta": np.pi / 2,
    "phi": -0.4,
    "sampling": "moments",
}


def bodies(*entries):
    data = copy.deepcopy(SCENE)
    data["bodies"] = [dict(b) for b in entries]
    return prepare(scene_from_dict(data, source="s.toml")).geometry.bodies


def axis_angle(sites, body, dx):
    """Angle between the spheroid's axis and its particles' nearest principal axis [rad]."""
    _, axes = equivalent_ellipsoid(sites, dx)
    a = rotation_matrix(body.orientation)[:, 0]
    return float(np.arccos(min(1.0, np.abs(axes.T @ a).max())))


def test_lattice_second_moment_of_a_block_is_v_l2_over_12():
    # n1 x n2 x n3 cubes: the block's second moment about its centre is V L_i^2 / 12 exactly,
    # and the ellipsoid of the same volume and moments has half-axes sqrt(5/12) L_i
    n = (3, 5, 8)
    sites = (
        np.stack(np.meshgrid(*(np.arange(k) for k in n), indexing="ij"), -1).reshape(-1, 3)
    ) * DX
    lengths = np.array(n) * DX
    volume = np.prod(lengths)
    np.testing.assert_allclose(
        lattice_second_moment(sites, DX), np.diag(volume * lengths**2 / 12), rtol=1e-12, atol=1e-25
    )
    half, _ = equivalent_ellipsoid(sites, DX)
    np.testing.assert_allclose(half, np.sqrt(5 / 12) * lengths, rtol=1e-12)


def test_shape_second_moment_is_the_limit_of_fine_lattices():
    # an ellipsoid's integral of r r^T is V/5 R diag(a^2, b^2, c^2) R^T: lattice particles at
    # 40 spacings per half-axis reproduce it to 0.5 % (the surface's staircase, O(dx/a))
    half = (1.0, 0.6, 0.35)
    q = quaternion_from_angles(0.7, 2.1)
    rot = rotation_matrix(q)
    exact = shape_second_moment(half, rot)
    np.testing.assert_allclose(np.trace(exact), 4 / 15 * np.pi * 0.21 * (1 + 0.36 + 0.1225))
    dx = 0.35 / 40
    body = Body(1, "ellipsoid", half, (0.0, 0.0, 0.0), q, sampling="centre")
    sites = _lattice_sites_inside(body, rot, *lattice_position(body, dx), dx)
    moment = lattice_second_moment(sites, dx)
    assert np.linalg.norm(moment - exact) / np.linalg.norm(exact) < 5e-3
    assert sampling_mismatch(sites, body, dx) < 1e-2


def test_centre_sampling_keeps_the_given_centre():
    (b,) = bodies({**PROLATE, "sampling": "centre"})
    cell, fraction = lattice_position(b.body, DX)
    np.testing.assert_allclose((cell + fraction + 0.5) * DX, PROLATE["center"], atol=1e-15)


def test_moments_sampling_takes_the_best_of_the_cell_positions():
    # the chosen particles reproduce the shape's moments at least as well as those at every
    # other candidate centre (each tried with sampling = "centre"), and the centre moved by
    # at most dx/2 along each axis
    (chosen,) = bodies(PROLATE)
    best = sampling_mismatch(chosen.unwrapped, chosen.body, DX)
    steps = np.arange(SAMPLING_STEPS) / SAMPLING_STEPS
    mismatches = []
    for offset in itertools.product(steps, repeat=3):
        centre = (np.floor(np.array(PROLATE["center"]) / DX - 0.5) + offset + 0.5) * DX
        (other,) = bodies({**PROLATE, "center": centre.tolist(), "sampling": "centre"})
        mismatches.append(sampling_mismatch(other.unwrapped, other.body, DX))
    assert best <= min(mismatches) * (1 + 1e-9)
    assert best < max(mismatches)  # the rule is not idle for this body
    cell, fraction = lattice_position(chosen.body, DX)
    shift = (cell + fraction + 0.5) * DX - np.array(PROLATE["center"])
    assert np.all(np.abs(shift) <= 0.5 * DX * (1 + 1e-12))


def test_moments_sampling_puts_the_prolate_axis_where_the_scene_does():
    # at the scene's own centre the particles' principal axis is 4.3 degrees off the
    # spheroid's and their volume 6 % too large; the rule brings both within 1 degree / 1 %
    (centred,) = bodies({**PROLATE, "sampling": "centre"})
    (moments,) = bodies(PROLATE)
    volume = 4 / 3 * np.pi * 0.00225 * 0.0015**2
    assert np.degrees(axis_angle(centred.unwrapped, centred.body, DX)) > 4.0
    assert centred.n_particles * DX**3 / volume - 1 > 0.05
    assert np.degrees(axis_angle(moments.unwrapped, moments.body, DX)) < 1.0
    assert abs(moments.n_particles * DX**3 / volume - 1) < 0.01


@pytest.mark.parametrize("centre", [[0.004, 0.004, 0.005], [0.00413, 0.00391, 0.00507]])
def test_a_sphere_stays_mirror_symmetric_wherever_it_is_placed(centre):
    # half-cell positions only: the sampled sphere's three equivalent half-axes are equal
    (b,) = bodies({"shape": "sphere", "radius": 0.002, "center": centre, "sampling": "moments"})
    half, _ = equivalent_ellipsoid(b.unwrapped, DX)
    np.testing.assert_allclose(half, half.mean(), rtol=1e-12)
    assert b.n_particles == pytest.approx(4 / 3 * np.pi * 64, rel=0.05)


def test_the_same_shape_is_sampled_alike_anywhere():
    (first,) = bodies(PROLATE)
    (second,) = bodies({**PROLATE, "center": [0.00607, 0.00413, 0.00531]})
    a = first.unwrapped - first.unwrapped.mean(axis=0)
    b = second.unwrapped - second.unwrapped.mean(axis=0)
    assert first.n_particles == second.n_particles
    np.testing.assert_allclose(a, b, atol=1e-12)


def test_sampling_is_checked():
    data = copy.deepcopy(SCENE)
    data["bodies"] = [{**PROLATE, "sampling": "exact"}]
    with pytest.raises(
        SceneError, match=r"\[\[bodies\]\] #1 sampling = 'exact': must be centre or"
    ):
        scene_from_dict(data, source="s.toml")
    data["bodies"] = [
        {"shape": "points", "file": "p.csv", "center": [0.004, 0.004, 0.005], "sampling": "moments"}
    ]
    with pytest.raises(SceneError, match="sampling"):
        scene_from_dict(data, source="s.toml")


def test_check_reports_what_the_lattice_made_of_the_body():
    data = copy.deepcopy(SCENE)
    for sampling in ("centre", "moments"):
        data["bodies"] = [{**PROLATE, "sampling": sampling}]
        text = assess(prepare(scene_from_dict(data, source="s.toml"))).format()
        assert re.search(rf"^body 1 sampled +\({sampling}\) centre of mass", text, re.M), text
        assert "dx from the scene's centre" in text and "(the shape's 3, 3, 4.5)" in text


def test_sampled_aspect_ratio_takes_the_axes_in_the_flow_gradient_plane():
    # a spheroid along x (phi = pi/2) sampled as half-axes 1.52 (x), 1.0 (y), 0.98 (z):
    # r_e in the flow-gradient plane is 1.52/0.98, not over the mean of y and z
    record = {
        "orientation": list(quaternion_from_angles(np.pi / 2, np.pi / 2)),
        "equivalent_half_axes": [0.98, 1.0, 1.52],
        "equivalent_axes": [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]],
    }
    assert analysis.sampled_aspect_ratio(record) == pytest.approx(1.52 / 0.98)
    # its axis along y (theta = 0), out of the plane: over the mean of the other two
    record["orientation"] = list(quaternion_from_angles(0.0, 0.0))
    record["equivalent_axes"] = [[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
    assert analysis.sampled_aspect_ratio(record) == pytest.approx(1.52 / 0.99)
    assert analysis.sampled_aspect_ratio({"orientation": [1, 0, 0, 0]}) is None
