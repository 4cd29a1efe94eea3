"""Scene files: TOML in SI units, loaded into frozen, validated data.

A scene says *what* is simulated (channel, fluid, walls, body force, run length); the numbers
of the method (lattice, mass, speed of sound, time step) are derived from it later
(:mod:`lammps_susp.geometry`, :mod:`lammps_susp.numerics`). Every value is checked here, and
a bad one raises :class:`SceneError` naming the file, table, key, value and what is allowed.

Tables and keys (units in brackets; defaults and their reasons in the README):

``[scene]``       ``name``
``[domain]``      ``lx, ly`` [m] periodic box lengths, ``height`` [m] gap between the walls,
                  ``resolution`` particles across the height
``[fluid]``       ``density`` [kg/m^3], ``viscosity`` [Pa s] or ``reynolds``,
                  optional ``sound_speed`` [m/s], ``background_pressure`` [Pa]
``[walls]``       ``speed`` [m/s] (top +U, bottom -U along x) or ``top``/``bottom`` vectors
``[body_force]``  ``acceleration = [gx, gy, gz]`` [m/s^2]
``[run]``         ``end_time`` [s], optional ``dt`` [s], ``output_interval`` [s]
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .errors import SceneError
from .kernel import SUPPORT_FACTOR

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

Vector = tuple[float, float, float]

#: smallest resolution: twice the kernel support, so that the middle of the channel has
#: particles whose support touches neither wall
MIN_RESOLUTION = math.ceil(2 * SUPPORT_FACTOR)


@dataclass(frozen=True)
class Domain:
    lx: float  #: box length along x, the flow direction [m] (periodic)
    ly: float  #: box length along y, the vorticity direction [m] (periodic)
    height: float  #: gap between the walls' fluid-side surfaces along z [m]
    resolution: int  #: particles across the height; lattice spacing dx = height/resolution

    @property
    def spacing(self) -> float:
        return self.height / self.resolution


@dataclass(frozen=True)
class Fluid:
    density: float  #: rest density rho0 [kg/m^3]
    viscosity: float  #: dynamic viscosity mu [Pa s]
    sound_speed: float | None = None  #: numerical speed of sound c [m/s]; None: derived
    background_pressure: float | None = None  #: p0 [Pa]; None: derived from c
    reynolds: float | None = None  #: the Reynolds number the viscosity came from, if given


@dataclass(frozen=True)
class Walls:
    top: Vector = (0.0, 0.0, 0.0)  #: velocity of the top wall [m/s]
    bottom: Vector = (0.0, 0.0, 0.0)  #: velocity of the bottom wall [m/s]

    @property
    def reference_speed(self) -> float:
        """Half the relative wall speed: U of Couette flow with walls at +-U [m/s]."""
        return 0.5 * math.dist(self.top, self.bottom)


@dataclass(frozen=True)
class RunSettings:
    end_time: float  #: simulated time [s]
    dt: float | None = None  #: time step [s]; None: from eq. 26 with a safety factor
    output_interval: float | None = None  #: time between outputs [s]; None: end_time/20


@dataclass(frozen=True)
class Scene:
    name: str
    domain: Domain
    fluid: Fluid
    walls: Walls = field(default_factory=Walls)
    body_force: Vector = (0.0, 0.0, 0.0)  #: acceleration g on fluid (and bodies) [m/s^2]
    run: RunSettings = field(default_factory=lambda: RunSettings(end_time=1.0))
    source: str = "<scene>"  #: where the scene came from (file path)


# ---------------------------------------------------------------------------- reading


class _Table:
    """One TOML table being read: typed getters that name the file, table and key."""

    def __init__(self, data: Any, table: str, source: str):
        self.table, self.source = table, source
        if not isinstance(data, dict):
            self.fail(f"[{table}] must be a table, got {type(data).__name__}")
        self.data = data
        self.used: set[str] = set()

    def fail(self, message: str):
        raise SceneError(f"{self.source}: {message}")

    def _bad(self, key: str, value: Any, allowed: str):
        self.fail(f"[{self.table}] {key} = {value!r}: {allowed}")

    def has(self, key: str) -> bool:
        return key in self.data

    def _get(self, key: str, required: bool, what: str):
        self.used.add(key)
        if key not in self.data:
            if required:
                self.fail(f"[{self.table}] missing key '{key}' ({what})")
            return None
        return self.data[key]

    def real(self, key: str, what: str, *, required=True, positive=True, default=None):
        value = self._get(key, required, what)
        if value is None:
            return default
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self._bad(key, value, f"must be a number ({what})")
        value = float(value)
        if not math.isfinite(value):
            self._bad(key, value, f"must be finite ({what})")
        if positive and value <= 0.0:
            self._bad(key, value, f"must be positive ({what})")
        return value

    def integer(self, key: str, what: str, *, minimum: int, reason: str):
        value = self._get(key, True, what)
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        if isinstance(value, bool) or not isinstance(value, int):
            self._bad(key, value, f"must be a whole number ({what})")
        if value < minimum:
            self._bad(key, value, f"must be at least {minimum} ({reason})")
        return value

    def vector(self, key: str, what: str, *, required=True, default=None) -> Vector | None:
        value = self._get(key, required, what)
        if value is None:
            return default
        if not isinstance(value, list) or len(value) != 3:
            self._bad(key, value, f"must be a list of three numbers ({what})")
        for x in value:
            if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
                self._bad(key, value, f"must be a list of three finite numbers ({what})")
        return tuple(float(x) for x in value)

    def string(self, key: str, what: str) -> str:
        value = self._get(key, True, what)
        if not isinstance(value, str) or not value.strip():
            self._bad(key, value, f"must be a non-empty string ({what})")
        return value.strip()

    def finish(self) -> None:
        unknown = sorted(set(self.data) - self.used)
        if unknown:
            allowed = ", ".join(sorted(self.used))
            self.fail(f"[{self.table}] unknown key '{unknown[0]}' (allowed: {allowed})")


_TABLES = ("scene", "domain", "fluid", "walls", "body_force", "run")


def load_scene(path: str | Path) -> Scene:
    """Read and validate a scene file (TOML, SI units)."""
    path = Path(path)
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise SceneError(f"scene file '{path}' not found") from None
    except OSError as err:
        raise SceneError(f"scene file '{path}' cannot be read: {err.strerror}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise SceneError(f"{path}: not valid TOML: {err}") from None
    return scene_from_dict(data, source=str(path))


def scene_from_dict(data: dict, source: str = "<scene>") -> Scene:
    """Validate a scene given as nested dictionaries (the structure of the TOML file)."""
    for name in data:
        if name in ("bodies", "contact"):
            raise SceneError(f"{source}: [{name}] is not supported yet: this version simulates "
                             "single-phase flow between walls")
        if name not in _TABLES:
            raise SceneError(f"{source}: unknown table [{name}] (allowed: {', '.join(_TABLES)})")
    for name in ("scene", "domain", "fluid", "run"):
        if name not in data:
            raise SceneError(f"{source}: missing table [{name}]")

    t = _Table(data["scene"], "scene", source)
    name = t.string("name", "name of the scene")
    t.finish()

    domain = _read_domain(_Table(data["domain"], "domain", source))
    walls = _read_walls(_Table(data.get("walls", {}), "walls", source))
    fluid = _read_fluid(_Table(data["fluid"], "fluid", source), domain, walls)

    body_force = (0.0, 0.0, 0.0)
    if "body_force" in data:
        t = _Table(data["body_force"], "body_force", source)
        body_force = t.vector("acceleration", "body-force acceleration [gx, gy, gz], m/s^2")
        t.finish()

    run = _read_run(_Table(data["run"], "run", source))
    return Scene(name=name, domain=domain, fluid=fluid, walls=walls, body_force=body_force,
                 run=run, source=source)


def _read_domain(t: _Table) -> Domain:
    lx = t.real("lx", "box length along x, m")
    ly = t.real("ly", "box length along y, m")
    height = t.real("height", "gap between the walls, m")
    resolution = t.integer(
        "resolution", "particles across the height", minimum=MIN_RESOLUTION,
        reason=f"twice the kernel support of {SUPPORT_FACTOR} lattice spacings, so the middle "
               "of the channel is resolved")
    t.finish()
    dx = height / resolution
    shortest = 2.0 * SUPPORT_FACTOR * dx
    for key, value in (("lx", lx), ("ly", ly)):
        if round(value / dx) * dx < shortest * (1.0 - 1e-12):
            t.fail(f"[domain] {key} = {value!r}: too short for the kernel support; must be at "
                   f"least 2 x {SUPPORT_FACTOR} dx = {shortest:.6g} m at dx = {dx:.6g} m")
    return Domain(lx=lx, ly=ly, height=height, resolution=resolution)


def _read_walls(t: _Table) -> Walls:
    if t.has("speed") and (t.has("top") or t.has("bottom")):
        t.fail("[walls] give either speed or top/bottom velocities, not both")
    if t.has("speed"):
        u = t.real("speed", "wall speed U along x, m/s: top +U, bottom -U", positive=False)
        walls = Walls(top=(u, 0.0, 0.0), bottom=(-u, 0.0, 0.0))
    else:
        zero = (0.0, 0.0, 0.0)
        top = t.vector("top", "top wall velocity, m/s", required=False, default=zero)
        bottom = t.vector("bottom", "bottom wall velocity, m/s", required=False, default=zero)
        for key, vec in (("top", top), ("bottom", bottom)):
            if vec[2] != 0.0:
                t.fail(f"[walls] {key} = {list(vec)!r}: the z component must be 0 (walls move "
                       "in their own plane)")
        walls = Walls(top=top, bottom=bottom)
    t.used.update({"speed", "top", "bottom"})
    t.finish()
    return walls


def _read_fluid(t: _Table, domain: Domain, walls: Walls) -> Fluid:
    density = t.real("density", "rest density, kg/m^3")
    if t.has("viscosity") and t.has("reynolds"):
        t.fail("[fluid] give either viscosity or reynolds, not both")
    reynolds = None
    if t.has("reynolds"):
        reynolds = t.real("reynolds", "Re = rho U H / mu with U the wall speed")
        speed = walls.reference_speed
        if speed == 0.0:
            t.fail("[fluid] reynolds needs moving walls (Re = rho U H / mu with U half the "
                   "relative wall speed); give viscosity instead")
        viscosity = density * speed * domain.height / reynolds
    else:
        viscosity = t.real("viscosity", "dynamic viscosity, Pa s")
    t.used.update({"viscosity", "reynolds"})
    sound_speed = t.real("sound_speed", "numerical speed of sound, m/s", required=False)
    background = t.real("background_pressure", "background pressure p0, Pa", required=False,
                        positive=False)
    if background is not None and background < 0.0:
        t.fail(f"[fluid] background_pressure = {background!r}: must be >= 0 (it keeps the "
               "pressure positive)")
    t.finish()
    return Fluid(density=density, viscosity=viscosity, sound_speed=sound_speed,
                 background_pressure=background, reynolds=reynolds)


def _read_run(t: _Table) -> RunSettings:
    end_time = t.real("end_time", "simulated time, s")
    dt = t.real("dt", "time step, s", required=False)
    interval = t.real("output_interval", "simulated time between outputs, s", required=False)
    if interval is not None and interval > end_time:
        t.fail(f"[run] output_interval = {interval!r}: must not exceed end_time = {end_time!r}")
    t.finish()
    return RunSettings(end_time=end_time, dt=dt, output_interval=interval)
