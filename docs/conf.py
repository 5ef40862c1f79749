"""Sphinx configuration of the shearband documentation.

Build the HTML with ``sphinx-build -W -b html docs docs/_build/html`` and run every
example with ``sphinx-build -W -b doctest docs docs/_build/doctest``.
"""

import os
import sys

sys.path.insert(0, os.path.abspath(".."))
os.environ.setdefault("MPLBACKEND", "Agg")

import shearband  # noqa: E402

project = "shearband"
author = "the shearband developers"
release = shearband.__version__
version = release

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.doctest",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "numpydoc",
]
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
myst_enable_extensions = ["dollarmath", "colon_fence"]
myst_heading_anchors = 3
exclude_patterns = ["_build", "**/.ipynb_checkpoints"]
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
autodoc_member_order = "bysource"
autodoc_typehints = "none"
html_theme = "alabaster"
suppress_warnings = ["myst.header"]
doctest_global_setup = "import numpy as np\nimport shearband"


def _generate_pages(app):
    """Write the pages generated from code (the scene-file reference)."""
    from shearband.scenes.schema import scene_reference

    text = scene_reference()
    if not text.lstrip().startswith("#"):
        text = "# Scene-file reference\n\n" + text
    path = os.path.join(app.srcdir, "scenes.md")
    old = open(path).read() if os.path.exists(path) else None
    if old != text:  # rewrite only on change, so Sphinx does not rebuild needlessly
        with open(path, "w") as fh:
            fh.write(text)


def setup(app):
    app.connect("builder-inited", _generate_pages)
