"""Compiled DEM kernels: Lees-Edwards geometry, neighbour list, forces, velocity Verlet.

Everything here is numba-compiled (``cache=True``) and works on structure-of-arrays float64
state (``x, y, vx, vy, ax, ay``) in the paper's units (length ``d``, time ``2d/U``, velocity
``U/2``; the disk diameter is 1).  :func:`advance` runs many time steps inside one compiled
call; Python only regains control for snapshots, checkpoints and progress.

Geometry (shared convention of the package)
-------------------------------------------
The box is ``[0, L) x [0, L)``, periodic in ``x``, Lees-Edwards in ``y``: the image above the
box is shifted by the offset ``s(t) = (U_le t) mod L`` and moves at ``+U_le`` (``U_le = 2``, the
shear velocity ``U`` in units of ``U/2``).  A disk leaving through the top gets
``y -= L, x -= s, vx -= U_le``; through the bottom ``y += L, x += s, vx += U_le``.  The
minimum-image separation of a pair uses the same rule (:func:`_min_image`).

Neighbour-list rebuild rule (proof that no contact is missed)
-------------------------------------------------------------
At a build at time ``t_b`` every pair whose minimum-image separation is below
``r_c = 1 + skin`` is listed.  For each disk define its *non-affine displacement* since the
build, ``A_i = r_i(t) - r_i(t_b) - (eps (y_i(t_b) - L/2) (t - t_b), 0)``, with ``r_i(t)`` the
continuous (unfolded) trajectory and ``eps = U_le / L``.  For any fixed image of a pair, whose
image vector is ``(k_y s(t) + k_x L, k_y L)``, the separation obeys exactly::

    sep(t) = M(gamma) sep(t_b) + A_i - A_j,   M = [[1, gamma], [0, 1]],  gamma = eps (t - t_b)

because the image offset grows at ``ds/dt = U_le = eps L``, exactly the affine flow between
heights differing by ``L``: the offset change of cross-boundary pairs (``2 dt`` per step) is
the ``gamma sep_y`` term.  ``|M v| >= sigma(gamma) |v|`` with the smallest singular value
``sigma = sqrt(1 + gamma^2/4) - gamma/2``.  An unlisted pair has ``|sep(t_b)| >= r_c`` for
every image, hence ``|sep(t)| >= sigma r_c - 2 max_i |A_i|``.  The list therefore contains every
contact (``|sep| < 1``) as long as ``2 max|A| < sigma(gamma) r_c - 1``; the kernel checks this
after every drift (fused into the position update) and rebuilds otherwise.  ``A_i`` is
computed from the wrapped positions by undoing a boundary crossing (``|y - y_b| > L/2``) with
the current offset and folding ``A_x`` into ``[-L/2, L/2]``; a disk cannot move ``L/2``
between builds because the rule fires long before.  A non-finite ``A`` forces a rebuild, and
the build reports non-finite or out-of-box positions as a blow-up.

Canonical arithmetic (bit reproducibility)
------------------------------------------
Each disk's neighbours are sorted by index and only contacting pairs contribute, so the force
on a disk is a sum over its contacts in increasing partner index, independent of when the
list was built.  Particles are reordered (cell order) only at steps ``n`` with
``n % reorder_every == 0``.  Hence a run split into arbitrary chunks, or resumed from a
checkpoint (``x, v, a`` and the particle order at a step boundary), is bit-identical to an
uninterrupted one, whatever the number of threads.

Integrator
----------
Velocity Verlet; the dashpot needs the velocity at the new time, which is predicted as
``w = v(t) + dt a(t)`` (equivalently ``v(t + dt/2) + dt/2 a(t)``).  This keeps the
restitution error at ``dt = t_c/100`` below 1e-4 (``shearband bench dem --accuracy``).
"""

from __future__ import annotations

import math
import types

import numpy as np
from numba import njit, prange

#: Kernel status codes returned by :func:`advance` and :func:`build_neighbour_list`.
STATUS_OK = 0
STATUS_LIST_FULL = 1
STATUS_NONFINITE = 2
STATUS_OVERLAP = 3

# indices into the int64 ``meta`` array kept between kernel calls
META_BUILD_STEP = 0  # step of the last neighbour-list build (-1: no valid list)
META_LAST_REORDER = 1  # step at which the last reorder happened (-1: none)
META_N_BUILDS = 2  # number of list builds (diagnostics)
META_FAIL_STEP = 3  # step at which a blow-up was detected
META_NPAIRS = 4  # number of listed pairs
META_SIZE = 5


