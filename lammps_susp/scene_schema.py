"""The scene file's schema: every table and key declared once, as pydantic models.

Each key is one field: its TOML type (an annotated type below: :data:`Number`,
:data:`Dimensional`, :data:`Whole`, :data:`Vector`, ...), unit, default, limits (``gt``,
``ge``, ``le``, ``lt``) and description. Rules that tie keys together (viscosity or reynolds,
the keys a shape needs, an interval within the run) are model validators. From these models

* :func:`validate` checks a scene as read from TOML and turns pydantic's errors into the
  package's one-line :class:`~lammps_susp.errors.SceneError` (file, ``[table] key = value``,
  what is allowed; an unknown key with the nearest valid one suggested);
* the manual's scene reference is generated (``docs/_ext/scene_reference.py``);
* :func:`json_schema` gives a JSON Schema for editors (``docs/scene.schema.json``;
  ``python -m lammps_susp.scene_schema`` prints it).

:mod:`lammps_susp.scene` then resolves the validated tables into the frozen scene the rest of
the package reads (derived values, points files, checks that need the lattice spacing).

Why pydantic (v2) rather than attrs + cattrs: a field's limits written once as ``gt``/``ge``/
``le`` are both checked and emitted as JSON Schema keywords (``exclusiveMinimum``, ...), and
``model_json_schema`` gives the editors' schema with the descriptions, where attrs + cattrs
have no JSON Schema of their own; ``extra="forbid"`` reports every unknown key with its
location; the errors are structured (type, location, input, limits) and so can be worded in
the package's own form.
"""

from __future__ import annotations

import difflib
import json
import math
import re
import types
import typing
from dataclasses import dataclass
from typing import Annotated, Any, Literal, Union

from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Discriminator,
    Field,
    Tag,
    ValidationError,
    model_validator,
)
from pydantic.fields import FieldInfo
from pydantic.json_schema import GenerateJsonSchema
from pydantic_core import PydanticCustomError, core_schema

from .errors import SceneError
from .kernel import SUPPORT_FACTOR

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
#: largest volume fraction random placement is asked to reach
MAX_VOLUME_FRACTION = 0.5

SHAPES = ("sphere", "spheroid", "ellipsoid", "points")
INITIAL_VELOCITIES = ("rest", "couette")
DISTRIBUTIONS = ("uniform", "normal")
DEFAULT_MAX_ATTEMPTS = 2000

# ---------------------------------------------------------------------------- value types
# Each type checks the TOML value itself (booleans are not numbers, integers beyond any float
# are not finite, ...) so that the messages say what a scene file can hold; the limits are
# the fields' own (gt, ge, ...), checked by pydantic after these.


@dataclass(frozen=True)
class Kind:
    """The TOML value a type takes, as the manual names it."""

    name: str


@dataclass(frozen=True)
class Magnitude:
    """A dimensional value: its magnitude (unless 0, when ``signed``) within MAGNITUDE_MIN to
    MAGNITUDE_MAX."""

    signed: bool


def _error(error_type: str, template: str, **context: Any) -> PydanticCustomError:
    return PydanticCustomError(error_type, template, context or None)


def _number(value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise _error("number", "must be a number")
    try:
        value = float(value)
    except OverflowError:  # an integer beyond any float
        raise _error("finite", "must be finite") from None
    if not math.isfinite(value):
        raise _error("finite", "must be finite")
    return value


def _dimensional(value: Any) -> float:
    """A number whose magnitude, if it is positive, is within MAGNITUDE_MIN to MAGNITUDE_MAX
    (the key's limits, checked next, refuse 0 and negative values: "must be positive")."""
    value = _number(value)
    if value > 0.0 and not MAGNITUDE_MIN <= value <= MAGNITUDE_MAX:
        raise _error("magnitude", "must be between the magnitudes")
    return value


def _signed(value: Any) -> float:
    """A number that is 0 or whose magnitude is within MAGNITUDE_MIN to MAGNITUDE_MAX."""
    value = _number(value)
    if value != 0.0 and not MAGNITUDE_MIN <= abs(value) <= MAGNITUDE_MAX:
        raise _error("signed_magnitude", "must be 0 or between the magnitudes")
    return value


def _whole(value: Any) -> int:
    if isinstance(value, float) and value.is_integer():
        value = int(value)
    if isinstance(value, bool) or not isinstance(value, int):
        raise _error("whole", "must be a whole number")
    return value


def _text(value: Any) -> str:
    if not isinstance(value, str) or not value.strip():
        raise _error("text", "must be a non-empty string")
    return value.strip()


def _flag(value: Any) -> bool:
    if not isinstance(value, bool):
        raise _error("flag", "must be true or false")
    return value


def _vector(value: Any) -> tuple[float, float, float]:
    if not isinstance(value, list) or len(value) != 3:
        raise _error("vector", "must be a list of three numbers")
    for x in value:
        if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
            raise _error("vector_finite", "must be a list of three finite numbers")
    vector = (float(value[0]), float(value[1]), float(value[2]))
    for x in vector:
        if x != 0.0 and not MAGNITUDE_MIN <= abs(x) <= MAGNITUDE_MAX:
            raise _error("vector_magnitude", "each component must be 0 or within the magnitudes")
    return vector


def _quaternion(value: Any) -> tuple[float, float, float, float]:
    if (
        not isinstance(value, list)
        or len(value) != 4
        or any(
            isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x)
            for x in value
        )
    ):
        raise _error("quaternion", "must be a list of four finite numbers [w, x, y, z]")
    if math.hypot(*value) < 1e-12:  # hypot: no overflow for large components
        raise _error("quaternion_zero", "has zero length: it gives no orientation")
    return (float(value[0]), float(value[1]), float(value[2]), float(value[3]))


