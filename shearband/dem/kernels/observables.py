"""Compiled measurements of the DEM state (read only: they never change the state).

Evaluated by the observables of :mod:`shearband.dem.observables` during a run; further
measurements (Fourier mode sums of the densities, the pressure tensor) belong here.
"""

from __future__ import annotations

from numba import njit


@njit(cache=True)
def streaming_temperature(x, y, vx, vy, L, U):
    """Granular temperature ``<|V|^2>/2`` in the streaming frame (units ``U^2/4``).

    ``V = v - (u(y), 0)`` with ``u(y) = (U/L) (y - L/2)``: the Eq. (cgtm) normalisation
    (per degree of freedom); the hydrodynamic theta of Table I is twice this.
    """
    n = x.size
    eps = U / L
    acc = 0.0
    for i in range(n):
        dvx = vx[i] - eps * (y[i] - 0.5 * L)
        acc += dvx * dvx + vy[i] * vy[i]
    return 0.5 * acc / n
