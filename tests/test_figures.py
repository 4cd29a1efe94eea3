"""Figures, movie and the VTK time series of a real run: files that matplotlib wrote in each
format at a journal column's size, velocity fields against the flow the run started with,
bodies' cross-sections against their exact shapes, and VTK files that ParaView (here:
meshio, which reads the same VTK XML) opens, with the run's particles in them."""

import copy
import math
import struct
import types
import xml.etree.ElementTree as ET

import meshio
import numpy as np
import pytest

from helpers import BASE, run_cli
from lammps_susp import analysis, figures, run, scene_from_dict, style
from lammps_susp.dump import Dump
from lammps_susp.errors import SuspError

U, H, RADIUS, A, B, PHI = 0.01, 0.01, 0.0012, 0.0015, 0.001, 0.3


@pytest.fixture(scope="module")
def suspension(tmp_path_factory):
    """A sphere and a spheroid in Couette flow started with the steady profile; plotted
    once in three formats with the movie (no VTK), once more as SVG with VTK on 2
    processes, v_x at two frames."""
    data = copy.deepcopy(BASE)
    data["domain"].update(lx=0.008, ly=0.008)
    data["fluid"]["initial_velocity"] = "couette"
    data["run"] = {"end_time": 0.01, "output_interval": 0.0025}
    data["bodies"] = [
        {"shape": "sphere", "radius": RADIUS, "center": [0.002, 0.004, 0.004]},
        {
            "shape": "spheroid",
            "a": A,
            "b": B,
            "center": [0.0055, 0.004, 0.006],
            "theta": math.pi / 2,
            "phi": PHI,
        },
    ]
    out = tmp_path_factory.mktemp("plot") / "out"
    run(scene_from_dict(data), out, progress=False)
    plain = run_cli("plot", out, "--format", "png,pdf,svg", "--movie")
    assert plain.returncode == 0, plain.stderr
    vtk_after_plain = (out / "particles.pvd").exists()
    again = run_cli(
        "plot", out, "--vtk", "--jobs", "2", "--times", "0,0.01", "--field", "vx", "--format", "svg"
    )
    assert again.returncode == 0, again.stderr
    return types.SimpleNamespace(out=out, plain=plain, again=again, vtk_after_plain=vtk_after_plain)


FIGURES = [
    "profile",
    "field_xz_body1",
    "field_xy",
    "bodies_height",
    "surface_point",
    "jeffery_rate_body2",
    "jeffery_angle_body2",
]


def png_size(path):
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    return struct.unpack(">II", data[16:24])


def svg_texts(path) -> list[str]:
    """The text of an SVG (matplotlib keeps text as text: svg.fonttype none), blanks and
    mathtext's glyph breaks removed."""
    root = ET.parse(path).getroot()
    assert root.tag.endswith("svg")
    return [
        "".join("".join(e.itertext()).split()).replace("\xa0", "")
        for e in root.iter()
        if e.tag.endswith("text")
    ]


@pytest.mark.parametrize("name", FIGURES)
def test_every_figure_in_every_format_one_column_wide(suspension, name):
    out = suspension.out
    width, height = png_size(out / f"{name}.png")
    assert width == int(style.COLUMN_WIDTH * style.DPI) and 0.3 * width < height < 2 * width
    assert (out / f"{name}.pdf").read_bytes()[:5] == b"%PDF-"
    texts = svg_texts(out / f"{name}.svg")
    assert any("[" in t and "]" in t for t in texts)  # a unit somewhere, labels as text


def test_a_figure_without_units_is_refused(tmp_path):
    with style.applied():
        fig, ax = style.figure()
        ax.plot([0, 1], [0, 1])
        ax.set_xlabel("t [s]")
        ax.set_ylabel("height")
        with pytest.raises(SuspError, match="'height'"):
            style.save(fig, tmp_path, "bad", ("png",))
    assert not (tmp_path / "bad.png").exists()
    assert style.parse_formats("png, PDF,svg") == ("png", "pdf", "svg")
    with pytest.raises(SuspError, match="jpg"):
        style.parse_formats("png,jpg")


