"""The built pages as a reader sees them, in headless Chromium at 1280 px: no table, code block
or displayed equation is wider than the text column (nothing hides behind a scroll bar), and
MathJax typesets every formula (no error box).

Needs Debian's ``chromium`` on PATH (not part of any extra: ``apt-get install chromium``) and a
build in ``docs/_build/html`` (``sphinx-build -b html docs docs/_build/html``); skipped
otherwise. Each page is copied with a measuring script appended, loaded once, and the script's
findings read back from the DOM Chromium prints (``--dump-dom``), after MathJax has typeset.

By hand: ``python tests/test_docs_browser.py [PAGE ...]`` prints the measurements and writes a
1280 px screenshot of each page to ``docs/_build/shots/``.
"""

from __future__ import annotations

import html as html_lib
import json
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

DOCS = Path(__file__).resolve().parents[1] / "docs"
BUILD = DOCS / "_build" / "html"
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")

#: Window width of the check, in CSS pixels.
WIDTH = 1280

#: Flags for a headless Chromium on a machine without network (see the machine notes).
FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--hide-scrollbars",
]

#: Appended to a copy of each page: after load (and MathJax's typesetting) it writes what is
#: wider than the text column into ``<body data-overflow=...>``.
MEASURE = """
<script>
(function () {
  function measure() {
    var art = document.querySelector("article[role=main]") || document.querySelector("article");
    var cs = getComputedStyle(art);
    var column = art.clientWidth - parseFloat(cs.paddingLeft) - parseFloat(cs.paddingRight);
    var out = [];
    function label(e) { return (e.innerText || "").trim().split("\\n")[0].slice(0, 60); }
    art.querySelectorAll("table").forEach(function (e) {
      if (e.closest("mjx-container")) return;
      if (e.scrollWidth > column + 1) out.push(["table", e.scrollWidth, column, label(e)]);
    });
    art.querySelectorAll("pre").forEach(function (e) {
      if (e.scrollWidth > e.clientWidth + 1 || e.scrollWidth > column + 1)
        out.push(["code", e.scrollWidth, Math.min(column, e.clientWidth), label(e)]);
    });
    art.querySelectorAll("mjx-container[display=true]").forEach(function (e) {
      var w = e.firstElementChild ? e.firstElementChild.getBoundingClientRect().width : 0;
      if (w > column + 1) out.push(["math", Math.round(w), column, label(e)]);
    });
    // a formula MathJax could not typeset (unknown macro, unbalanced braces) shows in red
    document.querySelectorAll("mjx-merror").forEach(function (e) {
      out.push(["math error", 0, column, e.getAttribute("data-mjx-error") || label(e)]);
    });
    // an undefined macro is typeset as its name in red
    document.querySelectorAll('mjx-assistive-mml mtext[mathcolor="red"]').forEach(function (e) {
      out.push(["undefined macro", 0, column, e.textContent]);
    });
    document.body.setAttribute("data-column", String(column));
    document.body.setAttribute("data-overflow", JSON.stringify(out));
  }
  window.addEventListener("load", function () {
    if (window.MathJax && MathJax.startup && MathJax.startup.promise) {
      MathJax.startup.promise.then(measure, measure);
    } else {
      measure();
    }
  });
})();
</script>
"""


def pages(build: Path) -> list[Path]:
    """The pages of a build a reader reads (not the index, search and module-source pages)."""
    skip = {"genindex.html", "search.html", "py-modindex.html"}
    return sorted(
        p
        for p in build.rglob("*.html")
        if p.name not in skip and not p.relative_to(build).parts[0].startswith("_")
    )


