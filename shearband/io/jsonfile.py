"""The package's one JSON convention (every JSON file it writes goes through here).

Policy
------
* Complex numbers are ``[re, im]`` (also what py-pde's ``FileStorage`` info needs).
* Non-finite floats (NaN, +-inf) are written as ``null``: the files stay standard JSON
  (``allow_nan=False``), readable by any JSON parser; a reader maps ``null`` back to "no
  value".  Tables meant for people (reports) say in words what a missing number means.
* NumPy scalars and arrays become Python numbers and lists; paths become strings;
  dataclasses with a ``to_dict()`` method are written through it.
* Anything else is an error (no silent ``str()`` of an unknown object).

Files are written atomically (:mod:`shearband.io.atomic`).  :func:`read_json` turns every
way a file can be unreadable into one ``ValueError`` naming the file.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from .atomic import write_text_atomic
from .outputs import check_input

__all__ = ["dumps", "read_json", "to_jsonable", "write_json"]


def to_jsonable(obj: Any) -> Any:
    """``obj`` with every leaf made JSON-safe by the policy of this module."""
    if obj is None or isinstance(obj, (bool, str)):
        return obj
    if isinstance(obj, (int, np.integer)) and not isinstance(obj, np.bool_):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, (float, np.floating)):
        v = float(obj)
        return v if math.isfinite(v) else None
    if isinstance(obj, (complex, np.complexfloating)):
        z = complex(obj)
        return [to_jsonable(z.real), to_jsonable(z.imag)]
    if isinstance(obj, Mapping):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, os.PathLike):
        return os.fspath(obj)
    to_dict = getattr(obj, "to_dict", None)
    if callable(to_dict):
        return to_jsonable(to_dict())
    raise TypeError(f"cannot write {type(obj).__name__} {obj!r} to JSON")


def dumps(obj: Any, *, indent: int | None = 1, sort_keys: bool = False) -> str:
    """JSON text of ``obj`` by the policy of this module.

    Parameters
    ----------
    obj : Any
        A JSON-serialisable object (module docstring).
    indent : int, optional
        Indentation (None: one line).
    sort_keys : bool
        Sort the keys of mappings.

    Returns
    -------
    str
    """
    return json.dumps(to_jsonable(obj), indent=indent, sort_keys=sort_keys, allow_nan=False)


def write_json(
    path: str | os.PathLike, obj: Any, *, indent: int | None = 1, sort_keys: bool = False
) -> Path:
    """Write ``obj`` as JSON to ``path`` atomically (trailing newline); return the path.

    Parameters
    ----------
    path : str or Path
        The file name.
    obj, indent, sort_keys
        As for :func:`dumps`.

    Returns
    -------
    Path
    """
    return write_text_atomic(path, dumps(obj, indent=indent, sort_keys=sort_keys) + "\n")


def read_json(path: str | os.PathLike, what: str = "JSON file") -> Any:
    """Read a JSON file; every failure is one ``ValueError``/``FileNotFoundError`` naming it.

    Parameters
    ----------
    path : str or Path
        The file.
    what : str
        What the file is, for the message (e.g. ``"--coeffs file"``).
    """
    p = check_input(path, what)
    try:
        text = p.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise ValueError(f"{what} {p} is not a text (UTF-8 JSON) file") from None
    except OSError as exc:
        raise ValueError(f"{what} {p} cannot be read: {exc.strerror or exc}") from None
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise ValueError(
            f"{what} {p} is not valid JSON (line {exc.lineno}, column {exc.colno}: {exc.msg})"
        ) from None
    except RecursionError:
        raise ValueError(f"{what} {p} is not a shearband file: its JSON nests too deep") from None
