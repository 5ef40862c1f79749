r"""Coefficient records as runs use them: a record whose only fault is its ``D1``/``D2`` tables.

A theory record carries the Taylor-matched :math:`D_1(\tau)`, :math:`D_2(\tau)` tables as
diagnostics; a record that asks for them as its operator (``kelvin="none"``) may be ill-posed at its
``eps``. :func:`coefficients_of_record` builds the coefficients, dropping only those tables when
they alone make the record invalid (an xi-independent state never feels them).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from .coefficients import TDGLCoefficients

__all__ = ["coefficients_of_record"]


def coefficients_of_record(
    record: Mapping[str, Any],
) -> tuple[TDGLCoefficients, dict[str, Any], str | None]:
    """The coefficients of a record, without its ``D1``/``D2`` tables if only they are bad.

    A theory record runs with the Lees-Edwards quadratic operator by default
    (:meth:`TDGLCoefficients.from_dict`; its Taylor-matched ``D1``/``D2`` tables are kept as
    diagnostics, never used as the operator).  Only a record with its own ``kelvin="none"``
    ``D1``/``D2`` tables that are ill-posed at this eps has them dropped: an xi-independent
    state never feels them.

    Parameters
    ----------
    record : mapping
        A coefficient record (docs/tdgl.md, "Coefficients").

    Returns
    -------
    (TDGLCoefficients, dict, str or None)
        The coefficients, the record they were built from (a copy of ``record``, or one
        without the tables) and a note saying what was dropped (None if nothing).

    Raises
    ------
    ValueError
        If the record is not valid even without the tables.
    """
    try:
        return TDGLCoefficients.from_dict(record), dict(record), None
    except ValueError as exc:
        if not record.get("D1_table") and not record.get("D2_table"):
            raise
        layering: dict[str, Any] = dict(record, tau_table=[], D1_table=[], D2_table=[])
        return TDGLCoefficients.from_dict(layering), layering, f"D1/D2 tables dropped ({exc})"
