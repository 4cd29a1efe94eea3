"""Numerical parameters of a run, derived from the scene and its geometry.

Defaults, each with its reason (Morris et al. 1997; the authors' HOOMD-blue code); the
measurements behind them are on the manual's Numerics page (docs/numerics.md):

* particle mass ``m = rho0 / n0`` with ``n0`` the kernel sum on the full lattice, so the
  summed density is exactly ``rho0`` at rest (``m = rho0 dx^3`` would make it 0.09 % high);
* the pair style's viscosity ``mu / f`` with ``f = -(1/n0) sum_j z_j^2 dW/dr / r`` on the
  full lattice (0.99791 for R = 3.4 dx): the Morris term's lattice sum gives ``f mu lap v``
  where the continuum's kernel moment gives ``mu lap v``, so without it the fluid acts 0.21 %
  less viscous (a Poiseuille flow 0.21 % too fast, a Couette cell's wall stress 0.21 % low);
* the viscous term: the Morris term alone (``[fluid] bulk_viscosity_ratio = -1/3``, its
  bulk viscosity); another ratio zeta/mu blends in its central form, beta = (zeta/mu + 1/3)/2
  of it (pair keyword ``viscous mixed beta``); the pair style's mu is then mu over the
  blend's factor for a shear along the lattice axes (kernel.mixed_viscous_lattice_factor)
  and the viscous limit of the time step below is shorter by the blend's largest rate on the
  lattice over the Morris term's (kernel.viscous_stiffness: 1.49 at beta = 1/3);
* speed of sound ``c^2 = max(U^2, |g| H, nu U / H) / delta`` with ``delta = 0.01``: density
  varies by about ``delta`` (1 %); ``U`` is the largest expected velocity: the fastest wall
  (or body's start) plus the Poiseuille centre-line speed ``|g_parallel| H^2 / (8 nu)`` of
  the body force; a body given a start velocity v compresses the fluid by v/c like a
  piston, so then also ``c >= v/delta``;
* scenes with bodies: the transport velocity (Adami, Hu & Adams 2013) with ``p_b = 8 rho0
  c^2`` and no background pressure in the momentum equation (``p0`` only the hydrostatic head
  ``rho0 |g_z| H``, 0 without gravity): the transport velocity keeps the fluid's particles
  evenly spread next to the bodies, where the background pressure in the momentum equation
  slowed their rotation; the stronger it is, the closer spheroids turn to Jeffery's rate, up
  to where its shift per step makes the fluid unstable: the shift number ``p_b dt^2/(rho0
  h^2)`` is 0.32 at the acoustic time step, 0.62 was stable and 0.85 not (the manual's Bodies
  page; ``lammps-susp check`` prints it and warns above 0.62);
* otherwise no transport velocity and ``p0 = 0.05 rho0 c^2``: five times the pressure
  fluctuation ``delta rho0 c^2``, so pressure stays positive, and at least the hydrostatic
  head. In single-phase flow p0 changes nothing measurable;
* time step ``dt = 0.8 min(0.25 h/c, h^2 rho0/(8 mu), sqrt(h/(16 |g|)))`` (eq. 26, h = R/2)
  with a safety factor 0.8: the full viscous limit is unstable when the viscous term sees an
  extrapolated velocity, 0.8 of it is stable and converged; with contact between
  bodies also ``0.2 sqrt(M/k)`` (the contact's stiffness k at a gap of 1/tau, the lightest
  body's mass M);
* outputs every ``output_interval`` (``end_time/20`` by default): dt is rounded down so that
  an interval is a whole number of steps, and the run ends at the first step at or after
  ``end_time``;
* a particle-dump frame at every output (or every ``particles_interval``, rounded to
  outputs: the dump of every particle is the largest output and, being written by one rank,
  a large share of a run with frequent outputs);
* a restart file about every ``end_time/20`` (or ``restart_interval``, rounded to outputs):
  an interrupted run loses at most that much.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

from .errors import SceneError
from .geometry import Geometry
from .kernel import mixed_viscous_lattice_factor, viscous_stiffness
from .limits import MAX_STEPS
from .scene import Scene

DENSITY_VARIATION = 0.01  #: delta: target relative density variation
#: neighbour skin in lattice spacings: s = sqrt(SKIN_COST_RATIO * d), d = u dt / dx the
#: expected displacement per step, which minimises (extra list entries) + (rebuilds): a skin s
#: costs about A s per step in list entries beyond the support and a rebuild B every
#: s / (2 d) steps (LAMMPS rebuilds once an atom moved s/2), so s_opt = sqrt(2 B d / A)
#: with the measured B / A (the manual's Numerics page). Clamped to [SKIN_MIN, SKIN_MAX].
SKIN_COST_RATIO = 4.25
SKIN_MIN, SKIN_MAX = 0.1, 1.0
CONTACT_RANGE = 0.5  #: default 1/tau in lattice spacings
CONTACT_CUTOFF = 5.0  #: the contact force is cut off at s = CONTACT_CUTOFF / tau
BACKGROUND_PRESSURE_FACTOR = 0.05  #: p0 = factor * rho0 c^2 (or the head)
TRANSPORT_PRESSURE_FACTOR = 8.0  #: p_b = factor * rho0 c^2 in scenes with bodies
#: the largest shift number p_b dt^2/(rho0 h^2) of the transport velocity measured stable
#: (10 s of flow), and the smallest measured unstable (within 100 steps); 0.70 was marginal
#: (the manual's Bodies page, "The transport velocity's strength"). The default p_b gives
#: 0.32 at the acoustic time step, less at a shorter one
TRANSPORT_SHIFT_STABLE = 0.62
TRANSPORT_SHIFT_UNSTABLE = 0.85
DT_SAFETY = 0.8  #: dt = DT_SAFETY * eq. 26 limit
DEFAULT_OUTPUTS = 20  #: outputs per run when output_interval is not given
DEFAULT_RESTARTS = 20  #: restart files per run when restart_interval is not given


@dataclass(frozen=True)
class Numerics:
    mass: float  #: mass of every particle [kg]
    rest_density: float  #: rho0 [kg/m^3]
    viscosity: float  #: mu [Pa s]
    #: the pair style's mu [Pa s]: mu over the viscous term's lattice factor (see the
    #: module's docstring)
    pair_viscosity: float
    #: beta of the viscous term, 1 - beta Morris + beta central (viscous_central_part)
    viscous_central_part: float
    sound_speed: float  #: c [m/s]
    sound_speed_reason: str  #: which criterion set c ("given" if from the scene)
    background_pressure: float  #: p0 [Pa]
    #: p_b of the transport velocity [Pa] (pair keyword transport, fix sph/adami/transport); 0:
    #: off
    transport_pressure: float
    #: its shift number p_b dt^2/(rho0 h^2) (transport_shift); 0 without it
    transport_shift: float
    reference_velocity: float  #: U: largest expected flow speed [m/s]
    dt: float  #: time step actually used [s]
    dt_limits: dict[str, float] = field(default_factory=dict)  #: eq. 26 terms [s]
    dt_limited_by: str = ""  #: the eq. 26 term that sets the stability limit
    n_steps: int = 0
    output_every: int = 1  #: steps between outputs
    restart_every: int = 1  #: steps between restart files (a multiple of output_every)
    particles_every: int = 1  #: steps between particle-dump frames (a multiple of output_every)
    skin: float = 0.0  #: neighbour skin [m]
    comm_cutoff: float | None = None  #: ghost cutoff when bodies need more than the pair's [m]
    body_mass: tuple[float, ...] = ()  #: particle mass of each body [kg]
    contact: "ContactParameters | None" = None

    @property
    def end_time(self) -> float:
        return self.n_steps * self.dt

    @property
    def output_interval(self) -> float:
        return self.output_every * self.dt

    @property
    def dt_max(self) -> float:
        return min(self.dt_limits.values())

    @property
    def mach(self) -> float:
        return self.reference_velocity / self.sound_speed


@dataclass(frozen=True)
class ContactParameters:
    """pair_coeff I J F0 tau d0 rc of repulsion/exp, and where the defaults came from."""

    f0: float  #: [N m]
    tau: float  #: [1/m]
    d0: float  #: contact distance [m] (one lattice spacing)
    cutoff: float  #: rc = d0 + 5/tau [m]
    force_scale: float  #: F_c = F0 tau, the force at gap 1/tau is 0.58 F_c [N]
    walls: bool
    reason: str


def neighbour_skin(displacement: float) -> float:
    """Neighbour skin in lattice spacings for an expected displacement per step (in lattice
    spacings): the cheapest balance of list length against rebuilds (see SKIN_COST_RATIO)."""
    return min(SKIN_MAX, max(SKIN_MIN, math.sqrt(SKIN_COST_RATIO * displacement)))


def reference_velocity(scene: Scene) -> float:
    """Largest expected flow speed: fastest wall (or body's start) plus the body force's
    Poiseuille peak."""
    nu = scene.fluid.viscosity / scene.fluid.density
    g = scene.body_force
    g_parallel = math.hypot(g[0], g[1])
    wall = max(math.hypot(*scene.walls.top), math.hypot(*scene.walls.bottom))
    bodies = max((math.hypot(*b.velocity) for b in scene.bodies), default=0.0)
    return max(wall, bodies) + g_parallel * scene.domain.height**2 / (8.0 * nu)


#: the criterion of a body started at speed v: it asks c^2 ~ 1/delta^2, the others ~ 1/delta
BODY_START = "body start ((v/delta)^2)"


def sound_speed_criteria(scene: Scene, delta: float = DENSITY_VARIATION) -> dict[str, float]:
    """c^2 [m^2/s^2] that each of Morris et al.'s criteria asks for the density to vary by
    about ``delta``: the flow U^2/delta, a body force abs(g) H/delta, the viscous stresses
    nu U/(H delta), and a body started at speed v, which pushes the fluid like a piston and
    compresses it by v/c: (v/delta)^2."""
    u = reference_velocity(scene)
    nu = scene.fluid.viscosity / scene.fluid.density
    height = scene.domain.height
    g = math.hypot(*scene.body_force)
    v_start = max((math.hypot(*b.velocity) for b in scene.bodies), default=0.0)
    return {
        "velocity (U^2/delta)": u * u / delta,
        "body force (|g| H/delta)": g * height / delta,
        "viscosity (nu U/(H delta))": nu * u / (height * delta),
        BODY_START: (v_start / delta) ** 2,
    }


def density_variation(scene: Scene, c: float) -> float:
    """The relative density variation the criteria of :func:`sound_speed_criteria` expect
    at sound speed ``c``: max(U^2, abs(g) H, nu U/H)/c^2 and v/c for a body's start."""
    at_one = sound_speed_criteria(scene, 1.0)
    start = at_one.pop(BODY_START)
    return max(max(at_one.values()) / c**2, math.sqrt(start) / c)


def lubrication_sound_speed(
    viscosity: float, rest_density: float, radius: float, speed: float, dx: float
) -> float:
    """c [m/s] that keeps the density within DENSITY_VARIATION in the gap of one lattice
    spacing between bodies of radius ``radius`` approaching at ``speed``: the lubrication
    pressure 3 mu a v/(2 dx^2) over rho c^2."""
    return math.sqrt(
        3.0 * viscosity * radius * speed / (2.0 * dx * dx * rest_density * DENSITY_VARIATION)
    )


def sound_speed(scene: Scene) -> tuple[float, str]:
    """c from the scene, or the largest of :func:`sound_speed_criteria` at a 1 % density
    variation (DENSITY_VARIATION)."""
    if scene.fluid.sound_speed is not None:
        return scene.fluid.sound_speed, "given"
    candidates = sound_speed_criteria(scene)
    reason = max(candidates, key=candidates.__getitem__)
    if candidates[reason] <= 0.0:
        raise SceneError(
            f"{scene.source}: [fluid] sound_speed must be given: nothing moves the "
            "fluid (walls at rest, no body force), so no velocity sets it"
        )
    c = math.sqrt(candidates[reason])
    _require_ordinary(
        scene,
        "the speed of sound",
        c,
        f"from the {reason} criterion",
        "give [fluid] sound_speed or values of ordinary proportions",
    )
    return c, reason


def _require_ordinary(
    scene: Scene, what: str, value: float, origin: str, remedy: str, zero_ok: bool = False
) -> None:
    """SceneError unless a derived value is finite and positive (or 0 where allowed): values
    each inside the scene's bounds can still combine beyond double precision."""
    if math.isfinite(value) and (value > 0.0 or (zero_ok and value == 0.0)):
        return
    raise SceneError(
        f"{scene.source}: {what} {origin} comes out as {value!r}: the scene's "
        f"values are too far apart to compute with; {remedy}"
    )


def viscous_central_part(bulk_viscosity_ratio: float) -> float:
    """beta of the viscous term 1 - beta times the Morris term plus beta times its central form,
    for the bulk viscosity zeta = bulk_viscosity_ratio mu: the blend's kernel moments give
    mu lap v + 2 beta mu grad div v, the divergence of the Newtonian stress with the shear
    viscosity mu and zeta = (2 beta - 1/3) mu, so beta = (zeta/mu + 1/3)/2 (0 for -1/3, the
    Morris term; 1 for 5/3, the central form)."""
    return min(1.0, max(0.0, (bulk_viscosity_ratio + 1.0 / 3.0) / 2.0))


def time_step_limits(
    geometry: Geometry, c: float, rho0: float, mu: float, g: float, beta: float = 0.0
) -> dict[str, float]:
    """The three terms of eq. 26 [s]; with a central part beta of the viscous term, its limit
    divided by the blend's stiffness on the lattice (kernel.viscous_stiffness)."""
    h = geometry.smoothing_length
    limits = {"acoustic (0.25 h/c)": 0.25 * h / c}
    if beta == 0.0:
        limits["viscous (h^2 rho0/(8 mu))"] = h * h * rho0 / (8.0 * mu)
    else:
        s = viscous_stiffness(geometry.spacing, geometry.support, beta)
        limits[f"viscous (h^2 rho0/(8 mu s), s = {s:.3g})"] = h * h * rho0 / (8.0 * mu * s)
    if g > 0.0:
        limits["body force (sqrt(h/(16|g|)))"] = math.sqrt(h / (16.0 * g))
    return limits


def contact_time_step(contact: "ContactParameters", body_masses: Sequence[float]) -> float:
    """0.2 sqrt(M/k): k = F0 tau^2 e/(1-e)^2 the contact stiffness at a gap of 1/tau
    (e = exp(-1)), M the lightest body's mass; velocity Verlet is stable for omega dt < 2."""
    e = math.exp(-1.0)
    stiffness = contact.f0 * contact.tau**2 * e / (1.0 - e) ** 2
    if stiffness == 0.0:  # underflow: reported as a non-finite limit by the caller
        return math.inf
    return 0.2 * math.sqrt(min(body_masses) / stiffness)


def transport_pressure(scene: Scene, c: float) -> float:
    """p_b of the transport velocity [Pa]: the scene's, else ``8 rho0 c^2`` in a scene with
    bodies and 0 (off) without."""
    given = scene.fluid.transport_pressure
    if given is not None:
        return given
    with_bodies = bool(scene.bodies or scene.populations)
    return TRANSPORT_PRESSURE_FACTOR * scene.fluid.density * c * c if with_bodies else 0.0


def transport_shift(p_b: float, dt: float, rest_density: float, h: float) -> float:
    """The transport velocity's shift number ``p_b dt^2 / (rho0 h^2)``: the push of p_b moves a
    particle by ``dt^2/2 (p_b/rho0)`` times the kernel sum's gradient in a step, so this is
    the step's displacement in smoothing lengths per unit of the particles' disorder. Its
    size decides stability (the push overshoots as an explicit relaxation with too large a
    gain), p_b dt alone does not."""
    return p_b * dt * dt / (rest_density * h * h)


def background_pressure(scene: Scene, c: float, p_b: float) -> float:
    """p0 [Pa]: the scene's; else the hydrostatic head ``rho0 |g_z| H`` when the transport
    velocity carries the background pressure (``p_b > 0``), and at least
    ``0.05 rho0 c^2`` without it."""
    fluid = scene.fluid
    if fluid.background_pressure is not None:
        return fluid.background_pressure
    head = fluid.density * abs(scene.body_force[2]) * scene.domain.height
    if p_b > 0.0:
        return head
    return max(BACKGROUND_PRESSURE_FACTOR * fluid.density * c * c, head)


def choose_numerics(scene: Scene, geometry: Geometry) -> Numerics:
    fluid, run = scene.fluid, scene.run
    c, c_reason = sound_speed(scene)
    p_b = transport_pressure(scene, c)
    if fluid.transport_pressure is None and p_b > 0.0:
        _require_ordinary(
            scene,
            "the transport velocity's background pressure",
            p_b,
            f"{TRANSPORT_PRESSURE_FACTOR:g} rho0 c^2",
            "give [fluid] transport_pressure or a smaller sound speed",
        )
    p0 = background_pressure(scene, c, p_b)
    if fluid.background_pressure is None:
        _require_ordinary(
            scene,
            "the background pressure",
            p0,
            "rho0 |g_z| H" if p_b > 0.0 else "0.05 rho0 c^2 (or rho0 |g_z| H)",
            "give [fluid] background_pressure or a smaller sound speed",
            zero_ok=True,
        )
    n0 = geometry.lattice_number_density
    _require_ordinary(
        scene,
        "the particle mass",
        fluid.density / n0,
        "rho0 / n0",
        "give [domain] height and resolution of ordinary size",
    )
    body_mass = tuple((b.body.density or fluid.density) / n0 for b in geometry.bodies)
    contact = contact_parameters(scene, geometry) if len(geometry.bodies) >= 2 else None
    beta = viscous_central_part(fluid.bulk_viscosity_ratio)
    limits = time_step_limits(
        geometry, c, fluid.density, fluid.viscosity, math.hypot(*scene.body_force), beta
    )
    if contact is not None:
        masses = [m * b.n_particles for m, b in zip(body_mass, geometry.bodies)]
        limits["contact (0.2 sqrt(M/k))"] = contact_time_step(contact, masses)
    for name, value in limits.items():
        _require_ordinary(
            scene,
            f"the time step limit of the {name} term",
            value,
            "(eq. 26)",
            "give values of ordinary proportions",
        )
    limited_by = min(limits, key=limits.__getitem__)
    dt_max = limits[limited_by]
    if run.dt is not None:
        if run.dt > dt_max:
            raise SceneError(
                f"{scene.source}: [run] dt = {run.dt!r}: exceeds the stability "
                f"limit of eq. 26, {dt_max:.4g} s, set by the {limited_by} term"
            )
        dt_wanted = run.dt
    else:
        dt_wanted = DT_SAFETY * dt_max
    interval = (
        run.output_interval if run.output_interval is not None else (run.end_time / DEFAULT_OUTPUTS)
    )
    steps = run.end_time / dt_wanted
    if not steps <= MAX_STEPS:  # also inf
        raise SceneError(
            f"{scene.source}: [run] end_time = {run.end_time!r} at a time step of "
            f"{dt_wanted:.4g} s ({'given' if run.dt is not None else limited_by}) "
            f"is {steps:.4g} steps: LAMMPS runs at most {MAX_STEPS} steps at once; "
            "shorten the run or raise the time step"
        )
    # a whole number of steps per output, so outputs fall exactly on multiples of the interval
    output_every = max(1, math.ceil(interval / dt_wanted * (1.0 - 1e-12)))
    dt = interval / output_every
    n_steps = max(1, math.ceil(run.end_time / dt * (1.0 - 1e-12)))

    def whole_outputs(seconds: float) -> int:
        """An interval [s] as the nearest whole number (>= 1) of outputs."""
        return max(1, round(seconds / (output_every * dt)))

    if run.particles_interval is not None:
        if run.particles_interval < interval * (1.0 - 1e-9):
            raise SceneError(
                f"{scene.source}: [run] particles_interval = "
                f"{run.particles_interval!r}: shorter than the output interval, "
                f"{interval:.4g} s (the particle fields are computed at outputs)"
            )
        particles_outputs = whole_outputs(run.particles_interval)
    else:
        particles_outputs = 1
    if run.restart_interval is not None:
        restart_outputs = whole_outputs(run.restart_interval)
    else:
        restart_outputs = max(1, math.ceil(n_steps / output_every / DEFAULT_RESTARTS))
    skin = neighbour_skin(reference_velocity(scene) * dt / geometry.spacing) * geometry.spacing
    comm_cutoff = None
    if geometry.bodies:
        # fix rigid/small needs every atom of a body within the ghost cutoff of the body's
        # owner atom (the one nearest the body's centre): extent + a lattice spacing margin
        largest = max(b.extent for b in geometry.bodies) + 2.0 * geometry.spacing + skin
        comm_cutoff = max(largest, geometry.support + skin)
    return Numerics(
        mass=fluid.density / n0,
        rest_density=fluid.density,
        viscosity=fluid.viscosity,
        pair_viscosity=fluid.viscosity
        / mixed_viscous_lattice_factor(geometry.spacing, geometry.support, beta),
        viscous_central_part=beta,
        sound_speed=c,
        sound_speed_reason=c_reason,
        background_pressure=p0,
        transport_pressure=p_b,
        transport_shift=transport_shift(p_b, dt, fluid.density, geometry.smoothing_length),
        reference_velocity=reference_velocity(scene),
        dt=dt,
        dt_limits=limits,
        dt_limited_by=limited_by,
        n_steps=n_steps,
        output_every=output_every,
        restart_every=restart_outputs * output_every,
        particles_every=particles_outputs * output_every,
        skin=skin,
        comm_cutoff=comm_cutoff,
        body_mass=body_mass,
        contact=contact,
    )


def contact_parameters(scene: Scene, geometry: Geometry) -> ContactParameters:
    """Defaults of the exponential contact force, each with its reason.

    * tau = 2/dx: the force acts over about half a lattice spacing of the particle-level gap
      s = r - dx, i.e. when two bodies come closer than about one fluid layer;
    * F0 = F_c / tau with F_c the larger of the Stokes drag 6 pi mu a U of the largest body
      (radius a of its volume-equivalent sphere, U the reference velocity, or nu/a where that
      is larger: a viscous speed for bodies in fluid at rest) and its net weight
      ``|rho_b - rho| V |g|``: at a gap of 1/tau the contact force is 0.58 F_c, at a tenth of
      that 10 F_c, enough to stop bodies pushed together by the flow.
    """
    dx = geometry.spacing
    fluid = scene.fluid
    c = scene.contact
    tau = c.tau if c.tau is not None else 1.0 / (CONTACT_RANGE * dx)
    if c.f0 is not None:
        f0, reason = c.f0, "given"
        force_scale = f0 * tau
    else:
        nu = fluid.viscosity / fluid.density
        n0 = geometry.lattice_number_density
        g = math.hypot(*scene.body_force)
        drag = weight = 0.0
        for b in geometry.bodies:
            volume = b.n_particles / n0
            radius = (3.0 * volume / (4.0 * math.pi)) ** (1.0 / 3.0)
            speed = max(reference_velocity(scene), nu / radius)
            drag = max(drag, 6.0 * math.pi * fluid.viscosity * radius * speed)
            rho_b = b.body.density or fluid.density
            weight = max(weight, abs(rho_b - fluid.density) * volume * g)
        force_scale = max(drag, weight)
        reason = "net weight of the heaviest body" if weight > drag else "Stokes drag"
        f0 = force_scale / tau
    cutoff = dx + CONTACT_CUTOFF / tau
    half_box = 0.5 * min(geometry.lx, geometry.ly, geometry.height)
    if cutoff > half_box:
        raise SceneError(
            f"{scene.source}: [contact] tau = {tau!r}: the contact force reaches "
            f"d0 + {CONTACT_CUTOFF:g}/tau = {cutoff:.4g} m, more than half the box "
            f"({half_box:.4g} m); raise tau"
        )
    return ContactParameters(
        f0=f0, tau=tau, d0=dx, cutoff=cutoff, force_scale=force_scale, walls=c.walls, reason=reason
    )
