"""Run small configurations on a KOKKOS build of LAMMPS with its CPU styles and with their
/kk twins, and write what they give into an .npz file (tests/test_kokkos.py compares).

Run in a child process with the build's own LAMMPS module (this process must not hold the
PyPI wheel's LAMMPS):

    python kokkos_cases.py BUILD_FOLDER forces OUT.npz     static fields of three configs
    python kokkos_cases.py BUILD_FOLDER runs OUT_DIR       short scene runs, both inputs

Configurations (forces): the channel of sph_cases (fluid of two viscosities, walls, a solid
cluster, body force, jittered positions, random velocities); the same with the cluster as a
rigid body turning (rigid yes); and two rigid bodies close enough for repulsion/exp
(hybrid/overlay), each turning its own way; the channel with the transport velocity (keyword
transport, its force as field "transport"). Modes: 'cpu' (the CPU styles, no -k), 'kk1' and
'kk2' (the /kk styles on 1 and 2 threads of the Kokkos host backend).
"""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

MODES = {
    "cpu": [],
    "kk1": ["-k", "on", "t", "1", "-sf", "kk", "-pk", "kokkos", "newton", "off", "neigh", "full"],
    "kk2": ["-k", "on", "t", "2", "-sf", "kk", "-pk", "kokkos", "newton", "off", "neigh", "full"],
}


def _prepare(build: Path):
    from lammps_susp import environment

    record = json.loads((build / "build.json").read_text())
    environment.prepare(kokkos_python=record["python_dir"], kokkos_plugin=record["plugin"])


def _new(mode: str):
    from lammps import lammps

    return lammps(cmdargs=["-nocite", "-log", "none", "-screen", "none"] + MODES[mode])


def _fields(lmp, with_totals: bool = False) -> dict:
    import sph_cases

    out = sph_cases.lammps_fields(lmp)
    if with_totals:
        from lammps import LMP_STYLE_GLOBAL, LMP_TYPE_SCALAR, LMP_TYPE_VECTOR

        out["virial"] = np.array(
            lmp.numpy.extract_compute("virial", LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR)
        )
        out["pe"] = np.array([lmp.extract_compute("pe", LMP_STYLE_GLOBAL, LMP_TYPE_SCALAR)])
    return out


def forces(out: Path) -> None:
    import sph_cases

    arrays = {}
    configs = {
        "channel": sph_cases.channel_config(),
        "rigid": sph_cases.channel_config(body_radius=2.0, omega=(30.0, -20.0, 50.0)),
        "two_bodies": sph_cases.two_body_config(),
        "transport": sph_cases.channel_config(),
        "mixed": sph_cases.channel_config(),
        "mixed_rigid": sph_cases.channel_config(body_radius=2.0, omega=(30.0, -20.0, 50.0)),
    }
    for name, config in configs.items():
        for mode in MODES:
            newton = "on" if mode == "cpu" else "off"
            lmp = _new(mode)
            if name == "two_bodies":
                sph_cases.setup_two_bodies(lmp, config, newton)
                fields = _fields(lmp, with_totals=True)
            else:
                transport = sph_cases.TRANSPORT_P if name == "transport" else None
                viscous = "mixed 0.3" if name.startswith("mixed") else None
                sph_cases.setup_lammps(lmp, config, newton, transport=transport, viscous=viscous)
                fields = _fields(lmp)
            for key, value in fields.items():
                arrays[f"{name}/{mode}/{key}"] = value
            lmp.close()
    np.savez(out, **arrays)


def _fix_styles(lmp, path: Path) -> list[str]:
    """The styles of the fixes defined, as LAMMPS's info command names them (with the
    suffix it applied)."""
    lmp.command(f'info fixes out overwrite "{path}"')
    return re.findall(r"^Fix\[.*style = (\S+),", path.read_text(), flags=re.M)


def runs(out: Path) -> None:
    """Two short scenes, each with its CPU input (fix pair, compute reduce) on the CPU styles
    and its KOKKOS input (compute sph/adami/atom, force/sum/kk, ave/time/kk) on the /kk
    styles: the final positions and velocities by atom ID, and the raw output files."""
    from lammps_susp import scene_from_dict
    from lammps_susp.plan import prepare
    from lammps_susp.render import render_input

    scenes = {"couette": COUETTE, "sphere": SPHERE_IN_SHEAR, "sphere-transport": SPHERE_TRANSPORT}
    arrays = {}
    for name, data in scenes.items():
        plan = prepare(scene_from_dict(data))
        for mode, kokkos in (("cpu", False), ("kk1", True)):
            folder = out / f"{name}-{mode}"
            folder.mkdir(parents=True)
            from lammps import lammps

            lmp = lammps(
                cmdargs=["-nocite", "-log", "none", "-screen", "none", "-var", "out", str(folder)]
                + MODES[mode]
            )
            lmp.commands_string(render_input(plan, kokkos=kokkos))
            nlocal = lmp.extract_global("nlocal")
            ids = lmp.numpy.extract_atom("id")[:nlocal]
            order = np.argsort(ids)
            arrays[f"{name}/{mode}/x"] = np.array(lmp.numpy.extract_atom("x")[:nlocal][order])
            arrays[f"{name}/{mode}/v"] = np.array(lmp.numpy.extract_atom("v")[:nlocal][order])
            arrays[f"{name}/{mode}/fixes"] = np.array(_fix_styles(lmp, folder / "info.txt"))
            lmp.close()
    np.savez(out / "runs.npz", **arrays)


BASE_SCENE = {
    "scene": {"name": "kokkos-case"},
    "domain": {"lx": 0.004, "ly": 0.004, "height": 0.005, "resolution": 10},
    "fluid": {"density": 1000.0, "viscosity": 0.1, "sound_speed": 0.1, "background_pressure": 0.5},
    "walls": {"speed": 0.01},
    "run": {"end_time": 0.02, "output_interval": 0.005},
}
COUETTE = BASE_SCENE
SPHERE_IN_SHEAR = {
    **BASE_SCENE,
    "scene": {"name": "kokkos-sphere"},
    "domain": {"lx": 0.008, "ly": 0.008, "height": 0.01, "resolution": 20},
    # without the transport velocity, which lammps-susp would give a scene with bodies
    "fluid": {**BASE_SCENE["fluid"], "initial_velocity": "couette", "transport_pressure": 0.0},
    "bodies": [{"shape": "sphere", "radius": 0.0015, "center": [0.004, 0.004, 0.0045]}],
    "run": {"end_time": 0.01, "output_interval": 0.0025},
}
#: the sphere with the fluid moving with the transport velocity (fix sph/adami/transport; in
#: a KOKKOS run its /kk twin, reading the /kk style's transport force on the device)
SPHERE_TRANSPORT = {
    **SPHERE_IN_SHEAR,
    "scene": {"name": "kokkos-sphere-transport"},
    "fluid": {**SPHERE_IN_SHEAR["fluid"], "transport_pressure": 10.0},
}


def main(argv: list[str]) -> int:
    build, what, out = Path(argv[0]), argv[1], Path(argv[2])
    _prepare(build)
    {"forces": forces, "runs": runs}[what](out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
