"""Sphinx configuration of the flexcraft documentation.

Build: ``pip install -e '.[docs]' && sphinx-build -W -b html docs docs/_build/html``.
The gallery scripts (docs/gallery/plot_*.py) and the diagrams of the user guide
run at build time: every figure is drawn by code, none is stored.
"""

from __future__ import annotations

import pathlib
import sys

import matplotlib

matplotlib.use("Agg")

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "_ext"))

import inventories  # noqa: E402

import flexcraft  # noqa: E402

project = "flexcraft"
author = "the flexcraft developers"
copyright = "flexcraft developers"
release = flexcraft.__version__
version = release

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.intersphinx",
    "sphinx.ext.mathjax",
    "numpydoc",
    "matplotlib.sphinxext.plot_directive",
    "sphinx_gallery.gen_gallery",
    "myst_parser",
    "absolute_bars",
    "optional_toctree",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "auto_gallery/*.ipynb", "**/README.md", "gallery/README.rst"]
templates_path: list[str] = []
html_theme = "alabaster"
html_theme_options = {"description": "Flexible spacecraft models for attitude control", "page_width": "1100px"}
html_static_path: list[str] = []

# -- autodoc and numpydoc ----------------------------------------------------
autodoc_default_options = {"member-order": "bysource"}
autodoc_typehints = "none"  # the numpydoc sections carry types, shapes and units
autodoc_class_signature = "separated"
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = True
numpydoc_xref_ignore = "all"
numpydoc_xref_aliases = {
    "ndarray": "numpy.ndarray",
    "Axes": "matplotlib.axes.Axes",
    "StateSpace": "control.StateSpace",
    "Spacecraft": "flexcraft.Spacecraft",
    "ModalModel": "flexcraft.ModalModel",
    "Portrait": "flexcraft.Portrait",
    "Simulation": "flexcraft.Simulation",
    "Classification": "flexcraft.Classification",
    "Reduction": "flexcraft.Reduction",
}
numpydoc_validation_checks: set[str] = set()  # tests/test_docs.py checks the docstrings

# -- intersphinx (offline inventories, see _ext/inventories.py) ---------------
intersphinx_mapping = inventories.write(HERE / "_build" / "inventories")

# -- figures -------------------------------------------------------------------
plot_include_source = True
plot_html_show_source_link = False
plot_html_show_formats = False
plot_formats = [("png", 110)]
plot_rcparams = {"figure.autolayout": False}

sphinx_gallery_conf = {
    "examples_dirs": "gallery",
    "gallery_dirs": "auto_gallery",
    "filename_pattern": r"/plot_",
    "within_subsection_order": "FileNameSortKey",
    "download_all_examples": False,
    "write_computation_times": False,
    "show_memory": False,
    "remove_config_comments": True,
    "abort_on_example_error": True,
    "image_scrapers": ("matplotlib",),
    "reset_modules": ("matplotlib",),
    "matplotlib_animations": False,
}

myst_heading_anchors = 3
myst_enable_extensions = ["dollarmath"]