def test_profile_names_its_reference_and_fields_their_units_and_time(suspension):
    texts = svg_texts(suspension.out / "profile.svg")
    assert "single-phasesteadyCouette(withoutthebodies)" in texts
    assert not any("start-up" in t for t in texts)  # the run started with the steady profile
    field = svg_texts(suspension.out / "field_xz_body1.svg")
    assert "|v|[mm/s]" in field  # the colour bar
    assert "t=0.01s,x-zplaneaty=4mm" in field
    assert {"x[mm]", "z[mm]"} <= set(field)
    assert not any(t.startswith("\u2212") for t in field)  # speeds: no negative ticks
    vx = svg_texts(suspension.out / "field_xz_body1_t0.svg")
    assert "v[mm/s]x" in vx  # v_x: mathtext writes the subscript last
    assert any(t.startswith("\u2212") for t in vx)  # a signed scale around 0
    assert "t=0s,x-zplaneaty=4mm" in vx


def test_vtk_only_when_asked_and_the_series_holds_every_output(suspension):
    out = suspension.out
    assert not suspension.vtk_after_plain
    pvd = ET.parse(out / "particles.pvd").getroot()
    sets = pvd.find("Collection").findall("DataSet")
    summary = analysis.summary(out)
    assert len(sets) == summary["n_outputs"] == 5
    times = [float(d.get("timestep")) for d in sets]
    np.testing.assert_allclose(times, np.arange(5) * 0.0025, atol=1e-12)
    u = analysis.particles(out)
    for k, d in enumerate(sets):
        mesh = meshio.read(out / d.get("file"))
        ts = u.trajectory[k]
        assert mesh.points.shape == (len(u.atoms), 3)
        # LAMMPS coordinates: z from the bottom wall's surface, walls below 0 and above H
        np.testing.assert_allclose(mesh.points, ts.positions, atol=1e-6)
        np.testing.assert_allclose(mesh.point_data["velocity"], ts.velocities, atol=1e-9)
        np.testing.assert_array_equal(mesh.point_data["id"].ravel(), u.atoms.ids)
        for name in ("density", "pressure", "type", "mol", "id"):
            assert name in mesh.point_data
    assert mesh.points[:, 2].min() < 0.0 < 0.01 < mesh.points[:, 2].max()


def test_times_pick_frames_and_a_time_outside_the_run_is_refused(suspension):
    out = suspension.out
    for t in ("0", "0.01"):
        for name in ("field_xz_body1", "field_xy"):
            assert any(x.startswith(f"t={t}s,") for x in svg_texts(out / f"{name}_t{t}.svg"))
    proc = run_cli("plot", out, "--times", "0.5")
    assert proc.returncode == 2 and "outside the run's particle frames" in proc.stderr
    proc = run_cli("plot", out, "--format", "png,jpg")
    assert proc.returncode == 2 and "not one of png, pdf, svg" in proc.stderr
    assert figures.select_frames(np.array([0.0, 0.1, 0.2]), [0.09, 0.2, 0.11]) == [1, 2]


def state_and_frame(out, k=0):
    s = analysis.summary(out)
    dump = Dump(out / "particles.lammpstrj")
    t = float(dump.steps[k] * s["dt"])
    return s, dump.frame(k), t, figures.body_states(s, analysis.bodies(out), t)


def test_field_at_the_start_is_the_couette_profile(suspension):
    """Frame 0 holds the steady profile v_x = U (2z/H - 1): the kernel interpolation gives
    it within 0.5 % of U away from the walls and the bodies (whose particles move rigidly)."""
    s, frame, t, states = state_and_frame(suspension.out)
    support = s["support"]
    for plane, offset in (("xz", 0.004), ("xy", 0.0075)):
        f = figures.slice_field(s, frame, t, plane, offset, states)
        aa, bb = np.meshgrid(f.a, f.b)
        z = bb if plane == "xz" else np.full_like(aa, offset)
        y = np.full_like(aa, offset) if plane == "xz" else bb
        far = (z > support) & (z < H - support)
        for b in states:
            far &= (
                np.sqrt(
                    (aa - b["centre"][0]) ** 2
                    + (y - b["centre"][1]) ** 2
                    + (z - b["centre"][2]) ** 2
                )
                > max(b["half_axes"]) + support
            )
        assert far.sum() > 100
        np.testing.assert_allclose(f.vx[far], U * (2 * z[far] / H - 1), atol=0.005 * U)
        np.testing.assert_allclose(f.v[far], 0.0, atol=0.005 * U)  # vz or vy
        assert not np.ma.getmaskarray(f.vx).any()  # a particle near every grid point


