"""Small fixed particle configurations for testing pair style sph/adami, and an independent
all-pairs NumPy implementation of the model (docs/model.md) to check its forces against.

Also used as a script under mpirun (tests/test_pair_sph_adami.py): it then writes the
forces of a configuration, gathered by atom ID, into an .npz file.
"""

from __future__ import annotations

import sys

import numpy as np

from lammps_susp.kernel import dw, w

# types: 1 fluid, 2 solid (walls and an interior "body" cluster), 3 a second fluid
FLUID, SOLID, FLUID2 = 1, 2, 3
PARAMS = {
    "rho0": 1000.0,
    "c": 0.1,
    "mu": 0.1,
    "mu2": 0.04,
    "p0": 0.5,
    "gravity": (0.3, -0.1, -9.81),
    "dx": 1.0e-3,
}


def channel_config(
    nx=8,
    ny=8,
    fluid_layers=8,
    wall_layers=4,
    seed=7,
    jitter=0.12,
    body_radius=1.3,
    omega=None,
    mu2=PARAMS["mu2"],
):
    """A periodic channel (x, y) with walls in z, jittered positions, random velocities,
    a solid cluster inside the fluid and a layer of the second fluid type (viscosity mu2).

    With ``omega`` the cluster is a rigid body (molecule 1) moving with v = V + omega x r.
    """
    rng = np.random.default_rng(seed)
    dx = PARAMS["dx"]
    nz = fluid_layers + 2 * wall_layers
    i, j, k = np.meshgrid(np.arange(nx), np.arange(ny), np.arange(nz), indexing="ij")
    sites = np.stack([i.ravel(), j.ravel(), k.ravel()], axis=1)
    x = (sites + 0.5) * dx
    x[:, 2] -= wall_layers * dx
    wall = (sites[:, 2] < wall_layers) | (sites[:, 2] >= wall_layers + fluid_layers)
    centre = np.array([nx / 2, ny / 2, wall_layers + fluid_layers / 2]) - 0.5
    body = np.linalg.norm(sites - centre, axis=1) < body_radius
    types = np.full(len(x), FLUID)
    types[sites[:, 2] == wall_layers + fluid_layers - 1] = FLUID2
    types[wall | body] = SOLID
    fluid = types != SOLID
    x[fluid] += rng.uniform(-jitter, jitter, size=(fluid.sum(), 3)) * dx
    v = np.zeros_like(x)
    v[fluid] = rng.normal(0.0, 0.01, size=(fluid.sum(), 3))
    top = wall & (sites[:, 2] >= wall_layers)
    bottom = wall & (sites[:, 2] < wall_layers)
    v[top, 0], v[bottom, 0] = 0.01, -0.01
    v[body] = [0.002, 0.0, -0.001]
    mol = np.zeros(len(x), dtype=int)
    if omega is not None:
        mol[body] = 1
        arm = x[body] - x[body].mean(axis=0)
        v[body] += np.cross(np.asarray(omega), arm)
    box = np.array(
        [[0.0, nx * dx], [0.0, ny * dx], [-wall_layers * dx, (fluid_layers + wall_layers) * dx]]
    )
    return {
        "x": x,
        "v": v,
        "type": types,
        "box": box,
        "periodic": (True, True, False),
        "mol": mol,
        "omega": omega,
        "mu2": mu2,
    }


def mass():
    return PARAMS["rho0"] * PARAMS["dx"] ** 3


def support():
    return 3.4 * PARAMS["dx"]


def pair_style_command(
    rigid: bool = False,
    omp: bool = False,
    simd: bool = True,
    transport: float | None = None,
    viscous: str | None = None,
) -> str:
    """``transport``: the transport velocity's background pressure p_b [Pa] (keyword
    transport), or none; ``viscous``: the keyword viscous (morris, central or mixed BETA), or none."""
    p = PARAMS
    g = " ".join(repr(x) for x in p["gravity"])
    return (
        f"pair_style sph/adami{'/omp' if omp else ''} fluid {FLUID} {FLUID2} solid {SOLID} rho0 {p['rho0']} "
        f"c {p['c']} mu {p['mu']} cutoff {support()!r} p0 {p['p0']} gravity {g}"
        + (" rigid yes" if rigid else "")
        + ("" if simd else " simd no")
        + (f" transport {transport!r}" if transport is not None else "")
        + (f" viscous {viscous}" if viscous else "")
    )


