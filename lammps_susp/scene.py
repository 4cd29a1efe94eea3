"""Scene files: TOML in SI units, loaded into frozen, validated data.

A scene says *what* is simulated (channel, fluid, walls, body force, run length); the numbers
of the method (lattice, mass, speed of sound, time step) are derived from it later
(:mod:`lammps_susp.geometry`, :mod:`lammps_susp.numerics`). Every value is checked here, and
a bad one raises :class:`SceneError` naming the file, table, key, value and what is allowed.

Every table and key is declared once in :data:`SCHEMA` (its description, kind, default and
limits); the reader takes the keys and their descriptions from there, and the manual's scene
reference is generated from it. In short (units in brackets; the defaults' reasons are on the
manual's Numerics page)::

    [scene]         name
    [domain]        lx, ly [m] periodic box lengths, height [m] gap between the walls,
                    resolution particles across the height
    [fluid]         density [kg/m^3], viscosity [Pa s] or reynolds,
                    optional sound_speed [m/s], background_pressure [Pa]
    [walls]         speed [m/s] (top +U, bottom -U along x) or top/bottom vectors
    [body_force]    acceleration = [gx, gy, gz] [m/s^2]
    [run]           end_time [s], optional dt [s], output_interval [s],
                    particles_interval [s], restart_interval [s]
"""

from __future__ import annotations

import copy
import difflib
import math
import re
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
#: largest resolution: a cube of that many particles across would hold 1e15 of them
MAX_RESOLUTION = 100_000
#: magnitudes of a scene's dimensional values (SI units): far beyond any physical scene on
#: both sides, and narrow enough that the derived quantities (dx^3, c^2, rho c^2, ...) of
#: values inside it stay ordinary double-precision numbers (no overflow, no subnormals)
MAGNITUDE_MIN, MAGNITUDE_MAX = 1e-30, 1e30
#: a scene name: it names the run's folder (runs/NAME-NNN) and appears in its files
NAME_PATTERN = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]*")
NAME_MAX_LENGTH = 100
#: most bodies one [[random_bodies]] entry may ask for by count, and tries per body
MAX_COUNT = 100_000
MAX_ATTEMPTS = 1_000_000
#: most points a points body may hold: each becomes a particle (LAMMPS needs about 1 kB each)
MAX_POINTS = 10_000_000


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
    #: background pressure p_b of the transport velocity [Pa] (Adami, Hu & Adams 2013: the
    #: fluid moves with v + dt/2 F~/m, F~ the force of p_b alone); 0: off; None: derived
    transport_pressure: float | None = None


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
    #: time between frames of the particle dump [s], rounded to outputs; None: every output
    particles_interval: float | None = None
    restart_interval: float | None = None  #: time between restart files [s]; None: ~end/20


SHAPES = ("sphere", "spheroid", "ellipsoid", "points")
Quaternion = tuple[float, float, float, float]


@dataclass(frozen=True, eq=False)
class Body:
    """A rigid body: its shape in its own frame, where it is and how it is turned.

    Half-axes (a, b, c) lie along the body's own x, y, z; the a-axis is the body's x-axis
    (a spheroid's symmetry axis). ``orientation`` is the unit quaternion (w, x, y, z) that
    turns the body frame into the lab frame.
    """

    index: int  #: position in the scene's [[bodies]] list, from 1
    shape: str  #: sphere, spheroid, ellipsoid or points
    half_axes: Vector  #: (a, b, c) [m]; for points: half the extent along the body axes
    center: Vector  #: [m]; z from the bottom wall's fluid-side surface
    orientation: Quaternion = (1.0, 0.0, 0.0, 0.0)
    density: float | None = None  #: [kg/m^3]; None: the fluid's (neutrally buoyant)
    points: Any = None  #: points bodies: (n, 3) body-frame coordinates [m], read-only
    points_file: str | None = None
    velocity: Vector = (0.0, 0.0, 0.0)  #: initial velocity of the centre of mass [m/s]

    @property
    def label(self) -> str:
        return f"body {self.index} ({self.shape})"


@dataclass(frozen=True)
class SizeSpec:
    """A half-axis: a fixed value, or a distribution to draw each body's from [m]."""

    kind: str  #: fixed, uniform or normal
    p1: float  #: the value; the minimum; the mean
    p2: float = 0.0  #: -; the maximum; the standard deviation (truncated at 3 of them)

    @property
    def smallest(self) -> float:
        return {"fixed": self.p1, "uniform": self.p1, "normal": self.p1 - 3.0 * self.p2}[self.kind]

    @property
    def mean(self) -> float:
        return {"fixed": self.p1, "uniform": 0.5 * (self.p1 + self.p2), "normal": self.p1}[
            self.kind
        ]

    def sample(self, rng) -> float:
        if self.kind == "fixed":
            return self.p1
        if self.kind == "uniform":
            return float(rng.uniform(self.p1, self.p2))
        while True:  # normal, truncated at 3 standard deviations
            x = float(rng.normal(self.p1, self.p2))
            if abs(x - self.p1) <= 3.0 * self.p2:
                return x


@dataclass(frozen=True, eq=False)
class Population:
    """Bodies of one shape and size distribution placed at random (``[[random_bodies]]``)."""

    index: int
    shape: str
    sizes: dict  #: radius, or a, b (spheroid), or a, b, c (ellipsoid): SizeSpec each
    count: int | None = None  #: number of bodies, or
    volume_fraction: float | None = None  #: of the fluid gap lx ly H, reached or just passed
    orientation: Quaternion | None = None  #: None: uniformly random
    density: float | None = None
    points: Any = None
    points_file: str | None = None

    @property
    def label(self) -> str:
        return f"[[random_bodies]] #{self.index}"


