"""Bodies: scene entries, lattice geometry, the checks, the rendered input and bodies.csv."""

import copy
import math
import re

import numpy as np
import pandas as pd
import pytest

from lammps_susp import SceneError, analysis, run, scene_from_dict
from lammps_susp.orientation import rotation_matrix
from lammps_susp.plan import prepare
from lammps_susp.render import render_input
from lammps_susp.scene import quaternion_from_angles
from helpers import BASE

DX = 5e-4
SUSPENSION = copy.deepcopy(BASE)
SUSPENSION["domain"].update(lx=0.008, ly=0.008)
SUSPENSION["run"]["end_time"] = 0.01


def with_bodies(*bodies, contact=None):
    data = copy.deepcopy(SUSPENSION)
    data["bodies"] = [dict(b) for b in bodies]
    if contact is not None:
        data["contact"] = contact
    return data


SPHERE = {"shape": "sphere", "radius": 0.0015, "center": [0.002, 0.004, 0.005]}


def test_angles_give_the_paper_axis():
    for theta, phi in [(0.0, 0.0), (math.pi / 2, 0.0), (math.pi / 2, math.pi / 2), (0.7, 2.1)]:
        axis = rotation_matrix(quaternion_from_angles(theta, phi)) @ [1.0, 0.0, 0.0]
        expected = [
            math.sin(theta) * math.sin(phi),
            math.cos(theta),
            math.sin(theta) * math.cos(phi),
        ]
        np.testing.assert_allclose(axis, expected, atol=1e-15)


def test_sphere_particles_fill_its_volume():
    # sites inside a sphere of radius 4 dx: the count approaches the volume 4/3 pi 64. At its
    # given centre (midway between 8 sites) 280 particles, +4.5 %; sampled by its moments the
    # centre moves onto a site (dx/2 along each axis): 257 particles, -4.1 %
    for sampling, count, shift in (("centre", 280, 0.0), ("moments", 257, -0.5 * DX)):
        plan = prepare(
            scene_from_dict(with_bodies({**SPHERE, "radius": 0.002, "sampling": sampling}))
        )
        (body,) = plan.geometry.bodies
        assert body.n_particles == count == pytest.approx(4 / 3 * math.pi * 64, rel=0.05)
        assert plan.geometry.n_fluid_removed == body.n_particles
        np.testing.assert_allclose(body.center_of_mass, np.add(SPHERE["center"], shift), atol=1e-12)


def test_body_across_the_periodic_boundary_gets_image_flags():
    plan = prepare(scene_from_dict(with_bodies({**SPHERE, "center": [0.0002, 0.004, 0.005]})))
    (body,) = plan.geometry.bodies
    assert (body.images[:, 0] == -1).any() and (body.images[:, 0] == 0).any()
    assert np.all((body.positions[:, 0] >= 0.0) & (body.positions[:, 0] < 0.008))
    text = render_input(plan)
    assert "image -1 0 0" in text and "rigid/small molecule" in text


def test_quaternion_and_density():
    q = [math.cos(0.3), 0.0, math.sin(0.3), 0.0]
    plan = prepare(
        scene_from_dict(
            with_bodies(
                {
                    "shape": "ellipsoid",
                    "a": 0.002,
                    "b": 0.0012,
                    "c": 0.001,
                    "center": [0.004, 0.004, 0.005],
                    "quaternion": [2 * x for x in q],
                    "density": 2500.0,
                }
            )
        )
    )
    (body,) = plan.geometry.bodies
    assert np.allclose(body.body.orientation, q)
    assert plan.numerics.body_mass[0] == pytest.approx(2.5 * plan.numerics.mass)