def load_atoms(lmp, config, atom_style: str, newton: str, threads: int, bodies=()):
    """The box, the atoms of a configuration with their velocities and one mass, and the
    molecule ID of each body in ``bodies`` (config["mol"] == ID); 'package omp' first with
    ``threads``."""
    (xlo, xhi), (ylo, yhi), (zlo, zhi) = config["box"]
    pbc = " ".join("p" if p else "f" for p in config["periodic"])
    n = len(config["x"])
    if threads:
        lmp.command(f"package omp {threads}")
    lmp.commands_string(f"""
units si
atom_style {atom_style}
atom_modify map array
boundary {pbc}
newton {newton}
region box block {xlo} {xhi} {ylo} {yhi} {zlo - 1e-3} {zhi + 1e-3} units box
create_box 3 box
mass * {mass()!r}
""")
    lmp.create_atoms(
        n,
        list(range(1, n + 1)),
        [int(t) for t in config["type"]],
        config["x"].ravel().tolist(),
        config["v"].ravel().tolist(),
    )
    for body in bodies:
        ids = np.flatnonzero(config["mol"] == body) + 1
        lmp.command(f"group body{body} id " + " ".join(map(str, ids)))
        lmp.command(f"set group body{body} mol {body}")


def setup_lammps(
    lmp,
    config,
    newton="on",
    threads=0,
    simd=True,
    fraction_trigger=0,
    fields_every=1,
    transport=None,
    run=True,
    viscous=None,
):
    """Load a configuration into a LAMMPS instance and compute forces (run 0); with
    ``threads``, by sph/adami/omp on that many OpenMP threads; with ``simd=False``, on the
    scalar loops only. ``fix fields`` (fix pair) copies the fields every ``fields_every``
    steps; ``fraction_trigger`` 1 has the style compute the solid fraction on those steps
    only. ``transport``: p_b of the keyword transport; fix fields then also holds the
    transport force (columns 4-6). ``run=False``: no run 0. ``viscous``: the keyword viscous."""
    rigid = config.get("omega") is not None
    load_atoms(
        lmp, config, "bond" if rigid else "atomic", newton, threads, bodies=(1,) if rigid else ()
    )
    extra = " transport_force 0" if transport is not None else ""
    lmp.commands_string(f"""
{pair_style_command(rigid, omp=bool(threads), simd=simd, transport=transport, viscous=viscous)}
pair_coeff * *
pair_coeff {FLUID2} {FLUID2} viscosity {config.get("mu2", PARAMS["mu2"])!r}
comm_modify vel yes
neighbor {0.3 * PARAMS["dx"]} bin
fix fields all pair {fields_every} sph/adami{"/omp" if threads else ""} number_density 0 pressure 0 solid_fraction {fraction_trigger}{extra}
""")
    if run:
        lmp.command("run 0 post no")


def two_body_config():
    """The channel with two rigid clusters (molecules 1 and 2) 2.6 dx apart at their surfaces,
    turning about different axes."""
    config = channel_config(nx=10, body_radius=0.0)
    dx = PARAMS["dx"]
    x = config["x"]
    centre = np.array([5.0, 4.0, 8.0]) * dx
    mol = np.zeros(len(x), dtype=int)
    types = config["type"].copy()
    v = config["v"].copy()
    for k, (shift, omega) in enumerate(((-1.7, (30.0, -20.0, 50.0)), (1.7, (-40.0, 10.0, 20.0)))):
        c = centre + np.array([shift * dx, 0.0, 0.0])
        inside = np.linalg.norm(x - c, axis=1) < 1.25 * dx
        mol[inside] = k + 1
        types[inside] = SOLID
        v[inside] = np.cross(np.asarray(omega), x[inside] - x[inside].mean(axis=0))
    return {**config, "type": types, "mol": mol, "v": v, "omega": "two bodies"}