@dataclass(frozen=True)
class Placement:
    seed: int = 0  #: seed of the random placement (numpy default_rng)
    max_attempts: int = 2000  #: tries per body before giving up


@dataclass(frozen=True)
class Contact:
    """Exponential repulsion between bodies (pair style repulsion/exp); None: defaults."""

    f0: float | None = None  #: magnitude F0 [N m]
    tau: float | None = None  #: inverse range [1/m]
    walls: bool = False  #: bodies also repel the walls


@dataclass(frozen=True)
class Scene:
    name: str
    domain: Domain
    fluid: Fluid
    walls: Walls = field(default_factory=Walls)
    body_force: Vector = (0.0, 0.0, 0.0)  #: acceleration g on fluid (and bodies) [m/s^2]
    run: RunSettings = field(default_factory=lambda: RunSettings(end_time=1.0))
    bodies: tuple[Body, ...] = ()
    populations: tuple[Population, ...] = ()  #: random bodies, placed by the geometry
    placement: Placement = field(default_factory=Placement)
    contact: Contact = field(default_factory=Contact)
    initial_velocity: str = "rest"  #: fluid at rest, or "couette": the steady wall profile
    #: (bodies then start with the profile's velocity projected on rigid motion)
    source: str = "<scene>"  #: where the scene came from (file path)
    data: dict = field(default_factory=dict, compare=False, repr=False)  #: as read (TOML)

    def with_resolution(self, resolution: int, name: str | None = None) -> "Scene":
        """The same scene at another resolution, validated anew (bodies may get too thin)."""
        data = copy.deepcopy(self.data)
        data["domain"]["resolution"] = resolution
        if name is not None:
            data["scene"]["name"] = name
        return scene_from_dict(data, source=self.source)


# ---------------------------------------------------------------------------- reading


class _Table:
    """One TOML table being read: typed getters that name the file, table and key.

    ``known``: every key the table can hold; a key outside it that resembles a missing
    required key is named as unknown, with that key suggested."""

    def __init__(
        self,
        data: Any,
        table: str,
        source: str,
        label: str | None = None,
        known: tuple[str, ...] = (),
    ):
        self.table, self.source = table, source
        self.label = label or f"[{table}]"
        if not isinstance(data, dict):
            self.fail(f"{self.label} must be a table, got {type(data).__name__}")
        self.data = data
        self.known = known
        self.used: set[str] = set()

    def fail(self, message: str):
        raise SceneError(f"{self.source}: {message}")

    def _bad(self, key: str, value: Any, allowed: str):
        self.fail(f"{self.label} {key} = {_shown(value)}: {allowed}")

    def has(self, key: str) -> bool:
        return key in self.data

    def _unknown(self, key: Any, candidates) -> None:
        """Refuse an unknown key, with the nearest of ``candidates`` when one is close."""
        self.fail(f"{self.label} unknown key {_shown(key)} {_suggestion(key, candidates)}")

    def _get(self, key: str, required: bool, what: str):
        self.used.add(key)
        if key not in self.data:
            if required:
                strangers = [k for k in self.data if k not in self.known and k not in self.used]
                for k in strangers:
                    if difflib.get_close_matches(str(k), [key], n=1, cutoff=0.6):
                        self.fail(f"{self.label} unknown key {_shown(k)} (did you mean {key!r}?)")
                self.fail(f"{self.label} missing key '{key}' ({what})")
            return None
        return self.data[key]

    def _magnitude(self, key: str, value, what: str, signed: bool) -> None:
        if signed and value == 0.0:
            return
        if not MAGNITUDE_MIN <= abs(value) <= MAGNITUDE_MAX:
            zero = "0 or " if signed else ""
            self._bad(
                key,
                value,
                f"must be {zero}between {MAGNITUDE_MIN:g} and "
                f"{MAGNITUDE_MAX:g}{' in magnitude' if signed else ''} ({what}; SI units)",
            )

    def real(
        self, key: str, what: str, *, required=True, positive=True, default=None, bounded=True
    ):
        """A finite number; ``positive``: > 0; ``bounded``: its magnitude (unless 0) within
        MAGNITUDE_MIN..MAGNITUDE_MAX."""
        value = self._get(key, required, what)
        if value is None:
            return default
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self._bad(key, value, f"must be a number ({what})")
        try:
            value = float(value)
        except OverflowError:  # an integer beyond any float
            self._bad(key, value, f"must be finite ({what})")
        if not math.isfinite(value):
            self._bad(key, value, f"must be finite ({what})")
        if positive and value <= 0.0:
            self._bad(key, value, f"must be positive ({what})")
        if bounded:
            self._magnitude(key, value, what, signed=not positive)
        return value

    def integer(
        self,
        key: str,
        what: str,
        *,
        minimum: int,
        reason: str,
        maximum: int | None = None,
        maximum_reason: str = "",
    ):
        value = self._get(key, True, what)
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        if isinstance(value, bool) or not isinstance(value, int):
            self._bad(key, value, f"must be a whole number ({what})")
        if value < minimum:
            self._bad(key, value, f"must be at least {minimum} ({reason})")
        if maximum is not None and value > maximum:
            self._bad(key, value, f"must be at most {maximum} ({maximum_reason})")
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
        vector = tuple(float(x) for x in value)
        for x in vector:
            if x != 0.0 and not MAGNITUDE_MIN <= abs(x) <= MAGNITUDE_MAX:
                self._bad(
                    key,
                    value,
                    f"each component must be 0 or between {MAGNITUDE_MIN:g} "
                    f"and {MAGNITUDE_MAX:g} in magnitude ({what}; SI units)",
                )
        return vector

    def string(self, key: str, what: str) -> str:
        value = self._get(key, True, what)
        if not isinstance(value, str) or not value.strip():
            self._bad(key, value, f"must be a non-empty string ({what})")
        return value.strip()

    def finish(self) -> None:
        unknown = sorted(set(self.data) - self.used, key=str)
        if unknown:
            self._unknown(unknown[0], self.used)


