"""The small-``k`` form of a conserved mode, fitted to measured rates: ``D_eff`` and ``B``.

A density (conserved) mode relaxes at a rate that vanishes as ``k -> 0``:

.. math:: s(k) = -D_\\mathrm{eff} k^2 - B k^4 \\; [- C k^6]

:func:`fit_dispersion` fits it to rates with errors by weighted linear least squares (the model is
linear in its coefficients), with the standard covariance :math:`(X^T W X)^{-1}` of the stated
errors (not rescaled by :math:`\\chi^2`: the :math:`\\chi^2/\\text{dof}` is reported beside it).
The
:math:`k^6` term is added when the two-term fit is rejected (:math:`\\chi^2` p-value below
``p_min``) and a third coefficient can be determined.  A separate fit with a free constant
``s_0`` tests the conserved form (``s_0`` within its errors of zero).

A long-wave instability is ``D_eff < 0``: with :math:`B > 0` every wavenumber below
:math:`k_c = \\sqrt{-D_{\\mathrm{eff}} / B}` grows, so a periodic box of side ``L`` has a growing
layer if its first mode :math:`2 \\pi / L < k_c`; the smallest such box is :math:`L_{\\mathrm{min}}
= 2 \\pi / k_c` (:func:`banding_box`).  The onset along a parameter (the area fraction) is where
``D_eff`` crosses zero (:func:`zero_crossing`).

Units: whatever the caller uses consistently.  The stability map passes ``k`` in :math:`1/d` and
rates in units of the shear rate (``rate / eps``, :math:`\\epsilon = 2d/L` the box's shear rate in
:math:`1/(2d/U)`), so that boxes of different sides share one ``s(k)``; ``D_eff`` is then in
:math:`d^2` times the shear rate.  Nothing here knows a theory.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy import stats

#: Absolute floor of the error criterion (``1/(2d/U)``).
ERROR_FLOOR = 3e-6


def error_criterion(rate: float) -> float:
    r"""The error a rate must reach: :math:`\max(10 \% \text{ of } \lvert \text{rate}\rvert ,
    3\times 10^{-6})` (:math:`1/(2d/U)`).
    """
    return max(0.1 * abs(rate), ERROR_FLOOR)


__all__ = [
    "ERROR_FLOOR",
    "BandingBox",
    "Crossing",
    "DispersionFit",
    "banding_box",
    "error_criterion",
    "fit_dispersion",
    "zero_crossing",
]


@dataclass(frozen=True)
class DispersionFit:
    r"""Result of :func:`fit_dispersion`.

    Attributes
    ----------
    d_eff, d_eff_err : float
        ``D_eff`` and its standard error (:math:`[s] [k]^{-2}`).
    b4, b4_err : float
        ``B`` and its standard error (:math:`[s] [k]^{-4}`).
    c6, c6_err : float or None
        ``C`` of the :math:`k^6` term, when it was added.
    covariance : ndarray
        Covariance of the coefficients ``(D_eff, B[, C])``.
    chi2, dof : float, int
        :math:`\chi^2` of the kept model and its degrees of freedom.
    p_value : float
        :math:`P(\chi^2_\text{dof} \ge \chi^2)`.
    offset, offset_err : float
        ``s_0`` of the fit with a free constant (the conserved-mode check), NaN if too few
        points.
    terms : int
        2 or 3.
    n_points : int
    """

    d_eff: float
    d_eff_err: float
    b4: float
    b4_err: float
    c6: float | None
    c6_err: float | None
    covariance: np.ndarray = field(repr=False)
    chi2: float
    dof: int
    p_value: float
    offset: float
    offset_err: float
    terms: int
    n_points: int

    @property
    def chi2_dof(self) -> float:
        r""":math:`\chi^2 / \text{dof}` (NaN for ``dof = 0``)."""
        return self.chi2 / self.dof if self.dof > 0 else math.nan

    def predict(self, k: np.ndarray | float) -> np.ndarray:
        """The fitted ``s(k)``."""
        coef = [self.d_eff, self.b4] + ([self.c6] if self.c6 is not None else [])
        return _design(np.asarray(k, dtype=float), len(coef)) @ np.asarray(coef)

    def to_dict(self) -> dict[str, float | int | None]:
        """Plain values (JSON)."""
        return {
            "d_eff": self.d_eff,
            "d_eff_err": self.d_eff_err,
            "b4": self.b4,
            "b4_err": self.b4_err,
            "c6": self.c6,
            "c6_err": self.c6_err,
            "cov_d_b4": float(self.covariance[0, 1]),
            "chi2": self.chi2,
            "dof": self.dof,
            "chi2_dof": self.chi2_dof if self.dof > 0 else None,
            "p_value": self.p_value,
            "offset": self.offset if math.isfinite(self.offset) else None,
            "offset_err": self.offset_err if math.isfinite(self.offset_err) else None,
            "terms": self.terms,
            "n_points": self.n_points,
        }


def _design(k: np.ndarray, terms: int, constant: bool = False) -> np.ndarray:
    cols = [-(k ** (2 * (j + 1))) for j in range(terms)]
    if constant:
        cols.insert(0, np.ones_like(k))
    return np.stack(cols, axis=-1)


def _wls(x: np.ndarray, s: np.ndarray, err: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    w = 1.0 / err
    a = x * w[:, None]
    b = s * w
    # column scaling keeps the normal equations well conditioned (k^2 .. k^6 span decades)
    scale = np.sqrt((a * a).sum(axis=0))
    q, r = np.linalg.qr(a / scale)
    coef = np.linalg.solve(r, q.T @ b) / scale
    rinv = np.linalg.inv(r)
    cov = (rinv @ rinv.T) / np.outer(scale, scale)
    res = b - a @ coef
    return coef, cov, float(res @ res)


def fit_dispersion(
    k: Sequence[float] | np.ndarray,
    rate: Sequence[float] | np.ndarray,
    rate_err: Sequence[float] | np.ndarray,
    *,
    terms: int | None = None,
    p_min: float = 0.01,
) -> DispersionFit:
    r"""Weighted fit of :math:`s(k) = -D_{\mathrm{eff}} k^2 - B k^4 [- C k^6]` (module docstring).

    Parameters
    ----------
    k : array
        Wavenumbers (``> 0``).
    rate, rate_err : array
        Rates and their standard errors (``> 0``), same units.
    terms : {2, 3}, optional
        Force the model; default: 2, or 3 when the 2-term fit has a :math:`\chi^2` p-value below
        ``p_min`` and there are at least 4 points.
    p_min : float
        Threshold of the :math:`\chi^2` test that adds the :math:`k^6` term.

    Returns
    -------
    DispersionFit

    Raises
    ------
    ValueError
        Fewer points than coefficients, non-positive ``k`` or errors, non-finite values.
    """
    kk = np.asarray(k, dtype=float).ravel()
    s = np.asarray(rate, dtype=float).ravel()
    e = np.asarray(rate_err, dtype=float).ravel()
    if not (kk.shape == s.shape == e.shape):
        raise ValueError(
            f"k, rate and rate_err must have the same length, got {kk.size}, {s.size}, {e.size}"
        )
    if not (np.isfinite(kk).all() and np.isfinite(s).all() and np.isfinite(e).all()):
        raise ValueError("k, rate and rate_err must be finite")
    if (kk <= 0).any():
        raise ValueError(f"k = {kk.min()!r} is outside the valid range (0, inf)")
    if (e <= 0).any():
        raise ValueError(f"rate_err = {e.min()!r} is outside the valid range (0, inf)")
    if terms is not None and terms not in (2, 3):
        raise ValueError(f"terms = {terms!r} is not one of 2, 3")
    need = terms or 2
    if kk.size < need:
        raise ValueError(f"{kk.size} points cannot fix {need} coefficients (need >= {need})")
    if np.unique(kk).size < need:
        raise ValueError(f"{np.unique(kk).size} distinct k cannot fix {need} coefficients")

    def fit(nt: int) -> tuple[np.ndarray, np.ndarray, float, int]:
        coef, cov, chi2 = _wls(_design(kk, nt), s, e)
        return coef, cov, chi2, kk.size - nt

    coef, cov, chi2, dof = fit(need)
    if terms is None and dof > 0 and np.unique(kk).size >= 4 and stats.chi2.sf(chi2, dof) < p_min:
        coef, cov, chi2, dof = fit(3)
    nt = coef.size
    if kk.size > nt and np.unique(kk).size > nt:
        c1, cov1, _ = _wls(_design(kk, nt, constant=True), s, e)
        offset, offset_err = float(c1[0]), float(math.sqrt(cov1[0, 0]))
    else:
        offset, offset_err = math.nan, math.nan
    p = float(stats.chi2.sf(chi2, dof)) if dof > 0 else math.nan
    err = np.sqrt(np.diag(cov))
    return DispersionFit(
        d_eff=float(coef[0]),
        d_eff_err=float(err[0]),
        b4=float(coef[1]),
        b4_err=float(err[1]),
        c6=float(coef[2]) if nt == 3 else None,
        c6_err=float(err[2]) if nt == 3 else None,
        covariance=cov,
        chi2=chi2,
        dof=int(dof),
        p_value=p,
        offset=offset,
        offset_err=offset_err,
        terms=int(nt),
        n_points=int(kk.size),
    )


@dataclass(frozen=True)
class BandingBox:
    r"""The long-wave instability of a fit with :math:`D_{\mathrm{eff}} < 0 < B`.

    Attributes
    ----------
    k_c, k_c_err : float
        Largest growing wavenumber :math:`\sqrt{-D_{\mathrm{eff}} / B}` and its error (``[k]``).
    l_min, l_min_err : float
        Smallest periodic box with a growing layer, :math:`2 \pi / k_c` (``1/[k]``).
    """

    k_c: float
    k_c_err: float
    l_min: float
    l_min_err: float


def banding_box(fit: DispersionFit) -> BandingBox | None:
    """``k_c`` and the smallest banding box of a long-wave unstable fit, else None.

    Errors by linear propagation of the covariance of ``(D_eff, B)``; :math:`k^6` term ignored
    (``k_c`` then solves the two-term form).
    """
    d, b = fit.d_eff, fit.b4
    if not (d < 0 < b):
        return None
    kc = math.sqrt(-d / b)
    # dk/dD = -1/(2 b kc), dk/dB = -kc/(2 b)
    g = np.array([-1.0 / (2.0 * b * kc), -kc / (2.0 * b)])
    var = float(g @ fit.covariance[:2, :2] @ g)
    kc_err = math.sqrt(max(var, 0.0))
    lmin = 2.0 * math.pi / kc
    return BandingBox(kc, kc_err, lmin, lmin * kc_err / kc)


@dataclass(frozen=True)
class Crossing:
    """Where a measured ``y(x)`` changes sign (:func:`zero_crossing`).

    Attributes
    ----------
    x0, x0_err : float or None
        The crossing (linear interpolation between the bracketing points) and its error
        (propagated from their errors); None when no sign change is found.
    bracket : tuple of float or None
        The two ``x`` that bracket it.
    significant : bool
        Both bracketing values are at least ``z`` errors from zero.
    bound : str
        A plain statement when there is no crossing (e.g. ``"y < 0 up to x = 0.6"``).
    """

    x0: float | None
    x0_err: float | None
    bracket: tuple[float, float] | None
    significant: bool
    bound: str


def zero_crossing(
    x: Sequence[float], y: Sequence[float], y_err: Sequence[float], *, z: float = 2.0
) -> Crossing:
    """The first sign change of ``y`` along increasing ``x`` (e.g. ``D_eff(nu_0)``).

    Parameters
    ----------
    x, y, y_err : array
        Points, values and their standard errors.
    z : float
        Number of errors for a bracketing value to count as significant.
    """
    xa = np.asarray(x, dtype=float)
    ya = np.asarray(y, dtype=float)
    ea = np.asarray(y_err, dtype=float)
    if not (xa.shape == ya.shape == ea.shape) or xa.size < 1:
        raise ValueError("x, y and y_err must be non-empty and of the same length")
    o = np.argsort(xa)
    xa, ya, ea = xa[o], ya[o], ea[o]
    for i in range(xa.size - 1):
        y1, y2 = ya[i], ya[i + 1]
        if y1 == 0.0 or np.sign(y1) != np.sign(y2):
            x1, x2 = xa[i], xa[i + 1]
            t = y1 / (y1 - y2)
            x0 = x1 + t * (x2 - x1)
            # d x0 / d y1 = (x2 - x1) * (-y2) / (y1 - y2)^2, d x0 / d y2 = (x2 - x1) y1 / (..)^2
            den = (y1 - y2) ** 2
            g1 = (x2 - x1) * (-y2) / den
            g2 = (x2 - x1) * y1 / den
            err = math.hypot(g1 * ea[i], g2 * ea[i + 1])
            sig = abs(y1) >= z * ea[i] and abs(y2) >= z * ea[i + 1]
            return Crossing(float(x0), float(err), (float(x1), float(x2)), bool(sig), "")
    sign = "> 0" if ya[-1] > 0 else "< 0"
    far = int(np.argmin(np.abs(ya) / ea))
    bound = (
        f"no sign change: y {sign} from x = {xa[0]:g} to {xa[-1]:g}; nearest to zero "
        f"at x = {xa[far]:g}: {ya[far]:.3g} ± {ea[far]:.2g}"
    )
    return Crossing(None, None, None, False, bound)