def setup_two_bodies(lmp, config, newton: str = "on", threads: int = 0):
    """Load two_body_config() with sph/adami (rigid yes) and repulsion/exp between the bodies
    in hybrid/overlay, the /omp variants on ``threads`` threads; computes forces (run 0) with
    compute virial (pair virial) and compute pe (pair energy) evaluated."""
    load_atoms(lmp, config, "bond", newton, threads, bodies=(1, 2))
    omp = "/omp" if threads else ""
    style = pair_style_command(rigid=True, omp=bool(threads)).replace(
        f"pair_style sph/adami{omp}", f"pair_style hybrid/overlay sph/adami{omp}"
    )
    dx = PARAMS["dx"]
    lmp.commands_string(f"""
{style} repulsion/exp{omp}
pair_coeff * * sph/adami{omp}
pair_coeff {SOLID} {SOLID} repulsion/exp{omp} 2e-7 4000 {0.5 * dx!r} {3.0 * dx!r}
comm_modify vel yes
neighbor {0.3 * dx} bin
fix fields all pair 1 sph/adami{omp} number_density 0 pressure 0 solid_fraction 0
compute virial all pressure NULL virial
compute pe all pe pair
thermo_style custom step c_virial[1] c_virial[2] c_virial[3] c_virial[4] c_virial[5] c_virial[6] c_pe
run 0 post no
""")


def lammps_fields(lmp):
    """Forces, number densities and pressures of the owned atoms, ordered by atom ID."""
    from lammps import LMP_STYLE_ATOM, LMP_TYPE_ARRAY

    nlocal = lmp.extract_global("nlocal")
    ids = lmp.numpy.extract_atom("id")[:nlocal]
    order = np.argsort(ids)
    f = lmp.numpy.extract_atom("f")[:nlocal][order]
    fields = lmp.numpy.extract_fix("fields", LMP_STYLE_ATOM, LMP_TYPE_ARRAY)[:nlocal][order]
    out = {
        "id": ids[order],
        "f": np.array(f),
        "n": np.array(fields[:, 0]),
        "p": np.array(fields[:, 1]),
        "solid_fraction": np.array(fields[:, 2]),
    }
    if fields.shape[1] >= 6:
        out["transport"] = np.array(fields[:, 3:6])
    return out


def reference_fields(config, transport: float | None = None, viscous: str = "morris"):
    """The model evaluated pair by pair in NumPy (minimum image on periodic axes); with
    ``transport`` (p_b) also the transport velocity's background-pressure force of the fluid
    atoms, F~_i = -p_b sum_j (1/n_i^2 + 1/n_j^2) dW/dr e_ij over all neighbours j (zero for
    solid atoms). ``viscous="central"``: the viscous term 5 (1/n_i^2 + 1/n_j^2) mu_ij dW/dr /
    r (e_ij . v_ij) e_ij and no couple between the atoms of a body; ``"mixed BETA"``: 1 - BETA
    times the Morris term and its couple plus BETA times the central form."""
    p = PARAMS
    x, v, types = config["x"], config["v"], config["type"]
    box = config["box"]
    lengths = box[:, 1] - box[:, 0]
    R, m = support(), mass()
    d = x[:, None, :] - x[None, :, :]
    for axis in range(3):
        if config["periodic"][axis]:
            d[..., axis] -= lengths[axis] * np.round(d[..., axis] / lengths[axis])
    r = np.linalg.norm(d, axis=-1)
    inside = r < R
    W = np.where(inside, w(r, R), 0.0)
    n = W.sum(axis=1)
    rho = m * n
    solid = types == SOLID
    solid_fraction = W[:, solid].sum(axis=1) / n
    press = p["rho0"] * p["c"] ** 2 / 7.0 * ((rho / p["rho0"]) ** 7 - 1.0) + p["p0"]

    # Adami: sums of solid s over fluid f
    Wsf = W * (solid[:, None] & ~solid[None, :])
    wsum = Wsf.sum(axis=1)
    has = wsum > 0
    safe = np.where(has, wsum, 1.0)
    v_tilde = (Wsf @ v) / safe[:, None]
    rx = np.einsum("ij,ijk->ik", Wsf * rho[None, :], d)  # sum_f rho_f (x_s - x_f) W
    p_star = (Wsf @ press + rx @ np.asarray(p["gravity"])) / safe
    P = np.where(solid & has, p_star, np.where(solid, p["p0"], press))
    V = np.where((solid & has)[:, None], 2.0 * v - v_tilde, v)
    rigid = config.get("omega") is not None
    in_body = config.get("mol", np.zeros(len(x), dtype=int)) > 0
    if rigid:
        # extrapolate relative to the rigid motion: + omega x (x~_f - x_s), exact omega
        x_tilde_offset = -(np.einsum("ij,ijk->ik", Wsf, d)) / safe[:, None]
        extra = np.cross(np.asarray(config["omega"]), x_tilde_offset)
        V = np.where((in_body & has)[:, None], V + extra, V)

    mu_type = {FLUID: p["mu"], FLUID2: config.get("mu2", p["mu2"]), SOLID: 0.0}
    mu = np.array([mu_type[t] for t in types])
    both_fluid = ~solid[:, None] & ~solid[None, :]
    mu_ij = np.where(
        both_fluid,
        2 * mu[:, None] * mu[None, :] / np.where(both_fluid, mu[:, None] + mu[None, :], 1.0),
        np.maximum(mu[:, None], mu[None, :]),
    )
    pair = inside & (r > 0) & ~(solid[:, None] & solid[None, :])
    safe_r = np.where(inside & (r > 0), r, 1.0)
    dW = np.where(pair, dw(safe_r, R), 0.0)
    inv_n2 = 1.0 / n**2
    fp = -(P * inv_n2)[:, None] - (P * inv_n2)[None, :]
    fv = (inv_n2[:, None] + inv_n2[None, :]) * mu_ij
    e = d / safe_r[..., None]
    dV = V[:, None, :] - V[None, :, :]
    beta = {"morris": 0.0, "central": 1.0}.get(viscous)
    if beta is None:
        beta = float(viscous.removeprefix("mixed "))
    F = (
        np.einsum("ij,ijk->ik", fp * dW, e)
        + np.einsum("ij,ijk->ik", (1.0 - beta) * fv * dW / safe_r, dV)
        + np.einsum(
            "ij,ijk->ik", 5.0 * beta * fv * dW / safe_r * np.einsum("ijk,ijk->ij", e, dV), e
        )
    )
    if rigid and beta < 1.0:
        # viscous couples between atoms of the body, with their own velocities
        same = inside & (r > 0) & in_body[:, None] & in_body[None, :]
        dW_b = np.where(same, dw(safe_r, R), 0.0)
        fv_b = (1.0 - beta) * (inv_n2[:, None] + inv_n2[None, :]) * p["mu"]
        F += np.einsum("ij,ijk->ik", fv_b * dW_b / safe_r, v[:, None, :] - v[None, :, :])
    out = {"f": F, "n": n, "p": P, "solid_fraction": solid_fraction}
    if transport is not None:
        neighbour = inside & (r > 0)
        dW_t = np.where(neighbour, dw(safe_r, R), 0.0)
        ft = -transport * (inv_n2[:, None] + inv_n2[None, :]) * dW_t
        out["transport"] = np.where(solid[:, None], 0.0, np.einsum("ij,ijk->ik", ft, e))
    return out