def _suggestion(name: Any, candidates) -> str:
    """'(did you mean X?)' for the nearest of ``candidates``, else '(allowed: ...)'."""
    names = sorted(str(c) for c in candidates)
    close = difflib.get_close_matches(str(name), names, n=1, cutoff=0.6)
    if close:
        return f"(did you mean {close[0]!r}?)"
    return f"(allowed: {', '.join(names)})"


def _shown(value: Any) -> str:
    """A value for a one-line message: its repr, shortened when long."""
    text = repr(value)
    return text if len(text) <= 80 else text[:60] + " ... " + text[-12:]


@dataclass(frozen=True)
class Key:
    """One key of a scene table, declared once: the reader takes its description for its
    messages and the set of keys from here, and the manual's scene reference is generated
    from the same declarations (docs/_ext/scene_reference.py)."""

    what: str  #: what the value is, with its unit, as the error messages name it
    kind: str  #: the TOML value: number, whole number, string, [x, y, z], true or false, ...
    required: bool = False  #: must be given (some keys are required unless another is given)
    default: str = ""  #: what an absent key means
    allowed: str = ""  #: the checks beyond the kind, as the reader makes them


@dataclass(frozen=True)
class TableSpec:
    """One table of a scene file: what it holds, whether it is required, its keys."""

    what: str
    keys: dict  #: key name -> Key, in the order the manual lists them
    required: bool = False
    array: bool = False  #: an array of tables ([[bodies]])


