"""Hostile and degenerate input: only the package's own errors, one line each, never a traceback.

A property-based part (hypothesis) feeds generated scene files and values to the loader, the
geometry, the numerics, the check and the renderer; the rest pins the messages for the cases
the issue names (numbers at the edges of double precision, files that are not UTF-8 or not
TOML, .npy files of the wrong type, misspelled keys, output folders that cannot be made,
damaged files of a run folder).
"""

import copy
import json
import math
import os
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from helpers import BASE, modified, run_cli
from lammps_susp import (
    SceneError,
    SuspError,
    analysis,
    load_scene,
    outputs,
    rawfiles,
    scene_from_dict,
)
from lammps_susp.check import assess
from lammps_susp.errors import DamagedOutputError, OutputPathError
from lammps_susp.plan import prepare
from lammps_susp.render import render_input

SPHERE = {"shape": "sphere", "radius": 0.0015, "center": [0.004, 0.004, 0.005]}

# ------------------------------------------------------------------------ generated input

#: values at the edges of what a float or a TOML document holds
EDGE_FLOATS = [
    0.0,
    -0.0,
    1e308,
    -1e308,
    5e-324,
    -5e-324,
    2.2250738585072014e-308,
    1e-300,
    1e-30,
    1e30,
    1e31,
    1e-31,
    math.inf,
    -math.inf,
    math.nan,
    1.0,
    -1.0,
    0.5,
]
#: numbers of every magnitude, most of them plausible enough to reach the numerics
numbers = st.one_of(
    st.sampled_from(EDGE_FLOATS),
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=1e-6, max_value=1e3),
    st.builds(lambda m, e: m * 10.0**e, st.floats(0.1, 10.0), st.integers(-40, 40)),
    st.integers(min_value=-(2**70), max_value=2**70),
    st.integers(min_value=0, max_value=60),
)
scalars = st.one_of(numbers, st.booleans(), st.text(max_size=12))
values = st.one_of(
    numbers,
    numbers,
    numbers,
    st.lists(numbers, min_size=3, max_size=3),
    scalars,
    st.lists(scalars, max_size=5),
    st.dictionaries(st.text(max_size=8), scalars, max_size=3),
)

KEYS = {
    "scene": ["name"],
    "domain": ["lx", "ly", "height", "resolution"],
    "fluid": [
        "density",
        "viscosity",
        "reynolds",
        "sound_speed",
        "background_pressure",
        "initial_velocity",
        "viscosty",
    ],
    "walls": ["speed", "top", "bottom"],
    "body_force": ["acceleration"],
    "run": ["end_time", "dt", "output_interval", "particles_interval", "restart_interval"],
    "contact": ["f0", "tau", "walls"],
    "placement": ["seed", "max_attempts"],
}
BODY_KEYS = [
    "shape",
    "radius",
    "a",
    "b",
    "c",
    "center",
    "theta",
    "phi",
    "quaternion",
    "density",
    "velocity",
    "file",
]


POPULATION = {
    "shape": "sphere",
    "radius": {"distribution": "uniform", "min": 0.001, "max": 0.0012},
    "count": 2,
}
RANDOM_KEYS = ["count", "volume_fraction", "orientation", "radius"]