def measure(page: Path, work: Path, text: str | None = None) -> tuple[float, list[list]]:
    """``(text column width, overflows)`` of the build's ``page`` at ``WIDTH`` px; an overflow
    is ``[kind, width, room, first line]``. ``work`` is a copy of the build to write into;
    ``text`` replaces the page's HTML (a probe)."""
    copy = work / page.relative_to(BUILD)
    copy = copy.with_name("_measure_" + copy.name)
    text = page.read_text() if text is None else text
    copy.write_text(text.replace("</body>", MEASURE + "</body>"))
    with tempfile.TemporaryDirectory() as profile:
        proc = subprocess.run(
            [CHROMIUM, *FLAGS, f"--user-data-dir={profile}", f"--window-size={WIDTH},1000"]
            + ["--virtual-time-budget=20000", "--dump-dom", copy.as_uri()],
            capture_output=True,
            text=True,
            timeout=300,
        )
    body = re.search(r"<body[^>]*>", proc.stdout)
    assert body, f"Chromium printed no page for {page.name}: {proc.stderr[-500:]}"
    attrs = dict(re.findall(r'(data-[a-z]+)="([^"]*)"', body.group(0)))
    assert "data-overflow" in attrs, f"the measuring script did not run on {page.name}"
    return float(attrs["data-column"]), json.loads(html_lib.unescape(attrs["data-overflow"]))


def screenshot(page: Path, out: Path, height: int = 2400) -> None:
    """A ``WIDTH`` px wide PNG of the top ``height`` px of ``page``."""
    with tempfile.TemporaryDirectory() as profile:
        subprocess.run(
            [CHROMIUM, *FLAGS, f"--user-data-dir={profile}", f"--window-size={WIDTH},{height}"]
            + ["--virtual-time-budget=20000", f"--screenshot={out}", page.as_uri()],
            capture_output=True,
            timeout=300,
            check=True,
        )


@pytest.fixture(scope="module")
def work(tmp_path_factory) -> Path:
    """A copy of the build, for the measuring copies of its pages."""
    dest = tmp_path_factory.mktemp("html") / "html"
    shutil.copytree(BUILD, dest)
    return dest


needs_browser = pytest.mark.skipif(
    CHROMIUM is None or not (BUILD / "index.html").is_file(),
    reason="needs chromium on PATH and a build in docs/_build/html",
)


@needs_browser
def test_the_measurement_sees_a_wide_table_and_math_errors_and_nothing_else_on_a_page(
    work,
):
    row = "<tr>" + "".join(f"<td>column-{k}-wide-cell</td>" for k in range(30)) + "</tr>"
    bad_math = (
        '<span class="math notranslate nohighlight">\\(\\frac{1}\\)</span>'
        '<span class="math notranslate nohighlight">\\(\\foo x\\)</span>'
    )
    text = (BUILD / "quickstart.html").read_text()  # a page with math (MathJax is loaded)
    extra = "<table>" + row + "</table>" + bad_math
    probe = re.sub(r"(<article[^>]*>)", lambda m: m.group(1) + extra, text, count=1)
    column, overflows = measure(BUILD / "quickstart.html", work, text=probe)
    assert column > 600
    assert sorted(o[0] for o in overflows) == ["math error", "table", "undefined macro"]


@needs_browser
@pytest.mark.parametrize(
    "page",
    pages(BUILD) if BUILD.is_dir() else [],
    ids=lambda p: str(p.relative_to(BUILD)),
)
def test_no_table_code_block_or_equation_is_wider_than_the_column_and_all_math_renders(page, work):
    column, overflows = measure(page, work)
    assert not overflows, (
        f"too wide for the {column:.0f} px column at {WIDTH} px, or math errors: "
        + "; ".join(f"{kind} {width} px ({first!r})" for kind, width, _room, first in overflows)
    )


if __name__ == "__main__":  # pragma: no cover - by hand
    names = sys.argv[1:]
    chosen = [BUILD / n for n in names] if names else pages(BUILD)
    shots = DOCS / "_build" / "shots"
    shots.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        copy = Path(tmp) / "html"
        shutil.copytree(BUILD, copy)
        for p in chosen:
            col, over = measure(p, copy)
            name = str(p.relative_to(BUILD)).replace("/", "_").replace(".html", ".png")
            screenshot(p, shots / name)
            print(f"{p.relative_to(BUILD)}: column {col:.0f} px, {len(over)} too wide")
            for kind, width, room, first in over:
                print(f"    {kind:5s} {width:5d} > {room:.0f}  {first}")
