"""The fluctuation estimator: hydrodynamic rates from the time correlations of a steady run.

For one layering mode ``n`` the 4-vector ``b(t)`` of its densities (symmetric basis,
:func:`~shearband.modes.series.symmetric_basis`) is, on hydrodynamic time scales, a linear
Markov process :math:`db = G b dt + \\text{noise}`.  Its correlation matrices

.. math:: C(\\tau) = \\langle b(t + \\tau)\\, b(t)^H \\rangle = e^{G \\tau} C(0)

give the generator at every lag, :math:`G(\\tau) = \\log(C(\\tau) C(0)^{-1}) / \\tau`; its
eigenvalues are the branch rates (Re < 0: decay, Im: frequency, in :math:`1/(2d/U)`).  At short lags
the non-hydrodynamic (kinetic) parts of the densities make :math:`G(\\tau)` lag dependent, at long
lags the noise grows: the estimate is read off a *plateau* (``fluctuation_spectrum``), and the
result says so when there is none.  Standard in molecular dynamics for hydrodynamic modes; written
here once, without any theory.

Details (each a decision):

* :math:`C(\\tau)` is averaged over every pair of samples ``tau`` apart of every run (several
  independent steady runs may be pooled); the mean of ``b`` is not subtracted (it is zero
  for :math:`n \\ge 1` by translation invariance of the sheared box along ``y``).
* ``symmetrize=True`` (default) takes the real part of ``C`` in the symmetric basis, the
  exact point-reflection symmetry of the box; it halves the noise of the generator.
* Eigenvalues: :math:`\\lambda = \\log(\\mu) / \\tau` of the eigenvalues ``mu`` of :math:`C(\\tau)
  C(0)^{-1}` (principal branch); a negative real ``mu`` (an aliased pair, :math:`\\lvert
  \\operatorname{Im} \\lambda\\rvert \\tau \\sim \\pi`) gives no rate at that lag.  Branch names by
  structure (:mod:`.branches`).
* Errors: block bootstrap.  Each run is cut into blocks of :attr:`FluctuationResult.block_length`;
  the products :math:`b(s + \\tau) b(s)^H` are summed per block (a pair belongs to the block of
  ``s``) and blocks are resampled with replacement; the bootstrap variance is multiplied by
  :math:`k/(k - 1)` (``k`` blocks: the bootstrap variance of a mean of ``k`` blocks is that much
  too small).  The default block length is three times the slowest decay time found at short
  lags (three largest lags at least), capped so that there are at least 16 blocks (flagged
  ``"short_blocks"`` when the cap bites: the errors may then be too small).  The default
  largest lag is 1.5 slowest decay times, at most a 40th of the shortest run.
* A lag is usable for a branch if the bootstrap error of :math:`\\operatorname{Re} \\lambda` times
  the lag is below ``0.25`` (:math:`\\lvert \\mu\\rvert` known to 25 %).  The plateau is the set of
  usable lags from the smallest lag ``tau_0`` on whose estimates all agree with the one at ``tau_0``
  (at least 3 lags; the largest standardised difference is tested against its bootstrap
  distribution, which carries the strong correlation between lags, :math:`p \\ge 0.01`).  The branch
  rate is the estimate at ``tau_0`` with its bootstrap error.
* A reference lag ``tau_0`` (``reference_lag``) generalises the generator to
  :math:`\\log(C(\\tau_0 + \\tau) C(\\tau_0)^{-1}) / \\tau`: a fast, non-hydrodynamic part of the
  densities (kinetic fluctuations, decaying within a few collision times) adds to ``C(0)`` and
  biases the textbook ``tau_0 = 0`` estimate by :math:`O(1/\\tau)` at *every* lag, but drops out of
  :math:`C(\\tau_0)` once it has decayed.  The default is :math:`\\tau_0 = \\tau`: the generator at
  lag ``tau`` is :math:`\\log(C(2 \\tau) C(\\tau)^{-1}) / \\tau`, whose bias decays with the fast
  part as the lag grows (measured on the DEM: at ``L = 60``, ``nu_0 = 0.30`` the textbook estimate
  of the ``n = 3, 4`` fast branch is 3-4 times too slow and has no plateau; docs/spectrum.md).
* The frequency of a pair is unwrapped (:math:`\\operatorname{Im} \\lambda` is known modulo :math:`2
  \\pi / \\tau` from the principal logarithm) towards its value at the shortest lag.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ..rates import PER_T, Rate
from .branches import is_oscillatory
from .tracking import named_rates, track_branches

logger = logging.getLogger(__name__)

__all__ = [
    "BranchEstimate",
    "FluctuationResult",
    "correlation_blocks",
    "default_lags",
    "fluctuation_spectrum",
    "lag_eigenvalues",
]

#: Usable lag: bootstrap error of ``Re lambda`` times the lag below this.
USABLE_LOG_ERROR = 0.1
#: Significance level of the plateau test.
PLATEAU_P = 0.01
#: Fewest blocks of the bootstrap.
MIN_BLOCKS = 16


@dataclass(frozen=True)
class BranchEstimate:
    r"""The eigenvalue ``lambda`` of one branch of one mode: its decay rate and frequency.

    Attributes
    ----------
    name : str
        Branch name (:mod:`.branches`).
    rate : Rate
        :math:`\operatorname{Re} \lambda` (:math:`1/(2d/U)`, negative: decay) with its standard
        error, estimator (``"fluctuation"`` or ``"seeded"``) and window: the plateau lags
        (fluctuation) or the fit window (seeded), :math:`2d/U`.
    frequency : Rate
        :math:`\operatorname{Im} \lambda \ge 0` (:math:`1/(2d/U)`) with its standard error (value
        and error 0 for a real branch), same estimator and window.
    lag : float or None
        Lag of the estimate (fluctuation; :math:`2d/U`).
    flags : tuple of str
        What to mistrust: ``"no_plateau"``, ``"short_blocks"``, ``"unresolved"``, ...
    error_parts : tuple of (str, float, float)
        The error estimates the printed ones were made of, ``(name, rate_err,
        frequency_err)`` in :math:`1/(2d/U)` (seeded: ``"jackknife"`` and ``"fisher"``,
        :mod:`.seeded`); empty for the fluctuation estimator.
    """

    name: str
    rate: Rate
    frequency: Rate
    lag: float | None = None
    flags: tuple[str, ...] = ()
    error_parts: tuple[tuple[str, float, float], ...] = ()

    @classmethod
    def from_eigenvalue(
        cls,
        name: str,
        eigenvalue: complex,
        rate_err: float,
        frequency_err: float,
        estimator: str,
        *,
        lag: float | None = None,
        window: tuple[float, float] | None = None,
        flags: tuple[str, ...] = (),
        n_points: int | None = None,
        n_replicas: int | None = None,
        error_parts: tuple[tuple[str, float, float], ...] = (),
    ) -> BranchEstimate:
        r"""The estimate of eigenvalue ``eigenvalue`` (:math:`1/(2d/U)`) with the standard errors
        of its real and imaginary parts.

        Parameters
        ----------
        name : str
            Branch name.
        eigenvalue : complex
            ``lambda`` (:math:`1/(2d/U)`).
        rate_err, frequency_err : float
            Standard errors of :math:`\operatorname{Re} \lambda` and :math:`\operatorname{Im}
            \lambda` (:math:`1/(2d/U)`).
        estimator : str
            ``"fluctuation"`` or ``"seeded"``.
        lag, window, flags, n_points, n_replicas, error_parts
            As the attributes (and :class:`~shearband.rates.Rate`).
        """
        z = complex(eigenvalue)

        def part(value: float, err: float) -> Rate:
            return Rate(value, float(err), PER_T, estimator, window, n_points, n_replicas)

        parts = tuple((str(k), float(a), float(b)) for k, a, b in error_parts)
        return cls(
            name, part(z.real, rate_err), part(z.imag, frequency_err), lag, tuple(flags), parts
        )

    @property
    def eigenvalue(self) -> complex:
        r""":math:`\lambda = \text{rate} + i \text{frequency}` (:math:`1/(2d/U)`)."""
        return complex(self.rate.value, self.frequency.value)

    @property
    def relative_error(self) -> float:
        r""":math:`\text{err} / \lvert \operatorname{Re} \lambda\rvert` of the decay rate."""
        return abs(self.rate.err / self.rate.value) if self.rate.value != 0 else math.inf

    def to_dict(self) -> dict:
        """Plain values (JSON): ``branch``, ``method``, ``rate_re``, ``rate_re_err``,
        ``rate_im``, ``rate_im_err``, ``lag``, ``window``, ``flags`` and, per entry of
        :attr:`error_parts`, ``rate_re_err_NAME`` and ``rate_im_err_NAME``.
        """
        window = self.rate.window
        out = {
            "branch": self.name,
            "method": self.rate.estimator,
            "rate_re": float(self.rate.value),
            "rate_re_err": float(self.rate.err),
            "rate_im": float(self.frequency.value),
            "rate_im_err": float(self.frequency.err),
            "lag": self.lag,
            "window": None if window is None else [float(w) for w in window],
            "flags": list(self.flags),
        }
        for key, re_err, im_err in self.error_parts:
            out[f"rate_re_err_{key}"] = float(re_err)
            out[f"rate_im_err_{key}"] = float(im_err)
        return out


@dataclass(frozen=True)
class FluctuationResult:
    r"""The fluctuation estimate of one mode (module docstring).

    Attributes
    ----------
    mode : int
        Mode number ``n`` (0 if unknown).
    lags : ndarray (L,)
        Lags (:math:`2d/U`).
    eigenvalues : dict of str to ndarray (L,) complex
        Named branch estimates at every lag (NaN where the branch is absent).
    errors_re, errors_im : dict of str to ndarray (L,)
        Their bootstrap standard errors.
    usable : dict of str to ndarray (L,) bool
        Lags usable for each branch.
    branches : dict of str to BranchEstimate
        The plateau estimates.
    block_length : float
        Bootstrap block length (:math:`2d/U`).
    n_blocks : int
        Number of blocks.
    duration : float
        Total length of the series used (:math:`2d/U`).
    flags : tuple of str
        ``"short_blocks"``, ``"few_blocks"``.
    reference_lag : float or None
        ``tau_0`` of the generator (:math:`2d/U`; None: :math:`\tau_0 = \tau`).
    """

    mode: int
    lags: np.ndarray
    eigenvalues: dict[str, np.ndarray]
    errors_re: dict[str, np.ndarray]
    errors_im: dict[str, np.ndarray]
    usable: dict[str, np.ndarray]
    branches: dict[str, BranchEstimate]
    block_length: float
    n_blocks: int
    duration: float
    flags: tuple[str, ...] = field(default=())
    reference_lag: float | None = None


def lag_eigenvalues(c0: np.ndarray, ctau: np.ndarray, tau: float) -> np.ndarray:
    r"""Rates :math:`\log(\mu)/\tau` of the eigenvalues :math:`\mu` of
    :math:`C(\tau) C(0)^{-1}` (batched).

    Parameters
    ----------
    c0 : numpy.ndarray
        Equal-time correlation matrices :math:`C(0)`, shape ``(..., 4, 4)``.
    ctau : numpy.ndarray
        Lagged correlation matrices :math:`C(\tau)`, same shape.
    tau : float
        The lag, in :math:`2d/U` (or the caller's time unit).

    Returns
    -------
    numpy.ndarray
        Shape ``(..., 4)``, complex, in :math:`1/(2d/U)` (the inverse of the unit of
        ``tau``); NaN for a negative real :math:`\mu` (aliased), a singular :math:`C(0)` or
        non-finite input.
    """
    c0 = np.asarray(c0)
    ctau = np.asarray(ctau)
    if np.iscomplexobj(c0) and not np.any(c0.imag) and not np.any(np.imag(ctau)):
        c0, ctau = c0.real, np.real(ctau)  # a real problem: exact conjugate pairs from LAPACK
    out = np.full(c0.shape[:-1], np.nan + 0j, dtype=complex)
    ok = np.all(np.isfinite(c0), axis=(-2, -1)) & np.all(np.isfinite(ctau), axis=(-2, -1))
    if not np.any(ok):
        return out
    # P = C(tau) C(0)^{-1} = (C(0)^{-T} C(tau)^T)^T
    try:
        pt = np.linalg.solve(np.swapaxes(c0[ok], -1, -2), np.swapaxes(ctau[ok], -1, -2))
    except np.linalg.LinAlgError:
        return out
    mu = np.linalg.eigvals(pt)  # the eigenvalues of P^T are those of P
    scale = np.maximum(np.abs(mu), 1e-300)
    aliased = (np.abs(mu.imag) <= 1e-12 * scale) & (mu.real < 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        lam = np.log(mu.astype(complex)) / tau
    lam[aliased] = np.nan
    # a real matrix: make conjugate pairs exact and real eigenvalues exactly real
    realish = np.abs(mu.imag) <= 1e-12 * scale
    lam[realish] = lam[realish].real
    out[ok] = lam
    return out


def correlation_blocks(
    runs: Sequence[np.ndarray], lags: np.ndarray, block: int, symmetrize: bool = True
) -> tuple[np.ndarray, np.ndarray]:
    r"""Per-block sums of :math:`b(s + \tau) b(s)^H` for every lag.

    Parameters
    ----------
    runs : sequence of arrays (T_r, 4)
        Mode-vector series (symmetric basis), same sampling interval.
    lags : array of int
        Lags in samples (``0`` first is added if missing).
    block : int
        Block length in samples.
    symmetrize : bool
        Keep the real part (module docstring).

    Returns
    -------
    sums : ndarray (K, L, 4, 4)
        Sum over the pairs whose first sample lies in block ``k``.
    counts : ndarray (K, L)
        Number of those pairs.
    """
    lags = np.asarray(lags, dtype=np.int64)
    sums_list = []
    counts_list = []
    for b in runs:
        b = np.asarray(b)
        t = b.shape[0]
        nblk = t // block
        if nblk < 1:
            continue
        s = np.zeros((nblk, lags.size, 4, 4), dtype=complex)
        c = np.zeros((nblk, lags.size))
        for li, lag in enumerate(lags):
            m = t - lag
            if m <= 0:
                continue
            m_used = min(m, nblk * block)
            prod = b[lag : lag + m_used, :, None] * np.conj(b[:m_used, None, :])  # (m, 4, 4)
            starts = np.arange(0, m_used, block)
            s[: starts.size, li] = np.add.reduceat(prod, starts, axis=0)
            c[: starts.size, li] = np.diff(np.append(starts, m_used))
        sums_list.append(s)
        counts_list.append(c)
    if not sums_list:
        raise ValueError(f"every run is shorter than one block of {block} samples")
    sums = np.concatenate(sums_list)
    counts = np.concatenate(counts_list)
    if symmetrize:
        sums = np.ascontiguousarray(sums.real)
    return sums, counts


def default_lags(max_lag: int, n: int = 24) -> np.ndarray:
    """``n`` roughly log-spaced integer lags from 1 to ``max_lag`` samples.

    Parameters
    ----------
    max_lag : int
        Largest lag, in samples (at least 1).
    n : int
        Number of log-spaced values before rounding.

    Returns
    -------
    numpy.ndarray
        Distinct ``int64`` lags in samples, ascending (at most ``n``).
    """
    max_lag = max(1, int(max_lag))
    return np.unique(np.rint(np.geomspace(1, max_lag, n)).astype(np.int64))


def _plateau(
    lam: np.ndarray, boot: np.ndarray, usable: np.ndarray, complex_branch: bool
) -> tuple[int | None, list[int], float]:
    """Start index, window indices and p-value of the plateau (module docstring).

    The test statistic of a window starting at ``s`` is the largest standardised difference
    ``max_j |lambda_j - lambda_s| / sd_j`` over the later usable lags (real and, for a
    complex branch, imaginary parts); its null distribution is that of the same maximum over
    the centred bootstrap replicates, which carries the strong correlation between lags.
    """
    idx = np.flatnonzero(usable)
    best: tuple[int | None, list[int], float] = (None, [], -1.0)
    for pos, s in enumerate(idx):
        window = list(idx[pos:])
        if len(window) < 3:
            break
        rest = window[1:]
        d = lam[rest] - lam[s]
        db = boot[:, rest] - boot[:, [s]]
        dv = np.concatenate([d.real] + ([d.imag] if complex_branch else []))
        bv = np.concatenate([db.real] + ([db.imag] if complex_branch else []), axis=1)
        finite = np.isfinite(bv)
        if np.any(finite.sum(axis=0) < 50):
            continue
        sd = np.nanstd(bv, axis=0, ddof=1)
        sd = np.where(sd > 0, sd, np.inf)
        z_obs = float(np.max(np.abs(dv) / sd))
        zb = np.where(finite, np.abs(bv - np.nanmean(bv, axis=0)) / sd, 0.0)
        z_boot = np.max(zb, axis=1)
        p = float(np.mean(z_boot >= z_obs))
        if p >= PLATEAU_P:
            return int(s), [int(v) for v in window], p
        if p > best[2]:
            best = (int(s), [int(v) for v in window], p)
    return None, best[1], best[2]


def fluctuation_spectrum(
    runs: Sequence[np.ndarray] | np.ndarray,
    interval: float,
    *,
    mode: int = 0,
    lags: Sequence[int] | None = None,
    max_lag: float | None = None,
    block_length: float | None = None,
    n_boot: int = 400,
    seed: int = 0,
    symmetrize: bool = True,
    reference_lag: float | None = None,
) -> FluctuationResult:
    r"""Branch rates of one mode from steady-state fluctuations (module docstring).

    Parameters
    ----------
    runs : array (T, 4) or sequence of them
        Mode-vector series in the symmetric basis (:meth:`ModeSeries.mode`), one per
        independent steady run, sampled every ``interval``.
    interval : float
        Sampling interval (:math:`2d/U`).
    mode : int
        Mode number (recorded in the result).
    lags : sequence of int, optional
        Lags in samples (default: :func:`default_lags` up to ``max_lag``).
    max_lag : float, optional
        Largest lag (:math:`2d/U`; default: 1.5 slowest decay times found at short lags, at
        most a 40th of the shortest run).
    block_length : float, optional
        Bootstrap block length (:math:`2d/U`; default in the module docstring).
    n_boot : int
        Bootstrap replicates.
    seed : int
        Seed of the bootstrap.
    symmetrize : bool
        Use the point-reflection symmetry (module docstring).
    reference_lag : float or None
        ``tau_0`` (:math:`2d/U`, rounded to samples): the generator at lag ``tau`` is
        :math:`\log(C(\tau_0 + \tau) C(\tau_0)^{-1}) / \tau`.  ``0`` is the textbook
        :math:`\log(C(\tau) C(0)^{-1}) / \tau`; a fast non-hydrodynamic part of the densities
        biases that by :math:`O(1/\tau)` at every lag (through ``C(0)``), a ``tau_0`` beyond its
        decay removes the bias.  ``None`` (default): :math:`\tau_0 = \tau` at every lag
        (:math:`\log(C(2 \tau) C(\tau)^{-1}) / \tau`), so that the bias decays with the fast part
        itself as the lag grows and the plateau search finds where it is gone.

    Returns
    -------
    FluctuationResult

    Raises
    ------
    ValueError
        For series of the wrong shape or too short for 10 blocks of the smallest block.
    """
    if isinstance(runs, np.ndarray) and runs.ndim == 2:
        runs = [runs]
    runs = [np.asarray(r, dtype=complex) for r in runs]
    for r in runs:
        if r.ndim != 2 or r.shape[1] != 4:
            raise ValueError(f"each run must be a (T, 4) array, got shape {r.shape}")
    if not interval > 0:
        raise ValueError(f"interval = {interval!r} is outside the valid range (0, inf)")
    t_min = min(r.shape[0] for r in runs)
    total = sum(r.shape[0] for r in runs)
    if t_min < 200:
        raise ValueError(f"runs of {t_min} samples are too short (the valid range is >= 200)")
    flags: list[str] = []

    # -- a first look at short lags: the slowest decay time fixes max lag and blocks
    probe = np.array([0, 1, 2, 4, 8], dtype=np.int64)
    s0, c0 = correlation_blocks(runs, probe, max(t_min // 4, 16), symmetrize)
    cmean = s0.sum(0) / c0.sum(0)[:, None, None]
    slow = math.nan
    for li in range(len(probe) - 1, 0, -1):
        lam = lag_eigenvalues(cmean[0], cmean[li], probe[li] * interval)
        names = named_rates(lam)
        if "slow" in names and names["slow"].real < 0:
            slow = -names["slow"].real
            break
    t_corr = 1.0 / slow if slow == slow and slow > 0 else t_min * interval / 40.0
    if lags is None:
        ml = max_lag if max_lag is not None else min(1.5 * t_corr, t_min * interval / 40.0)
        lag_samples = default_lags(max(2, int(ml / interval)))
    else:
        lag_samples = np.unique(np.asarray(lags, dtype=np.int64))
        if np.any(lag_samples < 1):
            raise ValueError("lags must be >= 1 sample")
    if reference_lag is not None and reference_lag < 0:
        raise ValueError(f"reference_lag = {reference_lag!r} is outside the valid range [0, inf)")
    ref = None if reference_lag is None else int(round(reference_lag / interval))
    reach = 2 * lag_samples if ref is None else ref + lag_samples
    lag_samples = lag_samples[reach < t_min // 4]
    if block_length is None:
        blk = int(max(3.0 * t_corr, 3.0 * lag_samples.max() * interval) / interval)
    else:
        blk = int(round(block_length / interval))
    cap = total // MIN_BLOCKS
    if blk > cap:
        if block_length is None:
            flags.append("short_blocks")
        blk = cap
    blk = max(blk, 2 * int(lag_samples.max()))
    if ref is None:
        all_lags = np.unique(np.concatenate([lag_samples, 2 * lag_samples]))
        pos = {int(v): i for i, v in enumerate(all_lags)}
        i_ref = [pos[int(v)] for v in lag_samples]
        i_tau = [pos[int(2 * v)] for v in lag_samples]
    else:
        all_lags = np.concatenate([[ref], ref + lag_samples])
        i_ref = [0] * lag_samples.size
        i_tau = list(range(1, lag_samples.size + 1))
    sums, counts = correlation_blocks(runs, all_lags, blk, symmetrize)
    k = sums.shape[0]
    if k < 2:
        raise ValueError(
            f"only {k} bootstrap block(s) of {blk * interval:g} (2d/U): runs too short"
        )
    if k < MIN_BLOCKS and "short_blocks" not in flags:
        flags.append("few_blocks")

    rng = np.random.default_rng(seed)
    weights = np.vstack([np.ones(k), rng.multinomial(k, np.full(k, 1.0 / k), size=n_boot)])
    cw = (
        np.einsum("bk,klij->blij", weights, sums)
        / np.einsum("bk,kl->bl", weights, counts)[..., None, None]
    )
    taus = lag_samples * interval
    nl = taus.size
    lam_all = np.empty((n_boot + 1, nl, 4), dtype=complex)
    for li in range(nl):
        lam_all[:, li] = lag_eigenvalues(cw[:, i_ref[li]], cw[:, i_tau[li]], taus[li])
    point = lam_all[0]

    eig, boot = track_branches(point, lam_all[1:], taus)
    names_all = list(eig)
    # the bootstrap variance of a mean of k blocks is (k - 1)/k of the unbiased one
    corr = math.sqrt(k / (k - 1))
    err_re = {nm: corr * _nanstd(boot[nm].real) for nm in names_all}
    err_im = {nm: corr * _nanstd(boot[nm].imag) for nm in names_all}
    usable = {nm: np.isfinite(eig[nm]) & (err_re[nm] * taus < USABLE_LOG_ERROR) for nm in names_all}
    branches: dict[str, BranchEstimate] = {}
    for nm in names_all:
        is_pair = is_oscillatory(nm)
        start, window, _p = _plateau(eig[nm], boot[nm], usable[nm], is_pair)
        bflags = [f for f in flags if f in ("short_blocks", "few_blocks")]
        if start is None:
            idx = np.flatnonzero(usable[nm])
            if idx.size == 0:
                continue  # the data do not resolve this branch at any lag
            bflags.append("no_plateau")
            start = int(idx[0])
            window = [start]
        z = eig[nm][start]
        branches[nm] = BranchEstimate.from_eigenvalue(
            nm,
            complex(z),
            float(err_re[nm][start]),
            float(err_im[nm][start]) if is_pair else 0.0,
            "fluctuation",
            lag=float(taus[start]),
            window=(float(taus[window[0]]), float(taus[window[-1]])),
            flags=tuple(bflags),
        )
    return FluctuationResult(
        mode=int(mode),
        lags=taus,
        eigenvalues=eig,
        errors_re=err_re,
        errors_im=err_im,
        usable=usable,
        branches=branches,
        block_length=blk * interval,
        n_blocks=int(k),
        duration=total * interval,
        flags=tuple(flags),
        reference_lag=None if ref is None else ref * interval,
    )


def _nanstd(a: np.ndarray) -> np.ndarray:
    finite = np.isfinite(a)
    n = finite.sum(axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.where(finite, a, 0.0).sum(0) / n
        var = np.where(finite, (a - mean) ** 2, 0.0).sum(0) / np.maximum(n - 1, 1)
    out = np.sqrt(var)
    out[n < 10] = np.inf
    return out
