"""Numbers in the coefficient records' JSON: real numbers, complex ones as ``[re, im]``."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..params import check_real


def parse_number(name: str, value: Any, *, allow_complex: bool = True) -> float | complex:
    """Parse a JSON number or an ``[re, im]`` pair.

    Parameters
    ----------
    name : str
        The record key, for the error message.
    value : float, complex or sequence of two floats
        The stored value.
    allow_complex : bool
        Whether a nonzero imaginary part is accepted (a ``TypeError`` otherwise).

    Returns
    -------
    float or complex
        A float when the imaginary part is zero, else the complex number.

    Raises
    ------
    ValueError
        A value that is not finite or not a number.
    """
    if isinstance(value, (list, tuple)) and len(value) == 2:
        re, im = check_real(f"{name}[0]", value[0]), check_real(f"{name}[1]", value[1])
        value = complex(re, im)
    if isinstance(value, (complex, np.complexfloating)):
        z = complex(value)
        if not (math.isfinite(z.real) and math.isfinite(z.imag)):
            raise ValueError(f"{name} must be finite, got {z!r}")
        if z.imag == 0:
            return z.real
        if not allow_complex:
            raise TypeError(f"{name} must be real, got {z!r}")
        return z
    return check_real(name, value)


def to_json_number(value: float | complex | None) -> Any:
    """The JSON form of a coefficient: a float, ``[re, im]`` for a complex one, or ``None``."""
    if value is None:
        return None
    if isinstance(value, complex):
        return [value.real, value.imag]
    return float(value)
