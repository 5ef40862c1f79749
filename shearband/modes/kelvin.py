"""Time correlations of sheared (Kelvin) mode sums (the measurement; theory-free).

A Kelvin label ``(m, n')`` followed from a start ``t0`` keeps the lab wavevector that the shear flow
advects, :math:`k(t_0 + s) = (2 \\pi m / L, 2 \\pi n' / L - 2 \\pi m \\gamma(t_0 + s) / L)`
(:func:`shearband.dem.kernels.modes.kelvin_mode_sums`, :math:`\\gamma = \\epsilon t` the strain
since step 0).  At a start the lab ``k_y`` is :math:`2 \\pi (n' - m \\gamma_0) / L`; it is fixed
modulo
:math:`2 \\pi / L` by the strain (Lees-Edwards periodicity), so a steady run has starts with the
wavevector :math:`(2 \\pi m / L, 2 \\pi n / L)` only near the strains where :math:`m \\gamma_0` is
close to an integer: :func:`kelvin_starts` picks them (:math:`n' = n + \\operatorname{round}(m
\\gamma_0)`, residual
:math:`\\lvert n' - m \\gamma_0 - n\\rvert \\le \\text{window}`).

For the 4-vector ``b`` of mode sums (number, ``m V_x``, ``m V_y``, :math:`m \\lvert V\\rvert ^2/2`,
divided by ``N``) linear fluctuating hydrodynamics with white noise gives, for :math:`s \\ge 0`,

.. math::

    C(s) = \\langle b(t_0 + s)\\, b(t_0)^H \\rangle = T\\, G(s)\\, T^{-1}\\, C(0),

``G(s)`` the 4x4 propagator of the linearised equations along the sheared label and ``T`` the
map from the theory's fields :math:`(d\\nu, du, dw, d\\theta)` to the sums (docs/spectrum.md section
1); that prediction is :mod:`shearband.compare.kelvin`.  :func:`start_correlation` is the
estimator of ``C(s)`` (mean over starts, blocks of consecutive starts for the errors).
"""

from __future__ import annotations

import numpy as np

__all__ = ["kelvin_starts", "start_correlation"]


def kelvin_starts(
    strain: np.ndarray, m: int, n: int, window: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    r"""Records usable as starts of the target label ``(m, n)`` (module docstring).

    Parameters
    ----------
    strain : array (R,)
        Strain :math:`\gamma = \epsilon t` of each record, accumulated since step 0.
    m, n : int
        Target label: lab wavevector :math:`(2 \pi m / L, 2 \pi n / L)` at the start (:math:`m \ge
        1`).
    window : float
        Largest :math:`\lvert \delta\rvert`, :math:`\delta = n' - m \gamma_0 - n` (in :math:`2 \pi /
        L`), in ``[0, 0.5]``.

    Returns
    -------
    (index, label, delta) : arrays
        Record index of each start, its kernel label ``n'`` and its residual ``delta`` (the
        start's lab ``k_y`` is :math:`2 \pi (n + \delta) / L`).
    """
    if m < 1:
        raise ValueError(f"m = {m!r} is outside the valid range m >= 1")
    if not 0.0 <= window <= 0.5:
        raise ValueError(f"window = {window!r} is outside the valid range [0, 0.5]")
    g = np.asarray(strain, dtype=float)
    label = n + np.rint(m * g).astype(np.int64)
    delta = label - m * g - n
    idx = np.flatnonzero(np.abs(delta) <= window)
    return idx, label[idx], delta[idx]


def start_correlation(series: np.ndarray, blocks: int) -> tuple[np.ndarray, np.ndarray]:
    r""":math:`C(s) = \langle b(t_0 + s) b(t_0)^H \rangle` over starts, pooled and per block.

    Parameters
    ----------
    series : array (S, K, F) complex
        ``series[i, l]`` = ``b`` of start ``i`` at lag ``l`` (``l = 0`` the start), ``F``
        components; starts in time order.
    blocks : int
        Number of blocks of consecutive starts (``1 <= blocks <= S``).

    Returns
    -------
    (pooled, per_block) : arrays (K, F, F) and (blocks, K, F, F)
        ``C[l, i, j] = mean b_i(t0 + s_l) conj(b_j(t0))``.
    """
    b = np.asarray(series)
    if b.ndim != 3 or b.shape[0] == 0:
        raise ValueError(f"series must have shape (S, K, F) with S >= 1, got {b.shape}")
    if not 1 <= blocks <= b.shape[0]:
        raise ValueError(f"blocks = {blocks!r} is outside the valid range [1, {b.shape[0]}]")
    prod = np.einsum("slf,sg->slfg", b, b[:, 0].conj())
    per = np.stack([p.mean(axis=0) for p in np.array_split(prod, blocks)])
    return prod.mean(axis=0), per