@njit(cache=True)
def lees_edwards_offset(step: int, dt: float, shear_velocity: float, box_length: float) -> float:
    """Offset ``s = (U_le * step * dt) mod L`` of the upper image at a given step (units ``d``)."""
    v = shear_velocity * (step * dt)
    r = v - box_length * math.floor(v / box_length)
    if r >= box_length:
        r -= box_length
    elif r < 0.0:
        r += box_length
    return r


@njit(cache=True, inline="always")
def _min_image(dx, dy, dvx, L, half, s, U):
    """Lees-Edwards minimum image of a separation ``(dx, dy)`` and x-velocity difference.

    Sign-symmetric: the result for ``(-dx, -dy, -dvx)`` is exactly the negated result, so the
    two sides of a pair see exactly opposite forces.
    """
    if dy > half:
        dy -= L
        dx -= s
        dvx -= U
    elif dy < -half:
        dy += L
        dx += s
        dvx += U
    if dx > half:
        dx -= L
        if dx > half:
            dx -= L
    elif dx < -half:
        dx += L
        if dx < -half:
            dx += L
    return dx, dy, dvx


@njit(cache=True)
def cell_grid_size(box_length: float, cutoff: float) -> int:
    """Number of cells per side with cell side ``>= cutoff``."""
    return int(math.floor(box_length / cutoff))


@njit(cache=True)
def build_pair_list(x, y, L, s, rc, pair_i, pair_j, cell_count, cell_members):
    """Build the half Verlet list: all pairs ``i < j`` closer than ``rc``, sorted by ``(i, j)``.

    Parameters
    ----------
    x, y : ndarray
        Positions in ``[0, L)`` (units ``d``).
    L, s : float
        Box side and current Lees-Edwards offset (units ``d``).
    rc : float
        List cutoff ``1 + skin`` (units ``d``); the cell side is ``>= rc``.
    pair_i, pair_j : ndarray of int32
        Output pair arrays (capacity ``len(pair_i)``).
    cell_count, cell_members : ndarray of int32
        Work arrays of sizes ``nc * nc + 1`` and ``N``.

    Returns
    -------
    status : int
        ``STATUS_OK``, ``STATUS_LIST_FULL`` (capacity exceeded) or ``STATUS_NONFINITE``.
    total : int
        Number of pairs (the required capacity if full).
    """
    n = x.size
    half = 0.5 * L
    nc = cell_grid_size(L, rc)
    inv_h = nc / L
    ncell = nc * nc
    for c in range(ncell + 1):
        cell_count[c] = 0
    for i in range(n):
        xi = x[i]
        yi = y[i]
        if not (xi >= 0.0 and xi < L and yi >= 0.0 and yi < L):
            return STATUS_NONFINITE, 0
        cx = min(int(xi * inv_h), nc - 1)
        cy = min(int(yi * inv_h), nc - 1)
        cell_count[cy * nc + cx + 1] += 1
    for c in range(ncell):
        cell_count[c + 1] += cell_count[c]
    # counting sort (cell_count[c] is the insertion pointer, restored afterwards)
    for i in range(n):
        cx = min(int(x[i] * inv_h), nc - 1)
        cy = min(int(y[i] * inv_h), nc - 1)
        c = cy * nc + cx
        cell_members[cell_count[c]] = i
        cell_count[c] += 1
    for c in range(ncell, 0, -1):
        cell_count[c] = cell_count[c - 1]
    cell_count[0] = 0

    rc2 = rc * rc
    cap = pair_i.size
    total = 0
    for i in range(n):
        xi = x[i]
        yi = y[i]
        cy = min(int(yi * inv_h), nc - 1)
        first = total
        for dyc in range(-1, 2):
            row = cy + dyc
            shift = 0.0
            if row == nc:  # upper image of the bottom row, shifted by +s
                row = 0
                shift = s
            elif row < 0:  # lower image of the top row, shifted by -s
                row = nc - 1
                shift = -s
            c0 = int(math.floor((xi - shift - rc) * inv_h))
            c1 = int(math.floor((xi - shift + rc) * inv_h))
            c0m = c0  # fold into [0, nc) without an integer division
            while c0m < 0:
                c0m += nc
            while c0m >= nc:
                c0m -= nc
            c1m = c0m + (c1 - c0)
            base = row * nc
            for part in range(2):
                if part == 0:
                    lo = cell_count[base + c0m]
                    hi = cell_count[base + min(c1m, nc - 1) + 1]
                else:
                    if c1m < nc:
                        break
                    lo = cell_count[base]
                    hi = cell_count[base + c1m - nc + 1]
                for m in range(lo, hi):
                    j = cell_members[m]
                    if j <= i:
                        continue
                    dx, dy, _ = _min_image(xi - x[j], yi - y[j], 0.0, L, half, s, 0.0)
                    if dx * dx + dy * dy < rc2:
                        if total < cap:
                            p = total  # insertion sort into this particle's block
                            while p > first and pair_j[p - 1] > j:
                                pair_j[p] = pair_j[p - 1]
                                p -= 1
                            pair_j[p] = j
                            pair_i[total] = i
                        total += 1
    if total > cap:
        return STATUS_LIST_FULL, total
    return STATUS_OK, total