@st.composite
def scenes(draw):
    """BASE (with bodies or not) with a few keys set to generated values or removed."""
    data = copy.deepcopy(BASE)
    kind = draw(st.sampled_from(["channel", "body", "two bodies", "random"]))
    if kind != "channel":
        data["domain"].update(lx=0.008, ly=0.008)
    if kind == "body":
        data["bodies"] = [dict(SPHERE)]
    elif kind == "two bodies":
        data["bodies"] = [
            {**SPHERE, "center": [0.002, 0.004, 0.005]},
            {**SPHERE, "center": [0.006, 0.004, 0.005]},
        ]
    elif kind == "random":
        data["domain"].update(lx=0.012, ly=0.012)
        data["random_bodies"] = [copy.deepcopy(POPULATION)]
    if kind != "random" and draw(st.booleans()):
        data["body_force"] = {"acceleration": [0.08, 0.0, 0.0]}
    for _ in range(draw(st.integers(1, 4))):
        table = draw(
            st.sampled_from(
                sorted(KEYS)
                + (["bodies"] if "bodies" in data else [])
                + (["random_bodies"] if kind == "random" else [])
            )
        )
        if table == "bodies":
            node, key = draw(st.sampled_from(data["bodies"])), draw(st.sampled_from(BODY_KEYS))
        elif table == "random_bodies":
            node, key = data["random_bodies"][0], draw(st.sampled_from(RANDOM_KEYS))
        else:
            node, key = data.setdefault(table, {}), draw(st.sampled_from(KEYS[table]))
        if draw(st.integers(0, 5)) == 0:
            node.pop(key, None)
        else:
            node[key] = draw(values)
    return data


def _pipeline(data):
    """Everything from the scene to the rendered input; only SuspError may come out."""
    scene = scene_from_dict(data, source="gen.toml")
    plan = prepare(scene)
    assess(plan)
    text = render_input(plan)
    assert "nan" not in text and "inf" not in text.replace("info", "")


def _only_our_errors(call, *args):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a RuntimeWarning (overflow, 0/0) is a failure too
        try:
            call(*args)
        except SuspError as err:
            message = str(err)
            assert message and "\n" not in message, message


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scenes())
def test_generated_scenes_give_only_package_errors(data):
    _only_our_errors(_pipeline, data)


@settings(max_examples=60, deadline=None)
@given(
    st.sampled_from(
        [
            "fluid.density",
            "fluid.viscosity",
            "fluid.sound_speed",
            "fluid.background_pressure",
            "walls.speed",
            "domain.height",
            "domain.lx",
            "run.end_time",
            "run.dt",
            "run.output_interval",
        ]
    ),
    st.floats(allow_nan=False, allow_infinity=False),
)
def test_every_finite_number_gives_a_plan_or_a_package_error(key, value):
    """The numerics with any float in any one place: subnormals, 1e308, negative zero."""
    _only_our_errors(_pipeline, modified(key, value))


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(allow_nan=False, allow_infinity=False), min_size=3, max_size=3))
def test_every_body_force_gives_a_plan_or_a_package_error(g):
    data = copy.deepcopy(BASE)
    data["body_force"] = {"acceleration": g}
    _only_our_errors(_pipeline, data)


@settings(max_examples=60, deadline=None)
@given(
    st.one_of(
        st.binary(max_size=200),
        st.text(max_size=200).map(lambda t: t.encode("utf-8", "surrogatepass")),
    )
)
def test_generated_files_give_only_package_errors(tmp_path_factory, content):
    path = tmp_path_factory.mktemp("gen") / "scene.toml"
    path.write_bytes(content)
    _only_our_errors(load_scene, path)


# ------------------------------------------------------------------------ named cases


@pytest.mark.parametrize(
    "key,value,message",
    [
        ("walls.speed", 1e308, "[walls] speed = 1e+308: must be 0 or between 1e-30 and 1e+30"),
        ("fluid.density", 5e-324, "[fluid] density = 5e-324: must be between 1e-30 and 1e+30"),
        (
            "fluid.viscosity",
            2.2250738585072014e-308,
            "[fluid] viscosity = 2.2250738585072014e-308: must be between",
        ),
        ("fluid.sound_speed", 1e-300, "[fluid] sound_speed = 1e-300: must be between 1e-30"),
        ("run.dt", 1e-300, "[run] dt = 1e-300: must be between 1e-30"),
        (
            "domain.resolution",
            10**30,
            "[domain] resolution = 1000000000000000000000000000000: must be at most 100000",
        ),
        ("domain.lx", 10**400, "[domain] lx = 1000000"),
    ],
)
def test_numbers_beyond_double_precision_are_refused(key, value, message):
    with pytest.raises(SceneError) as info:
        prepare(scene_from_dict(modified(key, value), source="s.toml"))
    assert str(info.value).startswith("s.toml: ") and message in str(info.value)


