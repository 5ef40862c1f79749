"""The seeded-ensemble estimator: damped exponentials and cosines fitted to replica means.

``R`` replicas start from independent realisations of the same perturbed state (a density
layer, or the density, velocity and temperature profiles of an eigenvector) and record the
mode vector ``b_n(t)`` (symmetric basis, :mod:`.series`).  Their mean relaxes, in the linear
regime, as a sum over branches

.. math:: \\bar b(t) = \\sum_{\\text{branches}} r_\\beta\\, e^{\\lambda_\\beta t},

a real branch contributing one exponential, an oscillatory branch (:math:`\\lambda = -g \\pm  i w`)
a damped cosine (two conjugate exponentials).  :func:`fit_seeded` fits the rates of all four
components at once by variable projection: for given rates the amplitude vectors ``r`` are a
linear least-squares solution, and the rates minimise the remaining residual
(``scipy.optimize.least_squares``; each component weighted by the inverse of its replica
spread).  Starting values come from a multi-channel matrix pencil (:func:`matrix_pencil`) on
the early, finely sampled part (fast branches) and on the whole, decimated series (slow
branch).  Errors: delete-one jackknife over the replicas (each refit starts at the full fit),
which carries the time correlation of the noise within a replica.

The printed error of one set: a jackknife over :math:`R` replicas is itself an estimate with
:math:`R - 1` degrees of freedom, and a set whose replicas happen to agree gets an error
several times too small (one DEM set of eight in six came out three times below the others).
The fit's noise-model (Fisher) error :math:`\\sigma_F` (:mod:`.noise_model`: the model's Fisher
matrix with the low-frequency noise power of the replicas' deviations from their mean, pooled
over every replica and time) scatters much less from set to set but misses the slow,
long-correlated part of the noise (the autocovariance is summed to its first zero): the
jackknife is on average :math:`\\kappa \\approx 2.1` times larger (rms of
:math:`\\sigma_\\text{jk} / \\sigma_F` over twelve DEM seed sets at :math:`\\nu_0 = 0.18` and
:math:`0.30`, :math:`L = 60`; 2.3 for the noisy layering hydrodynamics). The printed error is

.. math:: \\sigma = \\max(\\sigma_\\text{jk},\\; c\\, \\sigma_F), \\qquad c = 2.1
          \\ (\\mathtt{FISHER\\_FACTOR}),

so that an unlucky small jackknife cannot fall below the noise model's estimate of the
same error; both parts are kept (``error_parts``: ``"jackknife"``, ``"fisher"``, the
latter without :math:`c`).  The check (independent sets' :math:`\\chi^2` with the printed
errors, coverage of a known truth) is in docs/spectrum.md and tests/modes/test_seed_sets.py.

Model choice: the nested models ``slow``; ``slow + acoustic``; ``slow + acoustic + fourth``
are fitted and the largest one whose every branch is *resolved* is kept: the jackknife error
of its decay rate (and of its frequency, for a pair) below half the value, and its amplitude
above three jackknife errors.  A branch the data do not resolve is not reported (the slow
branch always is, flagged ``"unresolved"`` if it fails the test).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import partial

import numpy as np
from scipy.optimize import least_squares

from .fluctuation import BranchEstimate
from .noise_model import fisher_errors, noise_powers

logger = logging.getLogger(__name__)

__all__ = [
    "FISHER_FACTOR",
    "MODELS",
    "SeededFit",
    "SeededResult",
    "fit_seeded",
    "matrix_pencil",
    "rate_resolved",
]

#: The nested models, each a tuple of (branch name, kind) with kind "real" or "pair".
MODELS: tuple[tuple[tuple[str, str], ...], ...] = (
    (("slow", "real"),),
    (("slow", "real"), ("acoustic", "pair")),
    (("slow", "real"), ("acoustic", "pair"), ("fourth", "real")),
)
#: Resolved: jackknife error below this fraction of the value ...
RESOLVED_FRACTION = 0.5
#: ... and amplitude above this many jackknife errors.
RESOLVED_AMPLITUDE = 3.0
#: The floor of a printed seeded error in units of the fit's noise-model (Fisher) error:
#: calibrated on independent DEM seed sets (module docstring, docs/spectrum.md).
FISHER_FACTOR = 2.1


def rate_resolved(rate: float, stderr: float) -> bool:
    """Whether a measured rate is resolved: both finite and :math:`\\text{stderr} <
    \\mathtt{RESOLVED\\_FRACTION} \\lvert \\text{rate}\\rvert`.

    Parameters
    ----------
    rate : float
        The measured rate (any unit, e.g. :math:`1/(2d/U)`).
    stderr : float
        Its standard error, in the unit of ``rate``.

    Returns
    -------
    bool
        True when both are finite and the error is below :data:`RESOLVED_FRACTION` times
        :math:`|\\mathrm{rate}|`.
    """
    return math.isfinite(rate) and math.isfinite(stderr) and stderr < RESOLVED_FRACTION * abs(rate)


def matrix_pencil(y: np.ndarray, interval: float, order: int) -> np.ndarray:
    r"""Rates of ``order`` complex exponentials common to the columns of ``y`` (T, C).

    The multi-channel matrix pencil: the block-Hankel matrix of all channels, its ``order``
    leading right singular vectors :math:`V` (eigenvectors of its Gram matrix), and the
    eigenvalues :math:`z` of :math:`V_0^+ V_1` (:math:`V` without its last / first row);
    rates :math:`\log(z) / h`, :math:`h` the sampling interval.

    Parameters
    ----------
    y : numpy.ndarray
        Uniformly sampled series, shape ``(T,)`` or ``(T, C)`` (C channels sharing the rates).
    interval : float
        Sampling interval :math:`h`, in :math:`2d/U` (or the caller's time unit).
    order : int
        Number of exponentials.

    Returns
    -------
    numpy.ndarray
        ``order`` complex rates, in the inverse unit of ``interval``.

    Raises
    ------
    ValueError
        If ``T`` is too short for a pencil of that order.
    """
    y = np.asarray(y, dtype=complex)
    if y.ndim == 1:
        y = y[:, None]
    t = y.shape[0]
    lp = max(order + 1, t // 3)
    if t - lp < order + 1:
        raise ValueError(f"{t} samples are too few for a pencil of order {order}")
    rows = t - lp
    h = np.concatenate(
        [
            np.lib.stride_tricks.sliding_window_view(y[:, c], lp + 1)[:rows]
            for c in range(y.shape[1])
        ]
    )
    # right singular vectors from the small Gram matrix (an SVD of the tall matrix costs more)
    w, vecs = np.linalg.eigh(h.conj().T @ h)
    v = vecs[:, np.argsort(w)[::-1][:order]]
    z = np.linalg.eigvals(np.linalg.pinv(v[:-1]) @ v[1:])
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.log(z.astype(complex)) / interval


def _basis(params: np.ndarray, model: Sequence[tuple[str, str]], t: np.ndarray) -> np.ndarray:
    cols = []
    i = 0
    for _, kind in model:
        if kind == "real":
            cols.append(np.exp(params[i] * t))
            i += 1
        else:
            lam = complex(params[i], params[i + 1])
            cols.append(np.exp(lam * t))
            cols.append(np.exp(np.conj(lam) * t))
            i += 2
    return np.stack(cols, axis=1)


def _rates(params: np.ndarray, model: Sequence[tuple[str, str]]) -> dict[str, complex]:
    out = {}
    i = 0
    for name, kind in model:
        if kind == "real":
            out[name] = complex(params[i], 0.0)
            i += 1
        else:
            out[name] = complex(params[i], abs(params[i + 1]))
            i += 2
    return out


def _amplitudes(
    params: np.ndarray,
    model: Sequence[tuple[str, str]],
    t: np.ndarray,
    yw: np.ndarray,
    w: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Least-squares amplitudes (K, C) and the weighted residual (T, C)."""
    phi = _basis(params, model, t)
    gram = phi.conj().T @ phi
    try:  # normal equations: a few exponentials, a 4x4 system (much cheaper than lstsq)
        a = np.linalg.solve(gram, phi.conj().T @ yw)
        if not np.all(np.isfinite(a)):
            raise np.linalg.LinAlgError
    except np.linalg.LinAlgError:
        a, *_ = np.linalg.lstsq(phi, yw, rcond=None)
    return a / w, yw - phi @ a


def _fit_once(
    p0: np.ndarray, model: Sequence[tuple[str, str]], t: np.ndarray, yw: np.ndarray, w: np.ndarray
) -> tuple[np.ndarray, float]:
    def resid(p: np.ndarray) -> np.ndarray:
        _, r = _amplitudes(p, model, t, yw, w)
        return np.concatenate([r.real.ravel(), r.imag.ravel()])

    # rates between "decays within one sample" and "grows 100-fold over the window"
    span = max(float(t[-1]), 1e-300)
    dt = float(t[1] - t[0])
    lo = np.full(p0.size, -3.0 / dt)
    hi = np.full(p0.size, math.log(100.0) / span)
    i = 0
    for _, kind in model:
        if kind == "pair":  # frequency: up to the Nyquist frequency
            lo[i + 1], hi[i + 1] = 0.0, math.pi / dt
            i += 2
        else:
            i += 1
    p0 = np.clip(p0, lo + 1e-12 * np.abs(lo), hi - 1e-12 * np.abs(hi))
    scale = np.maximum(np.abs(p0), 1e-9)
    res = least_squares(
        resid, p0, bounds=(lo, hi), x_scale=scale, method="trf", max_nfev=200 * len(p0)
    )
    return res.x, float(np.sum(res.fun**2))


@dataclass(frozen=True)
class SeededFit:
    """One model fitted to the replica mean, with jackknife errors.

    Attributes
    ----------
    model : tuple of (str, str)
        The model's branches (name, kind).
    branches : dict of str to BranchEstimate
        Every branch of the model (estimator ``"seeded"``), flagged ``"unresolved"`` where it
        fails the resolution test (module docstring).
    amplitudes : dict of str to ndarray
        Amplitude vectors of each branch (one row for a real branch, two for a pair).
    amplitude_err : dict of str to float
        Jackknife error of each branch's weighted amplitude norm.
    residual_rms : float
        RMS of the weighted residual.
    params : ndarray
        The fitted rate parameters.
    """

    model: tuple[tuple[str, str], ...]
    branches: dict[str, BranchEstimate]
    amplitudes: dict[str, np.ndarray]
    amplitude_err: dict[str, float]
    residual_rms: float
    params: np.ndarray = field(repr=False)

    @property
    def resolved(self) -> dict[str, bool]:
        """Branch name -> whether it passes the resolution test."""
        return {k: "unresolved" not in b.flags for k, b in self.branches.items()}


@dataclass(frozen=True)
class SeededResult:
    """The seeded estimate of one mode (module docstring).

    Attributes
    ----------
    mode : int
        Mode number.
    branches : dict of str to BranchEstimate
        The resolved branches of the chosen model.
    fits : list of SeededFit
        Every model fitted (nested order).
    chosen : int
        Index of the chosen model in :attr:`fits`.
    time : ndarray
        Times of the fitted samples (:math:`2d/U`).
    mean : ndarray (T, 4)
        Replica mean of the mode vector (symmetric basis).
    mean_err : ndarray (T, 4)
        Its standard error (replica spread / sqrt(R)), real and imaginary parts combined.
    n_replicas : int
        ``R``.
    window : tuple of float
        Fit window (:math:`2d/U`).
    """

    mode: int
    branches: dict[str, BranchEstimate]
    fits: list[SeededFit]
    chosen: int
    time: np.ndarray
    mean: np.ndarray
    mean_err: np.ndarray
    n_replicas: int
    window: tuple[float, float]

    def model_curve(self, t: np.ndarray | None = None, fit: int | None = None) -> np.ndarray:
        """The fitted ``b(t)`` (T, 4) of model ``fit`` (default: the chosen one).

        Parameters
        ----------
        t : numpy.ndarray, optional
            Times in :math:`2d/U` (None: the fitted series' own times, :attr:`time`).
        fit : int, optional
            Index into :attr:`fits` (None: :attr:`chosen`).

        Returns
        -------
        numpy.ndarray
            Complex, shape ``(len(t), 4)``: the model mode vector (symmetric basis, in the
            units of :attr:`mean`).
        """
        f = self.fits[self.chosen if fit is None else fit]
        t = self.time if t is None else np.asarray(t, dtype=float)
        phi = _basis(f.params, f.model, t - self.window[0])
        amps = np.concatenate([f.amplitudes[name] for name, _ in f.model])
        return phi @ amps


def _initial_guesses(
    t: np.ndarray, y: np.ndarray, w: np.ndarray, interval: float
) -> dict[str, list[complex]]:
    """Candidate rates from matrix pencils on the early fine and the whole coarse series."""
    cands: dict[str, list[complex]] = {"real": [], "pair": []}
    yw = y * w
    span = t[-1] - t[0]
    for part, target in ((min(t.size, 300), 300), (t.size, 300)):
        seg = yw[:part]
        step = max(1, seg.shape[0] // target)
        seg = seg[::step]
        for order in (3, 4, 5):
            try:
                lam = matrix_pencil(seg, interval * step, order)
            except (ValueError, np.linalg.LinAlgError):
                continue
            for z in lam:
                if not np.isfinite(z) or z.real > 5.0 / span or z.real < -2.0 / interval:
                    continue
                if abs(z.imag) > 1e-3 * abs(z) + 0.5 / span:
                    cands["pair"].append(complex(z.real, abs(z.imag)))
                else:
                    cands["real"].append(complex(z.real, 0.0))
    return cands


def _starts(
    model: Sequence[tuple[str, str]],
    cands: dict[str, list[complex]],
    span: float,
    previous: dict[str, complex] | None,
) -> list[np.ndarray]:
    """Starting parameters of ``model``: the previous (smaller) model's rates plus pencil
    candidates for the new branch, or pencil candidates and time-scale guesses.
    """
    reals = sorted({round(z.real, 12) for z in cands["real"] if z.real < 0}, reverse=True)
    pairs = sorted(cands["pair"], key=lambda z: -z.real)
    opts: dict[str, list[tuple[float, ...]]] = {}
    for name, kind in model:
        if previous is not None and name in previous:
            z = previous[name]
            opts[name] = [(z.real,) if kind == "real" else (z.real, z.imag)]
        elif kind == "pair":
            opts[name] = [(z.real, z.imag) for z in pairs[:3]] or [(-10.0 / span, 20.0 / span)]
        elif name == "slow":
            opts[name] = [(float(r),) for r in reals[:2]]
            opts[name] += [(-1.0 / span,), (-3.0 / span,)]
        else:
            slow = previous.get("slow", complex(-1.0 / span)).real if previous else -1.0 / span
            faster = [r for r in reals if r < 2.0 * slow]
            opts[name] = [(float(r),) for r in faster[:3]]
            opts[name].append((30.0 * slow,))
    starts: list[np.ndarray] = [np.array([], dtype=float)]
    for name, _ in model:
        starts = [np.concatenate([p, o]) for p in starts for o in opts[name]]
    return starts


def _order_reals(params: np.ndarray, model: Sequence[tuple[str, str]]) -> np.ndarray:
    """Parameters with the real rates sorted by decreasing value (``slow`` the slowest)."""
    idx = []
    i = 0
    for _, kind in model:
        if kind == "real":
            idx.append(i)
            i += 1
        else:
            i += 2
    out = np.array(params, dtype=float)
    vals = sorted(out[idx], reverse=True)
    out[idx] = vals
    return out


def fit_seeded(
    replicas: np.ndarray | Sequence[np.ndarray],
    interval: float,
    *,
    mode: int = 0,
    t0: float = 0.0,
    t_min: float = 20.0,
    t_max: float | None = None,
    models: Sequence[Sequence[tuple[str, str]]] = MODELS,
    fisher_factor: float = FISHER_FACTOR,
) -> SeededResult:
    r"""Fit damped exponentials/cosines to the replica mean of one mode (module docstring).

    Parameters
    ----------
    replicas : array (R, T, 4) or sequence of (T, 4) arrays
        Mode vectors (symmetric basis) of each replica at times :math:`t_0 + k \cdot
        \text{interval}`.
    interval : float
        Sampling interval (:math:`2d/U`).
    mode : int
        Mode number (recorded).
    t0 : float
        Time of the first sample (:math:`2d/U`; the start of the perturbation is ``t = 0``).
    t_min, t_max : float
        Fit window (:math:`2d/U`): the kinetic transient of a constructed start is skipped
        (default: the first 20 :math:`2d/U`); ``t_max`` default the end.
    models : sequence
        Nested models to try (default :data:`MODELS`).
    fisher_factor : float
        The printed error of every rate and frequency is
        :math:`\max(\sigma_\text{jackknife}, c\, \sigma_\text{Fisher})` with this :math:`c`
        (default :data:`FISHER_FACTOR`; 0: the jackknife alone); both parts are kept in each
        branch's ``error_parts``.  The model choice uses the jackknife error.

    Returns
    -------
    SeededResult

    Raises
    ------
    ValueError
        For fewer than 3 replicas, unequal lengths, fewer than 20 samples in the window, or
        a negative ``fisher_factor``.
    """
    if not (math.isfinite(fisher_factor) and fisher_factor >= 0):
        raise ValueError(f"fisher_factor = {fisher_factor!r} is outside the valid range [0, inf)")
    reps = np.asarray(replicas, dtype=complex)
    if reps.ndim != 3 or reps.shape[2] != 4:
        raise ValueError(f"replicas must have shape (R, T, 4), got {reps.shape}")
    nrep = reps.shape[0]
    if nrep < 3:
        raise ValueError(f"{nrep} replicas are too few (the valid range is >= 3)")
    time = t0 + interval * np.arange(reps.shape[1])
    keep = (time >= t_min - 1e-9) & (time <= (np.inf if t_max is None else t_max) + 1e-9)
    if keep.sum() < 20:
        raise ValueError(f"only {keep.sum()} samples in the fit window [{t_min}, {t_max}]")
    time = time[keep]
    reps = reps[:, keep]
    mean = reps.mean(0)
    spread = np.sqrt(np.mean(np.abs(reps - mean) ** 2, axis=(0, 1)) * nrep / (nrep - 1))
    mean_err = np.sqrt((np.abs(reps - mean) ** 2).sum(0) / (nrep - 1) / nrep)
    w = 1.0 / np.where(spread > 0, spread, 1.0)
    tt = time - time[0]
    span = float(tt[-1])
    cands = _initial_guesses(tt, mean, w, interval)
    power = noise_powers(reps, w, interval)

    fits: list[SeededFit] = []
    previous: dict[str, complex] | None = None
    for model_spec in models:
        model: tuple[tuple[str, str], ...] = tuple((str(a), str(b)) for a, b in model_spec)
        best = None
        for p0 in _starts(model, cands, span, previous):
            try:
                p, cost = _fit_once(p0, model, tt, mean * w, w)
            except (ValueError, np.linalg.LinAlgError):
                continue
            if not np.all(np.isfinite(p)):
                continue
            if best is None or cost < best[1]:
                best = (p, cost)
        if best is None:
            continue
        p = _order_reals(best[0], model)
        previous = _rates(p, model)
        # jackknife over replicas
        jk_list: list[np.ndarray] = []
        amp_list: list[np.ndarray] = []
        total = reps.sum(0)
        for i in range(nrep):
            mi = (total - reps[i]) / (nrep - 1)
            try:
                pi, _ = _fit_once(p, model, tt, mi * w, w)
            except (ValueError, np.linalg.LinAlgError):
                continue
            pi = _order_reals(pi, model)
            ai, _ = _amplitudes(pi, model, tt, mi * w, w)
            jk_list.append(pi)
            amp_list.append(_amp_norms(ai, model, w))
        jk = np.array(jk_list)
        jk_amp = np.array(amp_list)
        m = jk.shape[0]
        fac = (m - 1) / m if m > 1 else math.nan
        perr = np.sqrt(fac * ((jk - jk.mean(0)) ** 2).sum(0)) if m > 1 else np.full(p.size, np.inf)
        aerr = (
            np.sqrt(fac * ((jk_amp - jk_amp.mean(0)) ** 2).sum(0))
            if m > 1
            else np.full(len(model), np.inf)
        )
        amps, resid = _amplitudes(p, model, tt, mean * w, w)
        norms = _amp_norms(amps, model, w)
        ferr = fisher_errors(p, partial(_basis, model=model, t=tt), amps, w, power, interval, nrep)
        # the printed error: the jackknife, floored at FISHER_FACTOR times the Fisher error
        floor = fisher_factor * np.where(np.isfinite(ferr), ferr, 0.0)
        shown = np.fmax(perr, floor)
        rates = _rates(p, model)
        window = (float(time[0]), float(time[-1]))
        amp_by, aerr_by, ests = {}, {}, {}
        i = 0
        k = 0
        for bi, (name, kind) in enumerate(model):
            if kind == "real":
                rre, rim = float(perr[i]), 0.0
                parts = (("jackknife", rre, 0.0), ("fisher", float(ferr[i]), 0.0))
                sre, sim = float(shown[i]), 0.0
                amp_by[name] = amps[k : k + 1]
                i, k = i + 1, k + 1
            else:
                rre, rim = float(perr[i]), float(perr[i + 1])
                parts = (
                    ("jackknife", rre, rim),
                    ("fisher", float(ferr[i]), float(ferr[i + 1])),
                )
                sre, sim = float(shown[i]), float(shown[i + 1])
                amp_by[name] = amps[k : k + 2]
                i, k = i + 2, k + 2
            aerr_by[name] = float(aerr[bi])
            z = rates[name]
            ok = rre < RESOLVED_FRACTION * abs(z.real) and norms[bi] > (
                RESOLVED_AMPLITUDE * aerr[bi]
            )
            if kind == "pair":
                ok = ok and rim < RESOLVED_FRACTION * abs(z.imag)
            ests[name] = BranchEstimate.from_eigenvalue(
                name,
                z,
                sre,
                sim,
                "seeded",
                window=window,
                flags=() if ok else ("unresolved",),
                n_points=int(time.size),
                n_replicas=nrep,
                error_parts=parts,
            )
        fits.append(
            SeededFit(
                model=model,
                branches=ests,
                amplitudes=amp_by,
                amplitude_err=aerr_by,
                residual_rms=float(np.sqrt(np.mean(np.abs(resid) ** 2))),
                params=p,
            )
        )
    if not fits:
        raise ValueError("no model could be fitted to the replica mean")
    chosen = 0
    for j, f in enumerate(fits):
        if all(f.resolved.values()):
            chosen = j
    f = fits[chosen]
    window = (float(time[0]), float(time[-1]))
    # the resolved branches of the chosen model (the slow one always, flagged if unresolved)
    branches = {name: b for name, b in f.branches.items() if name == "slow" or not b.flags}
    return SeededResult(
        mode=int(mode),
        branches=branches,
        fits=fits,
        chosen=chosen,
        time=time,
        mean=mean,
        mean_err=mean_err,
        n_replicas=nrep,
        window=window,
    )


def _amp_norms(amps: np.ndarray, model: Sequence[tuple[str, str]], w: np.ndarray) -> np.ndarray:
    """Weighted norm of each branch's amplitude vectors (pairs: both members)."""
    out = []
    k = 0
    for _, kind in model:
        n = 1 if kind == "real" else 2
        out.append(float(np.sqrt(np.sum(np.abs(amps[k : k + n] * w) ** 2))))
        k += n
    return np.array(out)