@njit(cache=True)
def build_with_growth(x, y, L, s, rc, pair_i, pair_j, cell_count, cell_members):
    """:func:`build_pair_list`, reallocating the pair arrays when they are too small.

    Returns
    -------
    status : int
        ``STATUS_OK`` or ``STATUS_NONFINITE``.
    npairs : int
        Number of listed pairs.
    pair_i, pair_j : ndarray of int32
        The (possibly new, larger) pair arrays.
    """
    while True:
        status, total = build_pair_list(x, y, L, s, rc, pair_i, pair_j, cell_count, cell_members)
        if status != STATUS_LIST_FULL:
            return status, total, pair_i, pair_j
        size = total + total // 4 + 64
        pair_i = np.empty(size, dtype=np.int32)
        pair_j = np.empty(size, dtype=np.int32)


@njit(cache=True)
def reorder_by_cell(x, y, vx, vy, fx, fy, ids, L, rc):
    """Permute all particle arrays in place into cell order (row-major cells, stable).

    Improves memory locality of the neighbour gathers; changes nothing physical.
    """
    n = x.size
    nc = cell_grid_size(L, rc)
    inv_h = nc / L
    count = np.zeros(nc * nc + 1, dtype=np.int64)
    key = np.empty(n, dtype=np.int64)
    for i in range(n):
        cx = min(max(int(x[i] * inv_h), 0), nc - 1)
        cy = min(max(int(y[i] * inv_h), 0), nc - 1)
        key[i] = cy * nc + cx
        count[key[i] + 1] += 1
    for c in range(nc * nc):
        count[c + 1] += count[c]
    perm = np.empty(n, dtype=np.int64)
    for i in range(n):
        perm[count[key[i]]] = i
        count[key[i]] += 1
    tmp = np.empty(n)
    for arr in (x, y, vx, vy, fx, fy):
        for i in range(n):
            tmp[i] = arr[perm[i]]
        arr[:] = tmp
    itmp = np.empty(n, dtype=ids.dtype)
    for i in range(n):
        itmp[i] = ids[perm[i]]
    ids[:] = itmp


@njit(cache=True)
def rebuild_threshold(gamma: float, rc: float) -> float:
    """Largest allowed ``|A_i|^2``: the list holds every contact while all ``|A_i|^2`` are below.

    From the rule ``2 max|A| < sigma(gamma) r_c - 1`` (module docstring); negative when a
    rebuild is due whatever the displacements.
    """
    sigma = math.sqrt(1.0 + 0.25 * gamma * gamma) - 0.5 * gamma
    margin = sigma * rc - 1.0
    if margin <= 0.0:
        return -1.0
    return 0.25 * margin * margin


@njit(cache=True)
def pair_forces(x, y, wx, wy, fx, fy, pair_i, pair_j, npairs, L, s, U, k_n, eta_n):
    """Add the spring-dashpot contact forces of the listed pairs to ``fx, fy``.

    ``f_n = k_n delta - eta_n delta_dot`` along the centre line (``delta = 1 - r``, paper
    Sec. III A), using the velocities ``wx, wy``.  Pairs are visited in ``(i, j)`` order, so
    each disk's force is summed over its contacts in increasing partner index.

    Returns
    -------
    float
        The largest overlap ``delta`` (units ``d``).
    """
    half = 0.5 * L
    omax = 0.0
    for p in range(npairs):
        i = pair_i[p]
        j = pair_j[p]
        dx, dy, dvx = _min_image(x[i] - x[j], y[i] - y[j], wx[i] - wx[j], L, half, s, U)
        r2 = dx * dx + dy * dy
        if r2 < 1.0:
            r = math.sqrt(r2)
            delta = 1.0 - r
            vn = (dvx * dx + (wy[i] - wy[j]) * dy) / r
            fn = (k_n * delta - eta_n * vn) / r
            cx = fn * dx
            cy = fn * dy
            fx[i] += cx
            fy[i] += cy
            fx[j] -= cx
            fy[j] -= cy
            if delta > omax:
                omax = delta
    return omax


