"""Size guard: particles, memory and steps estimated before anything is built; run refuses
what the machine cannot hold or cannot finish, unless the limits are ignored on purpose."""

import copy
import json
import time
import tracemalloc

import numpy as np
import pytest

from helpers import BASE, modified, run_cli
from lammps_susp import SceneError, limits, scene_from_dict
from lammps_susp.check import assess
from lammps_susp.geometry import body_particles, build_geometry
from lammps_susp.orientation import rotation_matrix
from lammps_susp.plan import prepare


def test_the_estimate_of_a_channel_is_its_particle_count():
    scene = scene_from_dict(BASE)
    est = limits.estimate(scene)
    geo = build_geometry(scene)
    assert (est.fluid, est.walls, est.bodies) == (geo.n_fluid, 2 * geo.n_wall_each, 0.0)
    assert est.memory_bytes == limits.BASE_BYTES + limits.BYTES_PER_PARTICLE * geo.n_particles


def test_the_estimate_of_a_body_is_its_volume_in_lattice_cells():
    data = copy.deepcopy(BASE)
    data["domain"].update(lx=0.008, ly=0.008)
    data["bodies"] = [
        {
            "shape": "spheroid",
            "a": 0.002,
            "b": 0.001,
            "center": [0.004, 0.004, 0.005],
            "theta": 1.0,
            "phi": 0.3,
        }
    ]
    scene = scene_from_dict(data)
    built = build_geometry(scene).bodies[0].n_particles
    assert limits.estimate(scene).bodies == pytest.approx(built, rel=0.1)  # 62 sites


def _big_sphere():
    """A 0.5 m sphere at dx = 1 mm: 5e8 particles, a 1000^3 grid around it."""
    data = copy.deepcopy(BASE)
    data["domain"] = {"lx": 1.2, "ly": 1.2, "height": 1.2, "resolution": 1200}
    data["bodies"] = [{"shape": "sphere", "radius": 0.5, "center": [0.6, 0.6, 0.6]}]
    return scene_from_dict(data, source="big.toml")


def test_a_scene_beyond_the_machine_is_refused_before_anything_is_built():
    scene = _big_sphere()
    tracemalloc.start()
    start = time.perf_counter()
    try:
        with pytest.raises(SceneError) as info:
            prepare(scene)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert time.perf_counter() - start < 2.0 and peak < 10e6
    est = limits.estimate(scene)
    assert str(info.value) == (
        f"big.toml: refused: the scene needs about {limits.gigabytes(est.memory_bytes)} of "
        f"memory ({est.particles:.3g} particles: fluid 1.73e+09, walls 1.15e+07, bodies "
        f"5.24e+08; about 1000 bytes each), more than this machine's "
        f"{limits.gigabytes(limits.machine_memory())}: lower [domain] resolution or the box, "
        "or pass --ignore-limits"
    )


def test_ignoring_the_limits_lets_the_size_check_pass():
    scene = _big_sphere()
    with limits.ignored():
        assert limits.check_size(scene).bodies == pytest.approx(4 / 3 * np.pi * 500**3)
        assert limits.are_ignored()
    assert not limits.are_ignored()
    with pytest.raises(SceneError, match="refused: the scene needs about"):
        limits.check_size(scene)


def test_cli_check_and_run_refuse_a_scene_beyond_the_machine(tmp_path):
    path = tmp_path / "big.toml"
    path.write_text(
        "[scene]\nname = 'big'\n[domain]\nlx = 0.004\nly = 0.004\nheight = 0.01\n"
        "resolution = 100000\n[fluid]\ndensity = 1000.0\nviscosity = 0.1\n[walls]\n"
        "speed = 0.01\n[run]\nend_time = 0.1\n"
    )
    for command in (["check", path], ["run", path, "-o", tmp_path / "out"]):
        start = time.perf_counter()
        proc = run_cli(*command)
        assert proc.returncode == 2 and time.perf_counter() - start < 30
        lines = proc.stderr.strip().splitlines()
        assert (
            len(lines) == 1
            and "refused: the scene needs about 1.6e+08 GB of memory (1.6e+14 particles" in lines[0]
            and "pass --ignore-limits" in lines[0]
        )
    assert not (tmp_path / "out").exists()


