"""The built documentation loads nothing from the network: every script, stylesheet, font and
image of every page is a file of the build (MathJax included), so math renders offline.

The check runs on a small Sphinx project built with the documentation's own ``conf.py``
(theme, extensions, static files: where every page's scripts and stylesheets come from) and a
page holding math, code and a table, and, where ``docs/_build/html`` exists (after
``sphinx-build -b html docs docs/_build/html``), on every page of that build too.
"""

from __future__ import annotations

import os
import re
from html.parser import HTMLParser
from pathlib import Path

import pytest

DOCS = Path(__file__).resolve().parents[1] / "docs"
BUILD = DOCS / "_build" / "html"

#: Addresses that leave the build: a scheme (http:, https:, ftp:, data: is fine) or ``//host``.
REMOTE = re.compile(r"^\s*(?:[a-z][a-z0-9+.-]*:|//)", re.I)

#: The page of the small project: inline and display math, code, a table.
PAGE = """# Offline

Inline $\\sigma_c - D q^2$ and a display:

$$
\\partial_\\tau A = \\sigma_c A + D \\partial_\\zeta^2 A + \\bar\\beta A |A|^2
$$

```python
print(1)
```

| a | b |
|---|---|
| $x$ | 1 |
"""


class _Loads(HTMLParser):
    """The addresses a page loads: ``src`` of every element, ``href`` of ``<link>``, and the
    ``url(...)`` of inline styles."""

    def __init__(self) -> None:
        super().__init__()
        self.loads: list[tuple[str, str]] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        a = dict(attrs)
        if a.get("src"):
            self.loads.append((tag, a["src"] or ""))
        if tag == "link" and a.get("href"):
            rel = (a.get("rel") or "").lower()
            if rel not in {"index", "search", "next", "prev", "canonical"}:
                self.loads.append((tag, a["href"] or ""))
        for url in re.findall(r"url\(([^)]*)\)", a.get("style") or ""):
            self.loads.append((tag, url.strip("'\" ")))


def remote_loads(html: str) -> list[tuple[str, str]]:
    """``(tag, address)`` of everything the page loads from outside the build."""
    parser = _Loads()
    parser.feed(html)
    return [
        (tag, url) for tag, url in parser.loads if REMOTE.match(url) and not url.startswith("data:")
    ]


def css_remote_urls(css: str) -> list[str]:
    """``url(...)`` and ``@import`` addresses of a stylesheet that leave the build."""
    urls = re.findall(r"url\(\s*['\"]?([^'\")]+)", css) + re.findall(
        r"@import\s+['\"]([^'\"]+)", css
    )
    return [u for u in urls if REMOTE.match(u) and not u.startswith("data:")]


def check_build(out: Path) -> list[str]:
    """Every load from the network in the HTML pages and stylesheets under ``out``."""
    bad = []
    for page in sorted(out.rglob("*.html")):
        bad += [f"{page.relative_to(out)}: <{t}> {u}" for t, u in remote_loads(page.read_text())]
    for sheet in sorted(out.rglob("*.css")):
        bad += [f"{sheet.relative_to(out)}: {u}" for u in css_remote_urls(sheet.read_text())]
    return bad


def test_the_parser_finds_a_cdn_script_and_stylesheet_and_passes_local_files():
    html = (
        '<script src="https://cdn.example/mathjax/tex-chtml.js"></script>'
        '<link rel="stylesheet" href="//fonts.example/css">'
        '<script src="_static/mathjax/tex-chtml.js"></script>'
        '<link rel="next" href="https://example.org/next.html">'
        '<img src="data:image/png;base64,AAAA">'
    )
    assert remote_loads(html) == [
        ("script", "https://cdn.example/mathjax/tex-chtml.js"),
        ("link", "//fonts.example/css"),
    ]
    assert css_remote_urls("@font-face{src:url(https://f.example/a.woff)} a{b:url(x.png)}") == [
        "https://f.example/a.woff"
    ]


@pytest.fixture(scope="module")
def small_build(tmp_path_factory) -> Path:
    """A one-page project built with docs/conf.py."""
    sphinx_app = pytest.importorskip("sphinx.application")
    src = tmp_path_factory.mktemp("src")
    (src / "index.md").write_text(PAGE)
    out = src / "_build"
    old = os.environ.get("SHEARBAND_DOCS_GALLERY")
    os.environ["SHEARBAND_DOCS_GALLERY"] = "0"  # the one page has no gallery
    try:
        app = sphinx_app.Sphinx(
            str(src), str(DOCS), str(out), str(src / "_doctrees"), "html", status=None, warning=None
        )
        app.build()
    finally:
        if old is None:
            del os.environ["SHEARBAND_DOCS_GALLERY"]
        else:
            os.environ["SHEARBAND_DOCS_GALLERY"] = old
    return out


def test_the_docs_serve_mathjax_from_the_build(small_build):
    pytest.importorskip("sphinx")
    html = (small_build / "index.html").read_text()
    scripts = re.findall(r'<script[^>]*src="([^"]*mathjax[^"]*)"', html)
    assert scripts, "no MathJax script on a page with math"
    for src in scripts:
        assert not REMOTE.match(src), src
        assert (small_build / src.split("?")[0]).is_file(), f"{src} is not in the build"
    # MathJax's CHTML output loads its fonts relative to the script: they are there too
    assert list((small_build / "_static" / "mathjax").rglob("*.woff")), "no MathJax fonts"


def test_no_page_of_the_small_build_loads_from_the_network(small_build):
    pytest.importorskip("sphinx")
    assert not check_build(small_build), "\n".join(check_build(small_build))


def test_no_docs_source_embeds_a_remote_script_or_stylesheet():
    bad = []
    for path in sorted(DOCS.rglob("*")):
        if "_build" in path.parts or path.suffix not in {".md", ".rst", ".html", ".css"}:
            continue
        text = path.read_text()
        bad += [f"{path.relative_to(DOCS)}: <{t}> {u}" for t, u in remote_loads(text)]
        bad += (
            [f"{path.relative_to(DOCS)}: {u}" for u in css_remote_urls(text)]
            if path.suffix == ".css"
            else []
        )
    assert not bad, "\n".join(bad)


@pytest.mark.skipif(
    not (BUILD / "index.html").is_file(), reason="no docs/_build/html (build it first)"
)
def test_no_page_of_the_docs_build_loads_from_the_network():
    assert not check_build(BUILD), "\n".join(check_build(BUILD))
