"""Checks of scene values against their :class:`~shearband.scenes.schema.Key` declarations.

Every error is a :class:`SceneError` (a ``ValueError``) naming the dotted key
(``dem.area_fraction``) and the file: unknown keys, wrong types, missing values, values
outside the valid range.  :func:`shearband.scenes.loader.validate` applies them section by
section and adds the checks across keys.
"""

from __future__ import annotations

import copy
import difflib
import math
import re
from typing import Any

from .schema import REQUIRED, SCHEMA, Key, Section

__all__ = ["SceneError", "lookup", "unknown", "validate_section"]


class SceneError(ValueError):
    """A scene file is invalid; ``key`` and ``path`` say where."""

    def __init__(self, message: str, key: str | None = None, path: str | None = None):
        self.key = key
        self.path = path
        where = f" in {path}" if path else ""
        name = f"{key}: " if key else ""
        super().__init__(f"{name}{message}{where}")


def _type_name(value: Any) -> str:
    return type(value).__name__


def _check_scalar(k: Key, dotted: str, value: Any, path: str | None, kind: str) -> Any:
    if kind == "int":
        if isinstance(value, bool) or not isinstance(value, int):
            raise SceneError(
                f"must be an integer, got {value!r} ({_type_name(value)})", dotted, path
            )
    elif kind == "float":
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise SceneError(f"must be a number, got {value!r} ({_type_name(value)})", dotted, path)
        value = float(value)
        if not math.isfinite(value):
            raise SceneError(f"must be finite, got {value!r}", dotted, path)
    elif kind == "str":
        if not isinstance(value, str):
            raise SceneError(f"must be a string, got {value!r} ({_type_name(value)})", dotted, path)
    elif kind == "bool" and not isinstance(value, bool):
        raise SceneError(
            f"must be true or false, got {value!r} ({_type_name(value)})", dotted, path
        )
    if kind in ("int", "float"):
        bad = (k.low is not None and (value < k.low or (k.low_open and value == k.low))) or (
            k.high is not None and (value > k.high or (k.high_open and value == k.high))
        )
        if bad:
            raise SceneError(
                f"= {value!r} is outside the valid range {k.range_text()}", dotted, path
            )
    if kind == "str" and k.choices is not None and value not in k.choices:
        raise SceneError(f"= {value!r} is not {k.range_text()}", dotted, path)
    if kind == "str" and k.pattern is not None and not re.fullmatch(k.pattern, value):
        raise SceneError(f"= {value!r} is not {k.range_text()}", dotted, path)
    return value


def _check_value(k: Key, dotted: str, value: Any, path: str | None) -> Any:
    if k.type.startswith("list["):
        item = k.type[5:-1]
        if not isinstance(value, list):
            raise SceneError(
                f"must be a list of {item}, got {value!r} ({_type_name(value)})", dotted, path
            )
        n = len(value)
        if (k.min_items is not None and n < k.min_items) or (
            k.max_items is not None and n > k.max_items
        ):
            raise SceneError(f"has {n} items, valid: {k.range_text()}", dotted, path)
        return [_check_scalar(k, f"{dotted}[{i}]", v, path, item) for i, v in enumerate(value)]
    return _check_scalar(k, dotted, value, path, k.type)


def unknown(dotted: str, known: tuple[str, ...], path: str | None, what: str) -> SceneError:
    """The error of an undeclared key or section, with the closest known name.

    Parameters
    ----------
    dotted : str
        The undeclared dotted name.
    known : tuple of str
        The names declared there.
    path : str or None
        The scene file.
    what : str
        ``"key"`` or ``"section"``.
    """
    close = difflib.get_close_matches(dotted.rsplit(".", 1)[-1], known, n=1)
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    return SceneError(f"unknown {what}{hint}; known: {', '.join(known)}", dotted, path)


def validate_section(sec: Section, table: Any, path: str | None) -> dict[str, Any]:
    """The checked values of one section's table, defaults filled in.

    Parameters
    ----------
    sec : Section
        The section's schema.
    table : object
        Its table as read (a dict, or an error).
    path : str or None
        The scene file (named in the errors).
    """
    if not isinstance(table, dict):
        raise SceneError(f"must be a table, got {_type_name(table)}", sec.name, path)
    sub_tables = tuple(s.name.split(".")[-1] for s in SCHEMA if s.name.startswith(sec.name + "."))
    out: dict[str, Any] = {}
    for name, value in table.items():
        if name in sub_tables:
            continue
        if name not in sec.names:
            raise unknown(f"{sec.name}.{name}", sec.names + sub_tables, path, "key")
        out[name] = _check_value(sec.key(name), f"{sec.name}.{name}", value, path)
    for k in sec.keys:
        if k.name not in out:
            if k.required:
                raise SceneError("is required but missing", f"{sec.name}.{k.name}", path)
            out[k.name] = None if k.default is REQUIRED else copy.deepcopy(k.default)
    return out


def lookup(raw: dict, dotted: str) -> Any:
    """The table at dotted name ``dotted`` of ``raw`` (None if absent).

    Parameters
    ----------
    raw : dict
        A scene's table as read.
    dotted : str
        A dotted name (``"tdgl.explicit"``).
    """
    table: Any = raw
    for part in dotted.split("."):
        if not isinstance(table, dict) or part not in table:
            return None
        table = table[part]
    return table
