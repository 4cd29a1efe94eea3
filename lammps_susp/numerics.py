"""Numerical parameters of a run, derived from the scene and its geometry.

Defaults, each with its reason (model.md; Morris et al. 1997; the authors' HOOMD-blue code):

* particle mass ``m = rho0 / n0`` with ``n0`` the kernel sum on the full lattice, so the
  summed density is exactly ``rho0`` at rest (``m = rho0 dx^3`` would make it 0.09 % high);
* speed of sound ``c^2 = max(U^2, |g| H, nu U / H) / delta`` with ``delta = 0.01``: density
  varies by about ``delta`` (1 %); ``U`` is the largest expected velocity: the fastest wall
  plus the Poiseuille centre-line speed ``|g_parallel| H^2 / (8 nu)`` of the body force;
* background pressure ``p0 = 0.05 rho0 c^2``: five times the pressure fluctuation
  ``delta rho0 c^2``, so pressure stays positive; between 0 and ``0.25 rho0 c^2`` it changes
  nothing measurable (model.md);
* time step ``dt = 0.8 min(0.25 h/c, h^2 rho0/(8 mu), sqrt(h/(16 |g|)))`` (eq. 26, h = R/2)
  with a safety factor 0.8: the full viscous limit is unstable when the viscous term sees an
  extrapolated velocity (model.md), 0.8 of it is stable and converged;
* outputs every ``output_interval`` (``end_time/20`` by default): dt is rounded down so that
  an interval is a whole number of steps, and the run ends at the first step at or after
  ``end_time``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from .errors import SceneError
from .geometry import Geometry
from .scene import Scene

DENSITY_VARIATION = 0.01  #: delta: target relative density variation
BACKGROUND_PRESSURE_FACTOR = 0.05  #: p0 = factor * rho0 c^2
DT_SAFETY = 0.8  #: dt = DT_SAFETY * eq. 26 limit
DEFAULT_OUTPUTS = 20  #: outputs per run when output_interval is not given


@dataclass(frozen=True)
class Numerics:
    mass: float  #: mass of every particle [kg]
    rest_density: float  #: rho0 [kg/m^3]
    viscosity: float  #: mu [Pa s]
    sound_speed: float  #: c [m/s]
    sound_speed_reason: str  #: which criterion set c ("given" if from the scene)
    background_pressure: float  #: p0 [Pa]
    reference_velocity: float  #: U: largest expected flow speed [m/s]
    dt: float  #: time step actually used [s]
    dt_limits: dict[str, float] = field(default_factory=dict)  #: eq. 26 terms [s]
    dt_limited_by: str = ""  #: the eq. 26 term that sets the stability limit
    n_steps: int = 0
    output_every: int = 1  #: steps between outputs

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


def reference_velocity(scene: Scene) -> float:
    """Largest expected flow speed: fastest wall plus the body force's Poiseuille peak."""
    nu = scene.fluid.viscosity / scene.fluid.density
    g = scene.body_force
    g_parallel = math.hypot(g[0], g[1])
    wall = max(math.hypot(*scene.walls.top), math.hypot(*scene.walls.bottom))
    return wall + g_parallel * scene.domain.height**2 / (8.0 * nu)


def sound_speed(scene: Scene) -> tuple[float, str]:
    """c from the scene, or the Morris criteria with a 1 % density variation."""
    if scene.fluid.sound_speed is not None:
        return scene.fluid.sound_speed, "given"
    u = reference_velocity(scene)
    nu = scene.fluid.viscosity / scene.fluid.density
    height = scene.domain.height
    g = math.hypot(*scene.body_force)
    candidates = {
        "velocity (U^2/delta)": u * u / DENSITY_VARIATION,
        "body force (|g| H/delta)": g * height / DENSITY_VARIATION,
        "viscosity (nu U/(H delta))": nu * u / (height * DENSITY_VARIATION),
    }
    reason = max(candidates, key=candidates.get)
    if candidates[reason] <= 0.0:
        raise SceneError(f"{scene.source}: [fluid] sound_speed must be given: nothing moves the "
                         "fluid (walls at rest, no body force), so no velocity sets it")
    return math.sqrt(candidates[reason]), reason


def time_step_limits(geometry: Geometry, c: float, rho0: float, mu: float,
                     g: float) -> dict[str, float]:
    """The three terms of eq. 26 [s]."""
    h = geometry.smoothing_length
    limits = {
        "acoustic (0.25 h/c)": 0.25 * h / c,
        "viscous (h^2 rho0/(8 mu))": h * h * rho0 / (8.0 * mu),
    }
    if g > 0.0:
        limits["body force (sqrt(h/(16|g|)))"] = math.sqrt(h / (16.0 * g))
    return limits


def choose_numerics(scene: Scene, geometry: Geometry) -> Numerics:
    fluid, run = scene.fluid, scene.run
    c, c_reason = sound_speed(scene)
    p0 = (fluid.background_pressure if fluid.background_pressure is not None
          else BACKGROUND_PRESSURE_FACTOR * fluid.density * c * c)
    limits = time_step_limits(geometry, c, fluid.density, fluid.viscosity,
                              math.hypot(*scene.body_force))
    limited_by = min(limits, key=limits.get)
    dt_max = limits[limited_by]
    if run.dt is not None:
        if run.dt > dt_max:
            raise SceneError(f"{scene.source}: [run] dt = {run.dt!r}: exceeds the stability "
                             f"limit of eq. 26, {dt_max:.4g} s, set by the {limited_by} term")
        dt_wanted = run.dt
    else:
        dt_wanted = DT_SAFETY * dt_max
    interval = run.output_interval if run.output_interval is not None else (
        run.end_time / DEFAULT_OUTPUTS)
    # a whole number of steps per output, so outputs fall exactly on multiples of the interval
    output_every = max(1, math.ceil(interval / dt_wanted * (1.0 - 1e-12)))
    dt = interval / output_every
    n_steps = max(1, math.ceil(run.end_time / dt * (1.0 - 1e-12)))
    return Numerics(
        mass=fluid.density / geometry.lattice_number_density,
        rest_density=fluid.density,
        viscosity=fluid.viscosity,
        sound_speed=c,
        sound_speed_reason=c_reason,
        background_pressure=p0,
        reference_velocity=reference_velocity(scene),
        dt=dt,
        dt_limits=limits,
        dt_limited_by=limited_by,
        n_steps=n_steps,
        output_every=output_every,
    )
