"""Scene files: TOML in SI units, loaded into frozen, validated data.

A scene says *what* is simulated (channel, fluid, walls, body force, run length); the numbers
of the method (lattice, mass, speed of sound, time step) are derived from it later
(:mod:`lammps_susp.geometry`, :mod:`lammps_susp.numerics`). Every value is checked, and a bad
one raises :class:`SceneError` naming the file, table, key, value and what is allowed.

Every table and key is declared once, in the pydantic models of
:mod:`lammps_susp.scene_schema` (type, unit, default, limits, description); they validate the
file, and the manual's scene reference and the editors' JSON Schema are generated from them.
This module resolves the validated tables into the frozen scene the rest of the package
reads (:class:`Scene`: the wall velocities of a speed, the viscosity of a Reynolds number,
the points of a points file, the checks that need the lattice spacing). In short (units in
brackets; the defaults' reasons are on the manual's Numerics page)::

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
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, NoReturn

from . import scene_schema as schema
from .errors import SceneError
from .scene_schema import (  # noqa: F401  (re-exported: the scene's limits, read elsewhere)
    INITIAL_VELOCITIES,
    MAGNITUDE_MAX,
    MAGNITUDE_MIN,
    MAX_ATTEMPTS,
    MAX_COUNT,
    MAX_POINTS,
    MAX_RESOLUTION,
    MIN_RESOLUTION,
    NAME_MAX_LENGTH,
    NAME_PATTERN,
    SHAPES,
    _shown,
)

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

if TYPE_CHECKING:
    import numpy as np

Vector = tuple[float, float, float]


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
    #: the viscous term's bulk viscosity over mu, zeta/mu: -1/3 the Morris term alone, up to
    #: 5/3 its central form alone (numerics.viscous_central_part)
    bulk_viscosity_ratio: float = -1.0 / 3.0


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
    #: centre: the lattice sites inside the shape at ``center``; moments: the centre moved
    #: within its lattice cell to where the sites best reproduce the shape's second moment
    sampling: str = "centre"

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

    def sample(self, rng: np.random.Generator) -> float:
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
    sampling: str = "centre"  #: as Body.sampling
    points: Any = None
    points_file: str | None = None

    @property
    def label(self) -> str:
        return f"[[random_bodies]] #{self.index}"


@dataclass(frozen=True)
class Placement:
    seed: int = 0  #: seed of the random placement (numpy default_rng)
    max_attempts: int = schema.DEFAULT_MAX_ATTEMPTS  #: tries per body before giving up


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
# The file's tables are validated by their models (scene_schema); what follows resolves
# them into the scene above: derived values, points files, and the checks that need the
# lattice spacing of the domain.


class _Where:
    """A table (or array entry) of a scene file, for the messages of the resolution: they
    name the file, the table and key, the value and what is allowed, as the schema's do."""

    def __init__(self, source: str, label: str):
        self.source, self.label = source, label

    def fail(self, message: str) -> NoReturn:
        raise SceneError(f"{self.source}: {message}")

    def bad(self, key: str, value: Any, allowed: str) -> NoReturn:
        self.fail(f"{self.label} {key} = {_shown(value)}: {allowed}")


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
    tables = schema.validate(data, source)
    domain = Domain(
        lx=tables.domain.lx,
        ly=tables.domain.ly,
        height=tables.domain.height,
        resolution=tables.domain.resolution,
    )
    top, bottom = tables.walls.velocities()
    fluid = Fluid(
        density=tables.fluid.density,
        viscosity=tables.viscosity(),
        sound_speed=tables.fluid.sound_speed,
        background_pressure=tables.fluid.background_pressure,
        reynolds=tables.fluid.reynolds,
        transport_pressure=tables.fluid.transport_pressure,
        bulk_viscosity_ratio=tables.fluid.bulk_viscosity_ratio,
    )
    run = tables.run
    return Scene(
        name=tables.scene.name,
        domain=domain,
        fluid=fluid,
        walls=Walls(top=top, bottom=bottom),
        body_force=tables.body_force.acceleration if tables.body_force else (0.0, 0.0, 0.0),
        run=RunSettings(
            end_time=run.end_time,
            dt=run.dt,
            output_interval=run.output_interval,
            particles_interval=run.particles_interval,
            restart_interval=run.restart_interval,
        ),
        bodies=tuple(_body(entry, k + 1, domain, source) for k, entry in enumerate(tables.bodies)),
        populations=tuple(
            _population(entry, k + 1, domain, source)
            for k, entry in enumerate(tables.random_bodies)
        ),
        placement=Placement(seed=tables.placement.seed, max_attempts=tables.placement.max_attempts),
        contact=Contact(f0=tables.contact.f0, tau=tables.contact.tau, walls=tables.contact.walls),
        initial_velocity=tables.fluid.initial_velocity,
        source=source,
        data=copy.deepcopy(data),
    )