_DIMENSIONAL = f"magnitude within {MAGNITUDE_MIN:g} to {MAGNITUDE_MAX:g}"
_DERIVED = "derived (see Numerics)"
_SHAPE_SPECS = {
    "shape": Key(
        f"one of {', '.join(SHAPES)}", "string", required=True, allowed=f"{', '.join(SHAPES)}"
    ),
    "radius": Key("sphere radius, m", "number", allowed=f"sphere only; > 0, {_DIMENSIONAL}"),
    "a": Key(
        "half-axis along the body's x (symmetry axis), m",
        "number",
        allowed="spheroid and ellipsoid; > 0",
    ),
    "b": Key(
        "half-axis along the body's y (equatorial), m",
        "number",
        allowed="spheroid and ellipsoid; > 0",
    ),
    "c": Key("half-axis along the body's z, m", "number", allowed="ellipsoid only; > 0"),
    "file": Key(
        "CSV or NPY file of body-frame coordinates, m",
        "string",
        allowed=f"points only; x, y, z per line (CSV with or without a header, or "
        f"whitespace), or a .npy array of shape (n, 3); at most {MAX_POINTS} "
        "points; a relative path is relative to the scene file",
    ),
    "theta": Key(
        "angle between the a-axis and e_y, rad",
        "number",
        default="0",
        allowed="any finite angle; not with quaternion",
    ),
    "phi": Key(
        "angle of the a-axis from e_z towards e_x, rad",
        "number",
        default="0",
        allowed="any finite angle; not with quaternion",
    ),
    "quaternion": Key(
        "[w, x, y, z]",
        "[w, x, y, z]",
        default="the body axes along the lab axes (without theta and phi)",
        allowed="four finite numbers, not all zero (normalised); not with theta/phi",
    ),
    "density": Key(
        "body density, kg/m^3",
        "number",
        default="the fluid's (neutrally buoyant)",
        allowed=f"> 0, {_DIMENSIONAL}",
    ),
}
#: every table of a scene file and every key each can hold (which of them apply may depend
#: on others, e.g. the shape)
SCHEMA = {
    "scene": TableSpec(
        "the scene's name",
        required=True,
        keys={
            "name": Key(
                "name of the scene",
                "string",
                required=True,
                allowed=f"at most {NAME_MAX_LENGTH} letters, digits and -_. starting "
                "with a letter or digit (it names the run's folder)",
            ),
        },
    ),
    "domain": TableSpec(
        "the channel: a box periodic along x (flow) and y (vorticity), walls "
        "closing it along z (gradient)",
        required=True,
        keys={
            "lx": Key(
                "box length along x, m",
                "number",
                required=True,
                allowed=f"> 0; at least 2 x {SUPPORT_FACTOR} dx; rounded to whole lattice spacings",
            ),
            "ly": Key(
                "box length along y, m",
                "number",
                required=True,
                allowed=f"> 0; at least 2 x {SUPPORT_FACTOR} dx; rounded to whole lattice spacings",
            ),
            "height": Key(
                "gap between the walls, m",
                "number",
                required=True,
                allowed=f"> 0, {_DIMENSIONAL}; between the walls' fluid-side surfaces",
            ),
            "resolution": Key(
                "particles across the height",
                "whole number",
                required=True,
                allowed=f"{MIN_RESOLUTION} to {MAX_RESOLUTION}; the lattice "
                "spacing is dx = height/resolution",
            ),
        },
    ),
    "fluid": TableSpec(
        "the Newtonian fluid",
        required=True,
        keys={
            "density": Key(
                "rest density, kg/m^3", "number", required=True, allowed=f"> 0, {_DIMENSIONAL}"
            ),
            "viscosity": Key(
                "dynamic viscosity, Pa s",
                "number",
                required=True,
                allowed="> 0; required unless reynolds is given, not with it",
            ),
            "reynolds": Key(
                "Re = rho U H / mu with U the wall speed",
                "number",
                default="(viscosity given instead)",
                allowed="> 0; needs moving walls; gives mu = rho U H / Re with U half "
                "the relative wall speed; not with viscosity",
            ),
            "sound_speed": Key(
                "numerical speed of sound, m/s",
                "number",
                default=_DERIVED,
                allowed=f"> 0, {_DIMENSIONAL}",
            ),
            "background_pressure": Key(
                "background pressure p0, Pa",
                "number",
                default=_DERIVED,
                allowed=">= 0 (it keeps the pressure positive)",
            ),
            "transport_pressure": Key(
                "background pressure p_b of the transport velocity, Pa",
                "number",
                default="rho0 c^2 with bodies, else 0 (off)",
                allowed=">= 0; > 0: the fluid moves with the transport velocity of that pressure",
            ),
            "initial_velocity": Key(
                "rest or couette",
                "string",
                default="rest",
                allowed=f"{', '.join(('rest', 'couette'))}: the fluid at rest, "
                "or the steady wall profile (bodies then start with "
                "its velocity projected on rigid motion)",
            ),
        },
    ),
    "walls": TableSpec(
        "the walls' velocities; without the table the walls are at rest",
        keys={
            "speed": Key(
                "wall speed U along x, m/s: top +U, bottom -U",
                "number",
                allowed="any sign or 0; not with top/bottom",
            ),
            "top": Key(
                "top wall velocity, m/s",
                "[x, y, z]",
                default="[0, 0, 0]",
                allowed="the z component 0 (walls move in their own plane)",
            ),
            "bottom": Key(
                "bottom wall velocity, m/s",
                "[x, y, z]",
                default="[0, 0, 0]",
                allowed="the z component 0 (walls move in their own plane)",
            ),
        },
    ),
    "body_force": TableSpec(
        "a uniform acceleration of the fluid (and the bodies)",
        keys={
            "acceleration": Key(
                "body-force acceleration [gx, gy, gz], m/s^2",
                "[x, y, z]",
                required=True,
                allowed=f"each component 0 or {_DIMENSIONAL}",
            ),
        },
    ),
    "run": TableSpec(
        "how long and how often",
        required=True,
        keys={
            "end_time": Key(
                "simulated time, s", "number", required=True, allowed=f"> 0, {_DIMENSIONAL}"
            ),
            "dt": Key(
                "time step, s",
                "number",
                default=_DERIVED,
                allowed="> 0; refused above the stability limits",
            ),
            "output_interval": Key(
                "simulated time between outputs, s",
                "number",
                default="end_time/20",
                allowed="> 0, at most end_time",
            ),
            "particles_interval": Key(
                "simulated time between frames of the particle dump, s",
                "number",
                default="output_interval",
                allowed="> 0, at most end_time, not below output_interval; "
                "rounded to whole outputs",
            ),
            "restart_interval": Key(
                "simulated time between restart files, s",
                "number",
                default="about end_time/20",
                allowed="> 0; rounded to whole outputs",
            ),
        },
    ),
    "bodies": TableSpec(
        "rigid bodies, any number",
        array=True,
        keys={
            **_SHAPE_SPECS,
            "center": Key(
                "centre of the body [x, y, z], m; z from the bottom wall",
                "[x, y, z]",
                required=True,
                allowed="at least one lattice spacing from the walls "
                "and the other bodies, surface to surface",
            ),
            "velocity": Key(
                "initial velocity of the body [vx, vy, vz], m/s", "[x, y, z]", default="[0, 0, 0]"
            ),
        },
    ),
    "random_bodies": TableSpec(
        "bodies placed at random, any number of entries",
        array=True,
        keys={
            **_SHAPE_SPECS,
            "count": Key(
                "number of bodies",
                "whole number",
                allowed=f"1 to {MAX_COUNT}; not with volume_fraction",
            ),
            "volume_fraction": Key(
                "solid volume fraction of the fluid gap",
                "number",
                allowed="> 0, below 0.5; of lx ly H, reached or just passed; not with count",
            ),
            "orientation": Key(
                "random or fixed",
                "string",
                default="random",
                allowed="random (uniform over all rotations) or fixed (with "
                "theta/phi or quaternion)",
            ),
        },
    ),
    "distribution": TableSpec(
        "a half-axis of [[random_bodies]] drawn at random: radius = { distribution = ..., ... }",
        keys={
            "distribution": Key(
                "uniform or normal",
                "string",
                required=True,
                allowed="uniform (min, max) or normal (mean, std)",
            ),
            "min": Key("smallest value, m", "number", allowed="uniform; > 0"),
            "max": Key("largest value, m", "number", allowed="uniform; > min"),
            "mean": Key("mean, m", "number", allowed="normal; > 0"),
            "std": Key(
                "standard deviation, m",
                "number",
                allowed="normal; >= 0 and mean - 3 std > 0 (truncated at 3 standard deviations)",
            ),
        },
    ),
    "placement": TableSpec(
        "the random placement",
        keys={
            "seed": Key(
                "seed of the random placement",
                "whole number",
                default="0",
                allowed=">= 0; the same seed gives the same suspension",
            ),
            "max_attempts": Key(
                "tries per body",
                "whole number",
                default=f"{Placement.max_attempts}",
                allowed=f"1 to {MAX_ATTEMPTS}",
            ),
        },
    ),
    "contact": TableSpec(
        "the repulsion between bodies (used with two or more)",
        keys={
            "f0": Key(
                "repulsion magnitude F0, N m",
                "number",
                default=_DERIVED,
                allowed=f"> 0, {_DIMENSIONAL}",
            ),
            "tau": Key(
                "inverse range of the repulsion, 1/m",
                "number",
                default=_DERIVED,
                allowed=f"> 0, {_DIMENSIONAL}",
            ),
            "walls": Key("true: bodies also repel the walls", "true or false", default="false"),
        },
    ),
}
_TABLES = tuple(name for name in SCHEMA if name != "distribution")
#: every key each table can hold
_KEYS = {name: tuple(spec.keys) for name, spec in SCHEMA.items()}


