"""The study scripts under studies/ against the input lammps-susp renders today: a change of
the rendered input that they edit must fail here, not in a long study."""

import importlib.util
import sys

import numpy as np

from helpers import ROOT


def _study(name: str):
    path = ROOT / "studies" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.path.insert(0, str(path.parent))
    try:
        spec.loader.exec_module(module)
    finally:
        sys.path.remove(str(path.parent))
    return module


def test_transport_deviation_reads_the_transport_force_of_a_short_run(capsys):
    """Two frames after the start (0.04 s of the oblate accuracy scene): the transport force
    is in the dump, so v~ - v is finite, positive and far below gamma_dot b; the disc's axis
    is still along the gradient (phi = 0 or pi) and the extra stress's torque finite."""
    study = _study("transport_deviation")
    assert study.main(["--end-time", "0.04", "--frame-interval", "0.02"]) == 0
    rows = [
        line.split()
        for line in capsys.readouterr().out.splitlines()
        if line and not line.startswith(("#", "time_s"))
    ]
    values = np.array(rows, dtype=float)
    assert values.shape == (2, 8)
    assert np.allclose(values[:, 0], [0.02, 0.04], rtol=0.01)
    assert np.all(values[:, 1:6] > 0.0) and np.all(np.isfinite(values))
    assert np.all(values[:, 3] < 0.05)  # v~ - v near the body over gamma_dot b, early on
    assert np.allclose(np.cos(2 * values[:, 7]), 1.0, atol=1e-3)
    assert np.all(np.abs(values[:, 6]) < 1e-11)  # N m: early, far below its ~1e-9 N m