# ---------------------------------------------------------------------------- bodies


def _size(value: float | schema.DistributionTable) -> SizeSpec:
    """A half-axis of the file: a value, or the parameters of its distribution."""
    if not isinstance(value, schema.DistributionTable):
        return SizeSpec("fixed", value)
    if value.distribution == "uniform":
        assert value.min is not None and value.max is not None
        return SizeSpec("uniform", value.min, value.max)
    assert value.mean is not None and value.std is not None
    return SizeSpec("normal", value.mean, value.std)


def _shape(
    table: schema.BodyTable | schema.PopulationTable, where: _Where
) -> tuple[dict[str, SizeSpec], Any, str | None]:
    """The half-axis specs (SizeSpec per key), the points and their file."""
    if table.shape == "points":
        assert table.file is not None
        points = _read_points(where, table.file)
        half = 0.5 * (points.max(axis=0) - points.min(axis=0))
        return {k: SizeSpec("fixed", float(v)) for k, v in zip("abc", half)}, points, table.file
    sizes = {k: _size(getattr(table, k)) for k in _SIZE_KEYS[table.shape]}
    return sizes, None, None


_SIZE_KEYS = {"sphere": ("radius",), "spheroid": ("a", "b"), "ellipsoid": ("a", "b", "c")}


def half_axes(shape: str, values: dict) -> Vector:
    """Half-axes (a, b, c) of a sphere (radius), spheroid (a, b) or ellipsoid (a, b, c)."""
    if shape == "sphere":
        return (values["radius"],) * 3
    if shape == "spheroid":
        return (values["a"], values["b"], values["b"])
    return (values["a"], values["b"], values["c"])


def _check_thickness(
    t: _Where, shape: str, thinnest_half_axis: float, dx: float, what: str = ""
) -> None:
    thinnest = 2.0 * thinnest_half_axis + (dx if shape == "points" else 0.0)
    if thinnest < 2.0 * dx * (1.0 - 1e-12):
        kind = "extent" if shape == "points" else "axis"
        t.fail(
            f"{t.label} is too thin to resolve: its thinnest {kind}{what} is {thinnest:.4g} "
            f"m, less than two lattice spacings (2 dx = {2 * dx:.4g} m)"
        )


def _orientation(table: schema.BodyTable | schema.PopulationTable) -> Quaternion:
    """The unit quaternion of the table's quaternion (normalised) or theta/phi."""
    if table.quaternion is not None:
        norm = math.hypot(*table.quaternion)  # no overflow for large components
        w, x, y, z = (q / norm for q in table.quaternion)
        return (w, x, y, z)
    if table.theta is None and table.phi is None:
        return (1.0, 0.0, 0.0, 0.0)
    return quaternion_from_angles(table.theta or 0.0, table.phi or 0.0)


def _body(table: schema.BodyTable, index: int, domain: Domain, source: str) -> Body:
    where = _Where(source, f"[[bodies]] #{index}")
    sizes, points, points_file = _shape(table, where)
    axes = (
        half_axes(table.shape, {k: v.p1 for k, v in sizes.items()})
        if table.shape != "points"
        else (sizes["a"].p1, sizes["b"].p1, sizes["c"].p1)
    )
    _check_thickness(where, table.shape, min(axes), domain.spacing)
    return Body(
        index=index,
        shape=table.shape,
        half_axes=axes,
        center=table.center,
        orientation=_orientation(table),
        density=table.density,
        points=points,
        points_file=points_file,
        velocity=table.velocity,
        sampling=table.sampling,
    )


