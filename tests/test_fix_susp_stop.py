"""fix susp/stop on the wheel's LAMMPS: a run ends at the next multiple of N steps once the
descriptor is readable, and not before; its arguments are checked."""

import os

import pytest
from lammps import LMP_STYLE_GLOBAL, LMP_TYPE_SCALAR

ATOMS = """
units si
atom_style atomic
region box block 0 1 0 1 0 1
create_box 1 box
create_atoms 1 single 0.5 0.5 0.5
mass 1 1.0
velocity all set 0.01 0 0
pair_style zero 0.1
pair_coeff * *
fix integrate all nve
timestep 0.01
"""


@pytest.fixture
def pipe():
    r, w = os.pipe()
    yield r, w
    os.close(r)
    os.close(w)


def _stopped(lmp) -> float:
    return lmp.extract_fix("stop", LMP_STYLE_GLOBAL, LMP_TYPE_SCALAR)


def test_a_readable_descriptor_ends_the_run_at_the_next_check(new_lammps, pipe):
    r, w = pipe
    lmp = new_lammps()
    lmp.commands_string(ATOMS + f"fix stop all susp/stop {r} 10\nrun 35\n")
    assert lmp.extract_global("ntimestep") == 35 and _stopped(lmp) == -1
    os.write(w, b"s")
    lmp.command("run 100")
    assert lmp.extract_global("ntimestep") == 40 and _stopped(lmp) == 40
    x = lmp.numpy.extract_atom("x")[0]
    assert x[0] == pytest.approx(0.5 + 0.01 * 0.01 * 40)  # the steps it ran were whole
    lmp.command("run 100")  # LAMMPS's timeout stays set: a later run ends at once
    assert lmp.extract_global("ntimestep") == 40 and _stopped(lmp) == 40


def test_no_descriptor_never_stops(new_lammps):
    lmp = new_lammps()
    lmp.commands_string(ATOMS + "fix stop all susp/stop -1 1\nrun 25\n")
    assert lmp.extract_global("ntimestep") == 25 and _stopped(lmp) == -1


@pytest.mark.parametrize(
    "args,message",
    [
        ("", "takes two arguments"),
        ("3", "takes two arguments"),
        ("x 10", "fd must be -1 (none) or a file descriptor >= 0, got 'x'"),
        ("-2 10", "got '-2'"),
        ("3 0", "every must be a whole number of steps >= 1, got '0'"),
        ("3 1.5", "got '1.5'"),
    ],
)
def test_bad_arguments_are_named(new_lammps, args, message):
    lmp = new_lammps()
    lmp.commands_string(ATOMS)
    with pytest.raises(Exception, match="susp/stop") as err:
        lmp.command(f"fix stop all susp/stop {args}")
    assert message in str(err.value)