#: any finite number (an angle)
Number = Annotated[float, BeforeValidator(_number), Kind("number")]
#: a dimensional value in SI units, its magnitude within MAGNITUDE_MIN to MAGNITUDE_MAX
Dimensional = Annotated[float, BeforeValidator(_dimensional), Kind("number"), Magnitude(False)]
#: a dimensional value that may also be 0
SignedDimensional = Annotated[float, BeforeValidator(_signed), Kind("number"), Magnitude(True)]
#: an integer (or a float with an integral value)
Whole = Annotated[int, BeforeValidator(_whole), Kind("whole number")]
#: a non-empty string, surrounding blanks removed
Text = Annotated[str, BeforeValidator(_text), Kind("string")]
Flag = Annotated[bool, BeforeValidator(_flag), Kind("true or false")]
#: three finite numbers, each 0 or within the magnitudes
Vector = Annotated[
    tuple[float, float, float], BeforeValidator(_vector), Kind("[x, y, z]"), Magnitude(True)
]
Quaternion = Annotated[
    tuple[float, float, float, float], BeforeValidator(_quaternion), Kind("[w, x, y, z]")
]

# ---------------------------------------------------------------------------- declaring keys

#: the default of a key without one: required
REQUIRED: Any = ...
DERIVED = "derived (see Numerics)"


def key(
    description: str,
    default: Any = REQUIRED,
    *,
    unit: str | None = None,
    default_text: str | None = None,
    notes: str = "",
    reasons: dict[str, str] | None = None,
    messages: dict[str, str] | None = None,
    shapes: tuple[str, ...] | None = None,
    distributions: tuple[str, ...] | None = None,
    schema: dict[str, Any] | None = None,
    **limits: Any,
) -> Any:
    """One key of a table, declared once.

    ``description`` and ``unit``: what the value is ("rest density", "kg/m^3"); the messages
    name it as "rest density, kg/m^3". ``default``: the value an absent key takes
    (``REQUIRED``: none), ``default_text`` what it means when that is not the value itself
    (``None``: derived). ``limits``: pydantic's ``gt``, ``ge``, ``lt``, ``le``, ...;
    ``reasons``: why a limit is there, given in its message (by pydantic error type, e.g.
    ``greater_than_equal``); ``messages``: a message that replaces the usual one for an error
    type. ``notes``: what else is allowed, checked by the table's rules. ``shapes`` /
    ``distributions``: the shapes or distributions the key belongs to (and is required for).
    ``schema``: JSON Schema keywords for the editors that pydantic does not give.
    """
    what = f"{description}, {unit}" if unit else description
    extra: dict[str, Any] = dict(schema or {})
    if unit:
        extra["unit"] = unit
    # private entries (a leading _) are for the messages and the manual; json_schema() drops
    # them from the editors' schema
    for name, value in (
        ("_default", default_text),
        ("_notes", notes),
        ("_reasons", reasons),
        ("_messages", messages),
        ("_shapes", list(shapes) if shapes else None),
        ("_distributions", list(distributions) if distributions else None),
    ):
        if value:
            extra[name] = value
    if "default_factory" in limits:
        return Field(description=what, json_schema_extra=extra, **limits)
    return Field(default, description=what, json_schema_extra=extra, **limits)


def meta(info: FieldInfo, name: str, default: Any = None) -> Any:
    """An entry of a field's declaration (unit, _notes, _reasons, ...)."""
    extra = info.json_schema_extra
    return extra.get(name, default) if isinstance(extra, dict) else default


class Table(BaseModel):
    """A table of a scene file: frozen, and an unknown key is an error."""

    model_config = ConfigDict(extra="forbid", frozen=True)


def _value_error(key_name: str, value: Any, allowed: str) -> PydanticCustomError:
    """``key = value: allowed``, raised by a table's rule."""
    return _error("scene_value", "{allowed}", key=key_name, value=value, allowed=allowed)


def _rule_error(message: str) -> PydanticCustomError:
    """A rule about the table as a whole; the message follows the table's name."""
    return _error("scene_rule", "{message}", message=message)


def _missing_error(key_name: str) -> PydanticCustomError:
    return _error("missing_key", "missing key {key}", key=key_name)


def _unknown_error(key_name: str, candidates: list[str]) -> PydanticCustomError:
    return _error("unknown_key", "unknown key {key}", key=key_name, candidates=candidates)


# ---------------------------------------------------------------------------- tables


class SceneTable(Table):
    """the scene's name"""

    name: Annotated[
        Text,
        Field(max_length=NAME_MAX_LENGTH, pattern=f"^{NAME_PATTERN.pattern}$"),
    ] = key(
        "name of the scene",
        # the pattern checked above, for the editors (pydantic leaves out the JSON Schema
        # pattern of a string that a function has checked first)
        schema={"pattern": f"^{NAME_PATTERN.pattern}$"},
        notes="letters, digits and -_., starting with a letter or digit (it names the run's "
        "folder)",
        messages=dict.fromkeys(
            ("too_long", "string_too_long", "string_pattern_mismatch"),
            f"must be at most {NAME_MAX_LENGTH} letters, digits and -_. starting with a "
            "letter or digit (it names the run's folder)",
        ),
    )


class DomainTable(Table):
    """the channel: a box periodic along x (flow) and y (vorticity), walls closing it along z
    (gradient)"""

    lx: Dimensional = key(
        "box length along x",
        unit="m",
        gt=0,
        notes=f"at least 2 x {SUPPORT_FACTOR} dx; rounded to whole lattice spacings",
    )
    ly: Dimensional = key(
        "box length along y",
        unit="m",
        gt=0,
        notes=f"at least 2 x {SUPPORT_FACTOR} dx; rounded to whole lattice spacings",
    )
    height: Dimensional = key(
        "gap between the walls",
        unit="m",
        gt=0,
        notes="between the walls' fluid-side surfaces",
    )
    resolution: Whole = key(
        "particles across the height",
        ge=MIN_RESOLUTION,
        le=MAX_RESOLUTION,
        notes="the lattice spacing is dx = height/resolution",
        reasons={
            "greater_than_equal": f"twice the kernel support of {SUPPORT_FACTOR} lattice "
            "spacings, so the middle of the channel is resolved",
            "less_than_equal": "a cube of that many particles across would hold 1e15 of them",
        },
    )

    @model_validator(mode="after")
    def _kernel_fits(self) -> DomainTable:
        dx = self.height / self.resolution
        shortest = 2.0 * SUPPORT_FACTOR * dx
        for name in ("lx", "ly"):
            value = getattr(self, name)
            if round(value / dx) * dx < shortest * (1.0 - 1e-12):
                raise _value_error(
                    name,
                    value,
                    f"too short for the kernel support; must be at least 2 x {SUPPORT_FACTOR} "
                    f"dx = {shortest:.6g} m at dx = {dx:.6g} m",
                )
        return self


