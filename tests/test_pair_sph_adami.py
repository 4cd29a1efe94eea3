"""Pair style sph/adami: forces against the model's formulas, against a stored reference, between
newton settings and MPI rank counts; and its error messages.

Configuration (tests/sph_cases.py): a periodic channel of 1024 jittered particles, 8 x 8
lattice sites across, walls of 4 layers, a solid cluster inside the fluid, two fluid types of
different viscosity, random velocities and a body force with components along all axes.
"""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

import sph_cases
from helpers import mpirun_command

HERE = Path(__file__).resolve().parent


def _compute(new_lammps, config, newton="on", threads=0, simd=True):
    lmp = new_lammps()
    sph_cases.setup_lammps(lmp, config, newton, threads, simd)
    return sph_cases.lammps_fields(lmp)


def _cpu_has_avx2():
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return False
    flags = next(
        (line.split(":", 1)[1].split() for line in text.splitlines() if line.startswith("flags")),
        [],
    )
    return "avx2" in flags and "fma" in flags


def _rel(a, b):
    return np.abs(a - b).max() / np.abs(b).max()


@pytest.fixture(scope="module")
def config():
    return sph_cases.channel_config()


@pytest.fixture(scope="module")
def reference(config):
    return sph_cases.reference_fields(config)


def test_forces_match_the_formulas_computed_in_python(new_lammps, config, reference):
    fields = _compute(new_lammps, config)
    # the NumPy evaluation sums in another order: agreement to round-off
    assert _rel(fields["n"], reference["n"]) < 1e-12
    assert _rel(fields["p"], reference["p"]) < 1e-12
    assert _rel(fields["f"], reference["f"]) < 1e-10
    assert _rel(fields["solid_fraction"], reference["solid_fraction"]) < 1e-12


@pytest.mark.parametrize("rigid", [False, True], ids=["walls", "rigid-body"])
def test_central_viscous_form_matches_its_formula_and_conserves_angular_momentum(new_lammps, rigid):
    """viscous central: the forces as the NumPy evaluation gives them (on the scalar loops,
    which that keyword uses), and, in a box without periodic axes, no total torque: every
    pair force lies along e_ij. The Morris form's total torque on the same atoms is of the
    order of its forces times a lattice spacing, so the check can fail."""
    config = sph_cases.channel_config(omega=(0.0, 3.0, 1.0) if rigid else None)
    config["periodic"] = (False, False, False)
    reference = sph_cases.reference_fields(config, viscous="central")

    def forces(viscous):
        lmp = new_lammps()
        sph_cases.setup_lammps(lmp, config, viscous=viscous)
        return sph_cases.lammps_fields(lmp)["f"]

    central, morris = forces("central"), forces("morris")
    assert _rel(central, reference["f"]) < 1e-10
    arm = config["x"] - config["x"].mean(axis=0)
    scale = np.abs(arm).max() * np.abs(central).max()
    assert np.abs(np.cross(arm, central).sum(axis=0)).max() < 1e-10 * scale
    assert np.abs(np.cross(arm, morris).sum(axis=0)).max() > 1e-4 * scale


@pytest.mark.parametrize("rigid", [False, True], ids=["walls", "rigid-body"])
def test_mixed_viscous_form_is_the_blend_of_morris_and_central(new_lammps, rigid):
    """viscous mixed 0.3: the forces as the NumPy evaluation of 0.7 times the Morris term (and
    its couple inside a body) plus 0.3 times the central form gives them, and, the force being
    linear in beta at a fixed state, 0.7 times the Morris run's forces plus 0.3 times the
    central run's. The pressure's share is the same in all three: the blend's forces differ
    from both ends', so neither end passes for it."""
    config = sph_cases.channel_config(omega=(0.0, 3.0, 1.0) if rigid else None)
    reference = sph_cases.reference_fields(config, viscous="mixed 0.3")

    def forces(viscous):
        lmp = new_lammps()
        sph_cases.setup_lammps(lmp, config, viscous=viscous)
        return sph_cases.lammps_fields(lmp)["f"]

    mixed, morris, central = forces("mixed 0.3"), forces("morris"), forces("central")
    assert _rel(mixed, reference["f"]) < 1e-10
    assert _rel(mixed, 0.7 * morris + 0.3 * central) < 1e-10
    assert min(_rel(mixed, morris), _rel(mixed, central)) > 1e-4