def test_a_body_force_of_1e308_is_refused_by_its_key():
    data = modified("body_force.acceleration", [1e308, 0.0, 0.0])
    with pytest.raises(
        SceneError,
        match=r"\[body_force\] acceleration = \[1e\+308, 0.0, 0.0\]: "
        r"each component must be 0 or between 1e-30 and 1e\+30",
    ):
        scene_from_dict(data, source="s.toml")


def test_values_in_bounds_that_overflow_together_are_refused():
    """Each value is inside the bounds; c^2 from the Poiseuille peak g H^2/(8 nu) and then
    p0 = 0.05 rho c^2 leave double precision."""
    data = modified("walls.speed", 0.0)
    data["domain"].update(lx=4e29, ly=4e29, height=1e30)
    data["fluid"].update(density=1e30, viscosity=1e-30)
    data["body_force"] = {"acceleration": [1e30, 0.0, 0.0]}
    with pytest.raises(
        SceneError,
        match=r"s.toml: the background pressure 0.05 rho0 c\^2 .* "
        r"comes out as inf: the scene's values are too far "
        r"apart",
    ):
        prepare(scene_from_dict(data, source="s.toml"))


@pytest.mark.parametrize(
    "table,typo,right",
    [
        ("fluid", "viscosty", "viscosity"),  # hides the required key viscosity
        ("domain", "heigth", "height"),  # hides the required key height
        ("run", "end_tme", "end_time"),
        ("walls", "sped", "speed"),
    ],
)
def test_misspelled_keys_are_named_with_the_nearest_valid_key(table, typo, right):
    data = copy.deepcopy(BASE)
    data[table][typo] = data[table].pop(right)
    with pytest.raises(SceneError) as info:
        scene_from_dict(data, source="s.toml")
    assert str(info.value) == f"s.toml: [{table}] unknown key '{typo}' (did you mean '{right}'?)"


def test_a_misspelled_optional_key_and_table_are_named_too():
    data = modified("fluid.sound_sped", 0.1)
    with pytest.raises(
        SceneError,
        match=r"\[fluid\] unknown key 'sound_sped' \(did you mean "
        r"'sound_speed'\?\)",
    ):
        scene_from_dict(data)
    data = copy.deepcopy(BASE)
    data["wals"] = data.pop("walls")
    with pytest.raises(SceneError, match=r"unknown table \[wals\] \(did you mean 'walls'\?\)"):
        scene_from_dict(data)


@pytest.mark.parametrize(
    "content,message",
    [
        (b'[scene]\nname = "caf\xe9"\n', "not UTF-8 text (byte 0xe9 at line 2)"),
        (b"\xff\xfe[\x00s\x00", "not UTF-8 text (byte 0xff at line 1)"),
        (b"[scene]\nname = \n", "not valid TOML: Invalid value (at line 2, column 8)"),
        (b"=" * 3, "not valid TOML"),
        (b"a = [" * 5000, "not valid TOML"),
    ],
)
def test_files_that_are_not_utf8_or_not_toml(tmp_path, content, message):
    path = tmp_path / "scene.toml"
    path.write_bytes(content)
    with pytest.raises(SceneError) as info:
        load_scene(path)
    assert str(info.value).startswith(f"{path}: ") and message in str(info.value)


@pytest.mark.parametrize(
    "array,message",
    [
        (np.array([["a", "b", "c"]]), "holds values of type <U1, not numbers"),
        (np.array([[1 + 2j, 0, 0]]), "holds values of type complex128, not numbers"),
        (np.zeros(2, dtype=[("x", float), ("y", float)]), "holds values of type"),
        (np.zeros((4, 2)), "must hold rows of x, y, z; got shape (4, 2)"),
        (np.zeros((2, 3, 1)), "got shape (2, 3, 1)"),
        (np.array([[True, False, True]]), "holds values of type bool, not numbers"),
    ],
)
def test_npy_points_of_the_wrong_type(tmp_path, array, message):
    path = tmp_path / "p.npy"
    np.save(path, array)
    data = copy.deepcopy(BASE)
    data["bodies"] = [{"shape": "points", "file": str(path), "center": [0.002, 0.002, 0.005]}]
    with pytest.raises(SceneError) as info:
        scene_from_dict(data, source="s.toml")
    assert "[[bodies]] #1 file = " in str(info.value) and message in str(info.value)


