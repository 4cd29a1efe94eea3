"""Sphinx configuration of the lammps-susp manual.

Build (from the repository's root, with the docs extra installed: pip install ".[docs]"):

    python -m sphinx -W --keep-going -b html docs docs/_build/html

Prose pages are MyST Markdown, the styles' manual pages (styles/) reStructuredText in the
LAMMPS manual's form; the scene reference is generated from the scene's pydantic models
(lammps_susp.scene_schema, by _ext/scene_reference.py) and the Python API from the docstrings (autodoc).
"""

import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "_ext"))

project = "lammps-susp"
author = "the lammps-susp developers"
copyright = "2026, the lammps-susp developers"

try:
    from importlib.metadata import version as _version

    release = _version("lammps-susp")
except Exception:  # not installed: the docs of a checkout
    release = "0.1.0"
version = release

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "lammps_lexer",
    "scene_reference",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "README.md"]
templates_path = []

myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence", "deflist"]
myst_heading_anchors = 3
myst_dmath_double_inline = True

autodoc_member_order = "bysource"
autodoc_default_options = {"members": True, "show-inheritance": False}
autodoc_typehints = "description"
napoleon_google_docstring = True
napoleon_numpy_docstring = True

html_theme = "alabaster"
html_title = f"lammps-susp {release}"
html_static_path = []
html_theme_options = {
    "description": "SPH of rigid non-spherical bodies in a Newtonian fluid, on LAMMPS",
    "fixed_sidebar": True,
    "page_width": "1100px",
    "sidebar_width": "240px",
}
html_sidebars = {"**": ["about.html", "navigation.html", "searchbox.html"]}

# the manual is built with -W: a broken reference is an error
nitpicky = False
