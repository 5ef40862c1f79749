r"""The theory beside the measured layering stability map: :math:`\sigma(k)`, ``D_eff``, onsets.

The measurement (:mod:`shearband.stability.measure`, :mod:`shearband.modes.dispersion_fit`)
is theory-free; this module gives the theory's numbers on the same footing:

* :func:`theory_slow_rates` — the slow-branch rate of the layering matrix at the box's
  modes (:math:`1/(2d/U)`), both dissipation options (``paper``: Eq. (chi) as printed;
  ``enskog``: twice its cooling);
* :func:`theory_small_k` — the exact small-``k`` coefficients ``D_eff``, ``B`` of the
  slow branch (a polynomial in :math:`k^2` fitted to :math:`s(k)/k^2` at :math:`k \le 0.03 / d`);
* :func:`longwave_onset` — the area fraction where the theory's ``D_eff`` changes sign
  (the infinite-box onset, 0.3225 at ``e = 0.905`` for both options);
* :func:`theory_map_fit` — the theory's own rates at the map's points, with the map's error
  target, through the same :func:`~shearband.modes.dispersion_fit.fit_dispersion` as the
  DEM (what the map could resolve if the DEM were the theory);
* :func:`base_state` — the theory's steady temperature and pressure in the DEM's units.

Units: :math:`s(k) = \text{rate} / \epsilon` (the rate in units of the box's shear rate
:math:`\epsilon = 2d/L`; the theory's slow rate at fixed ``k`` is exactly proportional to ``eps``,
so boxes of different sides share one ``s(k)``), ``k`` in :math:`1/d`, ``D_eff`` in :math:`d^2` and
``B`` in
:math:`d^4` (times the shear rate).  No coefficient is fitted to the DEM here.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from ..docstrings import fill_in_docstring
from ..modes.branches import name_branches
from ..modes.dispersion_fit import DispersionFit, error_criterion, fit_dispersion

__all__ = [
    "DISSIPATIONS",
    "base_state",
    "longwave_onset",
    "rate_error_target",
    "theory_d_eff_curves",
    "theory_map_fit",
    "theory_slow_rates",
    "theory_small_k",
]

#: The theory's two dissipation options, in the order of the records.
DISSIPATIONS: tuple[str, ...] = ("paper", "enskog")

#: Reference box for the eps-independent ``s(k)`` (any ``L`` gives the same; ``d``).
_REF_L = 60.0


def rate_error_target(rate: float) -> float:
    r"""The map's error target of a rate: :math:`\max(10 \% \text{ of } \lvert \text{rate}\rvert ,
    3\times 10^{-6})` (:math:`1/(2d/U)`;
    :func:`shearband.modes.dispersion_fit.error_criterion`).
    """
    return error_criterion(rate)


def _base(nu: float, e: float, L: float, dissipation: str) -> Any:
    """The theory's base state of the box: ``BaseState(nu, e, 2 / L, dissipation)``.

    Parameters
    ----------
    nu : float
        Base area fraction :math:`\\nu_0` (dimensionless).
    e : float
        Normal restitution.
    L : float
        Box side, in :math:`d` (shear rate :math:`\\epsilon = 2/L`).
    dissipation : str
        The theory's dissipation option (one of :data:`DISSIPATIONS`).

    Returns
    -------
    shearband.theory.BaseState
        The uniform shear state of the theory for that box.
    """
    from ..theory import BaseState  # deferred: keeps the import of this module light

    return BaseState(nu, e, 2.0 / L, dissipation)


def _slow(base: Any, k: float) -> float:
    """Slow-branch rate at ``k`` (1/d) in :math:`1/(2d/U)`; NaN where no real slow branch."""
    from ..theory import layering_spectrum  # deferred: keeps the import of this module light

    named = name_branches(layering_spectrum(base, k / base.eps) * base.eps**2)
    return float(named["slow"].real) if "slow" in named else math.nan


@fill_in_docstring
def theory_slow_rates(
    area_fraction: float, restitution: float, box_length: float, modes: Sequence[int]
) -> dict[str, dict[int, float]]:
    r""":math:`{\text{option}: {n: \operatorname{Re} \lambda_{\mathrm{slow}}(k_n)}}` at :math:`k_n =
    2\pi n / L` (:math:`1/(2d/U)`).

    Parameters
    ----------
    area_fraction : float
        {ARG_AREA_FRACTION}
    restitution : float
        {ARG_RESTITUTION}
    box_length : float
        {ARG_BOX_LENGTH}
    modes : sequence of int
        Layering modes :math:`n`.

    Returns
    -------
    dict
        Per dissipation option and mode, :math:`\mathrm{Re}\,\lambda_\mathrm{slow}` in
        :math:`1/(2d/U)`.
    """
    out: dict[str, dict[int, float]] = {}
    for d in DISSIPATIONS:
        base = _base(area_fraction, restitution, box_length, d)
        out[d] = {int(n): _slow(base, 2.0 * math.pi * n / box_length) for n in modes}
    return out


def _s_of_k(
    area_fraction: float, restitution: float, dissipation: str, k: np.ndarray
) -> np.ndarray:
    base = _base(area_fraction, restitution, _REF_L, dissipation)
    return np.array([_slow(base, float(kk)) / base.eps for kk in np.atleast_1d(k)])


@fill_in_docstring
def theory_small_k(
    area_fraction: float, restitution: float, dissipation: str
) -> dict[str, float | None]:
    """The theory's small-``k`` coefficients of the slow branch, :math:`s = -D k^2 - B k^4 +
    \\ldots`.

    A quadratic in :math:`k^2` fitted to :math:`s(k)/k^2` at 15 points in :math:`k = 0.002 \\ldots
    0.03 / d` (``s`` in units of the shear rate).

    Parameters
    ----------
    area_fraction : float
        {ARG_AREA_FRACTION}
    restitution : float
        {ARG_RESTITUTION}
    dissipation : str
        The theory's dissipation option.

    Returns
    -------
    dict
        ``d_eff`` in :math:`d^2` and ``b4`` in :math:`d^4` (with :math:`s` in units of the
        shear rate) and, for :math:`D_\\mathrm{eff} < 0 < B`, ``l_min`` :math:`= 2\\pi /
        \\sqrt{-D/B}` in :math:`d` (else None).
    """
    k = np.linspace(0.002, 0.03, 15)
    s = _s_of_k(area_fraction, restitution, dissipation, k)
    _c2, c1, c0 = np.polyfit(k**2, s / k**2, 2)
    d_eff, b4 = -float(c0), -float(c1)
    lmin = 2.0 * math.pi / math.sqrt(-d_eff / b4) if d_eff < 0 < b4 else None
    return {"d_eff": d_eff, "b4": b4, "l_min": lmin}


def _first_sign_change(f: Callable[[float], float], grid: Any, rising: bool) -> float | None:
    """The first root of ``f`` on ``grid``, refined with Brent's method (``xtol = 1e-6``).

    Parameters
    ----------
    f : callable
        A real function of one real variable.
    grid : array_like
        Increasing points at which ``f`` is evaluated to bracket the root.
    rising : bool
        Look for the first step with ``f(a) < 0 <= f(b)`` (else ``f(a) > 0 >= f(b)``).

    Returns
    -------
    float or None
        The root in the first bracketing step, None if ``f`` never changes sign that way.
    """
    from scipy.optimize import brentq  # deferred: keeps the import of this module light

    vals = [f(v) for v in grid]
    for a, b, fa, fb in zip(grid[:-1], grid[1:], vals[:-1], vals[1:], strict=True):
        if (fa < 0 <= fb) if rising else (fa > 0 >= fb):
            return float(brentq(f, a, b, xtol=1e-6))
    return None


@fill_in_docstring
def longwave_onset(
    restitution: float, dissipation: str, nu_range: tuple[float, float] = (0.05, 0.65)
) -> float | None:
    """Area fraction where the theory's ``D_eff`` first turns negative (infinite box).

    Scans ``nu_range`` on 61 points and refines the first sign change with Brent's method;
    None if ``D_eff`` keeps its sign.

    Parameters
    ----------
    restitution : float
        {ARG_RESTITUTION}
    dissipation : str
        The theory's dissipation option.
    nu_range : tuple of float
        Area fractions scanned (dimensionless).

    Returns
    -------
    float or None
        The onset area fraction.
    """

    def f(nu: float) -> float:
        d = theory_small_k(nu, restitution, dissipation)["d_eff"]
        assert d is not None
        return float(d)

    return _first_sign_change(f, np.linspace(nu_range[0], nu_range[1], 61), rising=False)


@fill_in_docstring
def theory_map_fit(
    area_fraction: float,
    restitution: float,
    dissipation: str,
    points: Sequence[tuple[float, int]],
    *,
    k_max: float | None = None,
) -> DispersionFit:
    """The theory's slow rates at the map's ``(L, n)`` points, fitted as the DEM's are.

    Each rate gets the map's error target (:func:`rate_error_target`), converted to ``s``
    units; no noise is added, so the result shows the fit's bias at that precision.
    Points with ``k > k_max`` (1/d) are left out, as in the DEM fit.

    Parameters
    ----------
    area_fraction : float
        {ARG_AREA_FRACTION}
    restitution : float
        {ARG_RESTITUTION}
    dissipation : str
        The theory's dissipation option.
    points : sequence of (float, int)
        The map's ``(L, n)``: box side in :math:`d` and mode
        (:math:`k = 2\\pi n / L` in :math:`1/d`).
    k_max : float, optional
        Largest wavenumber used, in :math:`1/d` (None: all).

    Returns
    -------
    DispersionFit
        The fit of :math:`s(k)`, rates in units of the shear rate (:math:`s = \\lambda /
        \\epsilon`), :math:`k` in :math:`1/d`.
    """
    k, s, err = [], [], []
    for L, n in points:
        kn = 2.0 * math.pi * n / L
        if k_max is not None and kn > k_max * (1 + 1e-9):
            continue
        base = _base(area_fraction, restitution, L, dissipation)
        r = _slow(base, kn)
        k.append(kn)
        s.append(r / base.eps)
        err.append(rate_error_target(r) / base.eps)
    return fit_dispersion(k, s, err)


@fill_in_docstring
def base_state(area_fraction: float, restitution: float, box_length: float) -> dict[str, float]:
    """The theory's steady temperature and pressure in the DEM's units, both options.

    Parameters
    ----------
    area_fraction : float
        Area fraction :math:`\\nu` (dimensionless).
    restitution : float
        {ARG_RESTITUTION}
    box_length : float
        Box side :math:`L`, in :math:`d` (shear rate :math:`\\epsilon = 2/L`).

    Returns
    -------
    dict of str to float
        ``temperature_paper``, ``temperature_enskog``
        (:math:`\\langle|V|^2\\rangle/2`, in :math:`U^2/4`) and ``pressure_paper``,
        ``pressure_enskog`` (:math:`(P_{xx} + P_{yy})/2` of the DEM's pressure tensor, in
        :math:`m (U/2)^2 / d^2`; the theory's :math:`p(\\nu) \\theta_0` divided by
        :math:`\\pi/4`).
    """
    out: dict[str, float] = {}
    for d in DISSIPATIONS:
        base = _base(area_fraction, restitution, box_length, d)
        th = base.theta0
        out[f"temperature_{d}"] = float(0.5 * th)
        out[f"pressure_{d}"] = float(base.closures.pressure(area_fraction) * th / (math.pi / 4.0))
    return out


def theory_d_eff_curves(
    restitutions: Sequence[float], nu_range: tuple[float, float] = (0.2, 0.65), points: int = 46
) -> dict[float, dict[str, tuple[np.ndarray, np.ndarray]]]:
    """``{e: {option: (nu, D_eff)}}``: the theory's small-``k`` ``D_eff`` (:math:`d^2`) on a grid.

    Parameters
    ----------
    restitutions : sequence of float
        Normal restitutions :math:`e`.
    nu_range : tuple of float
        First and last area fraction (dimensionless).
    points : int
        Number of area fractions.

    Returns
    -------
    dict
        Per restitution and dissipation option, the area fractions and
        :math:`D_\\mathrm{eff}` (:func:`theory_small_k`, in :math:`d^2`).
    """
    nus = np.linspace(nu_range[0], nu_range[1], points)
    return {
        float(e): {
            d: (nus, np.array([theory_small_k(float(v), float(e), d)["d_eff"] for v in nus], float))
            for d in DISSIPATIONS
        }
        for e in restitutions
    }