def test_points_body_from_csv(tmp_path):
    k = np.arange(-2, 3) * DX
    pts = np.stack(np.meshgrid(k, k, k, indexing="ij"), axis=-1).reshape(-1, 3)
    path = tmp_path / "cube.csv"
    path.write_text("x,y,z\n" + "\n".join(",".join(repr(float(v)) for v in p) for p in pts))
    np.save(tmp_path / "cube.npy", pts)
    for name in ("cube.csv", "cube.npy"):
        data = with_bodies(
            {"shape": "points", "file": str(tmp_path / name), "center": [0.00425, 0.00425, 0.00525]}
        )
        plan = prepare(scene_from_dict(data))
        (body,) = plan.geometry.bodies
        assert body.n_particles == 125 and plan.geometry.n_fluid_removed == 125


def test_single_phase_has_no_bodies_in_its_input():
    text = render_input(prepare(scene_from_dict(SUSPENSION)))
    assert "rigid" not in text and "atom_style      atomic" in text


def test_contact_only_with_two_bodies():
    one = render_input(prepare(scene_from_dict(with_bodies(SPHERE))))
    assert "repulsion/exp" not in one and "hybrid" not in one
    two = render_input(
        prepare(
            scene_from_dict(
                with_bodies(
                    SPHERE, {**SPHERE, "center": [0.006, 0.004, 0.005]}, contact={"walls": True}
                )
            )
        )
    )
    assert "pair_style      hybrid/overlay sph/adami" in two and "repulsion/exp" in two
    assert "pair_coeff      2 3 repulsion/exp" in two  # body-wall contact asked for


BAD_BODIES = [
    ({"shape": "cube", "center": [0.004, 0.004, 0.005]}, "shape = 'cube': unknown shape"),
    ({"shape": "spheroid", "a": 0.002, "center": [0.004, 0.004, 0.005]}, "missing key 'b'"),
    (
        {"shape": "sphere", "radius": -0.001, "center": [0.004, 0.004, 0.005]},
        "radius = -0.001: must be positive",
    ),
    (
        {"shape": "sphere", "radius": 0.0004, "center": [0.004, 0.004, 0.005]},
        "too thin to resolve: its thinnest axis is 0.0008 m, less than two lattice spacings",
    ),
    (
        {"shape": "sphere", "radius": 0.001, "a": 1.0, "center": [0.004, 0.004, 0.005]},
        "unknown key 'a'",
    ),
    ({**SPHERE, "quaternion": [0, 0, 0, 0]}, "quaternion = [0, 0, 0, 0]: has zero length"),
    ({**SPHERE, "quaternion": [1, 0, 0, 0], "theta": 0.3}, "either theta/phi or a quaternion"),
    ({**SPHERE, "density": 0.0}, "density = 0.0: must be positive"),
    (
        {"shape": "points", "file": "nowhere.csv", "center": [0.004, 0.004, 0.005]},
        "points file not found",
    ),
]


@pytest.mark.parametrize("body,message", BAD_BODIES, ids=[m for _, m in BAD_BODIES])
def test_bad_bodies(body, message):
    with pytest.raises(SceneError) as info:
        prepare(scene_from_dict(with_bodies(body), source="s.toml"))
    assert message in str(info.value) and "[[bodies]] #1" in str(info.value)


@pytest.mark.parametrize(
    "content,message",
    [
        ("", "holds no points"),
        ("x,y\n1,2\n", "must hold rows of x, y, z"),
        ("x,y,z\n1,2,abc\n", "cannot be read"),
    ],
)
def test_bad_points_files(tmp_path, content, message):
    path = tmp_path / "p.csv"
    path.write_text(content)
    with pytest.raises(SceneError, match=message):
        scene_from_dict(
            with_bodies({"shape": "points", "file": str(path), "center": [0.004, 0.004, 0.005]})
        )


@pytest.mark.parametrize(
    "second,message",
    [
        ({**SPHERE, "center": [0.004, 0.004, 0.005]}, "overlaps body 2 (sphere): surface gap -"),
        (
            {**SPHERE, "center": [0.0052, 0.004, 0.005]},
            "is too close to body 2 (sphere): surface gap",
        ),
    ],
)
def test_bodies_too_close_are_refused_with_the_distance(second, message):
    with pytest.raises(SceneError, match=re.escape("body 1 (sphere) " + message)):
        prepare(scene_from_dict(with_bodies(SPHERE, second)))


