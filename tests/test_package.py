"""Package-wide conventions: typed, one logger convention, tests that skip only for extras."""

import ast
import re
from pathlib import Path

import shearband

ROOT = Path(shearband.__file__).parent
TESTS = Path(__file__).parent


def _modules():
    return sorted(ROOT.rglob("*.py"))


def test_the_package_ships_its_type_information():
    assert (ROOT / "py.typed").is_file()
    text = (ROOT.parent / "pyproject.toml").read_text()
    assert re.search(r'"shearband" = \[[^]]*"py\.typed"', text)


def test_every_logger_is_named_after_its_module():
    """``logging.getLogger(__name__)`` everywhere (so ``-v`` output names the module)."""
    bad = []
    for path in _modules():
        for node in ast.walk(ast.parse(path.read_text())):
            if (
                isinstance(node, ast.Call)
                and getattr(node.func, "attr", getattr(node.func, "id", None)) == "getLogger"
                and not (
                    len(node.args) == 1
                    and isinstance(node.args[0], ast.Name)
                    and node.args[0].id == "__name__"
                )
            ):
                bad.append(f"{path.relative_to(ROOT.parent)}:{node.lineno}")
    assert not bad, bad


#: Test modules that still skip on a module of the package itself, to be fixed by their
#: owners (the check below fails once an entry is fixed, so the list only shrinks).
KNOWN_OWN_MODULE_SKIPS: set[str] = set()


def test_tests_skip_only_for_optional_third_party_packages():
    """``pytest.importorskip`` of a shearband module would hide a broken module as a skip."""
    offenders = set()
    for path in TESTS.rglob("test_*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if (
                isinstance(node, ast.Call)
                and getattr(node.func, "attr", None) == "importorskip"
                and node.args
                and isinstance(node.args[0], ast.Constant)
                and str(node.args[0].value).split(".")[0] in ("shearband", "pde", "numpy", "h5py")
            ):
                offenders.add(str(path.relative_to(TESTS)))
    assert offenders == KNOWN_OWN_MODULE_SKIPS


def test_no_test_module_is_executed_by_another():
    """Fixtures live in conftest.py or data files: no test file names another test module
    (as the path of a module to load)."""
    for path in TESTS.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Constant) and isinstance(node.value, str):
                assert not re.fullmatch(r"test_\w+\.py", node.value), (path, node.value)


