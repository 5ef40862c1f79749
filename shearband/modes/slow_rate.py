r"""The measured ``n = 1`` slow rate of a seeded DEM run, with its error, for reports.

:func:`measured_slow_rate` takes one or several trajectories of the same seeded start (a
scene's DEM run: snapshot frames at any times, or a recorded ``modes/layering`` series) and
returns the decay rate of the slow branch of mode ``n`` as a :class:`~shearband.rates.Rate`
(:math:`1/(2d/U)`; :meth:`~shearband.rates.Rate.in_unit` gives it per ``tau``) with a standard
error:

* three or more trajectories (replicas; estimator ``"seeded"``): the seeded estimator
  (:func:`~.seeded.fit_seeded`, slow branch only, on ``t >= t_min``), jackknife over the
  replicas;
* one or two trajectories (estimator ``"single run"``; the first one is used): a single
  exponential :math:`c(t) = A e^{\lambda t}` fitted to the relative density mode (symmetric
  basis, real part) on ``t >= t_min``.  Its error cannot come from a replica spread; it
  comes from a parametric bootstrap in which the deviation from the fit is an
  Ornstein-Uhlenbeck noise with the residuals' variance and the correlation rate
  :math:`\lvert \lambda\rvert` (the fluctuations of a mode relax with that mode's rates, the slowest
  of which is the fitted one: the conservative choice), resampled at the frames' own times and
  refitted.  This is the honest error of one realisation; it is large when the run is short compared
  with the decay time.

``t_min`` (default: 15 % of the run) skips the acoustic sloshing and the fast branch, which
decay within a few hundred :math:`2d/U` at the paper's densities.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from typing import Any

import numpy as np
from scipy.optimize import curve_fit

from ..io import open_trajectory
from ..rates import PER_T, Rate

__all__ = ["measured_slow_rate", "mode_history"]


def mode_history(
    path: str | os.PathLike, mode: int = 1
) -> tuple[np.ndarray, np.ndarray, float, dict[str, Any]]:
    """Times (:math:`2d/U`) and mode vectors ``(T, 4)`` (symmetric basis) of a trajectory.

    From the recorded ``modes/layering`` series if present, else from every frame (any
    spacing).  Also returns ``L`` and the parameters.

    Parameters
    ----------
    path : str or os.PathLike
        A trajectory :func:`shearband.io.open_trajectory` reads.
    mode : int
        Layering mode :math:`n \\ge 1` (wavenumber :math:`2\\pi n/L`).

    Returns
    -------
    time : numpy.ndarray
        Times in :math:`2d/U`, shape ``(T,)``.
    vectors : numpy.ndarray
        Complex mode vectors, shape ``(T, 4)`` (symmetric basis; per particle in ``1``,
        ``m U/2``, ``m U/2``, ``m U^2/4``).
    box_length : float
        :math:`L` in :math:`d`.
    parameters : dict
        The trajectory's parameters.
    """
    from .series import SERIES_NAME, frame_mode_sums, symmetric_basis  # deferred: loads scipy

    with open_trajectory(path) as tr:
        params = dict(tr.parameters)
        L = float(tr.box_length)
        if SERIES_NAME in tr.observable_names:
            ts = tr.observable(SERIES_NAME)
            return ts.time, symmetric_basis(np.asarray(ts.value)[:, mode - 1]), L, params
        U = float(params.get("shear_velocity", 2.0))
        m = float(params.get("mass", 1.0))
        vals = np.stack(
            [frame_mode_sums(tr.frame(k), mode, U, m)[mode - 1] for k in range(len(tr))]
        )
        return np.asarray(tr.times, dtype=float), symmetric_basis(vals), L, params


def _exp_fit(t: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    """``(A, lambda)`` of ``y = A exp(lambda (t - t[0]))`` by nonlinear least squares."""
    tt = t - t[0]
    pos = y > 0
    if pos.sum() >= 3:
        lam0, la0 = np.polyfit(tt[pos], np.log(y[pos]), 1)
        a0 = math.exp(la0)
    else:
        lam0, a0 = -1.0 / max(tt[-1], 1e-9), float(y[0]) or 1e-3
    try:
        (a, lam), _ = curve_fit(
            lambda s, a, lam: a * np.exp(lam * s), tt, y, p0=(a0, lam0), maxfev=5000
        )
    except RuntimeError:
        a, lam = a0, lam0
    return float(a), float(lam)


def _ou_noise(t: np.ndarray, sigma: float, kappa: float, rng: np.random.Generator) -> np.ndarray:
    out = np.empty(t.size)
    x = rng.standard_normal() * sigma
    out[0] = x
    for k in range(1, t.size):
        rho = math.exp(-kappa * (t[k] - t[k - 1]))
        x = rho * x + math.sqrt(max(1.0 - rho * rho, 0.0)) * sigma * rng.standard_normal()
        out[k] = x
    return out


def measured_slow_rate(
    paths: str | os.PathLike | Sequence[str | os.PathLike],
    mode: int = 1,
    *,
    t_min: float | None = None,
    n_boot: int = 200,
    seed: int = 0,
) -> Rate:
    r"""The slow decay rate of mode ``n`` of a seeded run (module docstring).

    Parameters
    ----------
    paths : path or sequence of paths
        Trajectories (H5MD or LAMMPS dumps) of the same seeded start.
    mode : int
        Mode number (the seeded one, usually 1).
    t_min : float, optional
        Start of the fit window (:math:`2d/U`; default 15 % of the run).
    n_boot : int
        Bootstrap replicates (single trajectory).
    seed : int
        Seed of the bootstrap.

    Returns
    -------
    Rate
        :math:`\operatorname{Re} \lambda` of the slow branch per :math:`2d/U` (negative: decay), its
        window in
        :math:`2d/U`, ``n_points`` samples and ``n_replicas`` trajectories.

    Raises
    ------
    ValueError
        If the window holds fewer than 5 samples.
    """
    if isinstance(paths, (str, os.PathLike)):
        paths = [paths]
    hist = [mode_history(p, mode) for p in paths]
    t_all = hist[0][0]
    if t_min is None:
        t_min = float(t_all[0] + 0.15 * (t_all[-1] - t_all[0]))
    if len(hist) >= 3:
        from .seeded import MODELS, fit_seeded  # deferred: loads scipy

        t0 = hist[0][0]
        dt = float(np.median(np.diff(t0)))
        m = min(h[1].shape[0] for h in hist)
        reps = np.stack([h[1][:m] for h in hist])
        res = fit_seeded(reps, dt, mode=mode, t0=float(t0[0]), t_min=t_min, models=MODELS[:1])
        slow = res.fits[0].branches["slow"]
        rate, err = slow.rate.value, slow.rate.err
        window, npts, estimator = res.window, int(res.time.size), "seeded"
    else:
        t, vec = hist[0][0], hist[0][1]
        keep = t >= t_min - 1e-9
        t, y = t[keep], vec[keep, 0].real
        if t.size < 5:
            raise ValueError(f"only {t.size} samples at t >= t_min = {t_min:g} (2d/U)")
        sign = 1.0 if y[0] >= 0 else -1.0
        y = sign * y
        a, rate = _exp_fit(t, y)
        resid = y - a * np.exp(rate * (t - t[0]))
        sigma = float(np.std(resid, ddof=2))
        kappa = abs(rate)
        rng = np.random.default_rng(seed)
        boot = []
        clean = a * np.exp(rate * (t - t[0]))
        for _ in range(n_boot):
            _, lb = _exp_fit(t, clean + _ou_noise(t, sigma, kappa, rng))
            boot.append(lb)
        err = float(np.std(boot, ddof=1))
        window, npts, estimator = (float(t[0]), float(t[-1])), int(t.size), "single run"
    return Rate(
        value=float(rate),
        err=float(err),
        unit=PER_T,
        estimator=estimator,
        window=(float(window[0]), float(window[1])),
        n_points=npts,
        n_replicas=len(hist),
    )