def test_bodies_close_to_a_wall_are_refused():
    # radius 3 dx: at z = 1.7 mm its lowest particle sits on the first fluid layer
    for z, what in ((0.0010, "overlaps"), (0.0017, "is too close to")):
        with pytest.raises(SceneError, match=f"{what} the bottom wall: surface gap"):
            prepare(scene_from_dict(with_bodies({**SPHERE, "center": [0.004, 0.004, z]})))


def test_a_refusal_says_how_far_the_sampling_moved_the_centre():
    # radius 4 dx at z = 5 dx, midway between two sites: at its centre the lowest particle is
    # 1 dx from the wall; sampled by its moments it moves by -dx/2 along each axis onto a site,
    # and its lowest particle onto the first fluid layer
    body = {**SPHERE, "radius": 0.002, "center": [0.004, 0.004, 0.0025]}
    prepare(scene_from_dict(with_bodies(body)))
    with pytest.raises(SceneError) as info:
        prepare(scene_from_dict(with_bodies({**body, "sampling": "moments"})))
    message = str(info.value)
    assert "is too close to the bottom wall" in message
    assert 'sampling = "moments" moved its centre by -0.5, -0.5, -0.5 dx' in message
    assert 'sampling = "centre" keeps the given centre' in message


def test_bodies_just_far_enough_are_accepted():
    # sphere radius 3 dx: surfaces one lattice spacing apart when centres are 8 dx apart
    for sampling in ("centre", "moments"):
        first = {**SPHERE, "sampling": sampling}
        second = {**first, "center": [0.006, 0.004, 0.005]}
        prepare(scene_from_dict(with_bodies(first, second)))


@pytest.mark.parametrize(
    "contact,message",
    [
        ({"f0": -1.0}, "[contact] f0 = -1.0: must be positive"),
        ({"tau": 0.0}, "[contact] tau = 0.0: must be positive"),
        ({"walls": "yes"}, "[contact] walls = 'yes': must be true or false"),
    ],
)
def test_bad_contact(contact, message):
    with pytest.raises(SceneError) as info:
        scene_from_dict(with_bodies(SPHERE, contact=contact))
    assert message in str(info.value)


@pytest.fixture(scope="module")
def two_bodies(tmp_path_factory):
    data = with_bodies(
        {**SPHERE, "center": [0.0005, 0.004, 0.005]},
        {
            "shape": "spheroid",
            "a": 0.0015,
            "b": 0.001,
            "center": [0.0045, 0.004, 0.005],
            "theta": 1.0,
            "phi": 0.3,
        },
    )
    return run(scene_from_dict(data), tmp_path_factory.mktemp("bodies") / "out", progress=False)


def test_bodies_csv_contract(two_bodies):
    df = pd.read_csv(two_bodies.out / "bodies.csv")
    assert list(df.columns) == [
        "time",
        "body",
        "x",
        "y",
        "z",
        "vx",
        "vy",
        "vz",
        "wx",
        "wy",
        "wz",
        "qw",
        "qx",
        "qy",
        "qz",
        "fx",
        "fy",
        "fz",
        "ax",
        "ay",
        "az",
        "theta",
        "phi",
    ]
    first = df[df.time == 0.0].set_index("body")
    assert list(first.index) == [1, 2]
    # the start orientation is the scene's: the spheroid's a-axis at theta = 1, phi = 0.3
    a = first.loc[2, ["ax", "ay", "az"]].to_numpy(dtype=float)
    np.testing.assert_allclose(
        a, [math.sin(1) * math.sin(0.3), math.cos(1), math.sin(1) * math.cos(0.3)], atol=1e-12
    )
    assert first.loc[2, "theta"] == pytest.approx(1.0) and first.loc[2, "phi"] == pytest.approx(0.3)
    # the centre of mass, unwrapped, of the sphere across the periodic boundary: its
    # particles' (summary.json), within dx/2 of the scene's centre along each axis (the
    # particles are sampled with the centre moved within its lattice cell)
    com = first.loc[1, ["x", "y", "z"]].to_numpy(dtype=float)
    np.testing.assert_allclose(com, two_bodies.summary["bodies"][0]["center_of_mass"], atol=1e-12)
    assert np.all(np.abs(com - [0.0005, 0.004, 0.005]) <= 0.5 * DX + 1e-12)


