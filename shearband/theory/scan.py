r"""The amplitude-equation coefficients along a range of area fractions, and where the
regime changes.

:func:`scan_coefficients` evaluates :func:`shearband.theory.amplitude.compute_coefficients`
(without the Kelvin tables) at each ``nu_0``; :func:`regime_boundaries` interpolates where
``sigma_c``, ``beta_bar`` or ``gamma_bar`` change sign (the boundaries of the super- and
subcritical regimes).  ``shearband coeffs --scan`` prints and plots both.  Coefficients are
in the scaled units of :mod:`shearband.theory.amplitude` (:math:`\tau = \epsilon^2 t`).
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

from .amplitude import compute_coefficients

__all__ = ["PAPER_THRESHOLDS", "SCAN_KEYS", "regime_boundaries", "scan_coefficients"]

#: The paper's regime thresholds in ``nu_0`` (supercritical below the first, subcritical
#: above the second), drawn beside a scan for comparison.
PAPER_THRESHOLDS: tuple[float, float] = (0.245, 0.275)

#: The coefficients whose sign changes are regime boundaries.
SCAN_KEYS: tuple[str, ...] = ("sigma_c", "beta_bar", "gamma_bar")


def scan_coefficients(
    nu_values: Iterable[float], e: float, eps: float, dissipation: str = "paper"
) -> dict[str, list[Any]]:
    r"""The critical growth rate, wavenumber, Landau constants and regime at each ``nu_0``.

    Parameters
    ----------
    nu_values : iterable of float
        Area fractions ``nu_0`` in (0, 0.7).
    e : float
        Restitution coefficient in (0, 1).
    eps : float
        Shear rate :math:`2 d / L`.
    dissipation : {"paper", "enskog"}
        Dissipation option of the closures.

    Returns
    -------
    dict
        Lists ``nu0``, ``sigma_c`` (scaled by :math:`\epsilon^2`), ``q_c``, ``beta_bar``,
        ``gamma_bar`` and ``regime`` (``"supercritical"``, ``"subcritical"`` or
        ``"neither"``), one entry per ``nu_0`` (no Kelvin tables).
    """
    out: dict[str, list[Any]] = {
        "nu0": [],
        "sigma_c": [],
        "q_c": [],
        "beta_bar": [],
        "gamma_bar": [],
        "regime": [],
    }
    for nu in nu_values:
        r = compute_coefficients(float(nu), e, eps, dissipation=dissipation, kelvin=False)
        out["nu0"].append(float(nu))
        out["sigma_c"].append(r.sigma_c)
        out["q_c"].append(r.q_c)
        out["beta_bar"].append(r.beta_bar)
        out["gamma_bar"].append(r.gamma_bar)
        out["regime"].append(r.regime)
    return out


def regime_boundaries(scan: dict[str, list[Any]]) -> list[tuple[float, str, str]]:
    """Where ``sigma_c``, ``beta_bar`` or ``gamma_bar`` change sign along a scan.

    Parameters
    ----------
    scan : dict
        A :func:`scan_coefficients` result.

    Returns
    -------
    list of (float, str, str)
        ``(nu_0, key, "- to +" or "+ to -")``, the ``nu_0`` linearly interpolated between
        neighbouring scan points, sorted by ``nu_0``.
    """
    res = []
    nu = scan["nu0"]
    for key in SCAN_KEYS:
        v = scan[key]
        for i in range(len(nu) - 1):
            if v[i] == 0 or v[i] * v[i + 1] < 0:
                x = nu[i] + (nu[i + 1] - nu[i]) * v[i] / (v[i] - v[i + 1])
                res.append((x, key, "- to +" if v[i + 1] > v[i] else "+ to -"))
    return sorted(res)
