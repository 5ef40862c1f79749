r"""The noise-model (Fisher) error of a seeded fit: many more degrees of freedom than a jackknife.

A seeded fit (:func:`~.seeded.fit_seeded`) of :math:`R` replicas has a jackknife error with
:math:`R - 1` degrees of freedom.  The noise model here estimates the same error from the
low-frequency noise power of every replica's deviation from the mean over the whole window
(:func:`noise_powers`, with :func:`~.power.noise_power`) and the Fisher matrix of the fitted
model (:func:`fisher_errors`, as :func:`~.power.fisher_covariance`); the seeded estimator
floors its printed error with it (:mod:`.seeded`).  Units: times in :math:`2d/U`.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from .power import noise_power

__all__ = ["fisher_errors", "noise_powers"]


def noise_powers(reps: np.ndarray, w: np.ndarray, interval: float) -> np.ndarray:
    r"""Low-frequency noise power of each real channel of the weighted replica deviations.

    Parameters
    ----------
    reps : numpy.ndarray
        ``(R, T, 4)`` complex mode vectors of :math:`R \ge 2` replicas.
    w : numpy.ndarray
        ``(4,)`` weights of the components (the fit's, 1 / replica spread).
    interval : float
        Sampling interval (:math:`2d/U`).

    Returns
    -------
    numpy.ndarray
        ``(8,)``: :math:`S` (:func:`~.power.noise_power`) of the real and then the imaginary
        parts of the four weighted components, each from the replicas' deviations from their
        mean, times :math:`R/(R-1)` (a deviation from the mean of :math:`R` has
        :math:`(R-1)/R` of a replica's variance); in (weighted unit):math:`^2 \cdot 2d/U`.
    """
    nrep = reps.shape[0]
    dev = (reps - reps.mean(axis=0)) * w
    chans = [dev[:, :, c].real for c in range(4)] + [dev[:, :, c].imag for c in range(4)]
    out = np.empty(8)
    for k, x in enumerate(chans):
        out[k] = noise_power(x, interval)["power"] if np.any(x) else 0.0
    return out * nrep / (nrep - 1)


def fisher_errors(
    params: np.ndarray,
    basis: Callable[[np.ndarray], np.ndarray],
    amplitudes: np.ndarray,
    w: np.ndarray,
    power: np.ndarray,
    interval: float,
    n_replicas: int,
) -> np.ndarray:
    r"""Noise-model (Fisher) errors of the rate parameters of a seeded fit.

    The fitted replica mean :math:`\bar b(t) = \sum_k r_k e^{\lambda_k t}` is taken as
    the model with stationary noise of low-frequency power :math:`S_c / R` in each weighted
    real channel :math:`c` (:func:`noise_powers`); its Fisher covariance over the rates and
    the (complex) amplitudes is :math:`(\sum_c \Delta t\, J_c^T J_c R / S_c)^{-1}`
    (:func:`~.power.fisher_covariance`, :math:`J_c` the derivatives of channel :math:`c`),
    the amplitudes marginalised.

    Parameters
    ----------
    params : numpy.ndarray
        The rate parameters of the model (:math:`1/(2d/U)`).
    basis : callable
        ``basis(params)`` -> ``(T, K)`` complex: the model's exponentials at the samples
        (times from the start of the window, :math:`2d/U`; :func:`~.seeded.fit_seeded`).
    amplitudes : numpy.ndarray
        ``(K, 4)`` complex amplitudes of the model's exponentials (unweighted).
    w : numpy.ndarray
        ``(4,)`` component weights.
    power : numpy.ndarray
        ``(8,)`` per-replica noise powers of the weighted channels (:func:`noise_powers`).
    interval : float
        Sampling interval (:math:`2d/U`).
    n_replicas : int
        :math:`R`.

    Returns
    -------
    numpy.ndarray
        One error per rate parameter (``params.size``), :math:`1/(2d/U)`; ``inf`` where the
        information matrix is singular, NaN without a noisy channel.
    """
    aw = np.asarray(amplitudes) * w
    ok = np.asarray(power) > 0
    if not ok.any():
        return np.full(params.size, math.nan)
    cols = []
    for i in range(params.size):
        h = 1e-6 * max(abs(float(params[i])), 1e-12)
        up, dn = np.array(params, dtype=float), np.array(params, dtype=float)
        up[i] += h
        dn[i] -= h
        cols.append((basis(up) @ aw - basis(dn) @ aw) / (2.0 * h))
    phi = basis(params)
    n_t = phi.shape[0]
    for k in range(phi.shape[1]):
        for c in range(4):
            col = np.zeros((n_t, 4), dtype=complex)
            col[:, c] = phi[:, k]
            cols.append(col)
            cols.append(1j * col)
    jac = np.stack(cols, axis=-1)  # (T, 4, P)
    chans = np.concatenate([jac.real, jac.imag], axis=1)  # (T, 8, P)
    weight = np.where(ok, n_replicas * interval / np.where(ok, power, 1.0), 0.0)
    info = np.einsum("tcp,c,tcq->pq", chans, weight, chans)
    d = np.sqrt(np.abs(np.diag(info)))
    # parameters the data say nothing about (the imaginary amplitudes of real data) drop out
    keep = d > 0
    out = np.full(params.size, math.inf)
    if not keep[: params.size].any():
        return out
    sub = info[np.ix_(keep, keep)] / np.outer(d[keep], d[keep])
    try:  # a pseudo-inverse: for real data a pair's conjugate amplitudes are degenerate
        cov = np.linalg.pinv(sub, rcond=1e-10, hermitian=True) / np.outer(d[keep], d[keep])
    except np.linalg.LinAlgError:
        return out
    var = np.full(keep.size, -1.0)
    var[keep] = np.diag(cov)
    var = var[: params.size]
    return np.where(var > 0, np.sqrt(np.abs(var)), math.inf)
