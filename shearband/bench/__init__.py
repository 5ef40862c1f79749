"""Benchmark programs behind ``shearband bench ...`` (scripts, not timed tests)."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any


def _numbers(text: str, option: str, convert: Callable[[str], Any], kind: str) -> tuple:
    """The comma-separated values of ``option`` through ``convert``, or a ValueError.

    ``kind`` names them in the message ("integers", "numbers").
    """
    try:
        values = tuple(convert(v) for v in str(text).split(",") if v.strip())
    except ValueError:
        raise ValueError(f"{option} {text!r} must be comma-separated {kind}") from None
    if not values:
        raise ValueError(f"{option} {text!r} names no value")
    return values


def int_list(text: str, option: str, minimum: int = 1) -> tuple[int, ...]:
    """The comma-separated integers of ``option`` (each ``>= minimum``), or a ValueError.

    Parameters
    ----------
    text : str
        The option's value, e.g. ``"128,256"``.
    option : str
        The option's name, for the error message.
    minimum : int
        Smallest valid integer.

    Returns
    -------
    tuple of int

    Examples
    --------
    >>> int_list("128, 256", "--grids", 2)
    (128, 256)
    """
    values = _numbers(text, option, int, "integers")
    for v in values:
        if v < minimum:
            raise ValueError(f"{option} {v} is outside the valid range [{minimum}, inf)")
    return values


def float_list(text: str, option: str, low: float, high: float) -> tuple[float, ...]:
    """The comma-separated numbers of ``option`` (each in the open range ``(low, high)``).

    Parameters
    ----------
    text : str
        The option's value, e.g. ``"0.4,0.5"``.
    option : str
        The option's name, for the error message.
    low, high : float
        The open range of valid values.

    Returns
    -------
    tuple of float

    Examples
    --------
    >>> float_list("0.4, 0.5", "--area-fractions", 0.0, 0.9)
    (0.4, 0.5)
    """
    values = _numbers(text, option, float, "numbers")
    for v in values:
        if not (low < v < high):
            raise ValueError(f"{option} {v:g} is outside the valid range ({low:g}, {high:g})")
    return values


def positive_time(value: float, option: str) -> float:
    """``value`` if it is a finite positive end time (``tau``), else a ValueError naming it.

    Parameters
    ----------
    value : float
        The end time (:math:`\\tau`).
    option : str
        The option's name, for the error message.

    Returns
    -------
    float
    """
    if not (0 < value < math.inf):
        raise ValueError(f"{option} {value!r} is outside the valid range (0, inf)")
    return float(value)