class FluidTable(Table):
    """the Newtonian fluid"""

    density: Dimensional = key("rest density", unit="kg/m^3", gt=0)
    viscosity: Dimensional | None = key(
        "dynamic viscosity",
        None,
        unit="Pa s",
        gt=0,
        default_text="required unless reynolds is given",
        notes="not with reynolds",
    )
    reynolds: Dimensional | None = key(
        "Re = rho U H / mu with U the wall speed",
        None,
        gt=0,
        default_text="(viscosity given instead)",
        notes="needs moving walls; gives mu = rho U H / Re with U half the relative wall "
        "speed; not with viscosity",
    )
    sound_speed: Dimensional | None = key(
        "numerical speed of sound", None, unit="m/s", gt=0, default_text=DERIVED
    )
    background_pressure: SignedDimensional | None = key(
        "background pressure p0",
        None,
        unit="Pa",
        ge=0,
        default_text=DERIVED,
        reasons={"greater_than_equal": "it keeps the pressure positive"},
    )
    transport_pressure: SignedDimensional | None = key(
        "background pressure p_b of the transport velocity",
        None,
        unit="Pa",
        ge=0,
        default_text=f"{DERIVED}: 8 rho0 c^2 with bodies, else 0 (off)",
        notes="> 0: the fluid moves with the transport velocity of that pressure; "
        "check prints its shift number p_b dt^2/(rho0 h^2) and warns above 0.62",
        reasons={"greater_than_equal": "0: off"},
    )
    bulk_viscosity_ratio: Number = key(
        "the viscous term's bulk viscosity over the shear viscosity, zeta/mu",
        -1.0 / 3.0,
        ge=-1.0 / 3.0,
        le=5.0 / 3.0,
        default_text="-1/3: the Morris term alone",
        notes="the viscous term is 1 - beta times the Morris term plus beta times its central "
        "form, beta = (zeta/mu + 1/3)/2 (pair keyword viscous mixed beta; 5/3: the central "
        "form alone); the time step's viscous limit is shorter by the blend's largest rate on the "
        "lattice over the Morris term's (1.49 at 1/3)",
        reasons={
            "greater_than_equal": "-1/3 is the Morris term alone",
            "less_than_equal": "5/3 is the central form alone",
        },
    )
    initial_velocity: Literal["rest", "couette"] = key(
        "rest or couette",
        "rest",
        notes="the fluid at rest, or the steady wall profile (bodies then start with its "
        "velocity projected on rigid motion)",
    )

    @model_validator(mode="after")
    def _viscosity_or_reynolds(self) -> FluidTable:
        given = self.model_fields_set
        if "viscosity" in given and "reynolds" in given:
            raise _rule_error("give either viscosity or reynolds, not both")
        if "viscosity" not in given and "reynolds" not in given:
            raise _missing_error("viscosity")
        return self


class WallsTable(Table):
    """the walls' velocities; without the table the walls are at rest"""

    speed: SignedDimensional | None = key(
        "wall speed U along x (top +U, bottom -U)",
        None,
        unit="m/s",
        default_text="(top and bottom given instead)",
        notes="any sign or 0; not with top/bottom",
    )
    top: Vector = key(
        "top wall velocity",
        (0.0, 0.0, 0.0),
        unit="m/s",
        notes="the z component 0 (walls move in their own plane)",
    )
    bottom: Vector = key(
        "bottom wall velocity",
        (0.0, 0.0, 0.0),
        unit="m/s",
        notes="the z component 0 (walls move in their own plane)",
    )

    @model_validator(mode="after")
    def _in_plane(self) -> WallsTable:
        given = self.model_fields_set
        if "speed" in given and ("top" in given or "bottom" in given):
            raise _rule_error("give either speed or top/bottom velocities, not both")
        for name in ("top", "bottom"):
            vector = getattr(self, name)
            if vector[2] != 0.0:
                raise _value_error(
                    name,
                    list(vector),
                    "the z component must be 0 (walls move in their own plane)",
                )
        return self

    def velocities(self) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        """The top and bottom walls' velocities [m/s]."""
        if self.speed is not None:
            return (self.speed, 0.0, 0.0), (-self.speed, 0.0, 0.0)
        return self.top, self.bottom


class BodyForceTable(Table):
    """a uniform acceleration of the fluid (and the bodies)"""

    acceleration: Vector = key("body-force acceleration [gx, gy, gz]", unit="m/s^2")


class RunTable(Table):
    """how long and how often"""

    end_time: Dimensional = key("simulated time", unit="s", gt=0)
    dt: Dimensional | None = key(
        "time step",
        None,
        unit="s",
        gt=0,
        default_text=DERIVED,
        notes="refused above the stability limits",
    )
    output_interval: Dimensional | None = key(
        "simulated time between outputs",
        None,
        unit="s",
        gt=0,
        default_text="end_time/20",
        notes="at most end_time",
    )
    particles_interval: Dimensional | None = key(
        "simulated time between frames of the particle dump",
        None,
        unit="s",
        gt=0,
        default_text="output_interval",
        notes="at most end_time, not below output_interval; rounded to whole outputs",
    )
    restart_interval: Dimensional | None = key(
        "simulated time between restart files",
        None,
        unit="s",
        gt=0,
        default_text="about end_time/20",
        notes="rounded to whole outputs",
    )

    @model_validator(mode="after")
    def _within_the_run(self) -> RunTable:
        for name in ("output_interval", "particles_interval"):
            value = getattr(self, name)
            if value is not None and value > self.end_time:
                raise _value_error(name, value, f"must not exceed end_time = {self.end_time!r}")
        return self


