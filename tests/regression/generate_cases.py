"""Write the regression reference of the style configurations beyond the plain channel
(tests/regression/cases.yaml): rigid yes with newton on and off, the /omp variants on two
threads, and two bodies in contact through repulsion/exp (hybrid/overlay).

Run only when a change of the styles' results is intended and understood:
    python tests/regression/generate_cases.py
Each configuration is stored with its atoms, so the test does not depend on the generators'
random numbers.
"""

import sys
from datetime import date
from pathlib import Path

import numpy as np
import yaml

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

import sph_cases  # noqa: E402
from lammps import LMP_STYLE_GLOBAL, LMP_TYPE_SCALAR, LMP_TYPE_VECTOR, lammps  # noqa: E402

import lammps_susp  # noqa: E402,F401

#: case -> (configuration, newton, OpenMP threads)
CASES = {
    "rigid": ("rigid", "on", 0),
    "rigid_newton_off": ("rigid", "off", 0),
    "rigid_omp2": ("rigid", "on", 2),
    "two_bodies": ("two_bodies", "on", 0),
    "two_bodies_newton_off": ("two_bodies", "off", 0),
    "two_bodies_omp2": ("two_bodies", "on", 2),
}


def configs() -> dict:
    return {
        "rigid": sph_cases.channel_config(body_radius=2.0, omega=(30.0, -20.0, 50.0)),
        "two_bodies": sph_cases.two_body_config(),
    }


def compute(config_name: str, config: dict, newton: str, threads: int) -> dict:
    lmp = lammps(cmdargs=["-nocite", "-log", "none", "-screen", "none"])
    try:
        if config_name == "two_bodies":
            sph_cases.setup_two_bodies(lmp, config, newton, threads)
        else:
            sph_cases.setup_lammps(lmp, config, newton, threads)
        fields = sph_cases.lammps_fields(lmp)
        out = {"force": fields["f"], "number_density": fields["n"], "pressure": fields["p"]}
        if config_name == "two_bodies":
            out["virial"] = np.array(
                lmp.numpy.extract_compute("virial", LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR)
            )
            out["energy"] = np.array([lmp.extract_compute("pe", LMP_STYLE_GLOBAL, LMP_TYPE_SCALAR)])
        return out
    finally:
        lmp.close()


def main():
    doc = {
        "date_generated": date.today().isoformat(),
        "epsilon": 1e-11,
        "params": {k: list(v) if isinstance(v, tuple) else v for k, v in sph_cases.PARAMS.items()},
        "configs": {},
        "cases": {},
    }
    cfg = configs()
    for name, c in cfg.items():
        doc["configs"][name] = {
            "box": c["box"].tolist(),
            "periodic": list(c["periodic"]),
            "type": c["type"].tolist(),
            "mol": c["mol"].tolist(),
            "omega": list(c["omega"]) if isinstance(c["omega"], tuple) else c["omega"],
            "x": c["x"].tolist(),
            "v": c["v"].tolist(),
        }
    for case, (config_name, newton, threads) in CASES.items():
        values = compute(config_name, cfg[config_name], newton, threads)
        doc["cases"][case] = {
            "config": config_name,
            "newton": newton,
            "threads": threads,
            **{k: v.tolist() for k, v in values.items()},
        }
    path = HERE / "cases.yaml"
    path.write_text(yaml.safe_dump(doc, default_flow_style=None, width=120))
    print(f"wrote {path} ({len(doc['cases'])} cases)")


if __name__ == "__main__":
    main()
