"""TDGL coefficients from a coefficient record (the JSON form the stages pass on).

A coefficient record is what :meth:`shearband.tdgl.TDGLCoefficients.from_dict` reads and the
report shows; the stages keep records as written (the report's coefficient tables) and build
the coefficients from them here, where they compute with them.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from ...tdgl.coefficients import TDGLCoefficients

__all__ = ["coefficients_of"]


def coefficients_of(
    record: Mapping[str, Any],
) -> tuple[TDGLCoefficients, dict[str, Any], str | None]:
    """The :class:`~shearband.tdgl.TDGLCoefficients` of a record.

    A theory record runs with the Lees-Edwards quadratic operator by default
    (:meth:`TDGLCoefficients.from_dict`; its Taylor-matched ``D1``/``D2`` tables are kept as
    diagnostics, never used as the operator).  Only a record with its own ``kelvin="none"``
    ``D1``/``D2`` tables that are ill-posed at this eps has them dropped (an xi-independent
    state never feels them).

    Returns
    -------
    (TDGLCoefficients, dict, str or None)
        The coefficients, the record they were built from (``record`` itself, or a copy
        without the tables) and a note saying what was dropped (None if nothing).

    Raises
    ------
    ValueError
        If the record is not valid even without the tables.
    """
    from ...tdgl.coefficients import TDGLCoefficients

    try:
        return TDGLCoefficients.from_dict(record), dict(record), None
    except ValueError as exc:
        if not record.get("D1_table") and not record.get("D2_table"):
            raise
        layering: dict[str, Any] = dict(record, tau_table=[], D1_table=[], D2_table=[])
        return TDGLCoefficients.from_dict(layering), layering, f"D1/D2 tables dropped ({exc})"