def test_solid_fraction_marks_the_inside_of_solids(new_lammps, config):
    """1 deep inside a wall, about 1/2 at a wall's surface, below 1/2 in the fluid."""
    fields = _compute(new_lammps, config)
    z = config["x"][:, 2]
    fluid = config["type"] != sph_cases.SOLID
    assert np.allclose(fields["solid_fraction"][z < -0.003], 1.0)
    assert 0.0 < fields["solid_fraction"][fluid].max() < 0.5


def test_a_few_forces_by_hand(new_lammps, config, reference):
    """Single atoms in detail: a bulk fluid atom, one next to the wall, a wall atom."""
    fields = _compute(new_lammps, config)
    types, z = config["type"], config["x"][:, 2]
    fluid = np.flatnonzero(types == sph_cases.FLUID)
    near_wall = fluid[np.argmin(z[fluid])]
    bulk = fluid[np.argmin(np.abs(z[fluid] - 0.002))]
    wall = np.flatnonzero((types == sph_cases.SOLID) & (np.abs(z + 0.0005) < 1e-9))[0]
    for i in (bulk, near_wall, wall):
        assert np.linalg.norm(reference["f"][i]) > 0.0
        np.testing.assert_allclose(
            fields["f"][i], reference["f"][i], rtol=1e-9, atol=1e-12 * np.abs(reference["f"]).max()
        )


def test_solid_atoms_feel_the_reaction_of_the_fluid(new_lammps, config):
    """Newton's third law on fluid-solid pairs: the pair forces of all atoms sum to zero."""
    fields = _compute(new_lammps, config)
    total = fields["f"].sum(axis=0)
    assert np.abs(total).max() < 1e-12 * np.abs(fields["f"]).sum()
    solid = config["type"] == sph_cases.SOLID
    assert np.abs(fields["f"][solid]).max() > 0.0


def test_body_force_term_of_the_adami_pressure_is_used(config, reference):
    """The reference depends on g through p*; the comparison above would notice its absence."""
    saved = sph_cases.PARAMS["gravity"]
    try:
        sph_cases.PARAMS["gravity"] = (0.0, 0.0, 0.0)
        without = sph_cases.reference_fields(config)
    finally:
        sph_cases.PARAMS["gravity"] = saved
    solid = config["type"] == sph_cases.SOLID
    assert np.abs(without["p"][solid] - reference["p"][solid]).max() > 1e-3


def test_newton_pair_on_and_off_agree(new_lammps, config):
    on = _compute(new_lammps, config, "on")
    off = _compute(new_lammps, config, "off")
    for key in ("f", "n", "p"):
        assert _rel(off[key], on[key]) < 1e-10


@pytest.mark.parametrize("newton", ["on", "off"])
@pytest.mark.parametrize("rigid", [False, True], ids=["walls", "rigid-body"])
def test_openmp_threads_give_the_plain_style_to_round_off(new_lammps, newton, rigid):
    """sph/adami/omp on 2 threads against sph/adami: only the order of the sums differs.
    Three computes at the same positions (run 0, then 2 steps without an integrator): the
    threads' private copies must be zero again after each step's reduction."""
    config = sph_cases.channel_config(omega=(30.0, -20.0, 50.0) if rigid else None)
    fields = []
    for threads in (0, 2):
        lmp = new_lammps()
        sph_cases.setup_lammps(lmp, config, newton, threads)
        lmp.command("run 2 post no")
        fields.append(sph_cases.lammps_fields(lmp))
    plain, threaded = fields
    for key in ("f", "n", "p", "solid_fraction"):
        assert _rel(threaded[key], plain[key]) < 1e-12, key


def _pair_virial(new_lammps, config, newton, threads, per_atom):
    """The pair virial W_ab (xx, yy, zz, xy, xz, yz) of one force compute: from the global
    pressure (newton on: sum_i f_i x_i over owned and ghost atoms, on the style's threads), or
    with per_atom from compute stress/atom summed over the atoms (LAMMPS tallies each pair,
    one thread)."""
    from lammps import LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR

    lmp = new_lammps()
    sph_cases.setup_lammps(lmp, config, newton, threads)
    if per_atom:
        lmp.command("compute sa all stress/atom NULL pair")
        lmp.command("compute w all reduce sum c_sa[1] c_sa[2] c_sa[3] c_sa[4] c_sa[5] c_sa[6]")
        scale = -1.0  # stress/atom is minus the virial
    else:
        lmp.command("compute w all pressure NULL pair")
        lo, hi = lmp.extract_box()[:2]
        scale = float(np.prod(np.subtract(hi, lo)))  # pressure = W / V (si: nktv2p 1)
    lmp.command("thermo_style custom step " + " ".join(f"c_w[{k}]" for k in range(1, 7)))
    lmp.command("run 0 post no")
    return scale * np.array(lmp.numpy.extract_compute("w", LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR))


