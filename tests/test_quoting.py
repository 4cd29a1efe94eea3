"""Nothing from a scene reaches LAMMPS as commands: names, paths and output folders.

Checked against the real LAMMPS parser: quoted words come back as the text they quote, the
output folder reaches the files LAMMPS writes through ${out} whatever it holds (but blanks,
'*' and '%'), and a rendered input whose scene path is hostile runs exactly the commands of
a harmless one.
"""

import os

import pytest

from helpers import modified, run_cli
from lammps_susp import SceneError, load_scene, scene_from_dict
from lammps_susp.errors import OutputPathError, UnsafeTextError
from lammps_susp.plan import prepare
from lammps_susp.quoting import comment_text, lammps_quote, output_folder_value
from lammps_susp.render import render_input

HOSTILE_WORDS = [
    "plain",
    "a#b",
    "#",
    "a$x",
    "a${x}",
    "$(1+1)",
    "a\\$x",
    "a b",
    'a"b',
    "a'b",
    "'",
    '"',
    "'a'",
    '"a',
    "a'b\"c",
    "'\"x",
    'a"""b',
    'a""b',
    "end&",
    "&",
    "a*%",
    "/tmp/x y/#z/$w/log.lammps",
]


@pytest.mark.parametrize("text", HOSTILE_WORDS)
def test_quoted_words_come_back_from_lammps_unchanged(new_lammps, text):
    lmp = new_lammps()
    lmp.command("variable x string SUBSTITUTED")
    lmp.command(f"variable probe index {lammps_quote(text)}")
    assert lmp.extract_variable("probe") == text


def test_plain_words_are_not_quoted():
    for text in ("/work/out/log.lammps", "runs/couette-001/restart.a.lammps", "a*%", "x&y"):
        assert lammps_quote(text) == text
    assert lammps_quote("a b") == '"a b"' and lammps_quote('a"b') == "'a\"b'"
    assert lammps_quote("a'b\"c") == '"""a\'b"c"""'


@pytest.mark.parametrize(
    "text,message",
    [
        ("", "an empty string"),
        ("caf\u00e9", "non-ASCII characters"),
        ("a\nshell touch x", "control characters"),
        ("a\tb", "control characters"),
        ("x'\"", "no LAMMPS quoting keeps it in one word"),
        ('\'"""', "no LAMMPS quoting keeps it in one word"),
    ],
)
def test_words_no_quoting_keeps_are_refused(text, message):
    with pytest.raises(UnsafeTextError, match=message):
        lammps_quote(text)


@pytest.mark.parametrize("folder", ["sp ace", "ha#sh", "dol$lar", 'dq"uote', "sq'uote", "amp&"])
def test_a_quoted_log_path_opens_exactly_that_file(new_lammps, tmp_path, folder):
    target = tmp_path / folder
    target.mkdir()
    lmp = new_lammps()
    lmp.command("variable lar string WRONG")
    lmp.command(f"log {lammps_quote(str(target / 'log.lammps'))}")
    lmp.command("print probe")
    lmp.command("log none")
    assert "probe" in (target / "log.lammps").read_text()
    assert sorted(p.name for p in tmp_path.iterdir()) == [folder]


# folders that reach LAMMPS's files through -var out and ${out} unchanged (the templates'
# way, and the way driver.py is to name its log and restart files)
OUT_VALUE_FOLDERS = [
    "ha#sh",
    "dol$lar",
    "dol${lar}",
    'dq"uote',
    "sq'uote",
    "amp&",
    "caf\u00e9",
    "nb\u00a0sp",
    "emoji\U0001f600",
    '"""tq',
    "br{a}c(e)[s]=~!@^+,;",
]


