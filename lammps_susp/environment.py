"""The LAMMPS environment of this Python installation: MPI library, plugin, mpirun.

The PyPI ``lammps`` wheel needs ``libmpi.so.12`` from the ``mpich`` wheel, but its RPATH
does not point there, so ``lammps()`` fails unless that library is loaded first. The
``lmp`` console script reads the ``lammps.plugins`` entry points, ``import lammps`` does
not; this module does both jobs for Python users. It is imported by the package, so
``import lammps_susp`` is enough for ``lammps()`` to work and to know ``sph/adami``.
"""

from __future__ import annotations

import ctypes
import importlib.util
import os
import sys
from functools import lru_cache
from importlib import metadata
from pathlib import Path


def _plugin_file() -> Path:
    """The compiled plugin: beside this package (an installed copy), else the installed
    distribution's when this package is a source checkout imported from its root (Python
    puts the current folder first), else an editable install's (scikit-build-core's finder
    knows it as a module, and rebuilds it first when custom_src/ changed)."""
    here = Path(__file__).resolve().parent / "plugins" / "suspplugin.so"
    if here.exists():
        return here
    try:
        files = metadata.files("lammps-susp") or []
    except metadata.PackageNotFoundError:
        files = []
    for entry in files:
        if Path(str(entry)).name == "suspplugin.so":
            found = Path(entry.locate()).resolve()
            if found.exists():
                return found
    try:
        spec = importlib.util.find_spec("lammps_susp.plugins.suspplugin")
    except (ImportError, ValueError):
        spec = None
    if spec is not None and spec.origin and Path(spec.origin).name == "suspplugin.so":
        return Path(spec.origin).resolve()
    return here


PLUGIN_FILE = _plugin_file()
PLUGIN_DIR = PLUGIN_FILE.parent
#: what to do when the plugin is missing
PLUGIN_ADVICE = (
    "install lammps-susp with 'pip install .' in its checkout (or, to develop it, "
    "the editable install of docs/development.md)"
)


def plugin_dir() -> str:
    """Entry point of the ``lammps.plugins`` group: the folder holding our plugin."""
    return str(PLUGIN_DIR)


def _mpich_file(name: str) -> Path | None:
    try:
        files = metadata.files("mpich") or []
    except metadata.PackageNotFoundError:
        return None
    for entry in files:
        if Path(str(entry)).name == name:
            return Path(entry.locate()).resolve()
    return None


@lru_cache(maxsize=None)
def mpi_library() -> Path | None:
    """``libmpi.so.12`` of the mpich wheel, or None when that wheel is not installed."""
    return _mpich_file("libmpi.so.12")


@lru_cache(maxsize=None)
def mpirun() -> Path | None:
    """The ``mpirun`` launcher of the mpich wheel."""
    return _mpich_file("mpirun")


def mpich_tool(name: str) -> Path | None:
    """A program of the mpich wheel (mpicxx, mpirun, ...), or None."""
    return _mpich_file(name)


def mpich_version() -> str:
    try:
        return metadata.version("mpich")
    except metadata.PackageNotFoundError:
        return "missing"


def mpi_include_dir() -> Path | None:
    """Folder with ``mpi.h`` of the mpich wheel (used when building the plugin)."""
    header = _mpich_file("mpi.h")
    return header.parent if header else None


_prepared: str | None = None


def prepare(
    kokkos_python: str | Path | None = None, kokkos_plugin: str | Path | None = None
) -> None:
    """Load the MPI library globally and put the plugin folder on LAMMPS_PLUGIN_PATH.

    Without arguments: the PyPI wheel's LAMMPS and this package's plugin. With a KOKKOS build
    (its python folder and its plugin): ``import lammps`` then finds that build's module and
    library first, and LAMMPS loads only that build's plugin (the wheel's plugin is built
    for another LAMMPS). Idempotent for the same choice; must run before the first
    ``lammps()`` instance is created, and a process uses one of the two, not both.
    """
    global _prepared
    choice = str(kokkos_python or "")
    if _prepared == choice:
        return
    if _prepared is not None and (_prepared or "lammps" in sys.modules):
        # the package's import chose the wheel; another choice is possible until a lammps
        # module is imported
        raise RuntimeError("this process has already loaded another LAMMPS")
    lib = mpi_library()
    if lib is not None:
        ctypes.CDLL(str(lib), mode=ctypes.RTLD_GLOBAL)
        lib_dir = str(lib.parent)
        # child processes (lmp, mpirun ranks) find it the same way
        paths = [p for p in os.environ.get("LD_LIBRARY_PATH", "").split(":") if p]
        if lib_dir not in paths:
            os.environ["LD_LIBRARY_PATH"] = ":".join(paths + [lib_dir])
    if kokkos_python is not None:
        if "lammps" in sys.modules:
            raise RuntimeError("the wheel's lammps module is already imported in this process")
        sys.path.insert(0, str(kokkos_python))
        os.environ["LAMMPS_PLUGIN_PATH"] = str(Path(kokkos_plugin).parent) if kokkos_plugin else ""
    elif PLUGIN_FILE.exists():
        paths = [p for p in os.environ.get("LAMMPS_PLUGIN_PATH", "").split(":") if p]
        if str(PLUGIN_DIR) not in paths:
            os.environ["LAMMPS_PLUGIN_PATH"] = ":".join([str(PLUGIN_DIR)] + paths)
    _prepared = choice


def python_module_command(module: str) -> list[str]:
    """The command that runs ``python -m MODULE`` in a child process importing this very copy
    of the package.

    ``python -m`` puts the current folder first on ``sys.path``, so a child started in a source
    checkout would import the checkout (which has no compiled plugin) instead of the installed
    package that started it. The child gets the folder above this package first instead.
    """
    root = str(Path(__file__).resolve().parent.parent)
    code = (
        "import runpy, sys; sys.path.insert(0, sys.argv.pop(1)); "
        f"runpy.run_module({module!r}, run_name='__main__', alter_sys=True)"
    )
    return [sys.executable, "-c", code, root]


def plugin_available() -> bool:
    return PLUGIN_FILE.exists()


def lammps_wheel_version() -> str:
    try:
        return metadata.version("lammps")
    except metadata.PackageNotFoundError:
        return "unknown"