@pytest.mark.parametrize("content", [b"\x93NUMPY\x01\x00v\x00{'descr'", b"", b"\x80\x04pickle"])
def test_npy_files_that_are_damaged(tmp_path, content):
    path = tmp_path / "p.npy"
    path.write_bytes(content)
    data = copy.deepcopy(BASE)
    data["bodies"] = [{"shape": "points", "file": str(path), "center": [0.002, 0.002, 0.005]}]
    with pytest.raises(
        SceneError,
        match=r"\[\[bodies\]\] #1 file = .*: points file cannot be "
        r"read",
    ):
        scene_from_dict(data, source="s.toml")


# ------------------------------------------------------------------------ output folders


def test_output_folder_under_a_file_is_refused(tmp_path):
    (tmp_path / "f").write_text("")
    with pytest.raises(OutputPathError, match=r"cannot be made: '.*/f' is a file, not a folder"):
        outputs.prepare_folder(tmp_path / "f" / "out", overwrite=False)


def test_output_folder_under_proc_is_refused():
    with pytest.raises(
        OutputPathError,
        match="output folder '/proc/lammps-susp/out' cannot be made: No such file or directory",
    ):
        outputs.prepare_folder(Path("/proc/lammps-susp/out"), False)


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_output_folder_without_write_permission_is_refused(tmp_path):
    (tmp_path / "ro").mkdir(mode=0o555)
    with pytest.raises(OutputPathError, match="cannot"):
        outputs.prepare_folder(tmp_path / "ro" / "out", overwrite=False)


@pytest.mark.skipif(not os.path.isdir("/sys/kernel"), reason="needs Linux's sysfs")
def test_output_folder_where_nothing_can_be_made_is_refused():
    """sysfs takes no new folders (EPERM, or EROFS where it is mounted read-only)."""
    with pytest.raises(
        OutputPathError,
        match=r"output folder '/sys/kernel/lammps-susp' cannot "
        r"be made: (Operation not permitted|Read-only "
        r"file system|Permission denied)$",
    ):
        outputs.prepare_folder(Path("/sys/kernel/lammps-susp"), False)


def test_cli_refuses_unusable_output_folders_with_one_line(tmp_path):
    (tmp_path / "f").write_text("")
    for out, message in (
        (tmp_path / "f" / "out", "is a file, not a folder"),
        ("/proc/lammps-susp", "cannot be made"),
    ):
        proc = run_cli("run", "-o", out)
        assert proc.returncode == 2, proc.stderr
        lines = proc.stderr.strip().splitlines()
        assert len(lines) == 1 and message in lines[0] and "Traceback" not in proc.stderr


# ------------------------------------------------------------------------ damaged run folders


def _summary_folder(tmp_path, **summary):
    out = tmp_path / "run"
    out.mkdir()
    base = {
        "scene": "t",
        "dt": 0.01,
        "n_steps": 10,
        "height": 0.01,
        "spacing": 5e-4,
        "viscosity": 0.1,
        "rest_density": 1000.0,
        "mass": 1e-7,
        "reference_velocity": 0.01,
        "body_force": [0.0, 0.0, 0.0],
        "box": [[0, 0.004], [0, 0.004], [-0.002, 0.012]],
        "wall_velocity": {"top": [0.01, 0, 0], "bottom": [-0.01, 0, 0]},
        "n_particles": {"total": 10},
        "wall_time_s": 1.0,
        "bodies": [],
    }
    (out / outputs.SUMMARY).write_text(json.dumps({**base, **summary}))
    return out


