"""Scene files: loading, defaults, and one clear error for each kind of bad input."""

import copy
import json
import math
import sys
from pathlib import Path

import pytest

from helpers import BASE, EXAMPLES, modified, run_cli
from lammps_susp import SceneError, load_scene, scene_from_dict, scene_schema
from lammps_susp.plan import prepare

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib


def test_base_scene_is_valid():
    scene = scene_from_dict(BASE)
    assert scene.domain.spacing == pytest.approx(5e-4)
    assert scene.walls.top == (0.01, 0.0, 0.0) and scene.walls.bottom == (-0.01, 0.0, 0.0)
    assert scene.body_force == (0.0, 0.0, 0.0)


def test_scene_is_frozen():
    scene = scene_from_dict(BASE)
    with pytest.raises(AttributeError):
        scene.name = "other"


def test_reynolds_sets_viscosity():
    data = modified("fluid.viscosity", ...)
    data["fluid"]["reynolds"] = 10.0
    scene = scene_from_dict(data)
    # mu = rho U H / Re with U the wall speed
    assert scene.fluid.viscosity == pytest.approx(1000 * 0.01 * 0.01 / 10.0)
    assert scene.fluid.reynolds == 10.0


def test_explicit_wall_vectors():
    data = modified("walls.speed", ...)
    data["walls"].update(top=[0.02, 0.0, 0.0], bottom=[0.0, 0.0, 0.0])
    scene = scene_from_dict(data)
    assert scene.walls.top == (0.02, 0.0, 0.0) and scene.walls.reference_speed == 0.01


def test_examples_load():
    for path in sorted(EXAMPLES.glob("*.toml")):
        prepare(path)


BAD = [
    ("fluid.viscosty", 0.1, "[fluid] unknown key 'viscosty'"),
    ("domain.height", ..., "[domain] missing key 'height'"),
    ("scene.name", ..., "[scene] missing key 'name'"),
    ("fluid.density", -1.0, "[fluid] density = -1.0: must be positive"),
    ("fluid.density", 0.0, "[fluid] density = 0.0: must be positive"),
    ("fluid.density", math.nan, "[fluid] density = nan: must be finite"),
    ("fluid.density", "heavy", "[fluid] density = 'heavy': must be a number"),
    ("fluid.viscosity", -0.1, "[fluid] viscosity = -0.1: must be positive"),
    ("fluid.viscosity", math.inf, "[fluid] viscosity = inf: must be finite"),
    ("domain.height", 0.0, "[domain] height = 0.0: must be positive"),
    ("domain.resolution", 0, "[domain] resolution = 0: must be at least 7"),
    ("domain.resolution", 6, "[domain] resolution = 6: must be at least 7 (twice the kernel"),
    ("domain.resolution", 20.5, "[domain] resolution = 20.5: must be a whole number"),
    ("domain.lx", 0.003, "[domain] lx = 0.003: too short for the kernel support"),
    ("domain.ly", 0.001, "[domain] ly = 0.001: too short for the kernel support"),
    ("run.end_time", 0.0, "[run] end_time = 0.0: must be positive"),
    ("run.end_time", math.nan, "[run] end_time = nan: must be finite"),
    ("run.dt", -1e-4, "[run] dt = -0.0001: must be positive"),
    ("run.output_interval", 1.0, "[run] output_interval = 1.0: must not exceed end_time"),
    ("run.particles_interval", 1.0, "[run] particles_interval = 1.0: must not exceed end_time"),
    ("run.particles_interval", 0.0, "[run] particles_interval = 0.0: must be positive"),
    ("fluid.sound_speed", 0.0, "[fluid] sound_speed = 0.0: must be positive"),
    ("fluid.background_pressure", -1.0, "[fluid] background_pressure = -1.0: must be >= 0"),
    ("fluid.transport_pressure", -1.0, "[fluid] transport_pressure = -1.0: must be >= 0"),
    (
        "fluid.bulk_viscosity_ratio",
        2.0,
        "[fluid] bulk_viscosity_ratio = 2.0: must be at most 1.6666666666666667 (5/3 is the "
        "central form alone)",
    ),
    ("walls.top", [0.01, 0.0, 0.0], "give either speed or top/bottom"),
    ("body_force.acceleration", [1.0, 0.0], "must be a list of three numbers"),
    ("fluids.density", 1.0, "unknown table [fluids]"),
    ("bodies.shape", "sphere", "bodies must be an array of tables: write [[bodies]]"),
]