# the keys of a body's shape, shared by [[bodies]] and [[random_bodies]] (whose half-axes may
# also be drawn from a distribution): their declarations, used by both tables
_SHAPE: dict[str, Any] = dict(
    description=f"one of {', '.join(SHAPES)}",
    messages={"literal_error": f"unknown shape (allowed: {', '.join(SHAPES)})"},
)
_RADIUS: dict[str, Any] = dict(description="sphere radius", unit="m", shapes=("sphere",))
_A: dict[str, Any] = dict(
    description="half-axis along the body's x (symmetry axis)",
    unit="m",
    shapes=("spheroid", "ellipsoid"),
)
_B: dict[str, Any] = dict(
    description="half-axis along the body's y (equatorial)",
    unit="m",
    shapes=("spheroid", "ellipsoid"),
)
_C: dict[str, Any] = dict(
    description="half-axis along the body's z", unit="m", shapes=("ellipsoid",)
)
_FILE: dict[str, Any] = dict(
    description="CSV or NPY file of body-frame coordinates",
    unit="m",
    shapes=("points",),
    notes="x, y, z per line (CSV with or without a header, or whitespace), or a .npy array "
    f"of shape (n, 3); at most {MAX_POINTS} points; a relative path is relative to the "
    "scene file",
)
_THETA: dict[str, Any] = dict(
    description="angle between the a-axis and e_y",
    unit="rad",
    default_text="0",
    notes="any finite angle; not with quaternion",
)
_PHI: dict[str, Any] = dict(
    description="angle of the a-axis from e_z towards e_x",
    unit="rad",
    default_text="0",
    notes="any finite angle; not with quaternion",
)
_QUATERNION: dict[str, Any] = dict(
    description="orientation: the unit quaternion [w, x, y, z] from the body frame to the lab",
    default_text="the body axes along the lab axes (without theta and phi)",
    notes="not all zero (normalised); not with theta/phi",
)
_DENSITY: dict[str, Any] = dict(
    description="body density",
    unit="kg/m^3",
    default_text="the fluid's (neutrally buoyant)",
)
_SAMPLING: dict[str, Any] = dict(
    description="which lattice sites become the body's particles: centre or moments",
    default="centre",
    shapes=("sphere", "spheroid", "ellipsoid"),
    notes="centre: the sites inside the shape at the given centre; moments: the sites inside "
    "it with its centre moved within its lattice cell (by 0 or half a lattice spacing along "
    "each axis) to where they best reproduce the shape's second moment of volume",
    messages={"literal_error": "must be centre or moments"},
)
_SIZE_KEYS = ("radius", "a", "b", "c", "file")


def _check_shape_keys(table: Table, shape: str) -> None:
    """The keys of the body's shape given, and no key of another shape."""
    fields = type(table).model_fields
    given = table.model_fields_set
    for name in _SIZE_KEYS:
        if shape in meta(fields[name], "_shapes") and name not in given:
            raise _missing_error(name)
    theirs = [n for n in fields if shape not in meta(fields[n], "_shapes", [shape])]
    for name in sorted(given & set(theirs)):
        raise _unknown_error(name, keys_of(type(table), {"shape": shape}))


def keys_of(model: type[Table], entry: Any) -> list[str]:
    """The keys an entry of a table can hold: for a body, those of its shape; for a drawn
    half-axis, those of its distribution; else all the table's keys."""
    fields = model.model_fields
    if not isinstance(entry, dict):
        return list(fields)
    if "shape" in fields and entry.get("shape") in SHAPES:
        shape = entry["shape"]
        return [n for n in fields if shape in meta(fields[n], "_shapes", [shape])]
    if "distribution" in fields and entry.get("distribution") in DISTRIBUTIONS:
        kind = entry["distribution"]
        return [n for n in fields if kind in meta(fields[n], "_distributions", [kind])]
    return list(fields)


def _owners_schema(schema: dict[str, Any], model: type[BaseModel]) -> None:
    """JSON Schema of the keys that belong to some shapes (or distributions) only: for each
    shape, the keys it requires and those it refuses, so that an editor knows them too."""
    fields = model.model_fields
    selector, entry, values = (
        ("shape", "_shapes", SHAPES)
        if "shape" in fields
        else ("distribution", "_distributions", DISTRIBUTIONS)
    )
    cases = []
    for value in values:
        owned = {n: meta(f, entry) for n, f in fields.items() if meta(f, entry)}
        # an owned key with a default (sampling) is allowed for its owners, not required
        needed = [n for n, owners in owned.items() if value in owners and fields[n].default is None]
        cases.append(
            {
                "if": {"properties": {selector: {"const": value}}, "required": [selector]},
                "then": {
                    "required": needed,
                    "properties": {n: False for n, owners in owned.items() if value not in owners},
                },
            }
        )
    schema["allOf"] = cases


def _check_angles(table: Table) -> None:
    given = table.model_fields_set
    if ("theta" in given or "phi" in given) and "quaternion" in given:
        raise _rule_error("give either theta/phi or a quaternion, not both")


