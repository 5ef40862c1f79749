"""Sphinx configuration of the shearband documentation.

Build the HTML with ``sphinx-build -W -b html docs docs/_build/html`` and run every
example with ``sphinx-build -W -b doctest docs docs/_build/doctest``.
"""

import os
import sys

sys.path.insert(0, os.path.abspath(".."))
os.environ.setdefault("MPLBACKEND", "Agg")

import shearband

project = "shearband"
author = "the shearband developers"
release = shearband.__version__
version = release

# ------------------------------------------------------------------------------ extensions
extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.doctest",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "numpydoc",
    "sphinx_copybutton",
    # MathJax from the built pages, not a CDN: copies the MathJax files the package ships into
    # _build/html/_static/mathjax (tests/test_docs_offline.py checks no page loads the network)
    "sphinx-mathjax-offline",
]

# ---------------------------------------------------------------------------------- sources
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence"]
myst_heading_anchors = 3
exclude_patterns = ["_build", "**/.ipynb_checkpoints"]

# ------------------------------------------------------------------------------- API pages
autosummary_generate = False  # the API pages (docs/api/*.rst) are written by hand
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
autodoc_member_order = "bysource"
autodoc_typehints = "none"
suppress_warnings = ["myst.header"]
doctest_global_setup = "import numpy as np\nimport shearband"

# ------------------------------------------------------------------------------------ math
mathjax_path = "mathjax/tex-chtml.js"  # relative: served from _static (sphinx-mathjax-offline)

# ------------------------------------------------------------------------------------ HTML
html_theme = "furo"
html_title = f"shearband {release}"
html_static_path = ["_static"]
html_css_files = ["shearband.css"]  # a wider text column (tests/test_docs_offline.py)
copybutton_prompt_text = r">>> |\.\.\. |\$ "
copybutton_prompt_is_regexp = True


def _generate_pages(app):
    """Write the pages generated from code (the scene-file reference)."""
    from shearband.scenes.schema import scene_reference

    text = scene_reference()
    if not text.lstrip().startswith("#"):
        text = "# Scene-file reference\n\n" + text
    path = os.path.join(app.srcdir, "scenes.md")
    old = None
    if os.path.exists(path):
        with open(path) as fh:
            old = fh.read()
    if old != text:  # rewrite only on change, so Sphinx does not rebuild needlessly
        with open(path, "w") as fh:
            fh.write(text)


def pipe_paragraphs(doctree):
    """Paragraphs that start with a table row, ``| ... |``: a Markdown table that did not render.

    (A paragraph starting with an absolute value, ``|A|^2 of ...``, is text, not a table row.)
    """
    import re

    from docutils import nodes

    row = re.compile(r"^\|\s.*\|$")
    return [
        p
        for p in doctree.findall(nodes.paragraph)
        if row.match(p.astext().strip().splitlines()[0].strip() if p.astext().strip() else "")
    ]


def _check_rendering(app, doctree, docname):
    """Warn (an error under ``-W``) about every paragraph that starts with ``|``."""
    from sphinx.util import logging

    log = logging.getLogger("shearband.docs")
    for p in pipe_paragraphs(doctree):
        log.warning(
            "a paragraph starts with '|' (a table that did not render): %r",
            p.astext()[:60],
            location=(docname, p.line),
        )


#: The paper's equation labels with a row on docs/paper_labels.md (``<span id="eq-...">``).
PAPER_LABELS_PAGE = "paper_labels"


def _label_anchor(label):
    """A label's anchor on the labels page: ``hybrid_GL3_red`` -> ``eq-hybrid-gl3-red``."""
    return "eq-" + label.lower().replace("_", "-")


def _known_labels(srcdir):
    """The anchors of the labels page's rows."""
    import re

    with open(os.path.join(srcdir, PAPER_LABELS_PAGE + ".md")) as fh:
        text = fh.read()
    return set(re.findall(r'<span id="(eq-[a-z0-9-]+)"></span>', text))


def peq_role(name, rawtext, text, lineno, inliner, options=None, content=None):
    """``{peq}`hybrid_GL3_red``` renders "(hybrid_GL3_red)" linked to its row of the labels page;
    an unknown label is an error."""
    from docutils import nodes

    env = inliner.document.settings.env
    anchor = _label_anchor(text)
    if anchor not in _known_labels(env.srcdir):
        msg = inliner.reporter.error(
            f"unknown paper label {text!r}: add it to {PAPER_LABELS_PAGE}.md", line=lineno
        )
        return [inliner.problematic(rawtext, rawtext, msg)], [msg]
    target = "../" * env.docname.count("/") + PAPER_LABELS_PAGE + ".html"
    return [nodes.reference(rawtext, f"({text})", refuri=f"{target}#{anchor}")], []


def setup(app):
    app.add_role("peq", peq_role)
    app.connect("builder-inited", _generate_pages)
    app.connect("doctree-resolved", _check_rendering)


# --- gallery of example scripts (sphinx-gallery, as py-pde's docs) --------------------------
# The scripts in examples/ (repository root) run in the HTML build; their figures and
# outputs go to docs/gallery/ (build output, not committed).  Heavy data are read from
# docs/data/ (the command that makes them is written in each example).
# SHEARBAND_DOCS_GALLERY=0 leaves it out (tests/test_docs_offline.py builds a one-page project
# with this conf.py, where the examples would run for nothing).
if os.environ.get("SHEARBAND_DOCS_GALLERY", "1") != "0":
    extensions.append("sphinx_gallery.gen_gallery")
sphinx_gallery_conf = {
    "examples_dirs": "../examples",
    "gallery_dirs": "gallery",
    "filename_pattern": r"/plot_",
    "within_subsection_order": "FileNameSortKey",
    "download_all_examples": False,
    "remove_config_comments": True,
    "matplotlib_animations": False,
    "image_scrapers": ("matplotlib",),
    "reset_modules": ("matplotlib",),
    "abort_on_example_error": True,
    "show_memory": False,
    "show_signature": False,
    # the execution-times pages load jQuery and DataTables from a CDN: the docs stay offline
    "write_computation_times": False,
}

# --- quoted numbers: README.md and findings.md filled from docs/data (docs/_ext) -------------
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "_ext"))
extensions.append("quoted_numbers")
