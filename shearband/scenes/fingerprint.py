"""Code identity of a stage: a hash of the source it runs, so edited code never reuses a result.

The hash of a stage (:func:`shearband.scenes.planner.stage_hashes`) covers its configuration,
its inputs and the shearband version, and also :func:`code_fingerprint` of its function: the
SHA-256 over

* the module that defines the function (all of it), and
* every module the function uses, followed through the imports of each used module, as far
  as they stay inside the package (``shearband``, and the function's own top-level package).

"Uses" means the module-level names the function's code reads (functions, classes and
modules imported by the stage module) and the imports inside its body; so the DEM stage's
hash follows ``shearband.dem`` (its kernels included) but not the comparison, while the
comparison stage follows ``shearband.compare``.  Each module enters by its syntax tree
without docstrings: reformatting, comments and documentation change no hash, a changed
statement does.  The modules are found and read statically (no code is run); a file's
text is parsed once per process.
"""

from __future__ import annotations

import ast
import functools
import hashlib
import importlib.util
import inspect
import sys
import textwrap
import types
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

__all__ = ["code_fingerprint", "code_modules"]


def _unwrap(func: Callable[..., Any]) -> Callable[..., Any]:
    while isinstance(func, functools.partial):
        func = func.func
    return inspect.unwrap(func)


def _module_file(name: str) -> Path | None:
    """The source file of module ``name`` (None if it is not a Python source module)."""
    mod = sys.modules.get(name)
    path = getattr(mod, "__file__", None) if mod is not None else None
    if path is None:
        try:
            spec = importlib.util.find_spec(name)
        except (ImportError, ValueError, AttributeError):
            return None
        path = spec.origin if spec is not None else None
    if path is None or not str(path).endswith(".py"):
        return None
    return Path(path)


def _strip_docstrings(tree: ast.AST) -> ast.AST:
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            body = node.body
            if (
                body
                and isinstance(body[0], ast.Expr)
                and isinstance(body[0].value, ast.Constant)
                and isinstance(body[0].value.value, str)
            ):
                node.body = body[1:] or [ast.Pass()]
    return tree


Imports = tuple[tuple[int, str, str], ...]


@functools.lru_cache(maxsize=1024)
def _parsed(raw: bytes, path: str) -> tuple[str, Imports, bool]:
    """(digest of the docstring-free syntax tree, imports, lazy) of one file's text.

    ``lazy``: the module defines a module-level ``__getattr__`` (PEP 562), i.e. a package
    face that loads its submodules on first use.
    """
    tree = ast.parse(raw, filename=path)
    imports = tuple(_imports(tree))
    lazy = any(isinstance(n, ast.FunctionDef) and n.name == "__getattr__" for n in tree.body)
    dump = ast.dump(_strip_docstrings(tree), annotate_fields=False, include_attributes=False)
    return hashlib.sha256(dump.encode()).hexdigest(), imports, lazy


def _file_info(path: Path) -> tuple[str, Imports, bool]:
    return _parsed(path.read_bytes(), str(path))


