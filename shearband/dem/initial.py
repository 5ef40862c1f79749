"""Initial states: random (paper Sec. III A) and density-seeded non-overlapping disks.

Positions come from cell-accelerated random sequential insertion (RSA) of unit disks into
the periodic ``L x L`` box (the Lees-Edwards offset is 0 at ``t = 0``).  RSA jams near an
area fraction of 0.547; with the cell grid it reaches ``nu_0 = 0.5`` for ``N = 8192`` in well
under a second.  Beyond what it can reach (``MAX_INSERTION_FRACTION``) the insertion refuses
with a ``ValueError``.  It is hand-written (numba) because no library offers periodic
hard-disk RSA with a prescribed density profile.

Velocities are the linear shear profile ``u(y) = (U/L) (y - L/2)`` (in ``U/2``) plus Gaussian
noise of standard deviation ``noise`` per component, with the noise's mean removed so the
peculiar momentum is exactly zero up to round-off.

The *seeded* state samples positions from ``nu(y) = nu_0 [1 + a cos(2 pi m (y - L/2) / L)]``,
i.e. ``nu_0 [1 + a cos(pi m zeta)]`` in the slow variable ``zeta = eps (y - L/2)``: for
``a > 0`` the box centre (``zeta = 0``) is dense.  The number of disks in each horizontal
strip (width about ``2 d``) is fixed to the integral of the target profile (stratified), and
inside a strip ``y`` follows the profile by rejection.
"""

from __future__ import annotations

import logging
import math

import numpy as np
from numba import njit

logger = logging.getLogger(__name__)

#: Largest local area fraction the insertion is guaranteed to reach (RSA jams at ~0.547).
MAX_INSERTION_FRACTION: float = 0.52

#: Default standard deviation of the initial velocity noise per component (units ``U/2``).
DEFAULT_NOISE: float = 0.05


@njit(cache=True)
def _insert_disks(n, L, strip_of_disk, strip_lo, strip_hi, amp, mode, seed, max_attempts):
    """Random sequential insertion of ``n`` unit disks; returns (x, y, number placed)."""
    np.random.seed(seed)  # noqa: NPY002 - numba's own, seeded, per-call stream
    nc = max(int(math.floor(L)), 1)
    h = L / nc
    inv_h = 1.0 / h
    head = -np.ones(nc * nc, dtype=np.int64)
    nxt = -np.ones(n, dtype=np.int64)
    x = np.empty(n)
    y = np.empty(n)
    half = 0.5 * L
    bound = 1.0 + abs(amp)
    twopi_m = 2.0 * math.pi * mode / L
    for p in range(n):
        b = strip_of_disk[p]
        lo = strip_lo[b]
        width = strip_hi[b] - lo
        placed = False
        for _attempt in range(max_attempts):
            xi = np.random.random() * L  # noqa: NPY002
            yi = lo + np.random.random() * width  # noqa: NPY002
            if amp != 0.0:
                w = 1.0 + amp * math.cos(twopi_m * (yi - half))
                if np.random.random() * bound > w:  # noqa: NPY002
                    continue
            if yi >= L:
                yi = np.nextafter(L, 0.0)
            cx = min(int(xi * inv_h), nc - 1)
            cy = min(int(yi * inv_h), nc - 1)
            ok = True
            for ddy in range(-1, 2):
                row = (cy + ddy) % nc
                for ddx in range(-1, 2):
                    col = (cx + ddx) % nc
                    j = head[row * nc + col]
                    while j >= 0:
                        dx = xi - x[j]
                        dy = yi - y[j]
                        if dx > half:
                            dx -= L
                        elif dx < -half:
                            dx += L
                        if dy > half:
                            dy -= L
                        elif dy < -half:
                            dy += L
                        if dx * dx + dy * dy < 1.0:
                            ok = False
                            break
                        j = nxt[j]
                    if not ok:
                        break
                if not ok:
                    break
            if ok:
                x[p] = xi
                y[p] = yi
                c = cy * nc + cx
                nxt[p] = head[c]
                head[c] = p
                placed = True
                break
        if not placed:
            return x, y, p
    return x, y, n


