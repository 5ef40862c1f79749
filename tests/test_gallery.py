"""The gallery's example scripts (examples/) use the public API and committed data only.

They run in the documentation build (sphinx-gallery), not here; this checks what can be
checked without running them.
"""

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = sorted((ROOT / "examples").glob("plot_*.py"))


def test_the_gallery_has_its_examples_and_a_readme():
    assert (ROOT / "examples" / "README.txt").exists()
    names = {p.stem for p in EXAMPLES}
    assert {
        "plot_band_decay",
        "plot_coarse_fields",
        "plot_tdgl_frames",
        "plot_dispersion",
        "plot_rheology",
        "plot_kelvin_modes",
    } <= names


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.stem)
def test_an_example_imports_no_private_name(path):
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("shearband"):
            parts = node.module.split(".") + [a.name for a in node.names]
            assert not [p for p in parts if p.startswith("_")], f"{path.name}: {node.module}"
        if (
            isinstance(node, ast.Attribute)
            and node.attr.startswith("_")
            and not (node.attr.startswith("__") and node.attr.endswith("__"))
        ):
            raise AssertionError(f"{path.name}: private attribute {node.attr}")


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.stem)
def test_an_example_has_a_title_and_reads_only_committed_data(path):
    text = path.read_text()
    doc = ast.get_docstring(ast.parse(text))
    assert doc and re.search(r"\n=+\n", doc), f"{path.name}: no gallery title"  # noqa: PT018
    for parts in re.findall(r'read_json\(ROOT((?: / "[^"]+")+)', text):
        rel = Path(*re.findall(r'"([^"]+)"', parts))
        assert (ROOT / rel).exists(), f"{path.name} reads {rel}, which is not committed"
        assert rel.parts[0] in ("docs", "tests"), rel