#: p_b of the transport-velocity cases [Pa]: a hundred times the p0 of PARAMS, so that over
#: the 20 steps of main() the transport moves the atoms by about 1e-4 dx
TRANSPORT_P = 50.0


def main(argv):
    """mpirun -np N python sph_cases.py OUT.npz [newton [transport]]: forces after run 0 and
    20 steps; with ``transport`` the fluid moves with the transport velocity (pair keyword
    transport TRANSPORT_P, fix sph/adami/transport)."""
    import lammps_susp  # noqa: F401  (prepares the MPI library and the plugin path)
    from lammps import lammps

    out = argv[0]
    newton = argv[1] if len(argv) > 1 else "on"
    transport = TRANSPORT_P if len(argv) > 2 and argv[2] == "transport" else None
    lmp = lammps(cmdargs=["-nocite", "-log", "none", "-screen", "none"])
    config = channel_config()
    setup_lammps(lmp, config, newton, transport=transport)
    f0 = np.array(lmp.gather_atoms("f", 1, 3)).reshape(-1, 3)
    lmp.commands_string("""
group mobile type 1 3
fix integrate mobile nve
timestep 1.0e-4
""")
    if transport is not None:
        lmp.command("fix transport mobile sph/adami/transport")
    lmp.commands_string("""
run 20 post no
""")
    f1 = np.array(lmp.gather_atoms("f", 1, 3)).reshape(-1, 3)
    x1 = np.array(lmp.gather_atoms("x", 1, 3)).reshape(-1, 3)
    if lmp.extract_setting("world_rank") == 0:
        np.savez(out, f0=f0, f1=f1, x1=x1, nprocs=lmp.extract_setting("world_size"))
    lmp.close()


if __name__ == "__main__":
    main(sys.argv[1:])
