"""The documentation stays true: every Python block of docs/*.md runs, the API pages list what
the tutorials and examples use, and the pages are free of what breaks their rendering.

The Python blocks of one page run in order, in one namespace, in a fresh working directory
(pages build on their earlier blocks, as a reader would type them). ``{doctest}`` blocks are run
by ``sphinx-build -b doctest`` (CI); the tutorials and examples by their own tests.
"""

from __future__ import annotations

import ast
import importlib
import re
from pathlib import Path

import pytest

DOCS = Path(__file__).resolve().parents[1] / "docs"
PAGES = sorted(p for p in DOCS.glob("*.md") if p.name != "scenes.md")  # scenes.md: generated

#: A fenced block: its info string and its text.
FENCE = re.compile(r"^(?P<fence>`{3,})(?P<info>[^\n`]*)\n(?P<body>.*?)^(?P=fence)\s*$", re.S | re.M)


def python_blocks(page: Path) -> list[str]:
    """The bodies of the page's ```python blocks (and ```{code-block} python)."""
    out = []
    for m in FENCE.finditer(page.read_text()):
        info = m.group("info").strip()
        if info == "python" or re.fullmatch(r"\{code-block\}\s+python", info):
            out.append(m.group("body"))
    return out


@pytest.mark.parametrize("page", [p for p in PAGES if python_blocks(p)], ids=lambda p: p.name)
def test_every_python_block_of_the_page_runs(page, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    namespace: dict = {"__name__": "__docs__"}
    for k, block in enumerate(python_blocks(page)):
        try:
            exec(compile(block, f"{page.name}[block {k}]", "exec"), namespace)
        except Exception as exc:  # pragma: no cover - the failure message is the point
            raise AssertionError(f"{page.name}, python block {k} fails: {exc!r}\n{block}") from exc


def test_the_collector_finds_the_blocks_it_must_run():
    names = {p.name for p in PAGES if python_blocks(p)}
    assert {"dem.md", "coarse.md", "tdgl.md", "run.md", "theory.md"} <= names


def _imports(source: str) -> list[tuple[str, str]]:
    """``(module, name)`` of every ``from shearband... import name`` in ``source``."""
    out = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("shearband"):
            out += [(node.module, a.name) for a in node.names]
    return out


def _documented() -> dict[str, set[str] | None]:
    """``{module: members}`` of the API pages' automodule directives (None: all members)."""
    text = "\n".join(p.read_text() for p in sorted((DOCS / "api").glob("*.rst")))
    out: dict[str, set[str] | None] = {}
    for m in re.finditer(r"\.\. automodule:: (\S+)\n((?:   .*\n|\s*\n)*)", text):
        body = m.group(2)
        members = re.search(r":members:(.*(?:\n {13}.*)*)", body)
        if members is None:
            continue
        names = {n.strip() for n in members.group(1).replace("\n", " ").split(",") if n.strip()}
        out[m.group(1)] = None if not names else (out.get(m.group(1)) or set()) | names
    return out


def test_the_api_pages_list_everything_the_tutorials_and_examples_use():
    sources = [p.read_text() for p in (DOCS / "tutorials").glob("*.py")]
    sources += [p.read_text() for p in (DOCS / "examples").glob("*.py")]
    sources += [b for p in PAGES for b in python_blocks(p)]
    documented = _documented()
    missing = []
    for src in sources:
        for module, name in _imports(src):
            obj = getattr(importlib.import_module(module), name, None)
            if obj is None or isinstance(obj, type(importlib)):
                continue  # a submodule
            home = getattr(obj, "__module__", module)
            members = documented.get(home, set())
            if members is not None and name not in members:
                missing.append(f"{module}.{name} (defined in {home})")
    assert not missing, "docs/api/*.rst do not document: " + ", ".join(sorted(set(missing)))


def test_no_page_cites_files_outside_the_repository():
    for page in PAGES + [DOCS.parent / "README.md"]:
        text = page.read_text()
        for name in ("THEORY.md", "COMMON.md", "DESIGN.md", "../shared"):
            assert name not in text, f"{page.name} cites {name}"


def test_no_table_row_has_a_cell_split_by_a_pipe_in_math_or_code():
    """A ``|`` inside ``$...$`` or backticks in a table row splits its cell (use \\lvert)."""
    for page in PAGES:
        for n, line in enumerate(page.read_text().splitlines(), 1):
            if not line.lstrip().startswith("|"):
                continue
            inner = re.findall(r"\$[^$]*\$|`[^`]*`", line)
            bad = [s for s in inner if "|" in s.replace("\\|", "")]
            assert not bad, f"{page.name}:{n}: {bad}"


def test_the_build_check_flags_a_paragraph_starting_with_a_pipe():
    """conf.py's doctree check: a broken table renders as a paragraph of pipes; -W fails it."""
    import sys

    # the docs extra (sphinx) brings docutils
    nodes = pytest.importorskip("docutils.nodes")
    new_document = pytest.importorskip("docutils.utils").new_document

    sys.path.insert(0, str(DOCS))
    try:
        conf = importlib.import_module("conf")
    finally:
        sys.path.pop(0)
    doc = new_document("page")
    doc += nodes.paragraph(text="| a | <|V|^2> |\n| --- | --- |")
    doc += nodes.paragraph(text="|A|^2 of the steady states is text, not a table")
    doc += nodes.paragraph(text="fine")
    assert [p.astext()[:8] for p in conf.pipe_paragraphs(doc)] == ["| a | <|"]


#: Longest line of a code block or diagram that fits the text column: furo's column widened by
#: docs/_static/shearband.css holds 122 monospace characters at 1280 px (measured in headless
#: Chromium; tests/test_docs_browser.py checks the built pages themselves); 100 leaves room for
#: a narrower window.
MAX_BLOCK_LINE = 100


def test_code_blocks_and_diagrams_fit_the_page():
    long = []
    for page in PAGES:
        for m in FENCE.finditer(page.read_text()):
            if m.group("info").strip().startswith("{"):
                continue  # directives (toctree, literalinclude, doctest)
            long += [f"{page.name}: {ln[:50]}..." for ln in m.group("body").splitlines()
                     if len(ln) > MAX_BLOCK_LINE]  # fmt: skip
    assert not long, "lines that scroll sideways:\n" + "\n".join(long)