@pytest.mark.parametrize("newton", ["on", "off"])
@pytest.mark.parametrize("threads", [0, 2])
def test_global_virial_equals_the_sum_of_the_pairs(new_lammps, config, newton, threads):
    """The style's global virial (with newton on: f.r over owned and ghost atoms, summed by
    the threads, ghosts on thread 0) against LAMMPS's pair-by-pair tally of per-atom virials,
    to round-off (1e-12 of the largest component; the channel is periodic in x and y, so
    ghosts carry part of it)."""
    global_ = _pair_virial(new_lammps, config, newton, threads, per_atom=False)
    tallied = _pair_virial(new_lammps, config, newton, threads, per_atom=True)
    assert np.abs(tallied).max() > 0.0
    assert _rel(global_, tallied) < 1e-12


@pytest.mark.parametrize("newton", ["on", "off"])
@pytest.mark.parametrize("threads", [0, 2])
def test_solid_fraction_on_the_steps_of_fix_pair_only_changes_nothing(
    new_lammps, config, newton, threads
):
    """With fix pair's trigger (solid_fraction 1, as lammps-susp's input has it) the fluid
    atoms' solid fraction is computed on the fix's steps only (every 3rd here; the Adami sums
    then travel between ranks and periodic images without it): after 4 steps the fix holds the
    solid fraction of step 3 and the atoms feel the forces of step 4, both as with
    solid_fraction 0 (computed every step) to round-off."""
    fields = []
    for trigger in (0, 1):
        lmp = new_lammps()
        sph_cases.setup_lammps(
            lmp, config, newton, threads, fraction_trigger=trigger, fields_every=3
        )
        lmp.command("run 4 post no")
        fields.append(sph_cases.lammps_fields(lmp))
    every_step, on_demand = fields
    for key in ("f", "n", "p", "solid_fraction"):
        assert _rel(on_demand[key], every_step[key]) < 1e-14, key
    assert on_demand["solid_fraction"].max() > 0.9  # the walls' inside: values, not zeros


@pytest.mark.parametrize("newton", ["on", "off"])
@pytest.mark.parametrize(
    "mu2",
    [sph_cases.PARAMS["mu2"], sph_cases.PARAMS["mu"]],
    ids=["two-viscosities", "one-viscosity"],
)
def test_simd_loops_give_the_scalar_loops_and_the_formulas(new_lammps, newton, mu2):
    """simd yes (AVX2 rows of fluid atoms, where the CPU has AVX2) against simd no, and both
    against the NumPy model; one viscosity takes the force loop's uniform-mu path."""
    config = sph_cases.channel_config(mu2=mu2)
    reference = sph_cases.reference_fields(config)
    lmp = new_lammps()
    sph_cases.setup_lammps(lmp, config, newton)
    assert lmp.extract_pair("simd") == (1.0 if _cpu_has_avx2() else 0.0)
    vector = sph_cases.lammps_fields(lmp)
    scalar = _compute(new_lammps, config, newton, simd=False)
    for key in ("f", "n", "p", "solid_fraction"):
        assert _rel(vector[key], scalar[key]) < 1e-12, key
    assert _rel(vector["f"], reference["f"]) < 1e-10
    assert _rel(vector["n"], reference["n"]) < 1e-12


def test_regression_against_stored_reference(new_lammps):
    doc = yaml.safe_load((HERE / "regression" / "sph_adami.yaml").read_text())
    assert doc["pair_style"] == sph_cases.pair_style_command(), "parameters changed"
    config = {
        "x": np.array(doc["x"]),
        "v": np.array(doc["v"]),
        "type": np.array(doc["type"]),
        "box": np.array(doc["box"]),
        "periodic": tuple(doc["periodic"]),
    }
    fields = _compute(new_lammps, config)
    eps = doc["epsilon"]
    assert _rel(fields["n"], np.array(doc["number_density"])) < eps
    assert _rel(fields["p"], np.array(doc["pressure"])) < eps
    assert _rel(fields["f"], np.array(doc["force"])) < eps


CASES = yaml.safe_load((HERE / "regression" / "cases.yaml").read_text())