def _type_checking_only(node: ast.AST) -> bool:
    test = getattr(node, "test", None)
    return isinstance(node, ast.If) and (
        (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING")
        or (isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")
    )


def _imports(tree: ast.AST) -> Iterator[tuple[int, str, str]]:
    """``(level, module, name)`` of every import in ``tree`` (``name`` "" for ``import m``).

    Imports under ``if TYPE_CHECKING:`` are left out: they run no code.
    """
    todo = [tree]
    while todo:
        node = todo.pop()
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield 0, alias.name, ""
        elif isinstance(node, ast.ImportFrom):
            for alias in node.names:
                yield node.level, node.module or "", alias.name
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.If) and _type_checking_only(child):
                todo.extend(child.orelse)
            else:
                todo.append(child)


def _submodules(package: str, init: Path) -> list[str]:
    """Every module of a package (for a face that loads them lazily)."""
    out = []
    for p in sorted(init.parent.rglob("*.py")):
        rel = p.relative_to(init.parent).with_suffix("")
        parts = [x for x in rel.parts if x != "__init__"]
        out.append(".".join([package, *parts]))
    return out


def _package_of(name: str, path: Path) -> str:
    return name if path.name == "__init__.py" else name.rpartition(".")[0]


def _resolve(level: int, module: str, name: str, package: str) -> str | None:
    """The module an import statement names (a submodule if ``name`` is one)."""
    if level:
        parts = package.split(".")
        if level > len(parts):
            return None
        base = ".".join(parts[: len(parts) - level + 1])
        base = f"{base}.{module}" if module else base
    else:
        base = module
    if name and name != "*":
        sub = f"{base}.{name}"
        if _module_file(sub) is not None:
            return sub
    return base


def _within(name: str, roots: frozenset[str]) -> bool:
    return name.split(".")[0] in roots


def _used_modules(func: Callable[..., Any], roots: frozenset[str]) -> set[str]:
    """Modules the function's code reads: its globals and the imports in its body.

    Functions and classes of the function's own module that it names are read the same
    way (helpers of a stage body belong to it).
    """
    home = func.__module__
    out: set[str] = set()
    seen: set[int] = set()
    todo: list[Any] = [func]
    while todo:
        f = todo.pop()
        if id(f) in seen:
            continue
        seen.add(id(f))
        if isinstance(f, type):  # a class of the home module: its methods
            for v in vars(f).values():
                v = getattr(v, "__func__", v)  # classmethod, staticmethod
                if isinstance(v, types.FunctionType):
                    todo.append(v)
            continue
        code = getattr(f, "__code__", None)
        if code is None:
            continue
        codes, names = [code], set()
        while codes:
            c = codes.pop()
            names.update(c.co_names)
            codes.extend(x for x in c.co_consts if isinstance(x, types.CodeType))
        glb = getattr(f, "__globals__", {})
        for n in names:
            if n not in glb:
                continue
            value = glb[n]
            mod = value.__name__ if isinstance(value, types.ModuleType) else None
            mod = mod or getattr(value, "__module__", None)
            if mod == home and isinstance(value, (types.FunctionType, type)):
                todo.append(value)
            elif isinstance(mod, str) and _within(mod, roots):
                out.add(mod)
        out |= _body_imports(f, roots)
    return out


def _body_imports(func: Callable[..., Any], roots: frozenset[str]) -> set[str]:
    """The modules imported inside a function's body."""
    try:
        src = textwrap.dedent(inspect.getsource(func))
    except (OSError, TypeError):
        return set()
    package = (func.__module__ or "").rpartition(".")[0]
    mfile = _module_file(func.__module__)
    if mfile is not None:
        package = _package_of(func.__module__, mfile)
    out = set()
    for level, module, name in _imports(ast.parse(src)):
        target = _resolve(level, module, name, package)
        if target and _within(target, roots):
            out.add(target)
    return out


def code_modules(func: Callable[..., Any]) -> dict[str, Path]:
    """The modules whose source :func:`code_fingerprint` covers, with their files."""
    func = _unwrap(func)
    home = func.__module__
    roots = frozenset({"shearband", home.split(".")[0]})
    found: dict[str, Path] = {}
    home_file = _module_file(home) or Path(inspect.getsourcefile(func) or "")
    found[home] = home_file
    todo = sorted(_used_modules(func, roots) - {home})
    while todo:
        name = todo.pop()
        if name in found:
            continue
        path = _module_file(name)
        if path is None:
            continue
        found[name] = path
        package = _package_of(name, path)
        _, imports, lazy = _file_info(path)
        if lazy and path.name == "__init__.py":
            todo.extend(m for m in _submodules(name, path) if m not in found)
        for level, module, imp in imports:
            target = _resolve(level, module, imp, package)
            if target and _within(target, roots) and target not in found:
                todo.append(target)
    return found


def code_fingerprint(func: Callable[..., Any]) -> str:
    """SHA-256 (hex) of the code a stage function runs (see the module docstring)."""
    h = hashlib.sha256()
    for name, path in sorted(code_modules(func).items()):
        h.update(name.encode())
        h.update(_file_info(path)[0].encode() if path.is_file() else b"?")
    return h.hexdigest()