def _what(table: str, key: str) -> str:
    """A key's description, as its messages give it."""
    return SCHEMA[table].keys[key].what


INITIAL_VELOCITIES = ("rest", "couette")


def load_scene(path: str | Path) -> Scene:
    """Read and validate a scene file (TOML, SI units)."""
    path = Path(path)
    name = _shown_path(path)
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise SceneError(f"scene file '{name}' not found") from None
    except OSError as err:
        raise SceneError(f"scene file '{name}' cannot be read: {err.strerror}") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as err:
        line = raw[: err.start].count(b"\n") + 1
        raise SceneError(
            f"{name}: not UTF-8 text (byte {raw[err.start]:#04x} at line {line}): "
            "a scene file is TOML, which is UTF-8"
        ) from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise SceneError(f"{name}: not valid TOML: {err}") from None
    except RecursionError:  # arrays or tables nested thousands deep
        raise SceneError(f"{name}: not valid TOML: nested too deeply") from None
    return scene_from_dict(data, source=str(path))


def _shown_path(path: Path) -> str:
    """A path for messages and the rendered input's header: undecodable bytes and control
    characters escaped, so that it stays on one line."""
    text = str(path)
    if any(ch in text for ch in "\n\r") or any(
        ord(ch) < 32 or "\udc80" <= ch <= "\udcff" for ch in text
    ):
        return ascii(text)[1:-1]
    return text


def scene_from_dict(data: dict, source: str = "<scene>") -> Scene:
    """Validate a scene given as nested dictionaries (the structure of the TOML file)."""
    if not isinstance(data, dict):
        raise SceneError(f"{source}: a scene is a set of tables, got {type(data).__name__}")
    for name in data:
        if name not in _TABLES:
            raise SceneError(
                f"{source}: unknown table [{_shown(name)[1:-1]}] {_suggestion(name, _TABLES)}"
            )
    for name in ("scene", "domain", "fluid", "run"):
        if name not in data:
            raise SceneError(f"{source}: missing table [{name}]")

    t = _Table(data["scene"], "scene", source, known=_KEYS["scene"])
    name = t.string("name", _what("scene", "name"))
    if len(name) > NAME_MAX_LENGTH or not NAME_PATTERN.fullmatch(name):
        t._bad(
            "name",
            name,
            f"must be at most {NAME_MAX_LENGTH} letters, digits and -_. "
            "starting with a letter or digit (it names the run's folder)",
        )
    t.finish()

    domain = _read_domain(_Table(data["domain"], "domain", source, known=_KEYS["domain"]))
    walls = _read_walls(_Table(data.get("walls", {}), "walls", source, known=_KEYS["walls"]))
    fluid_table = _Table(data["fluid"], "fluid", source, known=_KEYS["fluid"])
    fluid_initial = _read_initial_velocity(fluid_table)
    fluid = _read_fluid(fluid_table, domain, walls)

    body_force = (0.0, 0.0, 0.0)
    if "body_force" in data:
        t = _Table(data["body_force"], "body_force", source, known=_KEYS["body_force"])
        body_force = t.vector("acceleration", _what("body_force", "acceleration"))
        t.finish()

    run = _read_run(_Table(data["run"], "run", source, known=_KEYS["run"]))
    bodies = _read_bodies(data.get("bodies", []), domain, source)
    populations = _read_populations(data.get("random_bodies", []), domain, source)
    placement = _read_placement(
        _Table(data.get("placement", {}), "placement", source, known=_KEYS["placement"])
    )
    contact = _read_contact(
        _Table(data.get("contact", {}), "contact", source, known=_KEYS["contact"])
    )
    initial = fluid_initial
    return Scene(
        name=name,
        domain=domain,
        fluid=fluid,
        walls=walls,
        body_force=body_force,
        run=run,
        bodies=bodies,
        populations=populations,
        placement=placement,
        contact=contact,
        initial_velocity=initial,
        source=source,
        data=copy.deepcopy(data),
    )


def _read_domain(t: _Table) -> Domain:
    lx = t.real("lx", _what("domain", "lx"))
    ly = t.real("ly", _what("domain", "ly"))
    height = t.real("height", _what("domain", "height"))
    resolution = t.integer(
        "resolution",
        _what("domain", "resolution"),
        minimum=MIN_RESOLUTION,
        reason=f"twice the kernel support of {SUPPORT_FACTOR} lattice spacings, so the middle "
        "of the channel is resolved",
        maximum=MAX_RESOLUTION,
        maximum_reason="a cube of that many particles across would hold 1e15 of them",
    )
    t.finish()
    dx = height / resolution
    shortest = 2.0 * SUPPORT_FACTOR * dx
    for key, value in (("lx", lx), ("ly", ly)):
        if round(value / dx) * dx < shortest * (1.0 - 1e-12):
            t.fail(
                f"[domain] {key} = {value!r}: too short for the kernel support; must be at "
                f"least 2 x {SUPPORT_FACTOR} dx = {shortest:.6g} m at dx = {dx:.6g} m"
            )
    return Domain(lx=lx, ly=ly, height=height, resolution=resolution)


def _read_walls(t: _Table) -> Walls:
    if t.has("speed") and (t.has("top") or t.has("bottom")):
        t.fail("[walls] give either speed or top/bottom velocities, not both")
    if t.has("speed"):
        u = t.real("speed", _what("walls", "speed"), positive=False)
        walls = Walls(top=(u, 0.0, 0.0), bottom=(-u, 0.0, 0.0))
    else:
        zero = (0.0, 0.0, 0.0)
        top = t.vector("top", _what("walls", "top"), required=False, default=zero)
        bottom = t.vector("bottom", _what("walls", "bottom"), required=False, default=zero)
        for key, vec in (("top", top), ("bottom", bottom)):
            if vec[2] != 0.0:
                t.fail(
                    f"[walls] {key} = {list(vec)!r}: the z component must be 0 (walls move "
                    "in their own plane)"
                )
        walls = Walls(top=top, bottom=bottom)
    t.used.update({"speed", "top", "bottom"})
    t.finish()
    return walls