@pytest.mark.parametrize("path,value,message", BAD, ids=[b[0] + "=" + repr(b[1]) for b in BAD])
def test_bad_values_are_refused_with_a_clear_message(path, value, message):
    with pytest.raises(SceneError) as info:
        scene_from_dict(modified(path, value), source="s.toml")
    text = str(info.value)
    assert text.startswith("s.toml: ") and message in text
    assert "\n" not in text


def test_reynolds_without_moving_walls_is_refused():
    data = modified("walls.speed", 0.0)
    data["fluid"] = {"density": 1000.0, "reynolds": 1.0}
    with pytest.raises(SceneError, match="reynolds needs moving walls"):
        scene_from_dict(data)


def test_walls_cannot_move_through_the_fluid():
    data = modified("walls.speed", ...)
    data["walls"]["top"] = [0.0, 0.0, 0.01]
    with pytest.raises(SceneError, match="z component must be 0"):
        scene_from_dict(data)


def test_time_step_beyond_stability_limit_is_refused():
    with pytest.raises(SceneError, match=r"\[run\] dt = 0.01: exceeds the stability limit"):
        prepare(scene_from_dict(modified("run.dt", 0.01)))


def test_fluid_at_rest_needs_a_sound_speed():
    with pytest.raises(SceneError, match="sound_speed must be given"):
        prepare(scene_from_dict(modified("walls.speed", 0.0)))


def test_missing_and_malformed_files(tmp_path):
    with pytest.raises(SceneError, match="not found"):
        load_scene(tmp_path / "nope.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[scene\nname = 1\n")
    with pytest.raises(SceneError, match="not valid TOML"):
        load_scene(bad)


@pytest.mark.parametrize(
    "text,message",
    [
        (
            "[scene]\nname='x'\n[domain]\nlx=0.004\nly=0.004\nheight=-0.01\nresolution=20\n"
            "[fluid]\ndensity=1000.0\nviscosity=0.1\n[run]\nend_time=0.1\n",
            "[domain] height = -0.01: must be positive",
        ),
        ("[scene]\nname='x'\n", "missing table [domain]"),
    ],
)
def test_cli_prints_one_line_and_exits_2(tmp_path, text, message):
    path = tmp_path / "scene.toml"
    path.write_text(text)
    for command in (["render", path], ["run", path, "-o", tmp_path / "out"]):
        proc = run_cli(*command)
        assert proc.returncode == 2
        lines = proc.stderr.strip().splitlines()
        assert len(lines) == 1 and message in lines[0] and "Traceback" not in proc.stderr
    assert not (tmp_path / "out").exists()


# ------------------------------------------------------------------------ the schema

SCHEMA_FILE = Path(__file__).resolve().parent.parent / "docs" / "scene.schema.json"


def test_the_committed_json_schema_is_the_generated_one():
    """docs/scene.schema.json (for editors) is regenerated from the models:
    python -m lammps_susp.scene_schema > docs/scene.schema.json"""
    assert SCHEMA_FILE.read_text(encoding="utf-8") == scene_schema.json_schema_text()


def test_the_schema_command_prints_the_committed_json_schema():
    proc = run_cli("schema")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == SCHEMA_FILE.read_text(encoding="utf-8")
    assert json.loads(proc.stdout)["title"]