@pytest.mark.parametrize("folder", OUT_VALUE_FOLDERS)
def test_the_out_variable_carries_any_folder_name_into_lammps(tmp_path, folder):
    from lammps import lammps

    target = tmp_path / folder
    target.mkdir()
    lmp = lammps(cmdargs=["-nocite", "-log", "none", "-screen", "none", "-var", "out", str(target)])
    try:
        lmp.command("variable lar string WRONG")
        lmp.command("log ${out}/log.lammps")
        lmp.commands_string(
            "region box block 0 1 0 1 0 1\ncreate_box 1 box\n"
            "create_atoms 1 single 0.5 0.5 0.5\nmass 1 1.0\n"
            "write_dump all atom ${out}/particles.lammpstrj\n"
            "write_restart ${out}/restart.a.lammps\n"
        )
        lmp.command("log none")
    finally:
        lmp.close()
    assert sorted(p.name for p in target.iterdir()) == [
        "log.lammps",
        "particles.lammpstrj",
        "restart.a.lammps",
    ]
    assert sorted(p.name for p in tmp_path.iterdir()) == [folder]


@pytest.mark.parametrize(
    "folder,message",
    [
        ("sp ace", "holds a space: LAMMPS splits file names there"),
        ("ta\tb", "holds a tab"),
        ("line\nbreak", "holds a line break"),
        ("st*ar", "holds *: LAMMPS reads '*' in a dump or restart file name as the timestep"),
        ("per%cent", "holds %"),
        (os.fsdecode(b"not-utf8-\xff"), "is not valid UTF-8"),
    ],
)
def test_output_folders_lammps_cannot_name_are_refused(tmp_path, folder, message):
    with pytest.raises(OutputPathError) as info:
        output_folder_value(tmp_path / folder)
    assert message in str(info.value) and "\n" not in str(info.value)


def test_the_output_folder_is_checked_where_it_resolves_to(tmp_path):
    (tmp_path / "with space").mkdir()
    (tmp_path / "link").symlink_to(tmp_path / "with space")
    with pytest.raises(
        OutputPathError,
        match=r"'.*/link/out' \(resolved: '.*/with space/out'\) "
        r"holds a space",
    ):
        output_folder_value(tmp_path / "link" / "out")
    assert output_folder_value(tmp_path / "a&b") == str(tmp_path / "a&b")


# ------------------------------------------------------------------------ rendered input

PAYLOAD = "variable pwned equal 1\nshell touch PWNED"
HOSTILE_SOURCES = [
    f"scene.toml\n{PAYLOAD}",
    f"scene.toml\r\n{PAYLOAD}",
    f'scene.toml """\n{PAYLOAD}\n"""',
    "scene.toml &",
    "scene.toml & ",
    'x"""',
    "#$'\"{}",
    "caf\u00e9\U0001f600.toml",
    os.fsdecode(b"bad-\xff.toml"),
]


def _input(source: str, include_run: bool = True) -> str:
    data = modified("run.end_time", 0.01)
    return render_input(prepare(scene_from_dict(data, source=source)), include_run=include_run)


@pytest.mark.parametrize("source", HOSTILE_SOURCES, ids=range(len(HOSTILE_SOURCES)))
def test_a_hostile_scene_path_renders_exactly_the_intended_commands(source):
    hostile, harmless = _input(source).split("\n"), _input("scene.toml").split("\n")
    assert hostile[1:] == harmless[1:]
    header = hostile[0]
    assert header.startswith("# lammps-susp ") and "\r" not in header
    assert '"""' not in header and not header.rstrip().endswith("&")
    header.encode("utf-8")  # no surrogates: the input file can be written


@pytest.mark.parametrize("source", HOSTILE_SOURCES[:5], ids=range(5))
def test_lammps_runs_none_of_a_hostile_scene_path(new_lammps, tmp_path, source, monkeypatch):
    monkeypatch.chdir(tmp_path)
    plan = prepare(scene_from_dict(modified("run.end_time", 0.01), source=source))
    lmp = new_lammps()
    lmp.command(f"variable out index {tmp_path}")
    lmp.commands_string(render_input(plan, include_run=False))
    assert lmp.get_natoms() == plan.geometry.n_particles
    assert lmp.extract_variable("pwned") is None and not (tmp_path / "PWNED").exists()
    assert lmp.has_id("fix", "wall_forces")  # the last command of the input ran