@pytest.mark.parametrize(
    "text,message",
    [
        ("", "summary.json is empty"),
        (
            '{"scene": "t", "dt": 0.0',
            "summary.json is damaged: not valid JSON (Expecting ',' "
            "delimiter at line 1, column 25)",
        ),
        ("[1, 2]", "summary.json is damaged: a JSON object was expected, found list"),
        (
            '{"dt": "fast"}',
            "summary.json is damaged: 'dt' must be a positive number, found \"fast\"",
        ),
        ('{"wall_velocity": {"top": [1, 2]}}', "'wall_velocity.top' must be a list of 3 numbers"),
        ('{"box": [[0, 1], [0, 1]]}', "'box' must be three [lo, hi] pairs"),
        ('{"bodies": [{"index": "one"}]}', "'bodies[0].index' must be a whole number >= 0"),
    ],
)
def test_damaged_summary_json(tmp_path, text, message):
    out = tmp_path / "run"
    out.mkdir()
    (out / outputs.SUMMARY).write_bytes(text.encode())
    with pytest.raises(DamagedOutputError) as info:
        analysis.summary(out)
    assert str(info.value).startswith(str(out / outputs.SUMMARY)) and message in str(info.value)


def test_a_key_missing_from_summary_json_is_named_when_used(tmp_path):
    out = _summary_folder(tmp_path)
    data = json.loads((out / outputs.SUMMARY).read_text())
    del data["wall_velocity"]["bottom"]
    (out / outputs.SUMMARY).write_text(json.dumps(data))
    with pytest.raises(
        DamagedOutputError,
        match=r"summary.json is damaged: key "
        r"'wall_velocity.bottom' is missing",
    ):
        analysis.shear_rate(analysis.summary(out))


@pytest.mark.parametrize(
    "text,message",
    [
        ("", "profile.csv is empty"),
        ("time,z,vx\n", "profile.csv holds no rows"),
        ("time,z\n0.0,0.1\n", "profile.csv is damaged: no column vx"),
        (
            "time,z,vx\n0.0,0.00025,0.0\n0.1,0.00075\n",
            "profile.csv is damaged at line 3: a value is missing or not finite",
        ),
        (
            "time,z,vx\n0.0,0.00025,abc\n",
            "profile.csv is damaged: column vx holds values that are not numbers",
        ),
    ],
)
def test_empty_or_truncated_profile_csv(tmp_path, text, message):
    out = _summary_folder(tmp_path)
    (out / outputs.PROFILE).write_text(text)
    with pytest.raises(DamagedOutputError) as info:
        analysis.profile_vs_theory(out)
    assert message in str(info.value)


def test_truncated_bodies_csv(tmp_path):
    out = _summary_folder(tmp_path)
    header = ",".join(outputs.BODY_COLUMNS)
    row = ",".join(["1.0"] * len(outputs.BODY_COLUMNS))
    (out / outputs.BODIES).write_text(f"{header}\n{row}\n{row[:9]}\n")
    with pytest.raises(DamagedOutputError, match="bodies.csv is damaged at line 3"):
        analysis.bodies(out)


DUMP = (
    "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS pp pp ff\n0 1\n0 1\n"
    "0 1\nITEM: ATOMS id type x y z vx vy vz\n1 1 0.1 0.1 0.1 0 0 0\n2 1 0.2 0.2 0.2 0 0 0\n"
)


@pytest.mark.parametrize(
    "text,message",
    [
        ("", "particles.lammpstrj holds no particle frame"),
        (
            DUMP + DUMP[:-20],
            "particles.lammpstrj is damaged at line 22: an atom row of step 0 "
            "with 1 value(s), 8 expected (truncated?)",
        ),
        (DUMP + DUMP[:60], "particles.lammpstrj is damaged at line 17: ends before the box bounds"),
        (DUMP.replace("\n2\nITEM: BOX", "\nmany\nITEM: BOX"), "'many' is not a number of atoms"),
    ],
)
def test_empty_or_truncated_particle_dump(tmp_path, text, message):
    out = _summary_folder(tmp_path)
    (out / outputs.DUMP).write_text(text)
    with pytest.raises(DamagedOutputError) as info:
        analysis.particles(out)
    assert message in str(info.value)