class BodyTable(Table):
    """rigid bodies, any number"""

    model_config = ConfigDict(json_schema_extra=_owners_schema)

    shape: Literal["sphere", "spheroid", "ellipsoid", "points"] = key(**_SHAPE)
    radius: Dimensional | None = key(default=None, gt=0, **_RADIUS)
    a: Dimensional | None = key(default=None, gt=0, **_A)
    b: Dimensional | None = key(default=None, gt=0, **_B)
    c: Dimensional | None = key(default=None, gt=0, **_C)
    file: Text | None = key(default=None, **_FILE)
    theta: Number | None = key(default=None, **_THETA)
    phi: Number | None = key(default=None, **_PHI)
    quaternion: Quaternion | None = key(default=None, **_QUATERNION)
    density: Dimensional | None = key(default=None, gt=0, **_DENSITY)
    sampling: Literal["moments", "centre"] = key(**_SAMPLING)
    center: Vector = key(
        "centre of the body [x, y, z] (z from the bottom wall)",
        unit="m",
        notes="at least one lattice spacing from the walls and the other bodies, surface to "
        "surface",
    )
    velocity: Vector = key("initial velocity of the body [vx, vy, vz]", (0.0, 0.0, 0.0), unit="m/s")

    @model_validator(mode="after")
    def _keys_of_the_shape(self) -> BodyTable:
        _check_shape_keys(self, self.shape)
        _check_angles(self)
        return self


class DistributionTable(Table):
    """a half-axis of [[random_bodies]] drawn at random: radius = { distribution = ..., ... }"""

    model_config = ConfigDict(json_schema_extra=_owners_schema)

    distribution: Literal["uniform", "normal"] = key(
        "uniform or normal",
        notes="uniform (min, max) or normal (mean, std)",
        messages={"literal_error": "must be uniform or normal"},
    )
    min: Dimensional | None = key(
        "smallest value", None, unit="m", gt=0, distributions=("uniform",)
    )
    max: Dimensional | None = key(
        "largest value", None, unit="m", gt=0, distributions=("uniform",), notes="> min"
    )
    mean: Dimensional | None = key("mean", None, unit="m", gt=0, distributions=("normal",))
    std: SignedDimensional | None = key(
        "standard deviation",
        None,
        unit="m",
        distributions=("normal",),
        notes=">= 0 and mean - 3 std > 0 (truncated at 3 standard deviations)",
    )

    @model_validator(mode="after")
    def _parameters(self) -> DistributionTable:
        fields = type(self).model_fields
        given = self.model_fields_set
        own = [n for n in fields if self.distribution in meta(fields[n], "_distributions", ())]
        for name in own:
            if name not in given:
                raise _missing_error(name)
        for name in sorted(given - {"distribution", *own}):
            raise _unknown_error(
                name, keys_of(DistributionTable, {"distribution": self.distribution})
            )
        if self.distribution == "uniform":
            assert self.min is not None and self.max is not None
            if self.max <= self.min:
                raise _rule_error(f": max = {self.max!r} must exceed min = {self.min!r}")
        else:
            assert self.mean is not None and self.std is not None
            if self.std < 0.0 or self.mean - 3.0 * self.std <= 0.0:
                raise _rule_error(
                    f": std = {self.std!r} must be >= 0 and leave mean - 3 std > 0 (the "
                    "distribution is truncated at 3 standard deviations)"
                )
        return self


def _size_kind(value: Any) -> str:
    return "inline table" if isinstance(value, dict) else "value"


#: a half-axis of [[random_bodies]]: a fixed value, or an inline table of its distribution
Size = Annotated[
    Union[
        Annotated[Dimensional, Field(gt=0), Tag("value")],
        Annotated[DistributionTable, Tag("inline table")],
    ],
    Discriminator(_size_kind),
    Kind("number or inline table"),
]
_SIZE_TAGS = ("value", "inline table")
_DRAWN = "; or { distribution = ... } (below)"


class PopulationTable(Table):
    """bodies placed at random, any number of entries"""

    model_config = ConfigDict(json_schema_extra=_owners_schema)

    shape: Literal["sphere", "spheroid", "ellipsoid", "points"] = key(**_SHAPE)
    radius: Size | None = key(default=None, **{**_RADIUS, "notes": "> 0" + _DRAWN})
    a: Size | None = key(default=None, **{**_A, "notes": "> 0" + _DRAWN})
    b: Size | None = key(default=None, **{**_B, "notes": "> 0" + _DRAWN})
    c: Size | None = key(default=None, **{**_C, "notes": "> 0" + _DRAWN})
    file: Text | None = key(default=None, **_FILE)
    theta: Number | None = key(default=None, **_THETA)
    phi: Number | None = key(default=None, **_PHI)
    quaternion: Quaternion | None = key(default=None, **_QUATERNION)
    density: Dimensional | None = key(default=None, gt=0, **_DENSITY)
    sampling: Literal["moments", "centre"] = key(**_SAMPLING)
    count: Whole | None = key(
        "number of bodies",
        None,
        ge=1,
        le=MAX_COUNT,
        notes="not with volume_fraction",
        reasons={
            "greater_than_equal": "at least one body",
            "less_than_equal": "random placement is quadratic in the number of bodies",
        },
    )
    volume_fraction: Dimensional | None = key(
        "solid volume fraction of the fluid gap",
        None,
        gt=0,
        lt=MAX_VOLUME_FRACTION,
        notes="of lx ly H, reached or just passed; not with count",
        reasons={"less_than": "random placement of separated bodies cannot reach denser packings"},
    )
    orientation: Literal["random", "fixed"] = key(
        "random or fixed",
        "random",
        notes="random (uniform over all rotations) or fixed (with theta/phi or quaternion)",
        messages={"literal_error": "must be random or fixed (with theta/phi or quaternion)"},
    )

    @model_validator(mode="after")
    def _keys_of_the_shape(self) -> PopulationTable:
        _check_shape_keys(self, self.shape)
        given = self.model_fields_set
        if ("count" in given) == ("volume_fraction" in given):
            raise _rule_error("give either count or volume_fraction")
        if self.orientation == "fixed":
            _check_angles(self)
        else:
            for name in ("theta", "phi", "quaternion"):
                if name in given:
                    raise _rule_error(f'{name} needs orientation = "fixed"')
        return self


