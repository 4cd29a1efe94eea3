"""Figures and the VTK time series: files that matplotlib wrote and that ParaView (here:
meshio, which reads the same VTK XML) opens, with the run's particles in them."""

import copy
import xml.etree.ElementTree as ET

import meshio
import numpy as np
import pytest

from conftest import run_cli
from lammps_susp import analysis, run, scene_from_dict
from test_scene import BASE


@pytest.fixture(scope="module")
def suspension(tmp_path_factory):
    data = copy.deepcopy(BASE)
    data["domain"].update(lx=0.008, ly=0.008)
    data["fluid"]["initial_velocity"] = "couette"
    data["run"] = {"end_time": 0.01, "output_interval": 0.0025}
    data["bodies"] = [
        {"shape": "sphere", "radius": 0.0012, "center": [0.002, 0.004, 0.004]},
        {"shape": "spheroid", "a": 0.0015, "b": 0.001, "center": [0.0055, 0.004, 0.006],
         "theta": 1.5707963267948966, "phi": 0.3},
    ]
    out = tmp_path_factory.mktemp("plot") / "out"
    run(scene_from_dict(data), out, progress=False)
    proc = run_cli("plot", out)
    assert proc.returncode == 0, proc.stderr
    return out


@pytest.mark.parametrize("name", ["profile.png", "streamlines.png", "bodies_height.png",
                                  "surface_point.png", "jeffery_rate_body2.png",
                                  "jeffery_angle_body2.png"])
def test_png_figures(suspension, name):
    data = (suspension / name).read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000


def test_vtk_series_holds_every_output(suspension):
    pvd = ET.parse(suspension / "particles.pvd").getroot()
    sets = pvd.find("Collection").findall("DataSet")
    summary = analysis.summary(suspension)
    assert len(sets) == summary["n_outputs"] == 5
    times = [float(d.get("timestep")) for d in sets]
    np.testing.assert_allclose(times, np.arange(5) * 0.0025, atol=1e-12)
    u = analysis.particles(suspension)
    for k, d in enumerate(sets):
        mesh = meshio.read(suspension / d.get("file"))
        ts = u.trajectory[k]
        assert mesh.points.shape == (len(u.atoms), 3)
        # LAMMPS coordinates: z from the bottom wall's surface, walls below 0 and above H
        np.testing.assert_allclose(mesh.points, ts.positions, atol=1e-6)
        np.testing.assert_allclose(mesh.point_data["velocity"], ts.velocities, atol=1e-9)
        for name in ("density", "pressure", "type", "mol", "id"):
            assert name in mesh.point_data
    assert mesh.points[:, 2].min() < 0.0 < 0.01 < mesh.points[:, 2].max()


def test_velocity_slice_is_the_flow(suspension):
    from lammps_susp.figures import velocity_slice

    x, z, vx, vz, solid, _ = velocity_slice(suspension)
    # near the walls the fluid moves with them (+-0.01 m/s), the bodies cut the slice
    assert vx[-1].mean() == pytest.approx(0.0095, rel=0.05)
    assert vx[0].mean() == pytest.approx(-0.0095, rel=0.05)
    assert len(solid) > 10


def test_plot_refuses_a_folder_without_a_run(tmp_path):
    proc = run_cli("plot", tmp_path)
    assert proc.returncode == 2 and "not the output folder of a run" in proc.stderr
