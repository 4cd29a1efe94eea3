"""Stability and resolution check of a plan, before a run (``lammps-susp check``).

Reports the time step and the limit that sets it, the Mach number, the channel and particle
Reynolds numbers, the particles across each body's thinnest axis, the expected density
variation, and the steps and run time. Settings that cannot be stable are refused (a
``SceneError`` when asked to), doubtful ones warned about. The thresholds, with reasons:

* Mach >= 1: refused, the weakly compressible model cannot represent it;
* Mach > 0.3: warned, density then varies by ~10 % or more (Ma^2), far from incompressible;
* expected density variation > 3 %: warned (the sound speed is chosen for 1 %);
* the transport velocity's shift number ``p_b dt^2/(rho0 h^2)`` above the largest measured
  stable (``numerics.TRANSPORT_SHIFT_STABLE``): warned, larger ones made the fluid unstable
  within 100 steps;
* body thinner than 3 particles along its thinnest axis: warned, its hydrodynamic shape is
  poorly resolved (2 are refused by the scene); periods of spheroids with 6 particles across
  are several per cent off (the manual's Bodies page);
* background pressure below the hydrostatic head ``rho |g_z| H``: warned, pressure may turn
  negative near the top wall (tensile instability);
* channel Reynolds number > 1000: warned, beyond what the paper shows to work;
* estimated run time above a day: warned;
* contact energy: the repulsion's energy at the smallest starting gap between two bodies,
  given to the lightest pair as kinetic energy, would move them at v_c; refused when
  v_c > 0.5 c (the speed monitor would stop the run), warned when v_c/c > 3 %;
* bodies started towards each other less than 3 lattice spacings apart: warned when c is
  below the speed at which the lubrication pressure 3 mu a v/(2 dx^2) of the squeezed fluid
  keeps its density within 1 %;
* estimated memory above the machine's, or run time above 30 days (lammps_susp.limits):
  refused unless limits are ignored (``--ignore-limits``); the memory is also checked
  before the geometry is built (lammps_susp.plan.prepare).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from . import limits as guard
from . import numerics
from .errors import SceneError
from .plan import Plan
from .theory import shear_rate

if TYPE_CHECKING:
    from .geometry import BodyGeometry

#: rate used to estimate run times: measured on a 2-core AMD EPYC (the manual's Performance page)
ATOM_STEPS_PER_S_PER_RANK = 0.4e6


@dataclass
class Report:
    rows: list[tuple[str, str]] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    refusals: list[str] = field(default_factory=list)
    values: dict = field(default_factory=dict)

    def add(self, name: str, text: str, key: str | None = None, value: Any = None) -> None:
        self.rows.append((name, text))
        if key is not None:
            self.values[key] = value

    def format(self) -> str:
        width = max(len(name) for name, _ in self.rows)
        lines = [f"{name:<{width}}  {text}" for name, text in self.rows]
        lines += [f"warning: {w}" for w in self.warnings]
        lines += [f"refused: {r}" for r in self.refusals]
        return "\n".join(lines)


def placement(plan: Plan, backend: str) -> list[tuple[str, str]]:
    """What runs where in a KOKKOS run ('openmp': the device is the host's threads; 'cuda':
    the GPU), as (part, where) rows."""
    device = "the GPU" if backend == "cuda" else "the Kokkos OpenMP threads"
    bodies = bool(plan.geometry.bodies)
    rows = [
        (
            "pair forces",
            f"sph/adami/kk{' and repulsion/exp/kk' if plan.numerics.contact else ''}"
            f" on {device}, every step",
        ),
        (
            "integration",
            f"fluid nve/kk, walls nve/noforce/kk"
            f"{', body force gravity/kk' if any(plan.scene.body_force) else ''} on "
            f"{device}, every step",
        ),
        ("wall forces", f"summed on {device} every step (force/sum/kk, ave/time/kk)"),
        (
            "outputs",
            f"every output step ({plan.numerics.output_every} steps): the atom data "
            "copied to the host for the fields, profile, thermo, monitors and dumps",
        ),
    ]
    if bodies:
        where = (
            "on the host: fix rigid/small has no KOKKOS variant, so the positions, "
            "velocities and forces of all atoms go to the host and back every step"
            if backend == "cuda"
            else "on the host threads (fix rigid/small)"
        )
        rows.append(("rigid bodies", where))
    if plan.numerics.transport_pressure > 0.0:
        rows.append(("transport velocity", f"fix sph/adami/transport/kk on {device}, every step"))
    return rows


def assess(plan: Plan, n_ranks: int = 1, kokkos: str | None = None) -> Report:
    """The check of a plan for a run on ``n_ranks`` ranks; ``kokkos`` ('openmp' or 'cuda'):
    for a KOKKOS build, with what runs where."""
    scene, geo, num = plan.scene, plan.geometry, plan.numerics
    rep = Report()
    dx = geo.spacing
    nu = num.viscosity / num.rest_density
    counts = geo.counts
    rep.add(
        "particles",
        f"{geo.n_particles} ({', '.join(f'{k} {v}' for k, v in counts.items())})",
        "n_particles",
        geo.n_particles,
    )
    rep.add(
        "lattice",
        f"dx = {dx:.4g} m, {scene.domain.resolution} across H, box "
        f"{geo.nx} x {geo.ny} x {geo.n_layers_fluid} sites, kernel support {geo.support:.4g} m",
    )
    limits = ", ".join(f"{k} {v:.4g} s" for k, v in num.dt_limits.items())
    rep.add(
        "time step",
        f"{num.dt:.4g} s, limited by the {num.dt_limited_by} term ({limits})",
        "dt",
        num.dt,
    )
    rep.values["dt_limited_by"] = num.dt_limited_by
    particles = (
        ""
        if num.particles_every == num.output_every
        else f", particle dump every {num.particles_every} steps "
        f"({num.particles_every * num.dt:.4g} s)"
    )
    rep.add(
        "steps",
        f"{num.n_steps} to t = {num.end_time:.4g} s, output every "
        f"{num.output_every} steps ({num.output_interval:.4g} s){particles}",
        "n_steps",
        num.n_steps,
    )
    rep.add(
        "sound speed",
        f"{num.sound_speed:.4g} m/s ({num.sound_speed_reason}), background "
        f"pressure {num.background_pressure:.4g} Pa",
    )
    shift = num.transport_shift
    if num.transport_pressure > 0.0:
        factor = num.transport_pressure / (num.rest_density * num.sound_speed**2)
        rep.add(
            "transport pressure",
            f"p_b = {num.transport_pressure:.4g} Pa ({factor:.3g} rho0 c^2), shift number "
            f"p_b dt^2/(rho0 h^2) = {shift:.2g}",
            "transport_shift",
            shift,
        )
    else:
        rep.add("transport pressure", "0 (no transport velocity)", "transport_shift", 0.0)
    beta = num.viscous_central_part
    zeta = scene.fluid.bulk_viscosity_ratio * num.viscosity
    rep.add(
        "viscous term",
        "the Morris term (bulk viscosity -mu/3)"
        if beta == 0.0
        else f"{1.0 - beta:.3g} Morris + {beta:.3g} central (bulk viscosity {zeta:.4g} Pa s)",
        "viscous_central_part",
        beta,
    )
    mach = num.mach
    rep.add("Mach number", f"{mach:.3g} (U = {num.reference_velocity:.4g} m/s)", "mach", mach)

    g = scene.body_force
    delta = numerics.density_variation(scene, num.sound_speed)
    rep.add(
        "density variation",
        f"about {100 * delta:.3g} % (max(U^2, |g| H, nu U/H)/c^2, v_start/c)",
        "density_variation",
        delta,
    )

    reynolds = num.reference_velocity * geo.height / nu
    rep.add("Reynolds number", f"{reynolds:.4g} (U H/nu)", "reynolds", reynolds)
    shear = abs(shear_rate(scene.walls.top, scene.walls.bottom, geo.height))
    bodies = []
    for bg in geo.bodies:
        b = bg.body
        across = 2.0 * min(b.half_axes) / dx
        re_p = shear * max(b.half_axes) ** 2 / nu
        bodies.append(
            {
                "index": b.index,
                "particles": bg.n_particles,
                "across": across,
                "reynolds_particle": re_p,
            }
        )
        rep.add(
            f"body {b.index}",
            f"{b.shape}, {bg.n_particles} particles, {across:.3g} across "
            f"its thinnest axis, Re_p = gamma_dot a^2/nu = {re_p:.3g}",
        )
        if b.shape != "points":
            rep.add(f"body {b.index} sampled", _sampled(bg, dx))
        if across < 3.0 * (1.0 - 1e-9):
            rep.warnings.append(
                f"{b.label} is {across:.3g} particles across its thinnest axis: "
                "its hydrodynamic shape is poorly resolved (use 3 or more)"
            )
    rep.values["bodies"] = bodies

    if kokkos:
        rows = placement(plan, kokkos)
        for name, where in rows:
            rep.add(name, where)
        rep.values["kokkos"] = {"backend": kokkos, **dict(rows)}
    rate = ATOM_STEPS_PER_S_PER_RANK * n_ranks
    seconds = geo.n_particles * num.n_steps / rate
    rep.add(
        "run time",
        f"about {_duration(seconds)} on {n_ranks} rank(s) at "
        f"{rate / 1e6:.2g} M atom-steps/s" + (" (the CPU styles' rate)" if kokkos else ""),
        "run_time_s",
        seconds,
    )
    n_body = sum(bg.n_particles for bg in geo.bodies)
    memory = (
        guard.BASE_BYTES
        + guard.BYTES_PER_PARTICLE * geo.n_particles
        + guard.BUILD_BYTES_PER_BODY_PARTICLE * n_body
    )
    machine = guard.machine_memory()
    rep.add(
        "memory",
        f"about {guard.gigabytes(memory)} (about {guard.BYTES_PER_PARTICLE} "
        f"bytes per particle), machine "
        f"{'unknown' if machine is None else guard.gigabytes(machine)}",
        "memory_bytes",
        memory,
    )
    rep.values["machine_memory_bytes"] = machine
    if not guard.are_ignored():
        if machine is not None and memory > machine:
            rep.refusals.append(
                f"the run needs about {guard.gigabytes(memory)} of memory, more "
                f"than this machine's {guard.gigabytes(machine)} (pass "
                "--ignore-limits to run it anyway)"
            )
        if seconds > guard.MAX_RUN_SECONDS:
            rep.refusals.append(
                f"the run takes about {_duration(seconds)} ({num.n_steps} steps "
                f"of {num.dt:.4g} s, {geo.n_particles} particles, at "
                f"{rate / 1e6:.2g} M atom-steps/s), more than 30 days: raise "
                "the time step or shorten the run (or pass --ignore-limits)"
            )

    if mach >= 1.0:
        rep.refusals.append(
            f"Mach number {mach:.3g} >= 1: the weakly compressible model cannot "
            "represent supersonic flow; raise [fluid] sound_speed"
        )
    elif mach > 0.3:
        rep.warnings.append(
            f"Mach number {mach:.3g} > 0.3: density varies by ~{100 * mach**2:.0f} %"
            "; raise [fluid] sound_speed"
        )
    if delta > 0.03:
        rep.warnings.append(f"expected density variation {100 * delta:.3g} % > 3 %")
    if shift > numerics.TRANSPORT_SHIFT_STABLE:
        rep.warnings.append(
            f"the transport velocity's shift number p_b dt^2/(rho0 h^2) = {shift:.2g} is "
            f"above {numerics.TRANSPORT_SHIFT_STABLE:g}, the largest measured stable (from "
            f"{numerics.TRANSPORT_SHIFT_UNSTABLE:g} on the fluid went unstable within 100 "
            "steps): lower [fluid] transport_pressure or give a smaller [run] dt"
        )
    head = num.rest_density * abs(g[2]) * geo.height
    if head > num.background_pressure:
        rep.warnings.append(
            f"background pressure {num.background_pressure:.4g} Pa is below the "
            f"hydrostatic head rho |g_z| H = {head:.4g} Pa: pressure may turn "
            "negative near the top wall"
        )
    if reynolds > 1000.0:
        rep.warnings.append(f"Reynolds number {reynolds:.4g} > 1000, beyond what the paper shows")
    if seconds > 86400.0:
        rep.warnings.append(f"the run takes about {_duration(seconds)}")
    if len(geo.bodies) >= 2:
        _contact_checks(plan, rep)
    return rep


def _contact_checks(plan: Plan, rep: Report) -> None:
    import numpy as np

    with np.errstate(all="ignore"):  # a contact energy that overflows is refused below
        _contact_checks_quiet(plan, rep)


def _contact_checks_quiet(plan: Plan, rep: Report) -> None:
    import numpy as np

    from .geometry import min_distance

    geo, num, scene = plan.geometry, plan.numerics, plan.scene
    dx, c = geo.spacing, num.sound_speed
    lengths = np.array([geo.lx, geo.ly, np.inf])
    masses = [m * bg.n_particles for m, bg in zip(num.body_mass, geo.bodies)]
    nearest, pair = np.inf, None
    for i, a in enumerate(geo.bodies):
        for j in range(i + 1, len(geo.bodies)):
            b = geo.bodies[j]
            gap = min_distance(a.unwrapped, b.unwrapped, lengths) - dx  # particle-level s
            if gap < nearest:
                nearest, pair = gap, (i, j)
            va, vb = np.asarray(a.body.velocity), np.asarray(b.body.velocity)
            towards = b.center_of_mass - a.center_of_mass
            approach = float(np.dot(va - vb, towards) / np.linalg.norm(towards))
            if approach > 0.0 and gap < 3.0 * dx:
                radius = max(max(a.body.half_axes), max(b.body.half_axes))
                c_lub = numerics.lubrication_sound_speed(
                    num.viscosity, num.rest_density, radius, approach, dx
                )
                if c < c_lub:
                    rep.warnings.append(
                        f"{a.body.label} and {b.body.label} start {gap / dx:.2g} dx apart and "
                        f"approach at {approach:.3g} m/s: the fluid squeezed between them needs "
                        f"c >= {c_lub:.3g} m/s to stay within 1 % density (c = {c:.3g} m/s)"
                    )
    shear = abs(shear_rate(scene.walls.top, scene.walls.bottom, geo.height))
    if shear > 0.0:
        # bodies carried past each other by the shear, one diameter apart in z, squeeze the
        # fluid between them at gamma_dot (2 a) when they come within a lattice spacing
        radius = max(max(bg.body.half_axes) for bg in geo.bodies)
        v_rel = shear * 2.0 * radius
        c_lub = numerics.lubrication_sound_speed(num.viscosity, num.rest_density, radius, v_rel, dx)
        rep.values["sound_speed_for_gaps"] = float(c_lub)
        if c < c_lub:
            rep.warnings.append(
                f"bodies passing each other in the shear (at gamma_dot 2a = {v_rel:.3g} m/s) "
                f"squeeze the fluid between them: its density may vary by "
                f"~{100 * numerics.DENSITY_VARIATION * (c_lub / c) ** 2:.2g} % when they come within a lattice "
                f"spacing (c >= {c_lub:.3g} m/s keeps it within 1 %)"
            )
    contact = num.contact
    if contact is None or pair is None:
        return
    s = max(nearest, 0.01 / contact.tau)
    energy = -contact.f0 * np.log1p(-np.exp(-contact.tau * s))
    m_red = masses[pair[0]] * masses[pair[1]] / (masses[pair[0]] + masses[pair[1]])
    v_c = float(np.sqrt(2.0 * energy / m_red))
    rep.add(
        "contact",
        f"F0 = {contact.f0:.4g} N m, tau = {contact.tau:.4g} 1/m ({contact.reason})"
        f"; closest bodies {nearest / dx:.3g} dx apart (particle gap): contact speed "
        f"{v_c:.3g} m/s",
        "contact_speed",
        v_c,
    )
    label_a, label_b = (geo.bodies[k].body.label for k in pair)
    if v_c > 0.5 * c:
        rep.refusals.append(
            f"the contact energy between {label_a} and {label_b} at their starting gap would move them at "
            f"{v_c:.3g} m/s, more than 0.5 c = {0.5 * c:.3g} m/s: lower [contact] f0 or start "
            "them further apart"
        )
    elif v_c > 0.03 * c:
        rep.warnings.append(
            f"the contact energy between {label_a} and {label_b} at their starting gap "
            f"would move them at {v_c:.3g} m/s = {100 * v_c / c:.2g} % of c"
        )


def _sampled(bg: BodyGeometry, dx: float) -> str:
    """What the lattice made of a body: where its centre of mass is against the scene's
    centre, its volume, and the ellipsoid with its particles' second moments."""
    import numpy as np

    from .geometry import equivalent_ellipsoid

    b = bg.body
    shift = (bg.center_of_mass - np.asarray(b.center)) / dx
    volume = bg.n_particles * dx**3 / (4.0 / 3.0 * np.pi * float(np.prod(b.half_axes))) - 1.0
    half, _ = equivalent_ellipsoid(bg.unwrapped, dx)
    return (
        f"({b.sampling}) centre of mass {', '.join(f'{v:+.2f}' for v in shift)} dx from the "
        f"scene's centre, volume {100 * volume:+.1f} %, an ellipsoid of half-axes "
        f"{', '.join(f'{h / dx:.3g}' for h in half)} dx by its second moments "
        f"(the shape's {', '.join(f'{h / dx:.3g}' for h in sorted(b.half_axes))})"
    )


def require_stable(plan: Plan, report: Report) -> None:
    if report.refusals:
        raise SceneError(f"{plan.scene.source}: refused: {report.refusals[0]}")


def _duration(seconds: float) -> str:
    if seconds < 120:
        return f"{seconds:.0f} s"
    if seconds < 7200:
        return f"{seconds / 60:.0f} min"
    if seconds < 48 * 3600:
        return f"{seconds / 3600:.1f} h"
    if seconds < 730 * 86400:
        return f"{seconds / 86400:.0f} days"
    return f"{seconds / (365.25 * 86400):.3g} years"
