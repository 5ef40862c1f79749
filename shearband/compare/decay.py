r"""Rates of a band's amplitude, :math:`a(\tau) = a_0 \exp(\text{rate} (\tau - \tau_0))`, with
honest errors.

The signal of a seeded band is the signed projection of its density mode on the seed's phase,
:math:`2 \operatorname{Re}[c_m \exp(-i \phi_0)]` (:meth:`shearband.compare.BandHistory.projection`):
its noise has zero mean, unlike :math:`2 \lvert c_m\rvert`, which never falls below the noise level
:math:`\sqrt{\pi / N}` and so biases a decay rate toward zero.  The rate is fitted to the amplitude
itself (nonlinear least squares, ``scipy.optimize.curve_fit``), not to its logarithm, so points near
the noise weigh as much as their noise and no floor has to cut them out.

Errors.  With three or more independent replicas the standard error is the scatter of the
per-replica rates over :math:`\sqrt{R}` (the noise of one history is correlated in time, so the
fit's own covariance underestimates it; the replicas do not share that correlation).  With
fewer, it is the fit's covariance (stated as such: ``method = "fit covariance"``).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..rates import PER_TAU, Rate

__all__ = ["RateFit", "amplitude_at_rate", "fit_rate"]

#: Fewest replicas whose scatter gives the standard error.
MIN_REPLICAS_FOR_SCATTER = 3


@dataclass(frozen=True)
class RateFit:
    r"""An exponential fit :math:`a_0 \exp(\text{rate} (\tau - \tau_0))` of a band amplitude.

    The rate is a :class:`~shearband.rates.Rate`; the fit adds its amplitude, the replicas'
    own rates and, when there is no fit, the reason.

    Attributes
    ----------
    rate : Rate
        The rate per unit tau (:data:`~shearband.rates.PER_TAU`) with its standard error,
        the window ``(tau_from, tau_to)`` and the error's estimator (``"replica scatter"``,
        ``"fit covariance"``, or ``"none"`` when not fitted: value and error NaN).
    amplitude : float
        ``a_0`` at ``tau_0``.
    replica_rates : list of float
        The rate of every replica (one entry for a single history).
    reason : str or None
        Why there is no fit (too few points, no signal), else None.
    """

    rate: Rate
    amplitude: float
    replica_rates: list[float]
    reason: str | None = None

    @property
    def fitted(self) -> bool:
        """Whether a rate was fitted."""
        return self.reason is None and self.rate.measured

    @property
    def relative_error(self) -> float:
        r""":math:`\text{err} / \lvert \text{rate}\rvert` (inf if the rate is 0 or not fitted)."""
        return self.rate.relative_error if self.fitted else math.inf

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe form (NaN becomes null through the package's JSON policy): the keys
        ``rate``, ``stderr``, ``amplitude``, ``tau_from``, ``tau_to``, ``n_points``,
        ``n_replicas``, ``method``, ``replica_rates``, ``reason``.
        """
        r = self.rate
        window = r.window if r.window is not None else (math.nan, math.nan)
        return {
            "rate": r.value,
            "stderr": r.err,
            "amplitude": self.amplitude,
            "tau_from": window[0],
            "tau_to": window[1],
            "n_points": r.n_points,
            "n_replicas": r.n_replicas,
            "method": r.estimator,
            "replica_rates": list(self.replica_rates),
            "reason": self.reason,
        }


def _exp_fit(tau: np.ndarray, y: np.ndarray, t0: float) -> tuple[float, float, float] | None:
    """``(a_0, rate, stderr_rate)`` of ``y = a_0 exp(rate (tau - t0))`` (None if it fails)."""
    from scipy.optimize import (  # deferred: scipy is heavy, loaded on first use
        OptimizeWarning,
        curve_fit,
    )

    def model(t: np.ndarray, a: float, r: float) -> np.ndarray:
        return a * np.exp(r * (t - t0))

    pos = y[y > 0]
    start_rate = 0.0
    if pos.size >= 2 and y[0] > 0:
        start_rate = float(np.log(max(pos[-1], 1e-12) / y[0]) / max(tau[-1] - tau[0], 1e-12))
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", OptimizeWarning)
            p, cov = curve_fit(model, tau, y, p0=(float(y[0]), start_rate), maxfev=10_000)
    except (RuntimeError, ValueError, OptimizeWarning):
        return None
    if not np.all(np.isfinite(p)) or not np.all(np.isfinite(cov)):
        return None
    return float(p[0]), float(p[1]), float(math.sqrt(max(cov[1, 1], 0.0)))


