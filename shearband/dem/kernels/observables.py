"""Compiled measurements of the DEM state (read only: they never change the state).

Evaluated by the observables of :mod:`shearband.dem.observables` during a run; further
measurements (Fourier mode sums of the densities, the pressure tensor) belong here.
"""

from __future__ import annotations

from numba import njit


@njit(cache=True)
def streaming_temperature(x, y, vx, vy, L, U):
    r"""Granular temperature :math:`\langle |V|^2 \rangle / 2` in the streaming frame (``U^2/4``).

    :math:`V = v - (u(y), 0)` with :math:`u(y) = (U/L) (y - L/2)`: the Eq. (cgtm)
    normalisation (per degree of freedom); the hydrodynamic theta of Table I is twice this.

    Parameters
    ----------
    x, y, vx, vy : ndarray (N,)
        Positions (``d``) and full-step lab-frame velocities (``U/2``).
    L, U : float
        Box side (``d``) and shear velocity (``U/2``).

    Returns
    -------
    float
    """
    n = x.size
    eps = U / L
    acc = 0.0
    for i in range(n):
        dvx = vx[i] - eps * (y[i] - 0.5 * L)
        acc += dvx * dvx + vy[i] * vy[i]
    return 0.5 * acc / n


@njit(cache=True)
def streaming_temperature_of_state(x, y, vx, vy, fx, fy, hdt, inv_m, L, U):
    """:func:`streaming_temperature` of the full-step velocities ``v = v_half + hdt f / m``.

    Takes the kernels' half-step velocities and forces directly (no temporary arrays), with
    the same floating-point operations as ``Simulation.velocities_now`` followed by
    :func:`streaming_temperature`, hence the same bits.

    Parameters
    ----------
    x, y, vx, vy, fx, fy : ndarray (N,)
        Positions (``d``), half-step velocities (``U/2``) and forces.
    hdt, inv_m : float
        :math:`dt/2` (``2d/U``) and :math:`1/m`.
    L, U : float
        Box side (``d``) and shear velocity (``U/2``).

    Returns
    -------
    float
        In ``U^2/4``.
    """
    n = x.size
    eps = U / L
    acc = 0.0
    for i in range(n):
        wx = vx[i] + hdt * (fx[i] * inv_m)
        wy = vy[i] + hdt * (fy[i] * inv_m)
        dvx = wx - eps * (y[i] - 0.5 * L)
        acc += dvx * dvx + wy * wy
    return 0.5 * acc / n
