#!/usr/bin/env bash
# Development only: compile the plugin into the source tree (lammps_susp/plugins/), so that
# PYTHONPATH=. python ... uses the current C++ without reinstalling. pip install . is the
# supported way and builds the same files through CMake.
set -euo pipefail
cd "$(dirname "$0")/.."
py=${PYTHON:-python}
inc=$("$py" -c "import importlib.util, os; print(os.path.join(os.path.dirname(importlib.util.find_spec('lammps').origin), 'include', 'lammps'))")
mpi=$("$py" -c "import importlib.metadata as m, pathlib; print(next(pathlib.Path(f.locate()).resolve().parent for f in m.files('mpich') if f.name == 'mpi.h'))")
mkdir -p lammps_susp/plugins
g++ -O3 -std=c++17 -fPIC -shared -Wall -Wextra -DLMP_PLUGIN -DSUSP_LAMMPS_VERSION='"22 Jul 2025 - Update 4"' \
  -Icustom_src -I"$inc" -I"$mpi" custom_src/*.cpp -o lammps_susp/plugins/suspplugin.so
echo "built lammps_susp/plugins/suspplugin.so"
