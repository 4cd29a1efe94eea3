"""Write the regression reference of pair style sph/adami (tests/regression/sph_adami.yaml).

Run only when a change of the style's results is intended and understood:
    python tests/regression/generate_sph_adami.py
The configuration is stored in the file too (like LAMMPS's force-style YAML tests), so the
test does not depend on the generator's random numbers.
"""

import sys
from datetime import date
from pathlib import Path

import yaml

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

import sph_cases  # noqa: E402
from lammps import lammps  # noqa: E402

import lammps_susp  # noqa: E402,F401

CONFIG = {"nx": 7, "ny": 7, "fluid_layers": 4, "wall_layers": 4, "seed": 11}


def main():
    config = sph_cases.channel_config(**CONFIG)
    lmp = lammps(cmdargs=["-nocite", "-log", "none", "-screen", "none"])
    sph_cases.setup_lammps(lmp, config)
    fields = sph_cases.lammps_fields(lmp)
    lmp.close()
    doc = {
        "style": "sph/adami",
        "date_generated": date.today().isoformat(),
        "epsilon": 1e-11,
        "pair_style": sph_cases.pair_style_command(),
        "params": {k: list(v) if isinstance(v, tuple) else v for k, v in sph_cases.PARAMS.items()},
        "box": config["box"].tolist(),
        "periodic": list(config["periodic"]),
        "type": config["type"].tolist(),
        "x": config["x"].tolist(),
        "v": config["v"].tolist(),
        "number_density": fields["n"].tolist(),
        "pressure": fields["p"].tolist(),
        "force": fields["f"].tolist(),
    }
    path = HERE / "sph_adami.yaml"
    path.write_text(yaml.safe_dump(doc, default_flow_style=None, width=120))
    print(f"wrote {path} ({len(config['x'])} atoms)")


if __name__ == "__main__":
    main()