def test_summary_reports_each_body(two_bodies):
    s = two_bodies.summary
    counts = [b["n_particles"] for b in s["bodies"]]
    assert s["n_particles"]["bodies"] == sum(counts) and all(c > 20 for c in counts)
    assert s["n_particles"]["total"] == (s["n_particles"]["fluid"] + 2 * 1024 + sum(counts))
    assert s["contact"]["reason"] == "Stokes drag"
    # the transport velocity of a scene with bodies: p_b = 8 rho0 c^2 and its shift number
    assert s["transport_pressure"] == pytest.approx(8.0 * s["rest_density"] * s["sound_speed"] ** 2)
    h = s["support"] / 2.0
    shift = s["transport_pressure"] * s["dt"] ** 2 / (s["rest_density"] * h * h)
    assert s["transport_shift"] == pytest.approx(shift, rel=1e-12)


def test_dump_has_the_body_of_each_particle(two_bodies):
    u = analysis.particles(two_bodies.out)
    mol = u.trajectory[0].data["mol"]
    counts = [b["n_particles"] for b in two_bodies.summary["bodies"]]
    assert (mol == 1).sum() == counts[0] and (mol == 2).sum() == counts[1]


def test_surface_point_follows_the_body(two_bodies):
    a = 0.0015
    tip = analysis.surface_point(two_bodies.out, (a, 0.0, 0.0), body=2)
    traj = analysis.body_trajectory(two_bodies.out, body=2)
    offset = tip[["x", "y", "z"]].to_numpy() - traj[["x", "y", "z"]].to_numpy()
    np.testing.assert_allclose(offset, a * traj[["ax", "ay", "az"]].to_numpy(), atol=1e-15)


@pytest.mark.mpi
def test_body_trajectories_on_one_and_two_ranks_and_two_threads(tmp_path):
    """100 steps of two bodies in shear, one across the periodic boundary; the box is split
    between the ranks along x, so both bodies have atoms on both ranks at some point. Also
    with 2 OpenMP threads (1 rank), whose shares of the lists are made at each neighbour
    list build (two in each 50-step chunk here) and kept in between."""
    # off the centre plane, so that both bodies translate with the flow and turn
    data = with_bodies(
        {**SPHERE, "center": [0.0005, 0.004, 0.0035]},
        {
            "shape": "spheroid",
            "a": 0.0015,
            "b": 0.001,
            "center": [0.0045, 0.004, 0.0065],
            "theta": 1.0,
            "phi": 0.3,
        },
    )
    data["fluid"]["initial_velocity"] = "couette"
    data["run"].update(dt=2e-4, end_time=0.02, output_interval=0.01)
    frames = {}
    for name, np_, threads in (("np1", 1, 1), ("np2", 2, 1), ("t2", 1, 2)):
        result = run(
            scene_from_dict(data), tmp_path / name, np=np_, threads=threads, progress=False
        )
        assert result.summary["n_steps"] == 100 and result.summary["n_ranks"] == np_
        frames[name] = pd.read_csv(tmp_path / name / "bodies.csv")
    a = frames["np1"]
    for other in ("np2", "t2"):
        b = frames[other]
        assert a.shape == b.shape
        for cols in (
            ["x", "y", "z"],
            ["vx", "vy", "vz"],
            ["wx", "wy", "wz"],
            ["qw", "qx", "qy", "qz"],
        ):
            scale = np.abs(a[cols].to_numpy()).max()
            assert scale > 0.0
            assert np.abs(a[cols].to_numpy() - b[cols].to_numpy()).max() <= 1e-8 * scale, (
                other,
                cols,
            )