@pytest.mark.parametrize("case", sorted(CASES["cases"]))
def test_regression_of_rigid_omp_newton_off_and_contact_cases(new_lammps, case):
    """tests/regression/cases.yaml (generate_cases.py): rigid yes with newton on and off, the
    /omp variants on 2 threads, two bodies in contact through repulsion/exp (forces,
    densities, pressures, and for the contact the pair virial and energy)."""
    ref = CASES["cases"][case]
    stored = CASES["configs"][ref["config"]]
    omega = stored["omega"]
    config = {
        "x": np.array(stored["x"]),
        "v": np.array(stored["v"]),
        "type": np.array(stored["type"]),
        "mol": np.array(stored["mol"]),
        "box": np.array(stored["box"]),
        "periodic": tuple(stored["periodic"]),
        "omega": tuple(omega) if isinstance(omega, list) else omega,
    }
    lmp = new_lammps()
    if ref["config"] == "two_bodies":
        sph_cases.setup_two_bodies(lmp, config, ref["newton"], ref["threads"])
    else:
        sph_cases.setup_lammps(lmp, config, ref["newton"], ref["threads"])
    fields = sph_cases.lammps_fields(lmp)
    eps = CASES["epsilon"]
    assert _rel(fields["n"], np.array(ref["number_density"])) < eps
    assert _rel(fields["p"], np.array(ref["pressure"])) < eps
    assert _rel(fields["f"], np.array(ref["force"])) < eps
    if "energy" in ref:
        from lammps import LMP_STYLE_GLOBAL, LMP_TYPE_SCALAR, LMP_TYPE_VECTOR

        virial = lmp.numpy.extract_compute("virial", LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR)
        energy = lmp.extract_compute("pe", LMP_STYLE_GLOBAL, LMP_TYPE_SCALAR)
        assert _rel(np.array(virial), np.array(ref["virial"])) < eps
        assert abs(energy - ref["energy"][0]) <= eps * abs(ref["energy"][0])
        assert ref["energy"][0] > 0.0  # the bodies touch: the contact case has a repulsion


@pytest.mark.mpi
@pytest.mark.parametrize("transport", [False, True], ids=["plain", "transport"])
@pytest.mark.parametrize("newton", ["on", "off"])
def test_one_and_two_mpi_ranks_agree(tmp_path, newton, transport):
    """Forces at the start and after 20 steps of motion (atoms cross the rank boundary); with
    the transport velocity (its force reaches the owners of ghosts by reverse communication
    with newton on)."""
    results = {}
    for np_ in (1, 2):
        out = tmp_path / f"forces{np_}.npz"
        cmd = mpirun_command(np_) + [sys.executable, str(HERE / "sph_cases.py"), str(out), newton]
        if transport:
            cmd.append("transport")
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
        assert proc.returncode == 0, proc.stderr[-2000:]
        results[np_] = np.load(out)
        assert int(results[np_]["nprocs"]) == np_
    for key in ("f0", "f1", "x1"):
        assert _rel(results[2][key], results[1][key]) < 1e-10


BAD_ARGS = [
    ("fluid 1 solid 2 c 0.1 mu 0.1 cutoff 0.0034", "missing keyword rho0"),
    ("fluid 1 solid 2 rho0 -1 c 0.1 mu 0.1 cutoff 0.0034", "rho0 must be positive, got -1"),
    (
        "fluid 1 solid 2 rho0 1000 c abc mu 0.1 cutoff 0.0034",
        "c must be a finite number, got 'abc'",
    ),
    ("fluid 1 solid 2 rho0 1000 c 0.1 mu 0.1 cutoff 0.0034 p0 -2", "p0 must be >= 0, got -2"),
    ("fluid 1 solid 2 rho0 1000 c 0.1 mu 0.1 cutoff 0.0034 colour red", "unknown keyword 'colour'"),
    (
        "fluid solid 2 rho0 1000 c 0.1 mu 0.1 cutoff 0.0034",
        "keyword fluid needs at least one atom type",
    ),
    ("fluid 1 solid 2 rho0 1000 c 0.1 mu 0.1 cutoff", "keyword cutoff needs 1 value(s)"),
    (
        "fluid 1 solid 2 rho0 1000 c 0.1 mu 0.1 cutoff 0.0034 gravity 0 0",
        "keyword gravity needs 3 value(s)",
    ),
    ("fluid 1 solid 7 rho0 1000 c 0.1 mu 0.1 cutoff 0.0034", "solid type '7' out of range (1-2)"),
    (
        "fluid 1 solid 1*2 rho0 1000 c 0.1 mu 0.1 cutoff 0.0034",
        "atom type 1 is listed as fluid and solid",
    ),
    ("fluid x solid 2 rho0 1000 c 0.1 mu 0.1 cutoff 0.0034", "fluid type 'x' is not an atom type"),
    (
        "fluid 1 solid 2 rho0 1000 c 0.1 mu 0.1 cutoff 0.0034 transport -1",
        "transport (the transport velocity's background pressure) must be >= 0, got -1",
    ),
    (
        "fluid 1 solid 2 rho0 1000 c 0.1 mu 0.1 cutoff 0.0034 viscous symmetric",
        "viscous must be morris, central or mixed BETA, got symmetric",
    ),
    (
        "fluid 1 solid 2 rho0 1000 c 0.1 mu 0.1 cutoff 0.0034 viscous mixed 1.5",
        "viscous mixed (the central part beta) must be in [0, 1], got 1.5",
    ),
    (
        "fluid 1 solid 2 rho0 1000 c 0.1 mu 0.1 cutoff 0.0034 viscous mixed",
        "keyword viscous needs 2 value(s)",
    ),
]


