"""Every public function or method with two or more parameters has a numpydoc Parameters section.

The public API is walked module by module: every module under ``shearband/`` whose dotted name
has no part starting with ``_``; in each, the functions and the public classes *defined in that
module* (not re-exported) and the public methods defined in those classes' own bodies
(functions, static and class methods; properties take no parameters). A numba dispatcher
(``@njit``) is read through its ``py_func``. ``self`` and ``cls`` do not count as parameters.

The test is parametrized per subpackage (``theory``, ``tdgl``, ...; a top-level module such as
``shearband/units.py`` is its own entry, ``units``) so that progress shows. Subpackages or
modules still being documented are listed in ``PENDING`` and skipped; an entry names a
subpackage (``"scenes"``) or one module inside a subpackage (``"theory.commands"``, whose
offenders are then left out of the ``theory`` entry).
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil
import re
from collections.abc import Callable, Iterator

import pytest

import shearband

#: Subpackages (or single modules, ``"package.module"``) not yet documented: skipped.
PENDING: list[str] = []

# optional extras whose absence makes a module unimportable here (the module is then skipped)
_OPTIONAL = {"mpi4py", "numba_mpi", "lammps", "dask", "distributed", "docutils"}

_SECTION = re.compile(r"^[ \t]*Parameters[ \t]*\n[ \t]*-{3,}[ \t]*$", re.MULTILINE)


def _public_modules() -> list[str]:
    names = [shearband.__name__]
    for info in pkgutil.walk_packages(shearband.__path__, prefix="shearband."):
        if not any(part.startswith("_") for part in info.name.split(".")[1:]):
            names.append(info.name)
    return sorted(names)


def _entry(module_name: str) -> str | None:
    """The PENDING/parametrize key of a module: its subpackage or its top-level name."""
    parts = module_name.split(".")
    return parts[1] if len(parts) > 1 else None


def _is_pending_module(module_name: str) -> bool:
    rel = module_name.split(".", 1)[1] if "." in module_name else ""
    return any(rel == p or rel.startswith(p + ".") for p in PENDING if "." in p)


def _unwrap(obj: object) -> Callable[..., object] | None:
    """The Python function behind ``obj`` (a numba dispatcher's ``py_func``), or None."""
    py_func = getattr(obj, "py_func", None)
    if py_func is not None and inspect.isfunction(py_func):
        return py_func
    if inspect.isfunction(obj):
        return obj
    return None


def _n_parameters(func: Callable[..., object], is_method: bool) -> int:
    try:
        params = list(inspect.signature(func).parameters.values())
    except (TypeError, ValueError):  # no introspectable signature
        return 0
    if is_method and params and params[0].name in ("self", "cls"):
        params = params[1:]
    return len(params)


def _callables(module_name: str) -> Iterator[tuple[str, Callable[..., object], bool]]:
    """(qualified name, function, is_method) of every public callable defined in a module."""
    try:
        module = importlib.import_module(module_name)
    except ImportError as exc:  # pragma: no cover - an optional extra is missing
        if exc.name and exc.name.split(".")[0] in _OPTIONAL:
            return
        raise
    for name, obj in sorted(vars(module).items()):
        if name.startswith("_"):
            continue
        func = _unwrap(obj)
        if func is not None:
            if getattr(func, "__module__", None) == module_name:
                yield f"{module_name}.{name}", func, False
            continue
        if inspect.isclass(obj) and obj.__module__ == module_name:
            for attr, member in vars(obj).items():
                if attr.startswith("_"):
                    continue
                if isinstance(member, (staticmethod, classmethod)):
                    member = member.__func__
                method = _unwrap(member)
                if method is not None:
                    yield f"{module_name}.{name}.{attr}", method, True


def undocumented(module_names: list[str]) -> list[str]:
    """Public callables with two or more parameters and no numpydoc Parameters section."""
    found = []
    for module_name in module_names:
        for qualname, func, is_method in _callables(module_name):
            if _n_parameters(func, is_method) < 2:
                continue
            doc = inspect.getdoc(func) or ""
            if not _SECTION.search(doc):
                found.append(qualname)
    return found


# characters a docstring never holds on purpose: "\t" of ``:math:`\theta``` in a non-raw
# string is a tab, "\b" of ``\beta`` a backspace, "\f" of ``\frac`` a form feed, ...
_CONTROL = re.compile(r"[\x00-\x08\x0b\x0c\x0e-\x1f\t]")


def control_characters(module_names: list[str]) -> list[str]:
    """Module, class and public-callable docstrings holding a control character."""
    found = []
    for module_name in module_names:
        try:
            module = importlib.import_module(module_name)
        except ImportError as exc:  # pragma: no cover - an optional extra is missing
            if exc.name and exc.name.split(".")[0] in _OPTIONAL:
                continue
            raise
        docs = [(module_name, module.__doc__)]
        for name, obj in vars(module).items():
            if inspect.isclass(obj) and obj.__module__ == module_name and not name.startswith("_"):
                docs.append((f"{module_name}.{name}", obj.__doc__))
        docs += [(q, f.__doc__) for q, f, _ in _callables(module_name)]
        found += [q for q, d in docs if d and _CONTROL.search(d)]
    return found


_MODULES = _public_modules()
_ENTRIES = sorted({e for m in _MODULES if (e := _entry(m)) is not None})


def test_checker_finds_a_missing_parameters_section():
    """The section detector tells a numpydoc Parameters section from prose mentioning one."""
    assert _SECTION.search("Do a thing.\n\nParameters\n----------\nx : float\n    A value.\n")
    assert not _SECTION.search("Do a thing; see the Parameters of :func:`f`.\n")
    assert not _SECTION.search("Do a thing.\n\nReturns\n-------\nfloat\n")


def test_checker_finds_a_latex_escape_in_a_non_raw_string():
    """``"\\theta"`` written in a non-raw string holds a tab; in a raw string it does not."""
    assert _CONTROL.search(":math:`\theta`")
    assert not _CONTROL.search(r":math:`\theta`")
    assert not _CONTROL.search("Two lines,\n    indented.\n")


@pytest.mark.parametrize("entry", _ENTRIES)
def test_public_callables_with_two_parameters_have_a_parameters_section(entry: str):
    """Every public callable of the subpackage with >= 2 parameters documents them."""
    if entry in PENDING:
        pytest.skip(f"{entry!r} is in PENDING (not documented yet)")
    modules = [m for m in _MODULES if _entry(m) == entry and not _is_pending_module(m)]
    offenders = undocumented(modules)
    assert not offenders, (
        f"{len(offenders)} public callables of shearband.{entry} with two or more parameters "
        "have no numpydoc 'Parameters' section:\n  " + "\n  ".join(offenders)
    )


@pytest.mark.parametrize("entry", _ENTRIES)
def test_docstrings_hold_no_control_characters(entry: str):
    """No docstring of the subpackage holds a tab or another control character.

    Such a character is a LaTeX command in a non-raw string: make that docstring raw.
    """
    if entry in PENDING:
        pytest.skip(f"{entry!r} is in PENDING (not documented yet)")
    modules = [m for m in _MODULES if _entry(m) == entry and not _is_pending_module(m)]
    bad = control_characters(modules)
    assert not bad, (
        "docstrings with a control character (a LaTeX escape in a non-raw string?):\n  "
        + "\n  ".join(bad)
    )