def _advance_impl(
    x,
    y,
    vx,
    vy,
    fx,
    fy,
    wx,
    wy,
    xb,
    yb,
    ids,
    pair_i,
    pair_j,
    cell_count,
    cell_members,
    meta,
    step0,
    nsteps,
    dt,
    L,
    U,
    k_n,
    eta_n,
    mass,
    rc,
    overlap_bound,
    reorder_every,
):
    """Advance the state by ``nsteps`` velocity-Verlet steps starting at step ``step0``.

    State convention at a step boundary ``n``: ``x, y`` positions, ``vx, vy`` the half-step
    velocities ``v(t_n - dt/2)``, ``fx, fy`` the contact forces at ``t_n``; the velocity at
    ``t_n`` is *defined* as ``v = vx + (dt/2) fx / m`` (this is what snapshots store).  Arrays
    are modified in place.  ``wx, wy`` (predicted velocities), ``xb, yb`` (positions at the
    last build), the pair list and ``meta`` (``META_*``; set ``meta[META_BUILD_STEP] = -1`` to
    force a build) persist between calls.

    Returns
    -------
    status : int
        ``STATUS_OK``, or ``STATUS_NONFINITE`` / ``STATUS_OVERLAP`` (blow-up at
        ``meta[META_FAIL_STEP]``; the state is then invalid).
    step : int
        The step reached.
    max_overlap : float
        Largest overlap at the last force evaluation (units ``d``).
    npairs : int
        Number of listed pairs.
    pair_i, pair_j : ndarray of int32
        The pair arrays (new, larger ones if the list outgrew the old ones).
    """
    n = x.size
    half = 0.5 * L
    hdt = 0.5 * dt
    inv_m = 1.0 / mass
    inv_L = 1.0 / L
    y_top = np.nextafter(L, 0.0)
    eps = U / L
    step = step0
    omax = 0.0
    npairs = meta[META_NPAIRS]
    for _it in range(nsteps):
        # -- step-count-determined reordering (canonical, hence reproducible)
        if reorder_every > 0 and step % reorder_every == 0 and meta[META_LAST_REORDER] != step:
            reorder_by_cell(x, y, vx, vy, fx, fy, ids, L, rc)
            meta[META_LAST_REORDER] = step
            meta[META_BUILD_STEP] = -1
        if meta[META_BUILD_STEP] < 0:
            s_now = lees_edwards_offset(step, dt, U, L)
            status, npairs, pair_i, pair_j = build_with_growth(
                x, y, L, s_now, rc, pair_i, pair_j, cell_count, cell_members
            )
            if status != STATUS_OK:
                meta[META_FAIL_STEP] = step
                return status, step, omax, npairs, pair_i, pair_j
            for i in range(n):
                xb[i] = x[i]
                yb[i] = y[i]
            meta[META_BUILD_STEP] = step
            meta[META_NPAIRS] = npairs
            meta[META_N_BUILDS] += 1

        # -- kick (completing step n) + kick + drift + boundary crossing + list check, fused
        s_new = lees_edwards_offset(step + 1, dt, U, L)
        gamma = eps * ((step + 1 - meta[META_BUILD_STEP]) * dt)
        thr2 = rebuild_threshold(gamma, rc)
        violations = 0
        for i in prange(n):
            axi = fx[i] * inv_m
            ayi = fy[i] * inv_m
            vxh = (vx[i] + hdt * axi) + hdt * axi
            vyh = (vy[i] + hdt * ayi) + hdt * ayi
            xi = x[i] + dt * vxh
            yi = y[i] + dt * vyh
            cross = np.floor(yi * inv_L)  # +1 left through the top, -1 through the bottom
            yi -= cross * L
            xi -= cross * s_new
            vxh -= cross * U
            yi = min(max(yi, 0.0), y_top)
            xi -= L * np.floor(xi * inv_L)
            xi = min(max(xi, 0.0), y_top)
            x[i] = xi
            y[i] = yi
            vx[i] = vxh
            vy[i] = vyh
            wx[i] = vxh + hdt * axi
            wy[i] = vyh + hdt * ayi
            fx[i] = 0.0
            fy[i] = 0.0
            # non-affine displacement since the last build (unfold a boundary crossing)
            ybi = yb[i]
            ddy = yi - ybi
            back = np.floor(ddy * inv_L + 0.5)  # -1: crossed the top, +1: the bottom
            ddy -= back * L
            ddx = xi - xb[i] - back * s_new - gamma * (ybi - half)
            ddx -= L * np.floor(ddx * inv_L + 0.5)
            a2 = ddx * ddx + ddy * ddy
            if not (a2 < thr2):
                violations += 1
        step += 1

        if violations > 0:
            status, npairs, pair_i, pair_j = build_with_growth(
                x, y, L, s_new, rc, pair_i, pair_j, cell_count, cell_members
            )
            if status != STATUS_OK:
                meta[META_BUILD_STEP] = -1
                meta[META_FAIL_STEP] = step
                return status, step, omax, npairs, pair_i, pair_j
            for i in range(n):
                xb[i] = x[i]
                yb[i] = y[i]
            meta[META_BUILD_STEP] = step
            meta[META_NPAIRS] = npairs
            meta[META_N_BUILDS] += 1

        # -- contact forces at the new positions (serial pair loop, canonical order)
        omax = pair_forces(x, y, wx, wy, fx, fy, pair_i, pair_j, npairs, L, s_new, U, k_n, eta_n)
        if not (omax <= overlap_bound):
            meta[META_FAIL_STEP] = step
            return STATUS_OVERLAP, step, omax, npairs, pair_i, pair_j
    return STATUS_OK, step, omax, npairs, pair_i, pair_j


