"""Branch tracking across lags for the fluctuation estimator (:mod:`.fluctuation`).

At every lag the principal logarithm gives four rates whose frequencies are known only
modulo ``2 pi / tau``; these helpers name the rates at the first complete lag by structure
(:mod:`.branches`) and follow each branch lag by lag (assignment, wrapping and unwrapping of
the pair's frequency), for the point estimate and for every bootstrap replicate.
"""

from __future__ import annotations

import math
from itertools import permutations

import numpy as np

from .branches import is_oscillatory, name_branches

__all__ = ["named_rates", "track_branches"]


def named_rates(lam: np.ndarray) -> dict[str, complex]:
    """Branch names of the finite rates at one lag (an aliased pair member is dropped)."""
    finite = lam[np.isfinite(lam)]
    if finite.size < lam.size:  # a pair lost a member to aliasing: keep only complete pairs
        keep = [z for z in finite if z.imag == 0 or np.any(np.isclose(finite, np.conj(z)))]
        finite = np.array(keep, dtype=complex)
    return name_branches(finite)


def _unwrap(z: complex, omega_ref: float, tau: float, mirror: bool = True) -> complex:
    """``z`` with ``Im`` moved by a multiple of ``2 pi / tau`` nearest ``omega_ref``.

    The principal logarithm knows a frequency only modulo ``2 pi / tau``; for a member of a
    conjugate pair (``mirror``) also only up to its sign.
    """
    if not np.isfinite(z):
        return z
    w = np.array([z.imag, -z.imag] if mirror else [z.imag])
    j = np.round((omega_ref - w) * tau / (2 * math.pi))
    cand = w + 2 * math.pi * j / tau
    return complex(z.real, float(cand[np.argmin(np.abs(cand - omega_ref))]))


def _wrapped(z: complex, tau: float) -> complex:
    """The rate of ``z`` as the principal logarithm returns it at lag ``tau``."""
    w = (z.imag * tau + math.pi) % (2 * math.pi) - math.pi
    return complex(z.real, w / tau)


def _match_rows(ref: np.ndarray, vals: np.ndarray) -> np.ndarray:
    """For every row of ``vals`` (B, m) the values assigned to ``ref`` (K <= m), shape (B, K).

    The assignment minimises ``sum_k |v - ref_k| / |ref_k|`` over all injections (brute
    force over the permutations of at most 4 values, vectorised over the rows; the same
    optimum :func:`~.branches.match_eigenvalues` finds); non-finite values cost most.
    """
    k, m = ref.size, vals.shape[1]
    scale = np.abs(ref) + 1e-300 + 1e-12 * float(np.max(np.abs(ref)))
    cost = np.abs(vals[:, None, :] - ref[None, :, None]) / scale[None, :, None]  # (B, K, m)
    cost = np.where(np.isfinite(cost), cost, 1e300)
    perms = np.array(list(permutations(range(m), k)))  # (P, K)
    total = cost[:, np.arange(k)[None, :], perms].sum(axis=2)  # (B, P)
    best = perms[np.argmin(total, axis=1)]  # (B, K)
    return np.take_along_axis(vals, best, axis=1)


def _unwrap_rows(z: np.ndarray, omega_ref: float, tau: float, mirror: bool) -> np.ndarray:
    """:func:`_unwrap` of an array."""
    w = np.stack([z.imag, -z.imag] if mirror else [z.imag])  # (c, B)
    j = np.round((omega_ref - w) * tau / (2 * math.pi))
    cand = w + 2 * math.pi * j / tau
    pick = np.argmin(np.abs(cand - omega_ref), axis=0)
    im = np.take_along_axis(cand, pick[None, :], axis=0)[0]
    return np.where(np.isfinite(z), z.real + 1j * im, z)


def track_branches(
    point: np.ndarray, boot_lam: np.ndarray, taus: np.ndarray
) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """Name the rates at the first complete lag by structure, then follow them lag by lag.

    At each later lag the four rates are assigned (:func:`_match_rows`) to
    the branches of the previous lag, compared as the principal logarithm would return them
    at this lag (a pair's frequency wrapped by ``2 pi / tau``), and a pair's frequency is then
    unwrapped towards its previous value.  Following the branches, rather than naming every
    lag by structure, keeps the labels when a pair passes ``omega tau = 2 pi k`` (where it
    looks like two real rates).  Bootstrap replicates are matched to the point estimate of
    their lag the same way.  A pair matched to a real rate (or a real branch to a pair
    member) at some lag gives no value there: the structure has changed (noise, or
    ``omega tau`` near a multiple of ``pi``).

    Parameters
    ----------
    point : numpy.ndarray
        Complex rates of the point estimate per lag, shape ``(n_lags, 4)``, in
        :math:`1/(2d/U)` (NaN where a lag gives none).
    boot_lam : numpy.ndarray
        Complex rates of the bootstrap replicates, shape ``(n_boot, n_lags, 4)``.
    taus : numpy.ndarray
        The lags, in :math:`2d/U`, shape ``(n_lags,)``.

    Returns
    -------
    eigenvalues : dict of str to numpy.ndarray
        Per branch name (:mod:`.branches`), its rate at every lag, shape ``(n_lags,)``
        (NaN where the branch is not found).
    bootstrap : dict of str to numpy.ndarray
        Per branch name, the replicates' rates, shape ``(n_boot, n_lags)``.  Both dicts are
        empty when no lag has four finite rates.
    """
    nl = taus.size
    n_boot = boot_lam.shape[0]
    first = next((li for li in range(nl) if np.all(np.isfinite(point[li]))), None)
    if first is None:
        return {}, {}
    names = named_rates(point[first])
    order = sorted(names, key=lambda s: (s not in ("slow", "acoustic", "fourth"), s))
    pairs = {nm for nm in order if nm.startswith("acoustic")}
    osc = {nm for nm in order if is_oscillatory(nm)}
    eig = {nm: np.full(nl, np.nan + 0j) for nm in order}
    boot = {nm: np.full((n_boot, nl), np.nan + 0j) for nm in order}
    prev = {nm: names[nm] for nm in order}

    def assign(ref: dict[str, complex], vals: np.ndarray, tau: float) -> list[np.ndarray]:
        """Matched (and unwrapped) rates of every row of ``vals`` (B, 4) to ``ref``."""
        raw = np.array([_wrapped(ref[nm], tau) if nm in osc else ref[nm] for nm in order])
        got = _match_rows(raw, vals)  # (B, K); non-finite (aliased) values are matched last
        out = []
        for k, nm in enumerate(order):
            z = got[:, k]
            if nm in pairs:  # a pair matched to a real rate has lost its structure here
                z = np.where(z.imag == 0, np.nan + 0j, z)
            elif nm not in osc:  # and a real branch matched to a pair member
                z = np.where(z.imag != 0, np.nan + 0j, z)
            if nm in osc:
                z = _unwrap_rows(z, ref[nm].imag, tau, nm in pairs)
            out.append(z)
        return out

    for li in range(first, nl):
        if li > first:
            if not np.any(np.isfinite(point[li])):
                continue
            now_vals = [z[0] for z in assign(prev, point[li][None, :], taus[li])]
        else:
            now_vals = [names[nm] for nm in order]
        now = dict(zip(order, now_vals, strict=True))
        for nm, z in now.items():
            eig[nm][li] = z
        for nm, z in zip(order, assign(now, boot_lam[:, li], taus[li]), strict=True):
            boot[nm][:, li] = z
        prev = {nm: (z if np.isfinite(z) else prev[nm]) for nm, z in now.items()}
    return eig, boot