def _population(
    table: schema.PopulationTable, index: int, domain: Domain, source: str
) -> Population:
    where = _Where(source, f"[[random_bodies]] #{index}")
    sizes, points, points_file = _shape(table, where)
    smallest = min(spec.smallest for spec in sizes.values())
    _check_thickness(where, table.shape, smallest, domain.spacing, " (smallest drawn)")
    return Population(
        index=index,
        shape=table.shape,
        sizes=sizes,
        count=table.count,
        volume_fraction=table.volume_fraction,
        orientation=_orientation(table) if table.orientation == "fixed" else None,
        density=table.density,
        points=points,
        points_file=points_file,
        sampling=table.sampling,
    )


def _read_points(t: _Where, name: str) -> Any:
    import numpy as np

    try:
        base = Path(t.source).parent if Path(t.source).is_file() else Path.cwd()
        path = (base / name) if not Path(name).is_absolute() else Path(name)
        found = path.is_file()
    except (OSError, ValueError) as err:  # e.g. a NUL byte in the name
        t.bad("file", name, f"points file cannot be opened: {err}")
    if not found:
        t.bad("file", name, f"points file not found ({_shown_path(path)})")
    try:
        if path.suffix.lower() == ".npy":
            points = _read_points_npy(t, name, path)
        else:
            points = _read_points_text(t, name, path)
    except (OSError, ValueError, EOFError) as err:
        t.bad("file", name, f"points file cannot be read: {str(err).splitlines()[0]}")
    if points.size == 0:
        t.bad("file", name, "points file holds no points")
    if points.ndim != 2 or points.shape[1] != 3:
        t.bad("file", name, f"points file must hold rows of x, y, z; got shape {points.shape}")
    if not np.all(np.isfinite(points)):
        t.bad("file", name, "points file holds non-finite coordinates")
    if np.abs(points).max() > MAGNITUDE_MAX:
        t.bad("file", name, f"points file holds coordinates beyond {MAGNITUDE_MAX:g} m")
    points = points.copy()
    points.flags.writeable = False
    return points


def _read_points_npy(t: _Where, name: str, path: Path) -> Any:
    """A .npy array of shape (n, 3), integers or floats; its header is checked before the
    data are read."""
    import numpy as np

    array = np.load(path, mmap_mode="r", allow_pickle=False)
    if array.dtype.kind not in "iuf":
        t.bad(
            "file",
            name,
            f"points file holds values of type {array.dtype}, not numbers: "
            "a .npy array of floats (or integers), shape (n, 3)",
        )
    if array.ndim != 2 or array.shape[1] != 3:
        t.bad("file", name, f"points file must hold rows of x, y, z; got shape {array.shape}")
    if array.shape[0] > MAX_POINTS:
        t.bad(
            "file",
            name,
            f"points file holds {array.shape[0]} points, more than "
            f"{MAX_POINTS} (each is a particle)",
        )
    return np.array(array, dtype=float)


def _read_points_text(t: _Where, name: str, path: Path) -> Any:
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
                t.bad(
                    "file",
                    name,
                    f"points file cannot be read: line {number}: {_shown(bad)} is not a number",
                )
            first = False
            if len(row) != 3:
                t.bad(
                    "file",
                    name,
                    f"points file must hold rows of x, y, z; line {number} "
                    f"holds {len(row)} value(s)",
                )
            if len(values) >= 3 * MAX_POINTS:
                t.bad(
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


def quaternion_from_angles(theta: float, phi: float) -> Quaternion:
    """Unit quaternion of R = R_y(phi) R_x(theta) B0 (w, x, y, z).

    B0 turns the body's x, y, z axes onto e_y, e_z, e_x (the a-axis along the vorticity: theta
    = 0); R_x(theta) tilts the a-axis from e_y towards e_z, R_y(phi) turns it about e_y from
    e_z towards e_x. The a-axis ends along (sin theta sin phi, cos theta, sin theta cos phi).
    """

    def mul(p: Quaternion, q: Quaternion) -> Quaternion:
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
    w, x, y, z = q
    return (w / norm, x / norm, y / norm, z / norm)
