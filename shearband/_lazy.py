"""Lazy package attributes (PEP 562): the one loader behind every subpackage's ``__getattr__``.

The subpackages export names defined in submodules that import numba, h5py or py-pde; loading
those only on first use keeps ``import shearband.X`` and the CLI's start fast.
"""

from __future__ import annotations

import importlib
from collections.abc import Mapping, MutableMapping
from typing import Any

__all__ = ["load_export"]


def load_export(namespace: MutableMapping[str, Any], exports: Mapping[str, str], name: str) -> Any:
    """The attribute ``name`` of the package whose globals are ``namespace``, cached there.

    Parameters
    ----------
    namespace : dict
        The package's ``globals()`` (its ``__name__`` is the package name).
    exports : mapping
        Exported name -> where it lives: a submodule of the package (``"scan"``), an
        absolute module (``"shearband.dem.config"``), or ``"module:attribute"`` for a name
        defined under another name or elsewhere (``"shearband.io:Frame"``).
    name : str
        The attribute asked for.

    Raises
    ------
    AttributeError
        For a name the package does not export (as Python's own attribute lookup does).
    """
    package = namespace["__name__"]
    target = exports.get(name)
    if target is None:
        raise AttributeError(f"module {package!r} has no attribute {name!r}")
    module, _, attribute = target.partition(":")
    if not module.startswith("shearband"):
        module = f"{package}.{module}"
    value = getattr(importlib.import_module(module), attribute or name)
    namespace[name] = value
    return value