def _read_fluid(t: _Table, domain: Domain, walls: Walls) -> Fluid:
    density = t.real("density", _what("fluid", "density"))
    if t.has("viscosity") and t.has("reynolds"):
        t.fail("[fluid] give either viscosity or reynolds, not both")
    reynolds = None
    if t.has("reynolds"):
        reynolds = t.real("reynolds", _what("fluid", "reynolds"))
        speed = walls.reference_speed
        if speed == 0.0:
            t.fail(
                "[fluid] reynolds needs moving walls (Re = rho U H / mu with U half the "
                "relative wall speed); give viscosity instead"
            )
        viscosity = density * speed * domain.height / reynolds
        if not MAGNITUDE_MIN <= viscosity <= MAGNITUDE_MAX:
            t._bad(
                "reynolds",
                reynolds,
                f"gives the viscosity rho U H / Re = {viscosity:.4g} "
                f"Pa s, outside {MAGNITUDE_MIN:g} to {MAGNITUDE_MAX:g} (SI units)",
            )
    else:
        viscosity = t.real("viscosity", _what("fluid", "viscosity"))
    t.used.update({"viscosity", "reynolds"})
    sound_speed = t.real("sound_speed", _what("fluid", "sound_speed"), required=False)
    background = t.real(
        "background_pressure", _what("fluid", "background_pressure"), required=False, positive=False
    )
    if background is not None and background < 0.0:
        t.fail(
            f"[fluid] background_pressure = {background!r}: must be >= 0 (it keeps the "
            "pressure positive)"
        )
    transport = t.real(
        "transport_pressure", _what("fluid", "transport_pressure"), required=False, positive=False
    )
    if transport is not None and transport < 0.0:
        t.fail(f"[fluid] transport_pressure = {transport!r}: must be >= 0 (0: off)")
    t.finish()
    return Fluid(
        density=density,
        viscosity=viscosity,
        sound_speed=sound_speed,
        background_pressure=background,
        reynolds=reynolds,
        transport_pressure=transport,
    )


def _read_run(t: _Table) -> RunSettings:
    end_time = t.real("end_time", _what("run", "end_time"))
    dt = t.real("dt", _what("run", "dt"), required=False)
    interval = t.real("output_interval", _what("run", "output_interval"), required=False)
    if interval is not None and interval > end_time:
        t.fail(f"[run] output_interval = {interval!r}: must not exceed end_time = {end_time!r}")
    particles = t.real("particles_interval", _what("run", "particles_interval"), required=False)
    if particles is not None and particles > end_time:
        t.fail(f"[run] particles_interval = {particles!r}: must not exceed end_time = {end_time!r}")
    restart = t.real("restart_interval", _what("run", "restart_interval"), required=False)
    t.finish()
    return RunSettings(
        end_time=end_time,
        dt=dt,
        output_interval=interval,
        particles_interval=particles,
        restart_interval=restart,
    )


def _read_initial_velocity(t: _Table) -> str:
    value = t._get("initial_velocity", False, _what("fluid", "initial_velocity"))
    if value is None:
        return "rest"
    if value not in INITIAL_VELOCITIES:
        t._bad("initial_velocity", value, f"must be one of {', '.join(INITIAL_VELOCITIES)}")
    return value


# ---------------------------------------------------------------------------- bodies


def _read_bodies(entries: Any, domain: Domain, source: str) -> tuple[Body, ...]:
    if isinstance(entries, dict):
        raise SceneError(f"{source}: bodies must be an array of tables: write [[bodies]]")
    if not isinstance(entries, list):
        raise SceneError(f"{source}: bodies must be an array of tables ([[bodies]])")
    return tuple(_read_body(entry, k + 1, domain, source) for k, entry in enumerate(entries))


_SIZE_KEYS = {"sphere": ("radius",), "spheroid": ("a", "b"), "ellipsoid": ("a", "b", "c")}


def _read_shape(t: _Table, distributions: bool):
    """shape, half-axis specs (SizeSpec per key), points and their file."""
    shape = t._get("shape", True, _what("bodies", "shape"))
    if shape not in SHAPES:
        t._bad("shape", shape, f"unknown shape (allowed: {', '.join(SHAPES)})")
    what = {key: _what("bodies", key) for key in ("radius", "a", "b", "c")}
    if shape == "points":
        name = t.string("file", _what("bodies", "file"))
        points = _read_points(t, name)
        half = 0.5 * (points.max(axis=0) - points.min(axis=0))
        return shape, {k: SizeSpec("fixed", float(v)) for k, v in zip("abc", half)}, points, name
    sizes = {}
    for key in _SIZE_KEYS[shape]:
        value = t.data.get(key)
        if distributions and isinstance(value, dict):
            t.used.add(key)
            sizes[key] = _read_distribution(t, key, value, what[key])
        else:
            sizes[key] = SizeSpec("fixed", t.real(key, what[key]))
    return shape, sizes, None, None


def _read_distribution(t: _Table, key: str, value: dict, what: str) -> SizeSpec:
    d = _Table(value, t.table, t.source, label=f"{t.label} {key}", known=_KEYS["distribution"])
    kind = d._get("distribution", True, "uniform or normal")
    if kind == "uniform":
        lo, hi = d.real("min", what), d.real("max", what)
        if hi <= lo:
            d.fail(f"{d.label}: max = {hi!r} must exceed min = {lo!r}")
        spec = SizeSpec("uniform", lo, hi)
    elif kind == "normal":
        mean, std = d.real("mean", what), d.real("std", what, positive=False)
        if std < 0.0 or mean - 3.0 * std <= 0.0:
            d.fail(
                f"{d.label}: std = {std!r} must be >= 0 and leave mean - 3 std > 0 (the "
                "distribution is truncated at 3 standard deviations)"
            )
        spec = SizeSpec("normal", mean, std)
    else:
        d._bad("distribution", kind, "must be uniform or normal")
    d.finish()
    return spec