def _box(lmp):
    lmp.commands_string("""
units si
region box block 0 0.01 0 0.01 0 0.01
create_box 2 box
mass * 1e-6
comm_modify vel yes
""")


@pytest.mark.parametrize("args,message", BAD_ARGS, ids=[m for _, m in BAD_ARGS])
def test_bad_arguments_name_the_style_and_the_argument(new_lammps, args, message):
    lmp = new_lammps()
    _box(lmp)
    with pytest.raises(Exception) as info:
        lmp.commands_string(f"pair_style sph/adami {args}\npair_coeff * *\n")
    text = str(info.value)
    assert "Pair style sph/adami" in text and message in text


@pytest.mark.parametrize(
    "setup,message",
    [
        (
            "pair_style sph/adami fluid 1 rho0 1000 c 0.1 mu 0.1 cutoff 0.0034\npair_coeff * *\nrun 0",
            "atom type 2 is neither fluid nor solid",
        ),
        (
            "pair_style sph/adami fluid 1 solid 2 rho0 1000 c 0.1 mu 0.1 cutoff 0.0034\n"
            "pair_coeff 2 2 viscosity 0.1",
            "type 2, which is not a fluid type",
        ),
        (
            "pair_style sph/adami fluid 1 solid 2 rho0 1000 c 0.1 mu 0.1 cutoff 0.0034\n"
            "pair_coeff 1 2 viscosity 0.1",
            "pair_coeff viscosity needs I = J",
        ),
        (
            "comm_modify vel no\npair_style sph/adami fluid 1 solid 2 rho0 1000 c 0.1 mu 0.1 "
            "cutoff 0.0034\npair_coeff * *\nrun 0",
            "use comm_modify vel yes",
        ),
    ],
)
def test_bad_setups_name_the_style(new_lammps, setup, message):
    lmp = new_lammps()
    _box(lmp)
    lmp.command("create_atoms 1 single 0.005 0.005 0.005")
    with pytest.raises(Exception) as info:
        lmp.commands_string(setup)
    assert "sph/adami" in str(info.value) and message in str(info.value)


@pytest.fixture(scope="module")
def rigid_config():
    """The channel with its solid cluster (32 atoms) as a rigid body turning at omega."""
    return sph_cases.channel_config(body_radius=2.0, omega=(30.0, -20.0, 50.0))


@pytest.mark.parametrize("newton", ["on", "off"])
def test_rigid_bodies_match_the_formulas(new_lammps, rigid_config, newton):
    """rigid yes: viscous couples inside the body and Adami's extrapolation relative to the
    rigid motion; the style fits omega from the body's velocities, the reference knows it."""
    fields = _compute(new_lammps, rigid_config, newton)
    reference = sph_cases.reference_fields(rigid_config)
    assert _rel(fields["p"], reference["p"]) < 1e-12
    assert _rel(fields["f"], reference["f"]) < 1e-10
    # the two rigid-body terms change the forces: without them the comparison would fail
    plain = sph_cases.reference_fields({**rigid_config, "omega": None})
    assert _rel(plain["f"], reference["f"]) > 1e-3