def test_the_json_schema_accepts_the_examples_and_refuses_what_the_reader_refuses():
    jsonschema = pytest.importorskip("jsonschema")
    validator = jsonschema.Draft202012Validator(json.loads(SCHEMA_FILE.read_text()))
    for path in sorted(EXAMPLES.glob("*.toml")):
        validator.validate(tomllib.loads(path.read_text()))
    validator.validate(BASE)
    for path, value in [
        ("fluid.viscosty", 0.1),  # unknown key
        ("fluids.density", 1.0),  # unknown table
        ("domain.height", ...),  # missing key
        ("domain.resolution", 6),  # below its minimum
        ("fluid.density", 0.0),  # not positive
        ("fluid.transport_pressure", -1.0),
        ("body_force.acceleration", [1.0, 0.0]),
        ("scene.name", "a b"),
        ("fluid.initial_velocity", "moving"),
    ]:
        assert not validator.is_valid(modified(path, value)), path
        with pytest.raises(SceneError):
            scene_from_dict(modified(path, value))
    # the keys of a body's shape, and of a drawn half-axis's distribution
    sphere = {"shape": "sphere", "radius": 0.001, "center": [0.002, 0.002, 0.005]}
    drawn = {"distribution": "uniform", "min": 0.0011, "max": 0.0012}
    for bodies, population in [
        ([{k: v for k, v in sphere.items() if k != "radius"}], None),  # radius missing
        ([{**sphere, "a": 0.001}], None),  # a key of another shape
        (None, {"shape": "sphere", "count": 1, "radius": {**drawn, "mean": 0.001}}),
    ]:
        data = copy.deepcopy(BASE)
        data["bodies"] = bodies or []
        data["random_bodies"] = [population] if population else []
        assert not validator.is_valid(data)
        with pytest.raises(SceneError):
            scene_from_dict(data)
    data = copy.deepcopy(BASE)
    data["bodies"] = [sphere]
    data["random_bodies"] = [{"shape": "sphere", "count": 1, "radius": drawn}]
    validator.validate(data)
    scene_from_dict(data)


def test_every_key_is_declared_with_a_description():
    for name, model in {
        **scene_schema.TABLES,
        "distribution": scene_schema.DistributionTable,
    }.items():
        for key, info in model.model_fields.items():
            assert info.description, f"[{name}] {key}"


def test_the_reference_lists_every_key_with_its_limits():
    rows = {t.header: {r[0]: r for r in t.rows} for t in scene_schema.reference()}
    assert set(rows["[fluid]"]) == set(scene_schema.FluidTable.model_fields)
    key, kind, need, what = rows["[domain]"]["resolution"]
    assert (kind, need) == ("whole number", "required")
    assert f">= {scene_schema.MIN_RESOLUTION}" in what and "at most 100000" in what
    assert rows["[[bodies]]"]["radius"][2] == "required for sphere"
    assert "kg/m^3" in rows["[fluid]"]["density"][3]


@pytest.mark.parametrize(
    "path,value,message",
    [
        ("walls.sped", 0.01, "[walls] unknown key 'sped' (did you mean 'speed'?)"),
        ("run.end_tme", 0.1, "[run] unknown key 'end_tme' (did you mean 'end_time'?)"),
        ("fluid.initial_velocity", "moving", "[fluid] initial_velocity = 'moving': must be one"),
        ("contact.walls", 1, "[contact] walls = 1: must be true or false"),
        ("placement.seed", -1, "[placement] seed = -1: must be a whole number >= 0"),
        ("scene.name", "a" * 101, "[scene] name = 'aaaa"),
        ("domain.resolution", 10**6, "[domain] resolution = 1000000: must be at most 100000 (a"),
    ],
)
def test_pydantic_errors_read_as_the_scene_messages(path, value, message):
    with pytest.raises(SceneError) as info:
        scene_from_dict(modified(path, value), source="s.toml")
    assert str(info.value).startswith("s.toml: " + message)
    assert "\n" not in str(info.value) and "pydantic" not in str(info.value)


def test_a_misspelled_key_of_a_body_is_named_with_the_keys_of_its_shape():
    data = copy.deepcopy(BASE)
    data["bodies"] = [{"shape": "sphere", "radius": 0.001, "centre": [0.002, 0.002, 0.005]}]
    with pytest.raises(SceneError, match=r"#1 unknown key 'centre' \(did you mean 'center'\?\)"):
        scene_from_dict(data)
    data["bodies"] = [{"shape": "sphere", "radius": 0.001, "a": 1.0, "center": [0, 0, 0.005]}]
    with pytest.raises(SceneError) as info:
        scene_from_dict(data)
    assert (
        "unknown key 'a' (allowed: center, density, phi, quaternion, radius, sampling, shape"
        in str(info.value)
    )