def _half_axes(shape: str, values: dict) -> Vector:
    if shape == "sphere":
        return (values["radius"],) * 3
    if shape == "spheroid":
        return (values["a"], values["b"], values["b"])
    return (values["a"], values["b"], values["c"])


def _check_thickness(
    t: _Table, shape: str, thinnest_half_axis: float, dx: float, what: str = ""
) -> None:
    thinnest = 2.0 * thinnest_half_axis + (dx if shape == "points" else 0.0)
    if thinnest < 2.0 * dx * (1.0 - 1e-12):
        kind = "extent" if shape == "points" else "axis"
        t.fail(
            f"{t.label} is too thin to resolve: its thinnest {kind}{what} is {thinnest:.4g} "
            f"m, less than two lattice spacings (2 dx = {2 * dx:.4g} m)"
        )


def _read_body(data: Any, index: int, domain: Domain, source: str) -> Body:
    t = _Table(data, "bodies", source, label=f"[[bodies]] #{index}", known=_KEYS["bodies"])
    shape, sizes, points, points_file = _read_shape(t, distributions=False)
    half_axes = (
        _half_axes(shape, {k: v.p1 for k, v in sizes.items()})
        if shape != "points"
        else tuple(sizes[k].p1 for k in "abc")
    )
    center = t.vector("center", _what("bodies", "center"))
    orientation = _read_orientation(t)
    density = t.real("density", _what("bodies", "density"), required=False)
    velocity = t.vector(
        "velocity", _what("bodies", "velocity"), required=False, default=(0.0, 0.0, 0.0)
    )
    t.finish()
    _check_thickness(t, shape, min(half_axes), domain.spacing)
    return Body(
        index=index,
        shape=shape,
        half_axes=half_axes,
        center=center,
        orientation=orientation,
        density=density,
        points=points,
        points_file=points_file,
        velocity=velocity,
    )


def _read_populations(entries: Any, domain: Domain, source: str) -> tuple[Population, ...]:
    if isinstance(entries, dict) or not isinstance(entries, list):
        raise SceneError(
            f"{source}: random_bodies must be an array of tables: write [[random_bodies]]"
        )
    return tuple(_read_population(e, k + 1, domain, source) for k, e in enumerate(entries))


def _read_population(data: Any, index: int, domain: Domain, source: str) -> Population:
    t = _Table(
        data,
        "random_bodies",
        source,
        label=f"[[random_bodies]] #{index}",
        known=_KEYS["random_bodies"],
    )
    shape, sizes, points, points_file = _read_shape(t, distributions=True)
    if t.has("count") == t.has("volume_fraction"):
        t.fail(f"{t.label} give either count or volume_fraction")
    count = fraction = None
    if t.has("count"):
        count = t.integer(
            "count",
            _what("random_bodies", "count"),
            minimum=1,
            reason="at least one body",
            maximum=MAX_COUNT,
            maximum_reason="random placement is quadratic in the number of bodies",
        )
    else:
        fraction = t.real("volume_fraction", _what("random_bodies", "volume_fraction"))
        if fraction >= 0.5:
            t._bad(
                "volume_fraction",
                fraction,
                "must be below 0.5 (random placement of "
                "separated bodies cannot reach denser packings)",
            )
    orientation = None
    value = t._get("orientation", False, _what("random_bodies", "orientation"))
    if value not in (None, "random", "fixed"):
        t._bad("orientation", value, "must be random or fixed (with theta/phi or quaternion)")
    if value == "fixed":
        orientation = _read_orientation(t)
    else:
        t.used.update({"theta", "phi", "quaternion"})
        for key in ("theta", "phi", "quaternion"):
            if key in t.data:
                t.fail(f'{t.label} {key} needs orientation = "fixed"')
    density = t.real("density", _what("bodies", "density"), required=False)
    t.finish()
    smallest = min(spec.smallest for spec in sizes.values())
    _check_thickness(t, shape, smallest, domain.spacing, " (smallest drawn)")
    return Population(
        index=index,
        shape=shape,
        sizes=sizes,
        count=count,
        volume_fraction=fraction,
        orientation=orientation,
        density=density,
        points=points,
        points_file=points_file,
    )


def _read_placement(t: _Table) -> Placement:
    value = t._get("seed", False, _what("placement", "seed"))
    if value is not None and (isinstance(value, bool) or not isinstance(value, int) or value < 0):
        t._bad("seed", value, "must be a whole number >= 0")
    attempts = t._get("max_attempts", False, _what("placement", "max_attempts"))
    if attempts is not None and (
        isinstance(attempts, bool)
        or not isinstance(attempts, int)
        or not 1 <= attempts <= MAX_ATTEMPTS
    ):
        t._bad("max_attempts", attempts, f"must be a whole number from 1 to {MAX_ATTEMPTS}")
    t.finish()
    return Placement(seed=value or 0, max_attempts=attempts or Placement.max_attempts)