def test_rigid_needs_molecule_ids(new_lammps):
    lmp = new_lammps()
    _box(lmp)
    lmp.command("create_atoms 1 single 0.005 0.005 0.005")
    with pytest.raises(Exception, match="rigid yes needs molecule IDs"):
        lmp.commands_string(
            "pair_style sph/adami fluid 1 solid 2 rho0 1000 c 0.1 mu 0.1 "
            "cutoff 0.0034 rigid yes\npair_coeff * *\nrun 0"
        )


# ---- the transport velocity (keyword transport p_b, fix sph/adami/transport)


@pytest.mark.parametrize("simd", [True, False], ids=["simd", "scalar"])
@pytest.mark.parametrize("threads", [0, 2])
@pytest.mark.parametrize("newton", ["on", "off"])
def test_transport_force_matches_the_formulas(new_lammps, config, newton, threads, simd):
    """F~_i = -p_b sum_j (1/n_i^2 + 1/n_j^2) dW/dr e_ij of every fluid atom over its fluid
    and solid neighbours, 0 for solid atoms, against the NumPy evaluation (1e-12 of the
    largest: the sums over a near-lattice cancel to about 1e-14), in the AVX2 and the scalar
    loops; the keyword leaves the forces, densities and pressures as they are (to
    round-off)."""
    p_b = sph_cases.TRANSPORT_P
    reference = sph_cases.reference_fields(config, transport=p_b)
    lmp = new_lammps()
    sph_cases.setup_lammps(lmp, config, newton, threads, simd=simd, transport=p_b)
    fields = sph_cases.lammps_fields(lmp)
    solid = config["type"] == sph_cases.SOLID
    assert np.abs(reference["transport"][~solid]).max() > 0.0
    assert _rel(fields["transport"], reference["transport"]) < 1e-12
    assert np.all(fields["transport"][solid] == 0.0)
    plain = _compute(new_lammps, config, newton, threads, simd=simd)
    for key in ("f", "n", "p"):
        assert _rel(fields[key], plain[key]) < 1e-12, key


@pytest.mark.parametrize("newton", ["on", "off"])
def test_transport_fix_moves_the_fluid_by_the_transport_velocity(new_lammps, config, newton):
    """One step of fix nve with fix sph/adami/transport against fix nve alone: each fluid atom
    lies dt^2/2 F~_i/m further, F~ of the step's start (the NumPy evaluation), the solid atoms
    (no integrator) where they were; the half-step velocities v - dt/2 f/m are the same (the
    fix leaves v alone), to 1e-12 of the largest displacement and velocity."""
    dt = 1.0e-4
    p_b = sph_cases.TRANSPORT_P
    reference = sph_cases.reference_fields(config, transport=p_b)
    fluid = config["type"] != sph_cases.SOLID
    states = {}
    for fix in (False, True):
        lmp = new_lammps()
        sph_cases.setup_lammps(lmp, config, newton, transport=p_b, run=False)
        lmp.commands_string(f"""
group mobile type {sph_cases.FLUID} {sph_cases.FLUID2}
fix integrate mobile nve
timestep {dt}
""")
        if fix:
            lmp.command("fix transport mobile sph/adami/transport")
        lmp.command("run 1 post no")
        order = np.argsort(lmp.numpy.extract_atom("id")[: len(config["x"])])
        n = len(config["x"])
        x = np.array(lmp.numpy.extract_atom("x")[:n][order])
        v = np.array(lmp.numpy.extract_atom("v")[:n][order])
        f = np.array(lmp.numpy.extract_atom("f")[:n][order])
        states[fix] = (x, np.where(fluid[:, None], v - 0.5 * dt * f / sph_cases.mass(), v))
    shift = states[True][0] - states[False][0]
    expected = np.where(
        fluid[:, None], 0.5 * dt * dt * reference["transport"] / sph_cases.mass(), 0.0
    )
    assert np.abs(expected).max() > 0.0
    assert np.abs(shift - expected).max() < 1e-12 * np.abs(expected).max() + 1e-18
    assert np.abs(states[True][1] - states[False][1]).max() < 1e-12 * np.abs(states[False][1]).max()


def test_transport_fix_needs_the_keyword(new_lammps, config):
    lmp = new_lammps()
    sph_cases.setup_lammps(lmp, config, run=False)
    lmp.command("fix transport all sph/adami/transport")
    with pytest.raises(
        Exception,
        match="Fix sph/adami/transport needs the transport velocity's background pressure",
    ):
        lmp.command("run 0 post no")