def test_a_lattice_body_is_built_from_its_bounding_box_a_layer_at_a_time():
    """A needle 0.5 m long and 1 mm thick, turned across the box: its particles, not the cube
    of its length (1000^3 sites at dx = 0.5 mm), set the memory."""
    data = copy.deepcopy(BASE)
    data["domain"] = {"lx": 1.2, "ly": 1.2, "height": 0.01, "resolution": 20}
    data["bodies"] = [
        {
            "shape": "spheroid",
            "a": 0.25,
            "b": 0.0012,
            "center": [0.6, 0.6, 0.005],
            "theta": 1.5707963,
            "phi": 1.2,
        }
    ]
    scene = scene_from_dict(data)
    geo = build_geometry(scene.__class__(**{**scene.__dict__, "bodies": ()}))
    tracemalloc.start()
    try:
        body = body_particles(scene.bodies[0], geo, "s")
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < 200e6
    # exactly the lattice sites inside the spheroid
    local = (body.unwrapped - np.asarray(scene.bodies[0].center)) @ rotation_matrix(
        scene.bodies[0].orientation
    )
    assert np.all(
        np.sum((local / np.asarray(scene.bodies[0].half_axes)) ** 2, axis=1) <= 1.0 + 1e-9
    )
    assert body.n_particles == pytest.approx(limits.estimate(scene).bodies, rel=0.1)


def test_check_reports_the_memory():
    proc = run_cli("check", "--json")
    values = json.loads(proc.stdout)
    n = values["n_particles"]
    assert values["memory_bytes"] == limits.BASE_BYTES + limits.BYTES_PER_PARTICLE * n
    assert values["machine_memory_bytes"] == limits.machine_memory()
    assert "memory" in run_cli("check").stdout


LONG = (
    "[scene]\nname = 'long'\n[domain]\nlx = 0.004\nly = 0.004\nheight = 0.01\n"
    "resolution = 20\n[fluid]\ndensity = 1000.0\nviscosity = 0.1\n[walls]\nspeed = 0.01\n"
    "[run]\nend_time = 1e6\n"
)


def test_a_run_of_absurd_length_is_refused_with_its_figures_unless_limits_are_ignored(tmp_path):
    path = tmp_path / "long.toml"
    path.write_text(LONG)
    plan = prepare(path)
    steps, n = plan.numerics.n_steps, plan.geometry.n_particles
    proc = run_cli("check", path)
    assert proc.returncode == 2
    refusal = [line for line in proc.stdout.splitlines() if line.startswith("refused: ")]
    assert refusal == [
        f"refused: the run takes about 72 days ({steps} steps of "
        f"{plan.numerics.dt:.4g} s, {n} particles, at 0.4 M atom-steps/s), "
        "more than 30 days: raise the time step or shorten the run (or pass "
        "--ignore-limits)"
    ]
    assert run_cli("check", path, "--ignore-limits").returncode == 0
    proc = run_cli("run", path, "-o", tmp_path / "out")
    assert proc.returncode == 2 and "more than 30 days" in proc.stderr
    assert not (tmp_path / "out").exists()
    with limits.ignored():
        assert assess(plan).refusals == []


def test_more_steps_than_lammps_runs_are_refused_always():
    data = modified("run.end_time", 1e4)
    data["run"]["dt"] = 1e-12
    with limits.ignored(), pytest.raises(SceneError) as info:
        prepare(scene_from_dict(data, source="s.toml"))
    assert str(info.value) == (
        "s.toml: [run] end_time = 10000.0 at a time step of 1e-12 s "
        "(given) is 1e+16 steps: LAMMPS runs at most 2147483647 steps at "
        "once; shorten the run or raise the time step"
    )


def test_a_time_step_of_1e_300_is_refused_by_its_key():
    with pytest.raises(
        SceneError,
        match=r"\[run\] dt = 1e-300: must be between 1e-30 and "
        r"1e\+30 \(time step, s; SI units\)",
    ):
        scene_from_dict(modified("run.dt", 1e-300))