def insert_positions(
    n: int,
    box_length: float,
    seed: int,
    amplitude: float = 0.0,
    mode: int = 1,
    stratified: bool = False,
    max_attempts: int = 2_000_000,
) -> tuple[np.ndarray, np.ndarray]:
    """Non-overlapping random positions of ``n`` unit disks in ``[0, L)^2``.

    Parameters
    ----------
    n : int
        Number of disks.
    box_length : float
        Box side ``L`` (units ``d``).
    seed : int
        Seed of the insertion's random stream (bit-reproducible for a given seed).
    amplitude, mode : float, int
        Density modulation ``a`` and mode number ``m`` of the seeded profile (module
        docstring); ``amplitude = 0`` gives a uniform density.
    stratified : bool
        Fix the number of disks per horizontal strip to the profile's integral (used for the
        seeded state); otherwise every disk is drawn over the whole box (the random state).
    max_attempts : int
        Attempts per disk before giving up.

    Returns
    -------
    x, y : ndarray
        Positions (units ``d``), in insertion order.

    Raises
    ------
    ValueError
        If the (local) area fraction is beyond what the insertion can reach.
    """
    L = float(box_length)
    nu0 = n * math.pi / 4.0 / L**2
    peak = nu0 * (1.0 + abs(amplitude))
    if peak > MAX_INSERTION_FRACTION:
        what = "area_fraction" if amplitude == 0.0 else "area_fraction * (1 + |seed_amplitude|)"
        raise ValueError(
            f"{what} = {peak:.4g} is outside the range (0, {MAX_INSERTION_FRACTION}] that "
            "random sequential insertion of non-overlapping disks can reach (it jams near 0.547)"
        )
    rng = np.random.default_rng(seed)
    if stratified:
        nstrip = max(1, int(L // 2.0))
        edges = np.linspace(0.0, L, nstrip + 1)
        # cumulative of nu(y) / nu0 = 1 + a cos(2 pi m (y - L/2) / L)
        k = 2.0 * math.pi * mode / L
        cum = edges + amplitude / k * (np.sin(k * (edges - L / 2)) - math.sin(-k * L / 2))
        target = np.rint(n * cum / cum[-1]).astype(np.int64)
        counts = np.diff(target)
        strip_of_disk = np.repeat(np.arange(nstrip, dtype=np.int64), counts)
        rng.shuffle(strip_of_disk)
        lo, hi = edges[:-1].copy(), edges[1:].copy()
    else:
        strip_of_disk = np.zeros(n, dtype=np.int64)
        lo, hi = np.array([0.0]), np.array([L])
    x, y, placed = _insert_disks(
        n,
        L,
        strip_of_disk,
        lo,
        hi,
        float(amplitude),
        int(mode),
        int(rng.integers(2**31 - 1)),
        int(max_attempts),
    )
    if placed < n:
        raise ValueError(
            f"random sequential insertion placed only {placed} of n = {n} disks "
            f"(area fraction {nu0:.4g}, peak {peak:.4g}); lower area_fraction or seed_amplitude"
        )
    return x, y


def initial_velocities(
    y: np.ndarray, box_length: float, shear_velocity: float, noise: float, seed: int
) -> tuple[np.ndarray, np.ndarray]:
    """Linear shear profile plus mean-free Gaussian noise (units ``U/2``).

    ``vx = (U/L)(y - L/2) + noise * g_x``, ``vy = noise * g_y`` with standard normal ``g``
    (mean subtracted), from a stream independent of the position stream.
    """
    rng = np.random.default_rng([int(seed), 1])
    g = rng.standard_normal((2, y.size))
    g -= g.mean(axis=1, keepdims=True)
    vx = shear_velocity / box_length * (y - 0.5 * box_length) + noise * g[0]
    vy = noise * g[1]
    return vx, vy
