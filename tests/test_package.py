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


def _module_graph() -> dict[str, set[str]]:
    """``module -> modules it imports`` for every module of the package, imports inside
    functions included (a package's ``__init__`` is the package's own node)."""
    root = TESTS.parent / "shearband"
    names = {}
    for path in root.rglob("*.py"):
        parts = list(path.relative_to(root.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        names[".".join(parts)] = path
    graph: dict[str, set[str]] = {}
    for mod, path in names.items():
        is_pkg = path.name == "__init__.py"
        package = mod if is_pkg else mod.rpartition(".")[0]
        out = set()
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
                    out.add(sub if sub in names else target)
            elif isinstance(node, ast.Import):
                out.update(a.name for a in node.names)
        graph[mod] = {m for m in out if m in names and m != mod}
    return graph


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