def fit_rate(
    tau: np.ndarray,
    amplitude: np.ndarray,
    *,
    start_tau: float = 0.0,
    end_tau: float | None = None,
    noise: float | None = None,
) -> RateFit:
    r"""Fit :math:`a_0 \exp(\text{rate} (\tau - \mathtt{start\_tau}))` to one history or to replicas
    of it.

    Parameters
    ----------
    tau : array (T,)
        Times (tau).
    amplitude : array (T,) or (R, T)
        The band's amplitude (signed projection, or :math:`2 \lvert c_m\rvert`), one row per
        replica; the rate is fitted to the replica mean, its error from the replicas' scatter.
    start_tau, end_tau : float
        The window (``end_tau`` None: to the end).
    noise : float, optional
        Noise level of one history's amplitude: if the replica mean never rises above twice
        :math:`\text{noise} / \sqrt{R}` in the window there is no band to fit (``reason`` says so).

    Returns
    -------
    RateFit
    """
    t = np.asarray(tau, dtype=float)
    y = np.atleast_2d(np.asarray(amplitude, dtype=float))
    r = y.shape[0]
    end = float(t.max()) if end_tau is None else float(end_tau)
    keep = (t >= start_tau - 1e-12) & (t <= end + 1e-12) & np.all(np.isfinite(y), axis=0)
    t, y = t[keep], y[:, keep]
    mean = y.mean(axis=0)
    nan = float("nan")

    def rate_of(value: float, err: float, estimator: str) -> Rate:
        return Rate(value, err, PER_TAU, estimator, (start_tau, end), int(t.size), r)

    def none(reason: str) -> RateFit:
        return RateFit(rate_of(nan, nan, "none"), nan, [], reason)

    if t.size < 3:
        return none(f"not fitted: {t.size} points in tau {start_tau:g}..{end:g}")
    if noise is not None and not np.any(np.abs(mean) > 2.0 * noise / math.sqrt(r)):
        return none("not fitted: no band above noise")
    pooled = _exp_fit(t, mean, start_tau)
    if pooled is None:
        return none("not fitted: the exponential fit failed")
    a0, rate, err = pooled
    rates = [rate] if r == 1 else []
    if r > 1:
        for row in y:
            f = _exp_fit(t, row, start_tau)
            rates.append(f[1] if f is not None else nan)
    finite = [x for x in rates if math.isfinite(x)]
    if r >= MIN_REPLICAS_FOR_SCATTER and len(finite) == r:
        err, method = float(np.std(finite, ddof=1) / math.sqrt(r)), "replica scatter"
    else:
        method = "fit covariance"
    return RateFit(rate_of(rate, err, method), a0, rates)


def amplitude_at_rate(tau: Any, y: Any, rate: float, t0: float) -> float:
    r"""The least-squares amplitude :math:`a_0` of ``y`` for a given rate, from ``t0`` on.

    With the rate :math:`r` fixed, :math:`y \approx a_0 e^{r (\tau - \tau_0)}` over the points
    :math:`\tau_i \ge \tau_0` is linear in :math:`a_0`, and its least-squares solution is

    .. math::

        a_0 = \frac{\sum_i y_i \, e^{r (\tau_i - \tau_0)}}{\sum_i e^{2 r (\tau_i - \tau_0)}} .

    This is the amplitude a fitted rate's exponential starts from (the figure's fit line).

    Parameters
    ----------
    tau : array_like
        Times, in :math:`\tau`.
    y : array_like
        The amplitude at ``tau`` (units of the amplitude).
    rate : float
        The rate :math:`r`, per :math:`\tau`.
    t0 : float
        Start of the window, in :math:`\tau` (points from ``t0 - 1e-12`` on count).

    Returns
    -------
    float
        :math:`a_0`, in the units of ``y`` (NaN if no point is in the window).

    Examples
    --------
    >>> from shearband.compare.decay import amplitude_at_rate
    >>> import numpy as np
    >>> tau = np.linspace(0.0, 2.0, 9)
    >>> round(amplitude_at_rate(tau, 0.3 * np.exp(-1.5 * (tau - 0.5)), -1.5, 0.5), 12)
    0.3
    """
    tau, y = np.asarray(tau, dtype=float), np.asarray(y, dtype=float)
    keep = tau >= t0 - 1e-12
    if not keep.any():
        return math.nan
    a0 = float(np.sum(y[keep] * np.exp(rate * (tau[keep] - t0))))
    a0 /= float(np.sum(np.exp(2 * rate * (tau[keep] - t0))))
    return a0
