"""The layout of shearband.tdgl: no import cycle between its modules, small modules."""

from __future__ import annotations

import ast
from pathlib import Path

import shearband.tdgl

PACKAGE = Path(shearband.tdgl.__file__).parent


def _imports(path: Path) -> set[str]:
    """Modules of ``shearband.tdgl`` that ``path`` imports anywhere (also inside functions)."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            if node.level == 1:  # from .x import y / from . import x
                base = node.module
                names = [base] if base else [a.name for a in node.names]
            elif node.module and node.module.startswith("shearband.tdgl."):
                names = [node.module.removeprefix("shearband.tdgl.")]
            else:
                continue
            out.update(n.split(".")[0] for n in names)
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.name.startswith("shearband.tdgl."):
                    out.add(a.name.removeprefix("shearband.tdgl.").split(".")[0])
    return out


def test_no_import_cycle_between_the_modules_of_the_tdgl_package():
    modules = {p.stem for p in PACKAGE.glob("*.py") if p.stem != "__init__"}
    graph = {m: _imports(PACKAGE / f"{m}.py") & modules for m in modules}
    assert graph["grid"] == set()
    assert graph["expression"] == set()
    solver_side = ("spectral", "etdrk4", "etdrk4_tableau", "etdrk4_stages")
    tracker_side = ("trackers", "amplitude_statistics", "guard")
    assert not any("pdes" in graph[m] for m in solver_side + tracker_side)

    def visit(m, stack):
        assert m not in stack, f"import cycle: {' -> '.join([*stack, m])}"
        for n in graph[m]:
            visit(n, [*stack, m])

    for m in modules:
        visit(m, [])


def test_modules_are_small():
    for p in PACKAGE.glob("*.py"):
        assert len(p.read_text().splitlines()) <= 600, p.name


def test_the_split_modules_are_re_exported_from_their_old_paths():
    from shearband.tdgl import amplitude_statistics, etdrk4, etdrk4_tableau, guard, trackers

    for name in etdrk4_tableau.__all__:
        assert getattr(etdrk4, name) is getattr(etdrk4_tableau, name), name
        assert name in etdrk4.__all__
    for module in (amplitude_statistics, guard):
        for name in module.__all__:
            assert getattr(trackers, name) is getattr(module, name), name
            assert name in trackers.__all__
