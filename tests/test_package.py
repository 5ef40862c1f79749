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
