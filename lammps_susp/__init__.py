"""lammps-susp: fully resolved SPH of rigid non-spherical particles in a Newtonian fluid, on LAMMPS.

Pipeline, each layer knowing only the one before it:

    scene (validated data) -> geometry (numpy) -> numerics -> render (templates)
        -> run (LAMMPS, MPI, progress) -> analysis (profiles, theory)

Importing the package prepares the LAMMPS environment (MPI library, plugin path), so that
``lammps.lammps()`` works and knows ``pair_style sph/adami``. The heavier modules are
imported on first use.
"""

from importlib import import_module
from typing import Any

from . import environment
from .errors import LammpsRunError, OutputExistsError, SceneError, SetupError, SuspError

environment.prepare()

__version__ = "0.1.0"

_LAZY = {
    "load_scene": ("scene", "load_scene"),
    "scene_from_dict": ("scene", "scene_from_dict"),
    "prepare": ("plan", "prepare"),
    "render_input": ("render", "render_input"),
    "run": ("runner", "run"),
    "RunResult": ("runner", "RunResult"),
    "theory": ("theory", None),
    "analysis": ("analysis", None),
}

__all__ = ["SceneError", "OutputExistsError", "LammpsRunError", "SetupError", "SuspError", *_LAZY]


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        module, attr = _LAZY[name]
        mod = import_module(f".{module}", __name__)
        return mod if attr is None else getattr(mod, attr)
    raise AttributeError(f"module 'lammps_susp' has no attribute {name!r}")
