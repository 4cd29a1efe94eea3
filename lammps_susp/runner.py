"""Run a scene: prepare the output folder, render the input, drive LAMMPS on 1 or N ranks."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

from . import _env, driver, outputs
from .check import assess, require_stable
from .monitors import monitors
from .errors import LammpsRunError, OutputExistsError, SceneError, SetupError
from .plan import Plan, prepare
from .render import render_input
from .scene import Scene


@dataclass(frozen=True)
class RunResult:
    out: Path  #: the output folder
    summary: dict  #: the content of summary.json

    @property
    def profile_path(self) -> Path:
        return self.out / outputs.PROFILE

    def profile(self):
        """profile.csv as a pandas DataFrame (time, z, vx)."""
        import pandas as pd

        return pd.read_csv(self.profile_path)


def job_description(plan: Plan) -> dict:
    """What the driver needs, and the derived parameters worth keeping in summary.json."""
    scene, geo, num = plan.scene, plan.geometry, plan.numerics
    counts = geo.counts
    return {
        "scene": scene.name,
        "scene_source": scene.source,
        "n_particles": {"total": geo.n_particles, **counts},
        "n_steps": num.n_steps,
        "dt": num.dt,
        "output_every": num.output_every,
        "output_interval": num.output_interval,
        "particles_every": num.particles_every,
        "particles_interval": num.particles_every * num.dt,
        "end_time_planned": num.end_time,
        "spacing": geo.spacing,
        "support": geo.support,
        "box": [list(b) for b in geo.box],
        "height": geo.height,
        "mass": num.mass,
        "rest_density": num.rest_density,
        "viscosity": num.viscosity,
        "sound_speed": num.sound_speed,
        "sound_speed_reason": num.sound_speed_reason,
        "background_pressure": num.background_pressure,
        "reference_velocity": num.reference_velocity,
        "mach": num.mach,
        "dt_limits": num.dt_limits,
        "dt_limited_by": num.dt_limited_by,
        "wall_velocity": {"top": list(scene.walls.top), "bottom": list(scene.walls.bottom)},
        "body_force": list(scene.body_force),
        "initial_velocity": scene.initial_velocity,
        "bodies": [{
            "index": bg.body.index, "shape": bg.body.shape,
            "half_axes": list(bg.body.half_axes), "center": list(bg.body.center),
            "orientation": list(bg.body.orientation),
            "density": bg.body.density or scene.fluid.density,
            "velocity": list(bg.body.velocity),
            "points_file": bg.body.points_file, "n_particles": bg.n_particles,
            "particle_mass": mass, "mass": mass * bg.n_particles,
            "volume": bg.n_particles / geo.lattice_number_density,
            "center_of_mass": bg.center_of_mass.tolist(), "extent": bg.extent,
        } for bg, mass in zip(geo.bodies, num.body_mass)],
        "contact": None if num.contact is None else dict(num.contact.__dict__),
        "comm_cutoff": num.comm_cutoff,
        "lammps_susp_version": _package_version(),
    }


def _package_version() -> str:
    from . import __version__

    return __version__


def run(scene: Scene | str | Path, out: str | Path, *, np: int = 1, threads: int = 1,
        overwrite: bool = False, progress: bool = True, resume: bool = False) -> RunResult:
    """Simulate a scene into the folder ``out`` with ``np`` MPI ranks of ``threads`` OpenMP
    threads each (threads > 1: the /omp styles, LAMMPS's -sf omp -pk omp N).

    Raises SceneError for a bad scene or one that cannot be stable (lammps_susp.check),
    OutputExistsError when ``out`` holds an earlier run (unless ``overwrite``), LammpsRunError
    when LAMMPS fails (summary.json says why). The check's warnings go into summary.json.
    """
    if not isinstance(np, int) or isinstance(np, bool) or np < 1:
        raise SceneError(f"number of MPI ranks must be a whole number >= 1, got {np!r}")
    if not isinstance(threads, int) or isinstance(threads, bool) or threads < 1:
        raise SceneError(f"number of OpenMP threads must be a whole number >= 1, got "
                         f"{threads!r}")
    plan = prepare(scene)
    report = assess(plan, np)
    require_stable(plan, report)
    out = Path(out)
    if resume:
        _check_resumable(plan, out)
    else:
        outputs.prepare_folder(out, overwrite)
        (out / outputs.INPUT).write_text(render_input(plan))
        (out / outputs.RESUME_INPUT).write_text(render_input(plan, resume=True))
        source = Path(plan.scene.source)
        if source.is_file():
            shutil.copyfile(source, out / outputs.SCENE_COPY)
        outputs.write_json(out / outputs.JOB, {**job_description(plan),
                                               "warnings": report.warnings,
                                               "monitors": monitors(plan),
                                               "restart_every": plan.numerics.restart_every,
                                               "threads": threads})

    progress = progress and sys.stderr.isatty()
    if np == 1:
        summary = driver.execute(out, progress=progress, resume=resume)
    else:
        summary = _run_mpi(out, np, progress, resume)
    if summary["status"] != "ok":
        raise LammpsRunError(f"run in '{out}' stopped: {summary['status']}")
    return RunResult(out=out, summary=summary)


def _check_resumable(plan: Plan, out: Path) -> None:
    """Refuse to resume a folder that holds no interrupted run of this very scene."""
    if not (out / outputs.JOB).exists() or not (out / outputs.INPUT).exists():
        raise OutputExistsError(f"'{out}' holds no run to resume (no {outputs.JOB})")
    if not (out / outputs.PROGRESS).exists():
        raise OutputExistsError(f"'{out}' has no restart file to resume from (no "
                                f"{outputs.PROGRESS}): run it again with --overwrite")
    if (out / outputs.INPUT).read_text() != render_input(plan):
        raise SceneError(f"{plan.scene.source}: the scene differs from the one the run in "
                         f"'{out}' started with: resume with the same scene")
    summary = out / outputs.SUMMARY
    if summary.exists() and outputs.read_json(summary).get("status") == "ok":
        raise OutputExistsError(f"the run in '{out}' is complete: nothing to resume")


def _run_mpi(out: Path, np: int, progress: bool, resume: bool = False) -> dict:
    launcher = _env.mpirun()
    if launcher is None:
        raise SetupError("mpirun of the mpich wheel not found: install lammps[mpi]")
    _env.prepare()  # LD_LIBRARY_PATH for the ranks
    cmd = [str(launcher), "-np", str(np), *_env.python_module_command("lammps_susp.driver"),
           str(out)]
    if resume:
        cmd.append("--resume")
    env = dict(os.environ, **{driver.PROGRESS_ENV: "1" if progress else "0"})
    proc = subprocess.run(cmd, env=env)
    summary_path = out / outputs.SUMMARY
    if not summary_path.exists():
        raise LammpsRunError(f"the {np}-rank run in '{out}' ended (exit status "
                             f"{proc.returncode}) without writing {outputs.SUMMARY}; see "
                             f"{out / outputs.LOG}")
    return outputs.read_json(summary_path)