@pytest.mark.parametrize(
    "name,text,message",
    [
        (
            outputs.PROFILE_RAW,
            "# Chunk-averaged data\n# Timestep Number-of-chunks\n10 3\n 1 0.1 5 0.0\n",
            "the block of step 10 ends 2 row(s) early (truncated)",
        ),
        (outputs.PROFILE_RAW, "# Chunk\n10 x\n", "'10 x' is not a block header"),
        (
            outputs.BODIES_RAW,
            "ITEM: TIMESTEP\n10\nITEM: NUMBER OF ENTRIES\n",
            "ends before the number of entries (truncated)",
        ),
    ],
)
def test_truncated_raw_outputs(tmp_path, name, text, message):
    path = tmp_path / name
    path.write_text(text)
    reader = rawfiles.read_chunk_file if name == outputs.PROFILE_RAW else rawfiles.read_dump_local
    with pytest.raises(DamagedOutputError) as info:
        reader(path)
    assert str(info.value).startswith(str(path)) and message in str(info.value)


@pytest.mark.parametrize(
    "text,message",
    [
        ('{"step": 100, "restart": "restart.a.lammps"', "progress.json is damaged: not valid JSON"),
        (
            '{"step": -1, "restart": "restart.a.lammps", "wall_time_s": 1}',
            "'step' must be a whole number >= 0, found -1",
        ),
        (
            '{"step": 10, "restart": "../../etc/passwd", "wall_time_s": 1}',
            "'restart' must be one of restart.a.lammps, restart.b.lammps",
        ),
        (
            '{"step": 10, "restart": "restart.b.lammps", "wall_time_s": 1}',
            "no restart file to resume from in",
        ),
        (
            '{"step": 10, "restart": "restart.b.lammps", "wall_time_s": 1, "restarts": [1]}',
            "'restarts' must map restart files to their step and wall_time_s",
        ),
    ],
)
def test_damaged_progress_json(tmp_path, text, message):
    (tmp_path / outputs.PROGRESS).write_text(text)
    with pytest.raises(DamagedOutputError) as info:
        outputs.resume_point(tmp_path)
    assert message in str(info.value)


def test_damaged_job_json(tmp_path):
    (tmp_path / outputs.JOB).write_text('{"scene": "t", "n_steps": 10}')
    with pytest.raises(DamagedOutputError, match="job.json is damaged: key 'dt' is missing"):
        outputs.read_job(tmp_path)


@pytest.mark.parametrize("command", ["analyze", "plot"])
def test_cli_on_damaged_run_folders_exits_1_with_one_line(tmp_path, command):
    out = _summary_folder(tmp_path)
    (out / outputs.SUMMARY).write_text('{"scene": "t", "dt": ')
    proc = run_cli(command, out)
    assert proc.returncode == 1, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "summary.json is damaged: not valid JSON" in lines[0]
    assert "Traceback" not in proc.stderr


def test_resume_with_a_damaged_progress_json_exits_1_with_one_line(tmp_path):
    path = tmp_path / "scene.toml"
    path.write_text(
        "[scene]\nname = 't'\n[domain]\nlx = 0.007\nly = 0.007\nheight = 0.01\n"
        "resolution = 10\n[fluid]\ndensity = 1000.0\nviscosity = 0.1\n[walls]\n"
        "speed = 0.01\n[run]\nend_time = 0.02\n"
    )
    out = tmp_path / "out"
    assert run_cli("run", path, "-o", out, "--no-progress").returncode == 0
    (out / outputs.SUMMARY).unlink()  # as after a kill
    (out / outputs.PROGRESS).write_text('{"step": 10, "restart": "restart.a')
    proc = run_cli("run", path, "-o", out, "--resume", "--no-progress")
    assert proc.returncode == 1
    assert proc.stderr.strip().splitlines() == [
        f"lammps-susp: error: {out / outputs.PROGRESS} is damaged: not valid JSON (Unterminated "
        "string starting at line 1, column 25)"
    ]