def test_body_sections_are_the_exact_shapes(suspension):
    s, frame, t, states = state_and_frame(suspension.out)
    f = figures.slice_field(s, frame, t, "xz", 0.004, states)
    by_body = {sec.body: sec for sec in f.sections}
    assert set(by_body) == {1, 2}
    assert by_body[1].area == pytest.approx(math.pi * RADIUS**2, rel=1e-3)
    # the spheroid's plane holds its axis (theta = pi/2): an ellipse of half-axes a and b
    # whose long axis points along (sin phi, cos phi) in (x, z)
    spheroid = by_body[2]
    assert spheroid.area == pytest.approx(math.pi * A * B, rel=1e-3)
    r = spheroid.polygon - np.array([0.0055, 0.006])
    tip = r[np.argmax(np.hypot(r[:, 0], r[:, 1]))]
    assert np.hypot(*tip) == pytest.approx(A, rel=1e-3)
    assert abs(abs(tip @ np.array([math.sin(PHI), math.cos(PHI)])) - A) < 1e-3 * A
    # grid points inside a section are masked for the streamlines
    assert f.inside.sum() * (s["spacing"] / 2) ** 2 == pytest.approx(
        math.pi * (RADIUS**2 + A * B), rel=0.1
    )
    xy = figures.slice_field(s, frame, t, "xy", 0.004, states)
    assert [sec.body for sec in xy.sections] == [1]
    assert xy.sections[0].area == pytest.approx(math.pi * RADIUS**2, rel=1e-3)


def test_a_body_across_the_periodic_boundary_is_drawn_on_both_sides():
    s = {"box": [[0.0, 0.008], [0.0, 0.008], [-0.002, 0.012]], "spacing": 5e-4}
    state = {
        "index": 1,
        "shape": "sphere",
        "half_axes": np.full(3, 0.001),
        "centre": np.array([0.0002, 0.004, 0.005]),
        "rotation": np.eye(3),
    }
    grid = np.array([[0.0079, 0.004, 0.005], [0.0040, 0.004, 0.005]])
    sections, inside = figures.sections_and_mask(s, [state], "xz", 0.004, grid, None)
    centres = sorted(round(sec.centre[0], 6) for sec in sections)
    assert centres == [0.0002, 0.0082]
    assert inside.tolist() == [True, False]
    assert figures.ellipsoid_section(state, "xz", 0.0055) is None  # the plane misses it


def test_movie_has_a_frame_per_particle_frame(suspension, tmp_path):
    out = suspension.out
    n = len(Dump(out / "particles.lammpstrj"))
    _, suffix = figures.movie_writer()
    data = (out / f"field.{suffix}").read_bytes()
    if suffix == "gif":
        from PIL import Image

        assert data[:6] == b"GIF89a"
        assert Image.open(out / "field.gif").n_frames == n
    else:
        assert data[4:8] == b"ftyp"
    gif = figures.write_movie(out, quantity="vx", fmt="gif", streamlines=False)
    from PIL import Image

    assert gif.name == "field.gif" and Image.open(gif).n_frames == n


def test_plot_shows_progress(suspension, capsys):
    figures.plot_fields(suspension.out, ("png",), progress=True)
    assert "fields: 100%" in capsys.readouterr().err


def test_plot_refuses_a_folder_without_a_run(tmp_path):
    proc = run_cli("plot", tmp_path)
    assert proc.returncode == 2 and "not the output folder of a run" in proc.stderr
