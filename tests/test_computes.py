"""compute sph/adami/atom and compute force/sum against what they replace in a KOKKOS run's
input (fix pair, compute reduce), on the CPU styles of the wheel's LAMMPS."""

import numpy as np
import pytest
from lammps import LMP_STYLE_ATOM, LMP_STYLE_GLOBAL, LMP_TYPE_ARRAY, LMP_TYPE_VECTOR

import sph_cases


@pytest.fixture(scope="module")
def config():
    return sph_cases.channel_config()


def _setup(new_lammps, config):
    lmp = new_lammps()
    sph_cases.setup_lammps(lmp, config)
    lmp.commands_string(f"""
compute fields all sph/adami/atom number_density pressure density solid_fraction
compute near_wall all sph/adami/atom pressure
group low type {sph_cases.SOLID}
compute fsum low force/sum
compute fx low reduce sum fx fy fz
thermo_style custom step c_fsum[1] c_fx[1]
run 0 post no
""")
    return lmp


def test_fields_equal_fix_pair(new_lammps, config):
    lmp = _setup(new_lammps, config)
    nlocal = lmp.extract_global("nlocal")
    ours = lmp.numpy.extract_compute("fields", LMP_STYLE_ATOM, LMP_TYPE_ARRAY)[:nlocal]
    pair = lmp.numpy.extract_fix("fields", LMP_STYLE_ATOM, LMP_TYPE_ARRAY)[:nlocal]
    np.testing.assert_array_equal(ours[:, 0], pair[:, 0])  # number density
    np.testing.assert_array_equal(ours[:, 1], pair[:, 1])  # pressure
    np.testing.assert_array_equal(ours[:, 3], pair[:, 2])  # solid fraction
    mass = sph_cases.mass()
    np.testing.assert_allclose(ours[:, 2], mass * pair[:, 0], rtol=1e-15)
    assert ours[:, 3].max() == pytest.approx(1.0) and np.all(ours[:, 0] > 0.0)


def test_force_sum_equals_compute_reduce(new_lammps, config):
    lmp = _setup(new_lammps, config)
    ours = lmp.numpy.extract_compute("fsum", LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR)
    reduce = lmp.numpy.extract_compute("fx", LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR)
    assert np.abs(reduce).max() > 0.0
    np.testing.assert_array_equal(ours, reduce)


@pytest.mark.parametrize(
    "command,message",
    [
        ("compute c all sph/adami/atom", "needs at least one field"),
        ("compute c all sph/adami/atom velocity", "unknown field 'velocity'"),
        ("compute c all force/sum x", "takes no arguments"),
    ],
)
def test_bad_arguments(new_lammps, command, message):
    lmp = new_lammps()
    lmp.commands_string("units si\nregion box block 0 1 0 1 0 1\ncreate_box 1 box\n")
    with pytest.raises(Exception, match=message):
        lmp.command(command)
