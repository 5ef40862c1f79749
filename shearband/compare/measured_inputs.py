"""The measurements a DEM-measured TDGL is built from, read from their files.

:func:`slow_rates` reads the slow-branch rates per mode of a ``shearband spectrum`` document,
:func:`harmonic_records` the harmonic ratios of a ``shearband nonlinear`` document (or of the
power file of docs/nonlinear.md) at one point; both refuse documents of another kind with a
``ValueError`` naming the file.  :mod:`shearband.compare.measured_coefficients` turns them into
coefficients.  Rates in :math:`1/(2d/U)`, ``k`` in :math:`1/d`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

__all__ = ["METHODS", "harmonic_records", "slow_rates"]

#: How the rates of one mode measured by both estimators are used.
METHODS: tuple[str, ...] = ("combined", "seeded", "fluctuation")


# --------------------------------------------------------------------------------------
def _point(records: Sequence[Mapping[str, Any]], where: str) -> tuple[float, float, float]:
    """(area fraction, box length, restitution) shared by all records."""
    keys = ("area_fraction", "box_length", "restitution")
    vals = {
        (float(r[keys[0]]), float(r[keys[1]]), float(r[keys[2]]))
        for r in records
        if all(k in r for k in keys)
    }
    if not vals:
        raise ValueError(f"{where}: the records name no area_fraction, box_length, restitution")
    if len({(round(a, 9), round(b, 6)) for a, b, _ in vals}) > 1:
        raise ValueError(f"{where}: the records are of more than one point: {sorted(vals)}")
    return next(iter(vals))


def slow_rates(
    data: Mapping[str, Any], method: str = "combined", where: str = "spectrum"
) -> dict[str, Any]:
    """The measured slow-branch rates per mode of a spectrum document.

    Parameters
    ----------
    data : mapping
        What ``shearband spectrum --out`` wrote (its ``records``).
    method : {"combined", "seeded", "fluctuation"}
        Per mode, the inverse-variance mean of the estimators that measured it
        (``"combined"``: independent runs), or one estimator only.
    where : str
        The file's name, for the messages.

    Returns
    -------
    dict
        ``area_fraction``, ``box_length``, ``restitution``, ``modes``, ``k`` (:math:`1/d`),
        ``rate`` and ``rate_err`` (:math:`1/(2d/U)`), ``methods`` (per mode).

    Raises
    ------
    ValueError
        Not a spectrum (no ``records`` of modes, branches and rates), ``method`` unknown,
        a rate without a positive error, or fewer than two modes with a slow rate.
    """
    if method not in METHODS:
        raise ValueError(f"method = {method!r} is not one of {', '.join(METHODS)}")
    records = data.get("records") if isinstance(data, Mapping) else None
    need = ("mode", "k", "branch", "method", "rate_re", "rate_re_err")
    if not isinstance(records, list) or not records:
        raise ValueError(f"{where}: not a spectrum (no 'records' list; shearband spectrum --out)")
    if not all(isinstance(r, Mapping) and all(k in r for k in need) for r in records):
        raise ValueError(f"{where}: not a spectrum: every record needs the keys {', '.join(need)}")
    nu, box, e = _point(records, where)
    slow = [r for r in records if r["branch"] == "slow"]
    if method != "combined":
        slow = [r for r in slow if r["method"] == method]
    by_mode: dict[int, list[Mapping[str, Any]]] = {}
    for r in slow:
        if r["rate_re"] is None or r["rate_re_err"] is None:
            continue
        v, s = float(r["rate_re"]), float(r["rate_re_err"])
        if not (math.isfinite(v) and math.isfinite(s) and s > 0):
            raise ValueError(
                f"{where}: mode {r['mode']} ({r['method']}) has rate {v!r} +- {s!r}; the "
                "error must be finite and > 0"
            )
        by_mode.setdefault(int(r["mode"]), []).append(r)
    if len(by_mode) < 2:
        raise ValueError(
            f"{where}: slow-branch rates of {len(by_mode)} mode(s) "
            f"({'method ' + method if method != 'combined' else 'any method'}); sigma_c and D "
            "need at least 2"
        )
    modes = sorted(by_mode)
    k, rate, err, methods = [], [], [], []
    for n in modes:
        rs = by_mode[n]
        w = np.array([1.0 / float(r["rate_re_err"]) ** 2 for r in rs])
        vals = np.array([float(r["rate_re"]) for r in rs])
        k.append(float(rs[0]["k"]))
        rate.append(float((w * vals).sum() / w.sum()))
        err.append(float(1.0 / math.sqrt(w.sum())))
        methods.append("+".join(sorted(str(r["method"]) for r in rs)))
    return {
        "area_fraction": nu,
        "box_length": box,
        "restitution": e,
        "modes": modes,
        "k": k,
        "rate": rate,
        "rate_err": err,
        "methods": methods,
    }


def harmonic_records(
    data: Mapping[str, Any], area_fraction: float, box_length: float, where: str = "nonlinear"
) -> list[dict[str, Any]]:
    """The harmonic-ratio measurements of a ``shearband nonlinear`` document at one point.

    Parameters
    ----------
    data : mapping
        ``shearband nonlinear --out`` (its ``records``) or the power file of
        docs/nonlinear.md (its ``measurements``).
    area_fraction, box_length : float
        The point (:math:`\\nu_0`; ``L`` in ``d``).
    where : str
        The file's name, for the messages.

    Returns
    -------
    list of dict
        The records with ``quantity == "harmonic_ratio"`` at that point.

    Raises
    ------
    ValueError
        Not a nonlinear document, or none of its measurements is at the point.
    """
    rows = None
    if isinstance(data, Mapping):
        rows = data.get("measurements", data.get("records"))
    if not isinstance(rows, list):
        raise ValueError(f"{where}: not a nonlinear measurement (no 'records' list)")
    need = ("area_fraction", "box_length", "value", "err", "theory_paper", "theory_enskog")
    hs = [
        r
        for r in rows
        if isinstance(r, Mapping)
        and r.get("quantity") == "harmonic_ratio"
        and all(k in r for k in need)
    ]
    if not hs:
        raise ValueError(f"{where}: not a nonlinear measurement (no harmonic_ratio record)")
    at = [
        dict(r)
        for r in hs
        if math.isclose(float(r["area_fraction"]), area_fraction, abs_tol=1e-6)
        and math.isclose(float(r["box_length"]), box_length, rel_tol=1e-6)
    ]
    if not at:
        have = sorted({(float(r["area_fraction"]), float(r["box_length"])) for r in hs})
        raise ValueError(
            f"{where}: no harmonic ratio at area_fraction = {area_fraction!r}, box_length = "
            f"{box_length!r} (the file has (nu_0, L) = {have})"
        )
    for r in at:
        if not (float(r["err"]) > 0 and math.isfinite(float(r["value"]))):
            raise ValueError(f"{where}: harmonic ratio {r['value']!r} +- {r['err']!r}")
    return at