def _module_names() -> dict[str, Path]:
    """``dotted module name -> file`` of every module of the package (a package's
    ``__init__`` is the package's own name)."""
    names = {}
    for path in ROOT.rglob("*.py"):
        parts = list(path.relative_to(ROOT.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        names[".".join(parts)] = path
    return names


def _imports(names: dict[str, Path]) -> list[tuple[str, int, str, str | None]]:
    """Every import of the package's modules, imports inside functions included:
    ``(importer, line, imported module, imported name or None)``; relative imports resolved,
    ``from package import submodule`` counted as an import of the submodule."""
    out = []
    for mod, path in names.items():
        package = mod if path.name == "__init__.py" else mod.rpartition(".")[0]
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom):
                if node.level:
                    base = package.split(".")
                    base = base[: len(base) - (node.level - 1)]
                    target = ".".join(base + ([node.module] if node.module else []))
                else:
                    target = node.module or ""
                for a in node.names:
                    sub = f"{target}.{a.name}"
                    if sub in names:
                        out.append((mod, node.lineno, sub, None))
                    else:
                        out.append((mod, node.lineno, target, a.name))
            elif isinstance(node, ast.Import):
                out.extend((mod, node.lineno, a.name, None) for a in node.names)
    return out


def _module_graph() -> dict[str, set[str]]:
    """``module -> modules of the package it imports``, imports inside functions included."""
    names = _module_names()
    graph: dict[str, set[str]] = {m: set() for m in names}
    for mod, _, target, _ in _imports(names):
        if target in names and target != mod:
            graph[mod].add(target)
    return graph


def _layer(module: str) -> str:
    """The subpackage (or top-level module) a module belongs to: ``shearband.tdgl.pdes`` ->
    ``shearband.tdgl``, ``shearband.farm`` -> ``shearband.farm``."""
    return ".".join(module.split(".")[:2])


def _subpackage_graph(graph: dict[str, set[str]]) -> dict[str, set[str]]:
    out: dict[str, set[str]] = {}
    for mod, targets in graph.items():
        out.setdefault(_layer(mod), set()).update(
            _layer(t) for t in targets if _layer(t) != _layer(mod)
        )
    return out


def _find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import cycle of ``graph`` (as a path ``a -> ... -> a``), or None."""
    state: dict[str, int] = {}

    def visit(m: str, stack: list[str]) -> list[str] | None:
        state[m] = 1
        for n in sorted(graph[m]):
            if state.get(n) == 1:
                return [*stack[stack.index(n) :], m, n] if n in stack else [m, n]
            if n not in state and (found := visit(n, [*stack, m])):
                return found
        state[m] = 2
        return None

    for m in sorted(graph):
        if m not in state and (found := visit(m, [])):
            return found
    return None


def test_the_package_has_no_import_cycle():
    """No module reaches itself through imports (whatever the import's position), so every
    layer can be read, tested and replaced from the bottom up."""
    graph = _module_graph()
    assert {"shearband.tdgl.grid", "shearband.io", "shearband.scenes.stages.tdgl"} <= set(graph)
    assert "shearband.io.atomic" in graph["shearband.io"]  # relative imports are resolved
    cycle = _find_cycle(graph)
    assert cycle is None, "import cycle: " + " -> ".join(cycle or [])
    # the search finds a cycle where there is one
    assert _find_cycle({**graph, "shearband.io": graph["shearband.io"] | {"shearband.scenes"}})


def test_no_module_is_over_600_lines_without_a_stated_reason():
    for path in (TESTS.parent / "shearband").rglob("*.py"):
        text = path.read_text()
        if len(text.splitlines()) > 600:
            assert "longer than 600 lines because" in text, path


def test_no_subpackage_reaches_itself_through_imports():
    """The subpackages form layers (imports in functions count): e.g. the measurement
    (``modes``) below the comparison (``compare``) below the scenes, the task farm below all."""
    graph = _subpackage_graph(_module_graph())
    assert {"shearband.modes", "shearband.compare", "shearband.farm"} <= set(graph)
    assert "shearband.modes" in graph["shearband.compare"]
    cycle = _find_cycle(graph)
    assert cycle is None, "subpackage cycle: " + " -> ".join(cycle or [])
    # the search finds a subpackage cycle where there is one
    assert _find_cycle(
        {**graph, "shearband.modes": graph["shearband.modes"] | {"shearband.compare"}}
    )


def _private_imports() -> list[str]:
    """Imports of a private name (``_x``: a module, or a name in a module) from another
    subpackage than the one that holds it (``shearband._lazy``, the root package's, is
    everyone's)."""
    bad = []
    for mod, line, target, name in _imports(_module_names()):
        parts = target.split(".") + ([name] if name else [])
        if parts[0] != "shearband":
            continue
        for i, part in enumerate(parts):
            if part.startswith("_") and not part.startswith("__"):
                home = _layer(".".join(parts[:i]))  # the subpackage holding the private part
                if not (mod == home or mod.startswith(home + ".")):
                    bad.append(f"{mod}:{line} imports {'.'.join(parts)}")
                break
    return bad


def test_no_module_imports_a_private_name_of_another_package():
    bad = _private_imports()
    assert not bad, bad


def test_the_measurements_import_neither_the_theory_nor_the_tdgl():
    """``shearband.modes`` is theory-free (its comparison with the theory is ``compare``)."""
    graph = _module_graph()
    bad = sorted(
        f"{m} -> {t}"
        for m, targets in graph.items()
        if _layer(m) == "shearband.modes"
        for t in targets
        if _layer(t) in ("shearband.theory", "shearband.tdgl")
    )
    assert not bad, bad
    assert any(_layer(t) == "shearband.theory" for t in graph["shearband.compare.kelvin"])


def test_lazy_exports_are_visible_to_type_checkers():
    """Every subpackage that exports names lazily (``shearband._lazy``) imports each of them
    under ``if TYPE_CHECKING:`` too, so mypy and IDEs see what ``__getattr__`` returns."""
    checked = []
    for path in ROOT.rglob("__init__.py"):
        tree = ast.parse(path.read_text())
        maps = [
            node.value
            for node in tree.body
            if isinstance(node, (ast.Assign, ast.AnnAssign))
            and isinstance(node.value, ast.Dict)
            and "load_export" in path.read_text()
        ]
        if not maps:
            continue
        lazy = {k.value for d in maps for k in d.keys if isinstance(k, ast.Constant)}
        typed = {
            a.asname or a.name
            for node in tree.body
            if isinstance(node, ast.If) and ast.unparse(node.test) == "TYPE_CHECKING"
            for imp in node.body
            if isinstance(imp, ast.ImportFrom)
            for a in imp.names
        }
        assert lazy <= typed, (path, sorted(lazy - typed))
        checked.append(path.parent.name)
    assert {"dem", "tdgl", "coarse", "io", "rheology"} <= set(checked)


#: Modules whose imports inside functions still lack the comment that says what they defer
#: (command modules, scenes, DEM, bench: to be fixed by their owners; the check below fails
#: once an entry is clean, so the list only shrinks).
KNOWN_UNEXPLAINED_FUNCTION_IMPORTS = {
    "bench/coarse.py",
    "bench/dem.py",
    "bench/tdgl.py",
    "cli.py",
    "coarse/commands.py",
    "dem/collision.py",
    "dem/commands.py",
    "dem/config.py",
    "dem/kernels/cache.py",
    "dem/observables.py",
    "dem/runner.py",
    "lammps/commands.py",
    "lammps/dump.py",
    "lammps/runner.py",
    "params.py",
    "plots/_common.py",
    "plots/movie.py",
    "rheology/commands.py",
    "scenes/commands.py",
    "scenes/compilation.py",
    "scenes/loader.py",
    "scenes/stages/closures.py",
    "scenes/stages/coarse.py",
    "scenes/stages/compare.py",
    "scenes/stages/dem.py",
    "scenes/stages/plots.py",
    "scenes/stages/report.py",
    "scenes/stages/tdgl.py",
    "scenes/stages/theory.py",
    "sweep/commands.py",
    "sweep/runner.py",
    "sweep/variants.py",
    "tdgl/commands.py",
    "tdgl/frames.py",
    "tdgl/run.py",
    "theory/commands.py",
}


def _unexplained_function_imports() -> set[str]:
    """Modules with an import inside a function and no comment on it (same line, last line
    of the statement, or the line above) saying which heavy or optional dependency it defers."""
    out = set()
    for path in ROOT.rglob("*.py"):
        lines = path.read_text().splitlines()
        for fn in ast.walk(ast.parse(path.read_text())):
            if not isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
                continue
            for node in ast.walk(fn):
                if isinstance(node, (ast.Import, ast.ImportFrom)) and not (
                    "#" in lines[node.lineno - 1]
                    or "#" in lines[node.end_lineno - 1]  # type: ignore[operator]
                    or lines[node.lineno - 2].strip().startswith("#")
                ):
                    out.add(str(path.relative_to(ROOT)).replace("\\", "/"))
    return out


def test_imports_inside_functions_say_what_they_defer():
    """An import inside a function defers a heavy or optional dependency and says so
    (``# deferred: ...``); everything else is imported at the top of the module."""
    assert _unexplained_function_imports() == KNOWN_UNEXPLAINED_FUNCTION_IMPORTS


#: Modules that parse a command line (and only they build ``argparse.Namespace``).
CLI_MODULE_NAMES = ("commands.py", "cli.py")


def _namespaces_built(path: Path) -> list[int]:
    """Lines of ``path`` that build an ``argparse.Namespace`` (``argparse.Namespace(...)``,
    ``Namespace(...)`` imported from argparse, or under another name)."""
    tree = ast.parse(path.read_text())
    names = {"Namespace"} | {
        a.asname or a.name
        for node in ast.walk(tree)
        if isinstance(node, ast.ImportFrom) and node.module == "argparse"
        for a in node.names
        if a.name == "Namespace"
    }
    return [
        node.lineno
        for node in ast.walk(tree)
        if isinstance(node, ast.Call)
        and (
            (isinstance(node.func, ast.Attribute) and node.func.attr == "Namespace")
            or (isinstance(node.func, ast.Name) and node.func.id in names)
        )
    ]


def test_only_cli_modules_build_an_argparse_namespace(tmp_path):
    """A library function or a stage takes a typed spec, not a hand-built command line."""
    bad = [
        f"{path.relative_to(ROOT.parent)}:{line}"
        for path in _modules()
        if path.name not in CLI_MODULE_NAMES
        for line in _namespaces_built(path)
    ]
    assert not bad, bad
    # the walk finds a Namespace where there is one, under any of its names
    probe = tmp_path / "stage.py"
    probe.write_text(
        "import argparse\nfrom argparse import Namespace as NS\n\n\n"
        "def f():\n    return argparse.Namespace(a=1), NS(b=2)\n"
    )
    assert _namespaces_built(probe) == [6, 6]
