"""Pair style repulsion/exp: two particles against the formula (paper eq. 9, pair by pair).

F(s) = F0 tau exp(-tau s)/(1 - exp(-tau s)), s = r - d0, clamped at s_min = 0.01/tau;
E(s) = -F0 ln(1 - exp(-tau s)) shifted to zero at rc; no force inside one body.
"""

import math

import numpy as np
import pytest

F0, TAU, D0, RC = 2.0e-7, 4000.0, 5.0e-4, 1.75e-3
SMIN = 0.01 / TAU


def force(s):
    sc = max(s, SMIN)
    return F0 * TAU * math.exp(-TAU * sc) / (1.0 - math.exp(-TAU * sc))


def energy(s):
    raw = lambda u: -F0 * math.log(1.0 - math.exp(-TAU * u))  # noqa: E731
    if s < SMIN:
        return raw(SMIN) - raw(RC - D0) + force(SMIN) * (SMIN - s)
    return raw(s) - raw(RC - D0)


def two_particles(new_lammps, r, mol_a=1, mol_b=2, newton="on"):
    lmp = new_lammps()
    lmp.commands_string(f"""
units si
atom_style bond
atom_modify map array
newton {newton}
boundary f f f
region box block -0.01 0.01 -0.01 0.01 -0.01 0.01
create_box 1 box
mass 1 1e-6
create_atoms 1 single 0.0 0.0 0.0
create_atoms 1 single {r / math.sqrt(3)!r} {r / math.sqrt(3)!r} {r / math.sqrt(3)!r}
set atom 1 mol {mol_a}
set atom 2 mol {mol_b}
pair_style repulsion/exp
pair_coeff 1 1 {F0} {TAU} {D0} {RC}
thermo_style custom step pe
thermo_modify norm no
run 0 post no
run 2 post no
""")
    f = lmp.numpy.extract_atom("f")[:2].copy()
    return f, lmp.get_thermo("pe")


@pytest.mark.parametrize("s", [2e-5, 1e-4, 2.5e-4, 5e-4, 1.0e-3])
@pytest.mark.parametrize("newton", ["on", "off"])
def test_force_and_energy_against_the_formula(new_lammps, s, newton):
    r = D0 + s
    f, pe = two_particles(new_lammps, r, newton=newton)
    e = np.ones(3) / math.sqrt(3)
    expected = force(s)
    # repulsive: atom 2 (at +e) is pushed along +e, atom 1 along -e
    np.testing.assert_allclose(f[1], expected * e, rtol=1e-10)
    np.testing.assert_allclose(f[0], -expected * e, rtol=1e-10)
    assert pe == pytest.approx(energy(s), rel=1e-10)


def test_force_is_clamped_below_s_min(new_lammps):
    f, pe = two_particles(new_lammps, D0 + 0.1 * SMIN)
    assert np.linalg.norm(f[1]) == pytest.approx(force(SMIN), rel=1e-10)
    assert pe == pytest.approx(energy(0.1 * SMIN), rel=1e-10)
    f, _ = two_particles(new_lammps, 0.5 * D0)  # overlapping: still finite
    assert np.all(np.isfinite(f)) and np.linalg.norm(f[1]) == pytest.approx(force(SMIN), rel=1e-10)


def test_zero_within_one_body_and_beyond_the_cutoff(new_lammps):
    f, pe = two_particles(new_lammps, D0 + 1e-4, mol_a=3, mol_b=3)
    assert np.all(f == 0.0) and pe == 0.0
    f, pe = two_particles(new_lammps, RC * 1.0001)
    assert np.all(f == 0.0) and pe == 0.0
    f, pe = two_particles(new_lammps, RC * 0.9999)
    assert np.linalg.norm(f[1]) > 0.0 and abs(pe) < 1e-3 * F0


@pytest.mark.parametrize(
    "coeff,message",
    [
        ("1 1 -1 4000 5e-4 1.75e-3", "F0 must be positive, got -1"),
        ("1 1 2e-7 0 5e-4 1.75e-3", "tau must be positive, got 0"),
        ("1 1 2e-7 4000 5e-4 4e-4", "rc = 0.0004 must exceed d0 + s_min"),
        ("1 1 2e-7 4000 5e-4", "pair_coeff needs I J F0 tau d0 rc"),
        ("1 1 2e-7 x 5e-4 1e-3", "tau must be a finite number, got 'x'"),
    ],
)
def test_bad_coefficients_name_the_style(new_lammps, coeff, message):
    lmp = new_lammps()
    lmp.commands_string(
        "units si\natom_style bond\nregion box block 0 1 0 1 0 1\n"
        "create_box 1 box\npair_style repulsion/exp\n"
    )
    with pytest.raises(Exception) as info:
        lmp.command(f"pair_coeff {coeff}")
    assert "Pair style repulsion/exp" in str(info.value) and message in str(info.value)


def test_needs_molecule_ids(new_lammps):
    lmp = new_lammps()
    with pytest.raises(Exception, match="needs molecule IDs"):
        lmp.commands_string(
            "units si\natom_style atomic\nregion box block 0 1 0 1 0 1\n"
            "create_box 1 box\nmass 1 1\ncreate_atoms 1 single 0.5 0.5 0.5\n"
            f"pair_style repulsion/exp\npair_coeff 1 1 {F0} {TAU} {D0} {RC}\nrun 0"
        )


def many_particles(new_lammps, threads, newton):
    """400 particles of 40 bodies at random in a periodic box, most within the cut-off of
    particles of other bodies; forces (by atom ID) and energy after three computes at the
    same positions (run 0, then 2 steps without an integrator: the threads' private force
    copies must be zero again after each step)."""
    rng = np.random.default_rng(3)
    n = 400
    x = rng.uniform(0.0, 0.01, size=(n, 3))
    lmp = new_lammps()
    if threads:
        lmp.command(f"package omp {threads}")
    lmp.commands_string(f"""
units si
atom_style bond
atom_modify map array
newton {newton}
boundary p p p
region box block 0 0.01 0 0.01 0 0.01
create_box 1 box
mass 1 1e-6
""")
    lmp.create_atoms(n, list(range(1, n + 1)), [1] * n, x.ravel().tolist())
    lmp.commands_list([f"set atom {k + 1} mol {k % 40 + 1}" for k in range(n)])
    lmp.commands_string(f"""
pair_style repulsion/exp{"/omp" if threads else ""}
pair_coeff 1 1 {F0} {TAU} {D0} {RC}
thermo_style custom step pe
thermo_modify norm no
run 0 post no
run 2 post no
""")
    nlocal = lmp.extract_global("nlocal")
    order = np.argsort(lmp.numpy.extract_atom("id")[:nlocal])
    return lmp.numpy.extract_atom("f")[:nlocal][order].copy(), lmp.get_thermo("pe")


@pytest.mark.parametrize("newton", ["on", "off"])
def test_openmp_threads_give_the_plain_style_to_round_off(new_lammps, newton):
    f1, e1 = many_particles(new_lammps, 0, newton)
    f2, e2 = many_particles(new_lammps, 2, newton)
    assert np.abs(f1).max() > 0.0 and e1 > 0.0
    assert np.abs(f2 - f1).max() < 1e-12 * np.abs(f1).max()
    assert e2 == pytest.approx(e1, rel=1e-12)