def test_a_scene_file_named_with_a_command_renders_safely(tmp_path):
    path = tmp_path / f"scene.toml\n{PAYLOAD}"
    path.write_text(
        "[scene]\nname = 't'\n[domain]\nlx = 0.004\nly = 0.004\nheight = 0.01\n"
        "resolution = 20\n[fluid]\ndensity = 1000.0\nviscosity = 0.1\n[walls]\n"
        "speed = 0.01\n[run]\nend_time = 0.01\n"
    )
    text = render_input(prepare(load_scene(path)))
    assert text.split("\n")[1:] == _input("x").split("\n")[1:]
    assert "\\nvariable pwned equal 1\\nshell touch PWNED" in text.split("\n")[0]


def test_comment_text_keeps_ordinary_text():
    for text in ("examples/couette-startup.toml", "/a b/c#d$e/f.toml", "caf\u00e9.toml"):
        assert comment_text(text) == text
    assert comment_text("a\nb") == '"a\\nb"' and comment_text('x"""') == '"x\\"\\"\\""'
    assert comment_text("x &") == '"x &"'


@pytest.mark.parametrize(
    "name",
    [
        "t\nshell touch PWNED",
        "../../etc",
        "a/b",
        "a b",
        "",
        "-rf",
        ".hidden",
        "x" * 101,
        "caf\u00e9",
        "a;b",
        "a$b",
        'a"b',
        "a#b",
        "a&",
        "\u202ertl",
    ],
)
def test_hostile_scene_names_are_refused(name):
    with pytest.raises(SceneError) as info:
        scene_from_dict(modified("scene.name", name), source="s.toml")
    text = str(info.value)
    assert text.startswith("s.toml: [scene] name = ") and "\n" not in text
    assert (
        "must be at most 100 letters, digits and -_. starting with a letter or digit" in text
        or "must be a non-empty string" in text
    )


def test_ordinary_scene_names_are_kept():
    for name in ("couette", "jeffery-c-quick", "t", "run_2.5", "A1"):
        assert scene_from_dict(modified("scene.name", name)).name == name


# ------------------------------------------------------------------------ end to end

SMALL = (
    "[scene]\nname = 'q'\n[domain]\nlx = 0.007\nly = 0.007\nheight = 0.01\nresolution = "
    "10\n[fluid]\ndensity = 1000.0\nviscosity = 0.1\n[walls]\nspeed = 0.01\n[run]\n"
    "end_time = 0.02\n"
)


def test_a_run_into_a_folder_of_unusual_characters_keeps_every_file_there(tmp_path):
    (tmp_path / "scene.toml").write_text(SMALL)
    parent = tmp_path / "runs"
    parent.mkdir()
    out = parent / "a&b=(c)[d]{e}~!@^+,;"
    proc = run_cli("run", tmp_path / "scene.toml", "-o", out, "--no-progress")
    assert proc.returncode == 0, proc.stderr
    assert [p.name for p in parent.iterdir()] == [out.name]
    names = {p.name for p in out.iterdir()}
    assert {"log.lammps", "particles.lammpstrj", "profile.csv", "summary.json"} <= names
    assert "Step" in (out / "log.lammps").read_text()


@pytest.mark.parametrize("folder", ["sp ace", "st*ar", "per%cent"])
def test_a_folder_lammps_cannot_name_is_refused_before_anything_is_written(tmp_path, folder):
    (tmp_path / "scene.toml").write_text(SMALL)
    parent = tmp_path / "runs"
    parent.mkdir()
    proc = run_cli("run", tmp_path / "scene.toml", "-o", parent / folder / "out", "--no-progress")
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("lammps-susp: error: output folder ")
    assert list(parent.iterdir()) == []


@pytest.mark.parametrize("folder", ["ha#sh", "dol$lar", "q'uote", 'dq"uote', "caf\u00e9"])
def test_a_run_into_a_folder_with_hash_dollar_quotes_or_non_ascii(tmp_path, folder):
    (tmp_path / "scene.toml").write_text(SMALL)
    parent = tmp_path / "runs"
    parent.mkdir()
    out = parent / folder
    proc = run_cli("run", tmp_path / "scene.toml", "-o", out, "--no-progress")
    assert proc.returncode == 0, proc.stderr
    assert [p.name for p in parent.iterdir()] == [folder]
    assert {"log.lammps", "restart.lammps", "summary.json"} - {p.name for p in out.iterdir()} <= {
        "restart.lammps"
    }
    assert "Step" in (out / "log.lammps").read_text()