class PlacementTable(Table):
    """the random placement"""

    seed: Whole = key(
        "seed of the random placement",
        0,
        ge=0,
        notes="the same seed gives the same suspension",
        messages=dict.fromkeys(("whole", "greater_than_equal"), "must be a whole number >= 0"),
    )
    max_attempts: Whole = key(
        "tries per body",
        DEFAULT_MAX_ATTEMPTS,
        ge=1,
        le=MAX_ATTEMPTS,
        messages=dict.fromkeys(
            ("whole", "greater_than_equal", "less_than_equal"),
            f"must be a whole number from 1 to {MAX_ATTEMPTS}",
        ),
    )


class ContactTable(Table):
    """the repulsion between bodies (used with two or more)"""

    f0: Dimensional | None = key(
        "repulsion magnitude F0", None, unit="N m", gt=0, default_text=DERIVED
    )
    tau: Dimensional | None = key(
        "inverse range of the repulsion", None, unit="1/m", gt=0, default_text=DERIVED
    )
    walls: Flag = key("true: bodies also repel the walls", False)


def _array_of_tables(dict_message: str, other_message: str) -> BeforeValidator:
    """A [[name]] array: a list (of tables) and nothing else, with the TOML form in the
    message."""

    def check(value: Any) -> Any:
        if not isinstance(value, list):
            raise _error(
                "array",
                "{message}",
                message=dict_message if isinstance(value, dict) else other_message,
            )
        return value

    return BeforeValidator(check)


class SceneFile(Table):
    """A scene file (TOML, SI units): what is simulated."""

    scene: SceneTable = key("the scene's name")
    domain: DomainTable = key("the channel")
    fluid: FluidTable = key("the Newtonian fluid")
    walls: WallsTable = key("the walls' velocities", default_factory=WallsTable)
    body_force: BodyForceTable | None = key("a uniform acceleration of the fluid", None)
    run: RunTable = key("how long and how often")
    bodies: Annotated[
        tuple[BodyTable, ...],
        _array_of_tables(
            "bodies must be an array of tables: write [[bodies]]",
            "bodies must be an array of tables ([[bodies]])",
        ),
    ] = key("rigid bodies", ())
    random_bodies: Annotated[
        tuple[PopulationTable, ...],
        _array_of_tables(
            "random_bodies must be an array of tables: write [[random_bodies]]",
            "random_bodies must be an array of tables: write [[random_bodies]]",
        ),
    ] = key("bodies placed at random", ())
    placement: PlacementTable = key("the random placement", default_factory=PlacementTable)
    contact: ContactTable = key("the repulsion between bodies", default_factory=ContactTable)

    @model_validator(mode="after")
    def _reynolds_needs_moving_walls(self) -> SceneFile:
        if self.fluid.reynolds is not None:
            top, bottom = self.walls.velocities()
            if reference_speed(top, bottom) == 0.0:
                raise _error(
                    "scene_rule",
                    "{message}",
                    table="fluid",
                    message="reynolds needs moving walls (Re = rho U H / mu with U half the "
                    "relative wall speed); give viscosity instead",
                )
            viscosity = self.viscosity()
            if not MAGNITUDE_MIN <= viscosity <= MAGNITUDE_MAX:
                raise _error(
                    "scene_value",
                    "{allowed}",
                    table="fluid",
                    key="reynolds",
                    value=self.fluid.reynolds,
                    allowed=f"gives the viscosity rho U H / Re = {viscosity:.4g} Pa s, outside "
                    f"{MAGNITUDE_MIN:g} to {MAGNITUDE_MAX:g} (SI units)",
                )
        return self

    def viscosity(self) -> float:
        """The fluid's dynamic viscosity [Pa s]: given, or rho U H / Re."""
        if self.fluid.reynolds is None:
            assert self.fluid.viscosity is not None
            return self.fluid.viscosity
        speed = reference_speed(*self.walls.velocities())
        return self.fluid.density * speed * self.domain.height / self.fluid.reynolds


def reference_speed(top: tuple[float, ...], bottom: tuple[float, ...]) -> float:
    """Half the relative wall speed: U of Couette flow with walls at +-U [m/s]."""
    return 0.5 * math.dist(top, bottom)


#: the tables of a scene file and the model of each
TABLES: dict[str, type[Table]] = {
    "scene": SceneTable,
    "domain": DomainTable,
    "fluid": FluidTable,
    "walls": WallsTable,
    "body_force": BodyForceTable,
    "run": RunTable,
    "bodies": BodyTable,
    "random_bodies": PopulationTable,
    "placement": PlacementTable,
    "contact": ContactTable,
}
ARRAYS = ("bodies", "random_bodies")

# ---------------------------------------------------------------------------- validation


def validate(data: dict, source: str) -> SceneFile:
    """The scene file's tables, validated; a bad value raises :class:`SceneError` (one line:
    the file, where, the value and what is allowed)."""
    try:
        return SceneFile.model_validate(data)
    except ValidationError as err:
        raise SceneError(f"{source}: {describe(err.errors(), data)}") from None
    except RecursionError:  # tables nested thousands deep inside a value
        raise SceneError(f"{source}: a value is nested too deeply") from None


def describe(errors: list[Any], data: Any = None) -> str:
    """The first of pydantic's errors, in the package's words. Unknown tables come first,
    then missing ones, then the rest in the order of the file's tables and keys (as pydantic
    reports them); a missing key hidden by a misspelling is named as the misspelling."""

    def rank(e: Any) -> int:
        if len(e["loc"]) != 1:
            return 2
        return {"extra_forbidden": 0, "missing": 1}.get(e["type"], 2)

    errors = sorted(errors, key=rank)  # stable: pydantic's order within each rank
    first = errors[0]
    if first["type"] == "missing" and len(first["loc"]) > 1:
        where = tuple(first["loc"][:-1])
        for e in errors:
            if e["type"] == "extra_forbidden" and tuple(e["loc"][:-1]) == where:
                if difflib.get_close_matches(str(e["loc"][-1]), [str(first["loc"][-1])], n=1):
                    return _describe(e, suggest=[str(first["loc"][-1])])
    if first["type"] == "extra_forbidden" and len(first["loc"]) > 1:
        entry: Any = data
        for part in first["loc"][:-1]:  # the table or entry that holds the unknown key
            if part in _SIZE_TAGS:
                continue
            try:
                entry = entry[part]
            except (KeyError, IndexError, TypeError):
                entry = None
                break
        _, model, _ = _place(tuple(first["loc"]))
        if model is not None:
            return _describe(first, suggest=keys_of(model, entry))
    return _describe(first)