def _clone(func, suffix: str):
    """Copy of ``func`` under another qualified name (so both jit variants get own caches)."""
    f = types.FunctionType(
        func.__code__, func.__globals__, func.__name__ + suffix, func.__defaults__
    )
    f.__qualname__ = func.__qualname__ + suffix
    f.__module__ = func.__module__
    f.__doc__ = func.__doc__
    return f


#: Multi-threaded variant (prange over particles; thread count via ``numba.set_num_threads``).
advance_parallel = njit(cache=True, parallel=True)(_clone(_advance_impl, "_parallel"))
#: Single-threaded variant (no parallel-region overhead).
advance_serial = njit(cache=True)(_clone(_advance_impl, "_serial"))


@njit(cache=True)
def contact_statistics(x, y, pair_i, pair_j, npairs, L, s):
    """Number of contacts (pairs with overlap > 0) and the largest overlap (units ``d``)."""
    half = 0.5 * L
    count = 0
    omax = 0.0
    for p in range(npairs):
        i = pair_i[p]
        j = pair_j[p]
        dx, dy, _ = _min_image(x[i] - x[j], y[i] - y[j], 0.0, L, half, s, 0.0)
        r2 = dx * dx + dy * dy
        if r2 < 1.0:
            count += 1
            omax = max(omax, 1.0 - math.sqrt(r2))
    return count, omax


@njit(cache=True)
def brute_force_accelerations(x, y, vx, vy, L, s, U, k_n, eta_n, mass):
    """All-pairs reference for the contact accelerations (O(N^2); tests only).

    Sums each disk's contacts in increasing partner index, like the listed kernel.
    """
    n = x.size
    half = 0.5 * L
    ax = np.zeros(n)
    ay = np.zeros(n)
    for i in range(n):
        fx = 0.0
        fy = 0.0
        for j in range(n):
            if j == i:
                continue
            dx, dy, dvx = _min_image(x[i] - x[j], y[i] - y[j], vx[i] - vx[j], L, half, s, U)
            r2 = dx * dx + dy * dy
            if r2 < 1.0:
                r = math.sqrt(r2)
                delta = 1.0 - r
                vn = (dvx * dx + (vy[i] - vy[j]) * dy) / r
                fn = (k_n * delta - eta_n * vn) / r
                fx += fn * dx
                fy += fn * dy
        ax[i] = fx / mass
        ay[i] = fy / mass
    return ax, ay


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
