"""Stage records are JSON: the package's policy writes NaN as ``null``; read it back here."""

from __future__ import annotations

import math
from typing import Any

__all__ = ["number"]


def number(value: Any) -> float:
    """A float from a record (``null``, the JSON form of NaN, is NaN again)."""
    return math.nan if value is None else float(value)