def _place(loc: tuple) -> tuple[str, type[Table] | None, str | None]:
    """The label of a location ("[fluid]", "[[bodies]] #2", "[[random_bodies]] #1 radius"),
    the table model holding its key and the key (None for the table itself)."""
    drawn = "inline table" in loc  # in the inline table of a drawn half-axis
    items = [x for x in loc if x not in _SIZE_TAGS]
    if not items:
        return "", None, None
    table = str(items[0])
    model: type[Table] | None = TABLES.get(table)
    if table in ARRAYS and len(items) > 1 and isinstance(items[1], int):
        label, rest = f"[[{table}]] #{items[1] + 1}", items[2:]
    else:
        label, rest = f"[{table}]", items[1:]
    if drawn and rest:
        label, model, rest = f"{label} {rest[0]}", DistributionTable, rest[1:]
    return label, model, (str(rest[0]) if rest else None)


def _describe(e: Any, suggest: list[str] | None = None) -> str:
    kind, loc, value = e["type"], tuple(e["loc"]), e.get("input")
    ctx = e.get("ctx") or {}
    if not loc:  # a rule of the scene as a whole, about one table
        loc = (ctx.get("table", ""),)
    label, model, name = _place(loc)
    if len(loc) == 1 and kind in ("missing", "extra_forbidden"):
        table = _shown(loc[0])[1:-1] if isinstance(loc[0], str) else str(loc[0])
        if kind == "missing":
            return f"missing table [{table}]"
        return f"unknown table [{table}] {suggestion(loc[0], list(TABLES))}"
    if kind == "array":
        return ctx["message"]
    if kind in ("model_type", "model_attributes_type"):
        return f"{label} must be a table, got {type(value).__name__}"
    if kind == "scene_rule":
        message = ctx["message"]
        return f"{label}{'' if message.startswith(':') else ' '}{message}"
    if kind == "scene_value":
        return f"{label} {ctx['key']} = {_shown(ctx['value'])}: {ctx['allowed']}"
    if kind == "missing_key":
        name, kind = ctx["key"], "missing"
    if kind == "unknown_key":
        return (
            f"{label} unknown key {_shown(ctx['key'])} {suggestion(ctx['key'], ctx['candidates'])}"
        )
    if kind == "extra_forbidden":
        candidates = suggest or (list(model.model_fields) if model else [])
        return f"{label} unknown key {_shown(name)} {suggestion(name, candidates)}"
    info = model.model_fields.get(name) if model and name else None
    what = (info.description or "") if info else ""
    if kind == "missing":
        return f"{label} missing key '{name}' ({what})"
    if kind in _LIMITS and info is not None and isinstance(value, (int, float)):
        # the value as the key's type holds it (a limit is checked after the conversion)
        value = int(value) if Kind("whole number") in markers(info) else float(value)
    return f"{label} {name} = {_shown(value)}: {_allowed(kind, ctx, info, what, e['msg'])}"


_LIMITS = ("greater_than", "greater_than_equal", "less_than", "less_than_equal")


def _allowed(kind: str, ctx: dict, info: FieldInfo | None, what: str, fallback: str) -> str:
    """What a value that failed a check of type ``kind`` should have been."""
    override = meta(info, "_messages", {}).get(kind) if info else None
    if override:
        return override
    reason = (meta(info, "_reasons", {}).get(kind) if info else None) or what
    lo, hi = f"{MAGNITUDE_MIN:g}", f"{MAGNITUDE_MAX:g}"
    integral = info is not None and Kind("whole number") in markers(info)
    texts = {
        "greater_than": lambda: (
            "must be positive" if ctx.get("gt") == 0 else f"must be > {ctx.get('gt')}"
        ),
        "greater_than_equal": lambda: (
            f"must be at least {ctx['ge']}" if integral else f"must be >= {ctx['ge']:g}"
        ),
        "less_than_equal": lambda: f"must be at most {ctx['le']}",
        "less_than": lambda: f"must be below {ctx['lt']:g}",
        "magnitude": lambda: f"must be between {lo} and {hi}",
        "signed_magnitude": lambda: f"must be 0 or between {lo} and {hi} in magnitude",
        "vector_magnitude": lambda: (
            f"each component must be 0 or between {lo} and {hi} in magnitude"
        ),
        "literal_error": lambda: f"must be one of {', '.join(choices(info))}",
    }
    if kind in ("magnitude", "signed_magnitude", "vector_magnitude"):
        reason = f"{what}; SI units"
    if kind in ("quaternion", "quaternion_zero", "flag", "literal_error"):
        return texts[kind]() if kind in texts else _MESSAGES[kind]
    text = texts[kind]() if kind in texts else _MESSAGES.get(kind, fallback)
    return f"{text} ({reason})" if reason else text


#: the messages of this module's own value errors
_MESSAGES = {
    "number": "must be a number",
    "finite": "must be finite",
    "whole": "must be a whole number",
    "text": "must be a non-empty string",
    "flag": "must be true or false",
    "vector": "must be a list of three numbers",
    "vector_finite": "must be a list of three finite numbers",
    "quaternion": "must be a list of four finite numbers [w, x, y, z]",
    "quaternion_zero": "has zero length: it gives no orientation",
}