def _read_points(t: _Table, name: str):
    import numpy as np

    try:
        base = Path(t.source).parent if Path(t.source).is_file() else Path.cwd()
        path = (base / name) if not Path(name).is_absolute() else Path(name)
        found = path.is_file()
    except (OSError, ValueError) as err:  # e.g. a NUL byte in the name
        t._bad("file", name, f"points file cannot be opened: {err}")
    if not found:
        t._bad("file", name, f"points file not found ({_shown_path(path)})")
    try:
        if path.suffix.lower() == ".npy":
            points = _read_points_npy(t, name, path)
        else:
            points = _read_points_text(t, name, path)
    except (OSError, ValueError, EOFError) as err:
        t._bad("file", name, f"points file cannot be read: {str(err).splitlines()[0]}")
    if points.size == 0:
        t._bad("file", name, "points file holds no points")
    if points.ndim != 2 or points.shape[1] != 3:
        t._bad("file", name, f"points file must hold rows of x, y, z; got shape {points.shape}")
    if not np.all(np.isfinite(points)):
        t._bad("file", name, "points file holds non-finite coordinates")
    if np.abs(points).max() > MAGNITUDE_MAX:
        t._bad("file", name, f"points file holds coordinates beyond {MAGNITUDE_MAX:g} m")
    points = points.copy()
    points.flags.writeable = False
    return points


def _read_points_npy(t: _Table, name: str, path: Path):
    """A .npy array of shape (n, 3), integers or floats; its header is checked before the
    data are read."""
    import numpy as np

    array = np.load(path, mmap_mode="r", allow_pickle=False)
    if array.dtype.kind not in "iuf":
        t._bad(
            "file",
            name,
            f"points file holds values of type {array.dtype}, not numbers: "
            "a .npy array of floats (or integers), shape (n, 3)",
        )
    if array.ndim != 2 or array.shape[1] != 3:
        t._bad("file", name, f"points file must hold rows of x, y, z; got shape {array.shape}")
    if array.shape[0] > MAX_POINTS:
        t._bad(
            "file",
            name,
            f"points file holds {array.shape[0]} points, more than "
            f"{MAX_POINTS} (each is a particle)",
        )
    return np.array(array, dtype=float)


def _read_points_text(t: _Table, name: str, path: Path):
    """CSV or whitespace-separated x, y, z per line; '#' comment lines and one header line
    allowed."""
    from array import array

    import numpy as np

    values = array("d")
    first = True
    with open(path, encoding="utf-8") as handle:
        for number, line in enumerate(handle, 1):
            text = line.strip()
            if not text or text.startswith("#"):
                continue
            fields = text.replace(",", " ").split()
            try:
                row = [float(x) for x in fields]
            except ValueError:
                if first:  # a header line
                    first = False
                    continue
                bad = next(x for x in fields if not _is_number(x))
                t._bad(
                    "file",
                    name,
                    f"points file cannot be read: line {number}: {_shown(bad)} is not a number",
                )
            first = False
            if len(row) != 3:
                t._bad(
                    "file",
                    name,
                    f"points file must hold rows of x, y, z; line {number} "
                    f"holds {len(row)} value(s)",
                )
            if len(values) >= 3 * MAX_POINTS:
                t._bad(
                    "file",
                    name,
                    f"points file holds more than {MAX_POINTS} points (each is a particle)",
                )
            values.extend(row)
    return np.frombuffer(values, dtype=float).reshape(-1, 3)


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _read_orientation(t: _Table) -> Quaternion:
    has_angles = t.has("theta") or t.has("phi")
    if has_angles and t.has("quaternion"):
        t.fail(f"{t.label} give either theta/phi or a quaternion, not both")
    if t.has("quaternion"):
        value = t._get("quaternion", True, _what("bodies", "quaternion"))
        if (
            not isinstance(value, list)
            or len(value) != 4
            or any(
                isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x)
                for x in value
            )
        ):
            t._bad("quaternion", value, "must be a list of four finite numbers [w, x, y, z]")
        norm = math.hypot(*value)  # no overflow for large components
        if norm < 1e-12:
            t._bad("quaternion", value, "has zero length: it gives no orientation")
        return tuple(float(x) / norm for x in value)
    t.used.update({"quaternion"})
    if not has_angles:
        t.used.update({"theta", "phi"})
        return (1.0, 0.0, 0.0, 0.0)
    theta = t.real(
        "theta",
        _what("bodies", "theta"),
        required=False,
        positive=False,
        default=0.0,
        bounded=False,
    )
    phi = t.real(
        "phi", _what("bodies", "phi"), required=False, positive=False, default=0.0, bounded=False
    )
    return quaternion_from_angles(theta, phi)


def quaternion_from_angles(theta: float, phi: float) -> Quaternion:
    """Unit quaternion of R = R_y(phi) R_x(theta) B0 (w, x, y, z).

    B0 turns the body's x, y, z axes onto e_y, e_z, e_x (the a-axis along the vorticity: theta
    = 0); R_x(theta) tilts the a-axis from e_y towards e_z, R_y(phi) turns it about e_y from
    e_z towards e_x. The a-axis ends along (sin theta sin phi, cos theta, sin theta cos phi).
    """

    def mul(p, q):
        w1, x1, y1, z1 = p
        w2, x2, y2, z2 = q
        return (
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
        )

    b0 = (0.5, 0.5, 0.5, 0.5)  # rotation by 120 degrees about (1,1,1): x->y, y->z, z->x
    rx = (math.cos(theta / 2), math.sin(theta / 2), 0.0, 0.0)
    ry = (math.cos(phi / 2), 0.0, math.sin(phi / 2), 0.0)
    q = mul(ry, mul(rx, b0))
    norm = math.sqrt(sum(x * x for x in q))
    return tuple(x / norm for x in q)


def _read_contact(t: _Table) -> Contact:
    f0 = t.real("f0", _what("contact", "f0"), required=False)
    tau = t.real("tau", _what("contact", "tau"), required=False)
    walls = t._get("walls", False, _what("contact", "walls"))
    if walls is not None and not isinstance(walls, bool):
        t._bad("walls", walls, "must be true or false")
    t.finish()
    return Contact(f0=f0, tau=tau, walls=bool(walls))
