"""Test-only reference of the DEM kernels: all-pairs contact forces (``O(N^2)``).

Independent of the cell and Verlet lists of :mod:`shearband.dem.kernels.neighbours`, so a
test can check that the list misses no contact; it sums in the same canonical order as
:mod:`shearband.dem.kernels.forces`, so results agree bit for bit.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .kernels.geometry import _min_image


@njit(cache=True)
def brute_force_forces(x, y, wx, wy, L, s, U, k_n, eta_n):
    """All-pairs reference for the contact forces (O(N^2); tests only).

    Sums each disk's contacts in the kernel's canonical order: partners in its own index block
    ascending, then partners in the other block ascending (module docstring).

    Parameters
    ----------
    x, y : ndarray (N,)
        Positions in ``[0, L)`` (``d``).
    wx, wy : ndarray (N,)
        The velocities the dashpot uses (``U/2``).
    L, s, U : float
        Box side, Lees-Edwards offset (``d``) and shear velocity (``U/2``).
    k_n, eta_n : float
        Spring and dashpot of the contact law.

    Returns
    -------
    fx, fy : ndarray (N,)
        Contact forces.
    """
    n = x.size
    half = 0.5 * L
    split = n // 2
    fx = np.zeros(n)
    fy = np.zeros(n)
    for i in range(n):
        own0 = 0 if i < split else split
        own1 = split if i < split else n
        oth0 = split if i < split else 0
        oth1 = n if i < split else split
        for part in range(2):
            j0 = own0 if part == 0 else oth0
            j1 = own1 if part == 0 else oth1
            for j in range(j0, j1):
                if j == i:
                    continue
                dx, dy, dvx = _min_image(x[i] - x[j], y[i] - y[j], wx[i] - wx[j], L, half, s, U)
                r2 = dx * dx + dy * dy
                if r2 < 1.0:
                    r = math.sqrt(r2)
                    delta = 1.0 - r
                    vn = (dvx * dx + (wy[i] - wy[j]) * dy) / r
                    fn = (k_n * delta - eta_n * vn) / r
                    fx[i] += fn * dx
                    fy[i] += fn * dy
    return fx, fy
