"""Compiled stress measurements: the pressure tensor and the dashpots' dissipated power.

For disks of mass ``m`` in the box of area :math:`A = L^2` (paper units: length ``d``, time
:math:`2d/U`, velocity :math:`U/2`) the pressure tensor (momentum flux, compressive positive: the
sign of LAMMPS' ``compute pressure``) is

.. math::

    P = \\frac{1}{A} \\Big[ \\sum_i m V_i \\otimes V_i
        + \\sum_{\\text{contacts } i<j} r_{ij} \\otimes f_{ij} \\Big]

with :math:`V_i = v_i - (\\epsilon' (y_i - L/2), 0)` the peculiar velocity relative to the linear
streaming profile (:math:`\\epsilon' = U_{le} / L`; the same in every Lees-Edwards image),
:math:`r_{ij} = r_i - r_j` the Lees-Edwards minimum-image branch vector
(:func:`.geometry._min_image`) and ``f_ij`` the spring-dashpot force on ``i`` from ``j``
(:mod:`.forces`): :math:`f_{ij} = [k_n \\delta - \\eta_n (v_{ij} . n)] n` with :math:`n = r_{ij} /
\\lvert r_{ij}\\rvert`, :math:`\\delta = 1 - \\lvert r_{ij}\\rvert`.  A repulsive contact has
:math:`r_{ij} . f_{ij} > 0`: positive pressure.  Units: :math:`m (U/2)^2 / d^2`.

The dashpots dissipate the power :math:`\\Gamma = \\sum_{\\mathrm{contacts}} \\eta_n (v_{ij} . n)^2
\\ge 0` (units
:math:`m (U/2)^2 / (2d/U)`): the work rate of the pair's dashpot forces is ``-eta_n (v_ij . n)^2``.
In a steady sheared state the energy balance is :math:`\\langle -P_{xy} \\rangle \\epsilon' A =
\\langle \\Gamma \\rangle`.

Velocities: the full-step velocities of a snapshot, :math:`w = v_{\\mathrm{half}} + (dt/2) f / m`
(the same floating-point operations as ``Engine.velocities_now``), so that the contact forces here
are those of a stored frame's positions and velocities.  (The integrator's own dashpot force uses
the predicted velocity of its corrector, which differs from ``w`` by :math:`O(dt^2)`.)

Contacts are summed in the order of the pair list, which is canonical (sorted by
``(i, j)`` within the classes of :mod:`.forces`), so the result does not depend on when the
list was built: a resumed run records the same bits.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .geometry import _min_image

#: Layout of the array returned by :func:`pressure_sums`.
STRESS_KXX, STRESS_KXY, STRESS_KYY = 0, 1, 2
STRESS_CXX, STRESS_CXY, STRESS_CYY = 3, 4, 5
STRESS_POWER, STRESS_CONTACTS = 6, 7
STRESS_SIZE = 8


@njit(cache=True, inline="always")
def _pair_geometry(x, y, pair_i, pair_j, p, L, half, s, U):
    """Disks ``i, j`` of pair ``p``, their separation, x-velocity shift and squared distance.

    Separation :math:`r_i - r_j` (``d``) and the x-velocity difference of the image (:math:`U/2`)
    are those of :func:`~shearband.dem.kernels.geometry._min_image` (no velocity difference passed
    in).
    """
    i = pair_i[p]
    j = pair_j[p]
    dx, dy, sh = _min_image(x[i] - x[j], y[i] - y[j], 0.0, L, half, s, U)
    return i, j, dx, dy, sh, dx * dx + dy * dy


@njit(cache=True, inline="always")
def _contact_terms(wxi, wyi, wxj, wyj, dx, dy, sh, r2, k_n, eta_n):
    """Force on ``i`` from ``j`` and the normal relative velocity: ``(f_x, f_y, v_n)``.

    ``(dx, dy)`` is the minimum-image branch vector :math:`r_i - r_j` with ``r2 < 1``, ``sh`` the
    velocity shift of ``j``'s image; the formula is that of :mod:`.forces`
    (``f = (k_n delta - eta_n v_n) n``).
    """
    dvx = wxi - wxj + sh
    dvy = wyi - wyj
    r = math.sqrt(r2)
    delta = 1.0 - r
    vn = (dvx * dx + dvy * dy) / r
    fn = (k_n * delta - eta_n * vn) / r
    return fn * dx, fn * dy, vn


@njit(cache=True)
def pressure_sums(state, mass, pairs, geometry):
    r"""Kinetic and contact sums of the pressure tensor and the dissipated power.

    The arguments are four tuples (fewer to unbox per call: the stress observables are
    evaluated during runs).

    Parameters
    ----------
    state : (x, y, vx, vy, fx, fy)
        Positions in ``[0, L)`` (``d``), the engine's half-step velocities (:math:`U/2`) and
        forces: the full-step velocity is ``v + hdt f inv_m``.  Pass :math:`fx = fy = 0` with
        full-step velocities.
    mass : (hdt, inv_m, m)
        Half the time step (:math:`2d/U`), :math:`1/m` and ``m``.
    pairs : (pair_i, pair_j, npairs)
        A pair list holding every contact (its first ``npairs`` entries are read).
    geometry : (L, s, U, k_n, eta_n)
        Box side, Lees-Edwards offset (``d``), shear velocity (:math:`U/2`), spring and dashpot.

    Returns
    -------
    ndarray (8,)
        :math:`\sum m V_x V_x, \sum m V_x V_y, \sum m V_y V_y` (not divided by the area),
        :math:`\sum r_x f_x, \sum r_x f_y, \sum r_y f_y` over contacts, the dissipated power
        :math:`\sum \eta_n v_n^2` and the number of contacts (index constants ``STRESS_*``).
    """
    x, y, vx, vy, fx, fy = state
    hdt, inv_m, mass_ = mass
    pair_i, pair_j, npairs = pairs
    L, s, U, kn, en = geometry
    n = x.size
    eps = U / L
    half = 0.5 * L
    out = np.zeros(STRESS_SIZE)
    kxx = 0.0
    kxy = 0.0
    kyy = 0.0
    for i in range(n):
        wx = vx[i] + hdt * (fx[i] * inv_m)
        wy = vy[i] + hdt * (fy[i] * inv_m)
        dvx = wx - eps * (y[i] - half)
        kxx += dvx * dvx
        kxy += dvx * wy
        kyy += wy * wy
    out[STRESS_KXX] = mass_ * kxx
    out[STRESS_KXY] = mass_ * kxy
    out[STRESS_KYY] = mass_ * kyy
    cxx = 0.0
    cxy = 0.0
    cyy = 0.0
    power = 0.0
    count = 0
    for p in range(npairs):
        i, j, dx, dy, sh, r2 = _pair_geometry(x, y, pair_i, pair_j, p, L, half, s, U)
        if r2 < 1.0:
            wxi = vx[i] + hdt * (fx[i] * inv_m)
            wyi = vy[i] + hdt * (fy[i] * inv_m)
            wxj = vx[j] + hdt * (fx[j] * inv_m)
            wyj = vy[j] + hdt * (fy[j] * inv_m)
            cfx, cfy, vn = _contact_terms(wxi, wyi, wxj, wyj, dx, dy, sh, r2, kn, en)
            cxx += dx * cfx
            cxy += dx * cfy
            cyy += dy * cfy
            power += en * vn * vn
            count += 1
    out[STRESS_CXX] = cxx
    out[STRESS_CXY] = cxy
    out[STRESS_CYY] = cyy
    out[STRESS_POWER] = power
    out[STRESS_CONTACTS] = count
    return out


@njit(cache=True)
def contact_list(x, y, vx, vy, pair_i, pair_j, npairs, L, s, U, kn, en):
    """Every contact of a pair list with its branch vector, force and dissipated power.

    Parameters
    ----------
    x, y, vx, vy : ndarray (N,)
        Positions in ``[0, L)`` (``d``) and full-step velocities (:math:`U/2`).
    pair_i, pair_j : ndarray of int32
        A pair list holding every contact.
    npairs : int
        Its entries in use.
    L, s, U : float
        Box side, Lees-Edwards offset (``d``) and shear velocity (:math:`U/2`).
    kn, en : float
        Spring :math:`k_n` and dashpot :math:`\\eta_n` of the contact law.

    Returns
    -------
    i, j : ndarray of int64
        The disks of each contact (rows of the input arrays), in the order of the list.
    geom : ndarray (K, 5)
        ``r_x, r_y`` (the branch vector :math:`r_i - r_j`, ``d``), ``f_x, f_y`` (force on ``i``
        from ``j``, :math:`m (U/2)^2/d`) and the dissipated power :math:`\\eta_n v_n^2`.
    """
    half = 0.5 * L
    count = 0
    for p in range(npairs):
        if _pair_geometry(x, y, pair_i, pair_j, p, L, half, s, U)[5] < 1.0:
            count += 1
    ci = np.empty(count, dtype=np.int64)
    cj = np.empty(count, dtype=np.int64)
    geom = np.empty((count, 5))
    k = 0
    for p in range(npairs):
        i, j, dx, dy, sh, r2 = _pair_geometry(x, y, pair_i, pair_j, p, L, half, s, U)
        if r2 < 1.0:
            cfx, cfy, vn = _contact_terms(vx[i], vy[i], vx[j], vy[j], dx, dy, sh, r2, kn, en)
            ci[k] = i
            cj[k] = j
            geom[k, 0] = dx
            geom[k, 1] = dy
            geom[k, 2] = cfx
            geom[k, 3] = cfy
            geom[k, 4] = en * vn * vn
            k += 1
    return ci, cj, geom