def markers(info: FieldInfo) -> list[Any]:
    """The Kind and Magnitude markers of a field's type (through Optional and Annotated)."""
    found: list[Any] = []

    def walk(t: Any) -> None:
        if typing.get_origin(t) is Annotated:
            args = typing.get_args(t)
            found.extend(m for m in args[1:] if isinstance(m, (Kind, Magnitude)))
            if not any(isinstance(m, Kind) for m in args[1:]):
                walk(args[0])
        elif typing.get_origin(t) in (Union, types.UnionType):
            for arg in typing.get_args(t):
                walk(arg)

    walk(info.annotation)
    found.extend(m for m in info.metadata if isinstance(m, (Kind, Magnitude)))
    return found


def choices(info: FieldInfo | None) -> tuple[str, ...]:
    """The values of a Literal field."""
    if info is None:
        return ()
    t = info.annotation
    return tuple(typing.get_args(t)) if typing.get_origin(t) is Literal else ()


def suggestion(name: Any, candidates: list[str]) -> str:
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


# ---------------------------------------------------------------------------- the manual


@dataclass(frozen=True)
class ReferenceTable:
    """A table of the manual's scene reference."""

    header: str  #: [name], [[name]], or the title of the inline table
    what: str
    required: bool
    array: bool
    rows: list[tuple[str, str, str, str]]  #: key, value, required / default, what; allowed


def _limits(info: FieldInfo) -> list[str]:
    """A field's limits in words ("> 0", "at most 100000", ...)."""
    words = []
    for m in info.metadata:
        for attr, text in (
            ("gt", "> {}"),
            ("ge", ">= {}"),
            ("lt", "below {}"),
            ("le", "at most {}"),
        ):
            value = getattr(m, attr, None)
            if value is not None:
                words.append(text.format(f"{value:g}" if isinstance(value, float) else value))
        if getattr(m, "max_length", None) is not None:
            words.append(f"at most {m.max_length} characters")
        if getattr(m, "pattern", None) is not None:
            words.append(f"matching {m.pattern}")
    for m in markers(info):
        if isinstance(m, Magnitude):
            zero = "0 or " if m.signed else ""
            each = "each component " if Kind("[x, y, z]") in markers(info) else ""
            words.append(f"{each}{zero}magnitude within {MAGNITUDE_MIN:g} to {MAGNITUDE_MAX:g}")
    if choices(info):
        words.append("one of " + ", ".join(choices(info)))
    return words


def _shown_default(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, tuple):
        return "[" + ", ".join(f"{x:g}" for x in value) + "]"
    return str(value)


def _rows(model: type[Table]) -> list[tuple[str, str, str, str]]:
    rows = []
    for name, info in model.model_fields.items():
        kinds = [m.name for m in markers(info) if isinstance(m, Kind)]
        kind = kinds[0] if kinds else ("string" if choices(info) else "table")
        owners = meta(info, "_shapes") or meta(info, "_distributions")
        if info.is_required():
            need = "required"
        elif owners and info.default is None:
            need = "required for " + ", ".join(owners)
        elif meta(info, "_default"):
            need = meta(info, "_default")
        elif info.default is None:
            need = "optional"
        else:
            need = _shown_default(info.default)
        allowed = ([f"only for {', '.join(owners)}"] if owners else []) + _limits(info)
        if meta(info, "_notes"):
            allowed.append(meta(info, "_notes"))
        what = "; ".join([info.description or "", *allowed])
        rows.append((name, kind, need, what))
    return rows


def reference() -> list[ReferenceTable]:
    """The scene reference of the manual, from the models: one entry per table (and the
    inline table of a drawn half-axis after [[random_bodies]])."""
    tables = []
    for name, info in SceneFile.model_fields.items():
        model = TABLES[name]
        array = name in ARRAYS
        header = f"[[{name}]]" if array else f"[{name}]"
        what = " ".join((model.__doc__ or "").split())
        tables.append(ReferenceTable(header, what, info.is_required(), array, _rows(model)))
        if name == "random_bodies":
            what = " ".join((DistributionTable.__doc__ or "").split())
            tables.append(
                ReferenceTable(
                    "Inline table: a drawn half-axis", what, False, False, _rows(DistributionTable)
                )
            )
    return tables


# ---------------------------------------------------------------------------- JSON Schema


class _EditorSchema(GenerateJsonSchema):
    """The scene's JSON Schema as a TOML editor needs it: TOML has no null, so an optional
    key is its value's schema alone (absent, not null)."""

    def nullable_schema(self, schema: core_schema.NullableSchema) -> dict[str, Any]:
        return self.generate_inner(schema["schema"])


#: pydantic's names of limits it could not attach to a JSON Schema type (those of a value
#: checked by a function first, as every key here is) and their JSON Schema keywords
_KEYWORDS = {"gt": "exclusiveMinimum", "ge": "minimum", "lt": "exclusiveMaximum", "le": "maximum"}


def _public(node: Any) -> Any:
    """The schema without the declarations' private entries (a leading _) and without null
    defaults (an absent key); the notes join the description, so that an editor shows what
    is allowed."""
    if isinstance(node, list):
        return [_public(x) for x in node]
    if not isinstance(node, dict):
        return node
    out = {
        _KEYWORDS.get(k, k): _public(v)
        for k, v in node.items()
        if not k.startswith("_") and not (k == "default" and v is None)
    }
    notes = [node[k] for k in ("_default", "_notes") if isinstance(node.get(k), str)]
    if "description" in out and notes:
        out["description"] = "; ".join([out["description"], *notes])
    return out


def json_schema() -> dict[str, Any]:
    """The JSON Schema of a scene file (draft 2020-12), for editors (docs/scene.schema.json)."""
    schema = _public(SceneFile.model_json_schema(schema_generator=_EditorSchema))
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": "lammps-susp scene",
        **{k: v for k, v in schema.items() if k != "title"},
    }


def json_schema_text() -> str:
    """The JSON Schema as the committed file holds it (sorted keys would lose the order of
    the keys; the models' order is kept)."""
    return json.dumps(json_schema(), indent=2, ensure_ascii=False) + "\n"


if __name__ == "__main__":  # python -m lammps_susp.scene_schema > docs/scene.schema.json
    print(json_schema_text(), end="")
