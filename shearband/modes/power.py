r"""Power of a seeded measurement, computed before running it: signal, noise, replicas.

A design measures one parameter :math:`p` of a seeded ensemble from mode-sum histories
:math:`y_r(t) = m(t; \theta) + n_r(t)` (one per replica :math:`r`; :math:`\theta` the model
parameters, :math:`p` one of them) with stationary noise :math:`n_r` of autocovariance
:math:`C(\ell)`.  For a record long compared with the noise correlation time the
least-squares (Fisher) covariance of :math:`\theta` from one replica is

.. math:: \operatorname{cov}\theta = S \, \Big(\int J^T J \, dt\Big)^{-1}, \qquad
          S = \int_{-\infty}^{\infty} C(\ell)\, d\ell = \sigma^2 \, 2 \tau_\text{int},

:math:`J = \partial m / \partial \theta` (columns), :math:`S` the noise power at low
frequency (:func:`noise_power`).  For a template :math:`m = c\, g(t)` it reduces to
:math:`\operatorname{var} c = S / \int g^2 dt` (:func:`template_error`).  :math:`R` replicas
divide the variance by :math:`R`; a result :math:`n_\sigma` standard errors from zero needs
:math:`R = \lceil (n_\sigma \sigma_1 / |p|)^2 \rceil` replicas (:func:`replicas_needed`),
:math:`\sigma_1` the error of one replica.

The second harmonic (:func:`harmonic_ratio`): a seeded :math:`n = 1` layer drives an
:math:`n = 2` response :math:`a_2 = H a_1^2` (mode sums per particle; the amplitude
expansion's slaved :math:`h_{20}` gives :math:`H = \nu_0 h_{20,\nu}`, once the :math:`n = 2`
mode has relaxed).  It is fitted per replica as the amplitude of the template
:math:`u(t) = w(t)\, \bar a_1(t)^2` (:math:`\bar a_1` the ensemble mean, :math:`w` the
predicted build-up from 0 to 1).

The amplitude model of the slow decay is the cubic amplitude equation
:math:`\dot A = s A + \beta A^3` (real :math:`A`, :func:`cubic_amplitude`).

Units: times in :math:`2d/U`; :math:`S` in (unit of :math:`y`):math:`^2 \cdot 2d/U`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

__all__ = [
    "cubic_amplitude",
    "fisher_covariance",
    "harmonic_ratio",
    "noise_power",
    "replicas_needed",
    "template_error",
]


def replicas_needed(signal: float, error_per_replica: float, n_sigma: float = 5.0) -> int:
    r"""Replicas for a result ``n_sigma`` standard errors from zero.

    Parameters
    ----------
    signal : float
        The predicted value :math:`p` (any unit, nonzero).
    error_per_replica : float
        The standard error of one replica's estimate :math:`\sigma_1 > 0` (unit of ``signal``).
    n_sigma : float
        Significance (> 0).

    Returns
    -------
    int
        :math:`\max(2, \lceil (n_\sigma \sigma_1/|p|)^2 \rceil)` (two replicas at least: a
        replica scatter needs two).

    Raises
    ------
    ValueError
        If ``signal`` is zero or not finite, or ``error_per_replica`` or ``n_sigma`` not > 0.
    """
    if not (math.isfinite(signal) and signal != 0.0):
        raise ValueError(f"signal = {signal!r} must be finite and nonzero")
    if not (math.isfinite(error_per_replica) and error_per_replica > 0):
        raise ValueError(f"error_per_replica = {error_per_replica!r} must be finite and > 0")
    if not n_sigma > 0:
        raise ValueError(f"n_sigma = {n_sigma!r} must be > 0")
    return max(2, math.ceil((n_sigma * error_per_replica / abs(signal)) ** 2 - 1e-9))


def noise_power(residuals: np.ndarray, dt: float, max_lag: int | None = None) -> dict[str, float]:
    r"""Low-frequency noise power :math:`S` of replica residuals (module docstring).

    The autocovariance :math:`C(\ell)` is averaged over replicas and summed up to its first
    zero crossing (or ``max_lag``): :math:`S = \Delta t\, [C(0) + 2 \sum_{\ell \ge 1} C(\ell)]`.

    Parameters
    ----------
    residuals : numpy.ndarray
        Shape ``(R, T)``: real residual series (data minus the ensemble mean or a model), one
        row per replica, sampled every ``dt``.
    dt : float
        Sampling interval (:math:`2d/U`, > 0).
    max_lag : int, optional
        Largest lag summed (samples; default: ``T // 4``).

    Returns
    -------
    dict
        ``variance`` (:math:`C(0)`), ``tau_int`` (:math:`S / (2 C(0))`, :math:`2d/U`),
        ``power`` (:math:`S`), ``lags`` (lags summed).

    Raises
    ------
    ValueError
        For a non-2D array, fewer than 8 samples, or ``dt`` not > 0.
    """
    x = np.asarray(residuals, dtype=float)
    if x.ndim != 2 or x.shape[1] < 8:
        raise ValueError(f"residuals has shape {x.shape}; (replicas, >= 8 samples) expected")
    if not dt > 0:
        raise ValueError(f"dt = {dt!r} must be > 0")
    n_t = x.shape[1]
    top = n_t // 4 if max_lag is None else min(int(max_lag), n_t - 1)
    x = x - x.mean(axis=1, keepdims=True)
    cov = np.array([np.mean(x[:, : n_t - k] * x[:, k:]) for k in range(top + 1)])
    c0 = float(cov[0])
    stop = top + 1
    neg = np.nonzero(cov[1:] <= 0)[0]
    if neg.size:
        stop = int(neg[0]) + 1
    power = dt * (c0 + 2.0 * float(cov[1:stop].sum()))
    return {"variance": c0, "tau_int": power / (2.0 * c0), "power": power, "lags": stop - 1}


def template_error(template: np.ndarray, dt: float, power: float) -> float:
    r"""Error of the amplitude :math:`c` of :math:`c\, g(t)` from one replica.

    Parameters
    ----------
    template : numpy.ndarray
        :math:`g(t)` sampled every ``dt`` (real, the unit of the data per unit :math:`c`).
    dt : float
        Sampling interval (:math:`2d/U`, > 0).
    power : float
        Noise power :math:`S` of the data (:func:`noise_power`, > 0).

    Returns
    -------
    float
        :math:`\sqrt{S / (\Delta t \sum g^2)}`, in the unit of :math:`c`.

    Raises
    ------
    ValueError
        If ``dt`` or ``power`` is not > 0 or the template is zero.
    """
    g = np.asarray(template, dtype=float)
    if not (dt > 0 and power > 0):
        raise ValueError(f"dt = {dt!r} and power = {power!r} must be > 0")
    norm = float(dt * np.sum(g**2))
    if not norm > 0:
        raise ValueError("the template is zero")
    return math.sqrt(power / norm)


def fisher_covariance(
    model: Callable[[np.ndarray], np.ndarray],
    theta: Sequence[float],
    dt: float,
    power: float,
    rel_step: float = 1e-4,
) -> np.ndarray:
    r"""Per-replica covariance of the parameters of ``model`` (module docstring).

    Parameters
    ----------
    model : callable
        ``model(theta)`` -> the mean history :math:`m(t; \theta)`, sampled every ``dt``
        (several concatenated histories for a design of several starts).
    theta : sequence of float
        The parameters at which the design is evaluated (nonzero scales are used for the
        central-difference steps).
    dt : float
        Sampling interval (:math:`2d/U`, > 0).
    power : float
        Noise power :math:`S` (:func:`noise_power`, > 0).
    rel_step : float
        Relative step of the central differences.

    Returns
    -------
    numpy.ndarray
        ``(P, P)``: :math:`S (\Delta t\, J^T J)^{-1}`.

    Raises
    ------
    ValueError
        If ``dt`` or ``power`` is not > 0.
    """
    if not (dt > 0 and power > 0):
        raise ValueError(f"dt = {dt!r} and power = {power!r} must be > 0")
    th = np.asarray(theta, dtype=float)
    cols = []
    for i in range(th.size):
        h = rel_step * (abs(th[i]) if th[i] != 0 else 1.0)
        up, dn = th.copy(), th.copy()
        up[i] += h
        dn[i] -= h
        cols.append((np.asarray(model(up)) - np.asarray(model(dn))) / (2.0 * h))
    jac = np.stack(cols, axis=1)
    return power * np.linalg.inv(dt * jac.T @ jac)


def cubic_amplitude(t: np.ndarray, s: float, beta: float, a0: float) -> np.ndarray:
    r"""Solution of :math:`\dot A = s A + \beta A^3`, :math:`A(0) = a_0` (real).

    .. math:: A(t) = a_0 e^{s t} \Big/ \sqrt{1 - \beta a_0^2 (e^{2 s t} - 1)/s}

    Parameters
    ----------
    t : numpy.ndarray
        Times from the start (:math:`2d/U`).
    s : float
        Linear rate (:math:`1/(2d/U)`, nonzero).
    beta : float
        Cubic coefficient (:math:`1/(2d/U)` per unit :math:`A^2`).
    a0 : float
        Initial amplitude.

    Returns
    -------
    numpy.ndarray
        :math:`A(t)` (NaN after a finite-time blow-up of a growing solution).
    """
    t = np.asarray(t, dtype=float)
    g = np.exp(2.0 * s * t)
    den = 1.0 - beta * a0**2 * (g - 1.0) / s
    with np.errstate(invalid="ignore"):
        return np.where(den > 0, a0 * np.sqrt(g) / np.sqrt(np.abs(den)), np.nan)


def harmonic_ratio(m1: np.ndarray, m2: np.ndarray, shape: np.ndarray | None = None) -> dict:
    r"""The second-harmonic ratio :math:`H` of seeded replicas (module docstring).

    Parameters
    ----------
    m1, m2 : numpy.ndarray
        Shape ``(R, T)``, complex: the number mode sums :math:`a_1(t)`, :math:`a_2(t)` of
        :math:`R \ge 2` replicas (per particle, dimensionless), on the fit window.
    shape : numpy.ndarray, optional
        ``(T,)``, the predicted build-up :math:`w(t)` of the slaved harmonic (default 1).

    Returns
    -------
    dict
        ``per_replica`` (in-phase :math:`H_r = \operatorname{Re} \sum_t a_{2,r} \bar u /
        \sum_t |u|^2`), ``value`` (their mean), ``err`` (their standard error),
        ``quadrature`` and ``quadrature_err`` (the same with :math:`\operatorname{Im}`:
        zero for a real :math:`H`), ``sd_per_replica``, ``replicas``, ``template`` (``u``).

    Raises
    ------
    ValueError
        For arrays of different shapes, fewer than 2 replicas, or a zero template.
    """
    a1 = np.asarray(m1, dtype=complex)
    a2 = np.asarray(m2, dtype=complex)
    if a1.shape != a2.shape or a1.ndim != 2 or a1.shape[0] < 2:
        raise ValueError(f"m1 {a1.shape} and m2 {a2.shape} must be one (R >= 2, T) shape")
    w = np.ones(a1.shape[1]) if shape is None else np.asarray(shape, dtype=float)
    if w.shape != (a1.shape[1],):
        raise ValueError(f"shape has {w.shape}; ({a1.shape[1]},) expected")
    u = w * a1.mean(axis=0) ** 2
    norm = float(np.sum(np.abs(u) ** 2))
    if not norm > 0:
        raise ValueError("the template w(t) mean(a_1)^2 is zero")
    z = (a2 * np.conj(u)).sum(axis=1) / norm
    n = a1.shape[0]
    return {
        "per_replica": z.real.tolist(),
        "value": float(z.real.mean()),
        "err": float(z.real.std(ddof=1) / math.sqrt(n)),
        "quadrature": float(z.imag.mean()),
        "quadrature_err": float(z.imag.std(ddof=1) / math.sqrt(n)),
        "sd_per_replica": float(z.real.std(ddof=1)),
        "replicas": n,
        "template": u,
    }
