"""The per-disk parts of a velocity-Verlet step, shared by the serial and the two-thread kernel.

Each helper works on one index block of disks (``[0, S)`` or ``[S, N)`` for the list's split
``S``, the blocks of the pair classes of :mod:`.forces`) or one index range, with exactly the
arithmetic of the serial step, so that :func:`.integrator.advance_serial` and
:func:`.team.advance_team` run the same operations in the same order on every disk (the same
bits).  All are inlined into the kernels.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .edges import edge_disks, edge_list_valid
from .forces import TC_STRIDE, _touch_at
from .sync import unmanaged


@njit(cache=True, inline="always")
def _unmanaged_arrays(particles, lists):
    """The arrays of ``particles`` and ``lists`` as views without reference counting.

    Two tuples in the order of :class:`.integrator.ParticleArrays` and
    :class:`.integrator.ListArrays` (:func:`.sync.unmanaged`): the step loops' tuples,
    slices and buffer swaps then cost no atomic counter updates, each of which, on an array
    both threads of the team kernel use, moves a cache line between the cores.  The caller
    keeps the originals (and hands those, never a view, back to Python).
    """
    x, y, vx, vy, fx, fy, gx, gy, ids = particles
    pair_i, pair_j, cell_count, cell_members, meta, fmeta = lists
    return (
        (
            unmanaged(x), unmanaged(y), unmanaged(vx), unmanaged(vy), unmanaged(fx),
            unmanaged(fy), unmanaged(gx), unmanaged(gy), unmanaged(ids),
        ),
        (
            unmanaged(pair_i), unmanaged(pair_j), unmanaged(cell_count),
            unmanaged(cell_members), unmanaged(meta), unmanaged(fmeta),
        ),
    )  # fmt: skip


@njit(cache=True, inline="always")
def _list_forced_block(b, split, fx, fy, flag, tl, tc):
    """Rebuild block ``b``'s sparse list of disks with a non-zero force (ascending).

    Block 0 is ``[0, split)``, block 1 ``[split, N)``; the list is ``tl[b N:]``.
    """
    n = fx.size
    lo = 0 if b == 0 else split
    hi = split if b == 0 else n
    base = b * n
    count = 0
    for i in range(lo, hi):
        flag[i] = 0
        if fx[i] != 0.0 or fy[i] != 0.0:
            count = _touch_at(i, flag, tl, base, count)
    tc[b * TC_STRIDE] = count


@njit(cache=True, inline="always")
def _kick_block(b, forced, fx, fy, vx, vy, hdt, inv_m, check):
    r"""The two half kicks of block ``b``'s disks with a force: ``v += dt/2 a + dt/2 a``.

    ``forced = (tl, tc, stride)``: the sparse lists of disks with a force (block ``b``'s at
    ``tl[b stride:]``); ``check = (y, eps,
    half, lim2)``.  Returns the number of kicked disks whose peculiar speed
    :math:`\lvert v - (\epsilon (y - L/2), 0)\rvert` exceeds ``sqrt(lim2)`` (or is not
    finite): the speed-cap test of the rebuild rule (:mod:`.neighbours`), which only a kick
    can break.
    """
    tl, tc, stride = forced
    y, eps, half, lim2 = check
    base = b * stride
    over = 0
    for q in range(tc[b * TC_STRIDE]):
        i = tl[base + q]
        axi = fx[i] * inv_m
        ayi = fy[i] * inv_m
        vxi = (vx[i] + hdt * axi) + hdt * axi
        vyi = (vy[i] + hdt * ayi) + hdt * ayi
        vx[i] = vxi
        vy[i] = vyi
        vp = vxi - eps * (y[i] - half)
        if not (vp * vp + vyi * vyi <= lim2):
            over += 1
    return over


@njit(cache=True, inline="always")
def _take_corrected_block(b, forced, fx, fy, hx, hy):
    """Block ``b``'s corrected forces ``hx, hy`` into ``fx, fy`` (the touched disks), cleared."""
    tl, tc, stride = forced
    base = b * stride
    for q in range(tc[b * TC_STRIDE]):
        i = tl[base + q]
        fx[i] = hx[i]
        fy[i] = hy[i]
        hx[i] = 0.0
        hy[i] = 0.0


@njit(cache=True, inline="always")
def _clear_block(b, forced, fx, fy, flag):
    """Clear block ``b``'s entries of a force buffer and its flags (sparsely)."""
    tl, tc, stride = forced
    base = b * stride
    for q in range(tc[b * TC_STRIDE]):
        i = tl[base + q]
        fx[i] = 0.0
        fy[i] = 0.0
        flag[i] = 0


@njit(cache=True, inline="always")
def _fold(xi, yi, u, geo):
    """The Lees-Edwards boundary map of a drifted disk outside the box.

    ``u = yi / L`` (as the drift computed it), ``geo = (L, inv_L, s_new, y_top)``.  Returns
    the folded ``(x, y)`` and ``cross`` (+1 left through the top, -1 through the bottom, 0
    through a side only); the caller shifts ``vx`` by ``-cross U``.
    """
    L, inv_L, s_new, y_top = geo
    cross = np.floor(u)
    yi -= cross * L
    xi -= cross * s_new
    yi = min(max(yi, 0.0), y_top)
    xi -= L * np.floor(xi * inv_L)
    xi = min(max(xi, 0.0), y_top)
    return xi, yi, cross


@njit(cache=True, inline="always")
def _fold_disk(state, i, geo, U):
    """Apply the boundary map (:func:`_fold`) to disk ``i`` if it is outside the box."""
    x, y, vx, _ = state
    xi = x[i]
    yi = y[i]
    u = yi * geo[1]
    w = xi * geo[1]
    if u >= 0.0 and u < 1.0 and w >= 0.0 and w < 1.0:
        return
    xi, yi, cross = _fold(xi, yi, u, geo)
    x[i] = xi
    y[i] = yi
    vx[i] -= cross * U


@njit(cache=True, inline="always")
def _drift_range(state, lo, hi, dt, inv_L):
    """Drift disks ``lo .. hi-1`` by ``dt v``; returns the number that left ``[0, L)^2``.

    ``state = (x, y, vx, vy)``.  The loop runs over slices, so its index is known to be >= 0
    and the loop vectorises (over an index range numba's negative-index test would stop it).
    No speed test here: a free flight does not change the quantity the rebuild rule caps
    (:func:`_kick_block` tests the kicked disks).
    """
    x, y, vx, vy = state
    xs = x[lo:hi]
    ys = y[lo:hi]
    vxs = vx[lo:hi]
    vys = vy[lo:hi]
    outside = 0
    for k in range(hi - lo):
        xi = xs[k] + dt * vxs[k]
        yi = ys[k] + dt * vys[k]
        u = yi * inv_L
        w = xi * inv_L
        if not (u >= 0.0 and u < 1.0 and w >= 0.0 and w < 1.0):
            outside += 1
        xs[k] = xi
        ys[k] = yi
    return outside


@njit(cache=True, inline="always")
def _advect_range(state, lo, hi, dt):
    """Drift disks ``lo .. hi-1`` by ``dt v`` without a box test (:mod:`.edges`).

    ``state = (x, y, vx, vy)``; over slices, so the loop vectorises.
    """
    x, y, vx, vy = state
    xs = x[lo:hi]
    ys = y[lo:hi]
    vxs = vx[lo:hi]
    vys = vy[lo:hi]
    for k in range(hi - lo):
        xs[k] = xs[k] + dt * vxs[k]
        ys[k] = ys[k] + dt * vys[k]


@njit(cache=True, inline="always")
def _fold_edges(state, edge, e0, e1, geo, U):
    """Apply the boundary maps (:func:`_fold`) to the disks ``edge[e0:e1]`` outside the box."""
    for q in range(e1 - e0):
        _fold_disk(state, edge[e0 + q], geo, U)


@njit(cache=True, inline="always")
def _drift_with_maps(state, lo, hi, dt, geo, U, over_cap, edge, edges, bounds):
    """The drift of disks ``lo .. hi-1`` and the boundary maps of those that left the box.

    The edge list's disks are tested (:mod:`.edges`; refreshed first when stale or when its
    rule would fail after this drift), or every disk after a speed-cap breach
    (``over_cap > 0``).  ``edges = (end, stale, step, bound)`` is the edge list's state (its
    entries are ``edge[lo:end]``), ``bounds = (B, B_next, step, eps, band)`` the bound now and
    after this drift, the current step, the shear rate and the band.  Returns the new
    ``edges``.
    """
    end, stale, e_step, e_bound = edges
    bound, bound_next, step, eps, band = bounds
    if over_cap > 0:
        if _drift_range(state, lo, hi, dt, geo[1]) > 0:
            _fold_range(state, lo, hi, geo, U)
        return end, True, e_step, e_bound
    elapsed = (step + 1 - e_step) * dt
    if stale or not edge_list_valid(bound_next, e_bound, elapsed, 0.5 * U + eps * bound_next, band):
        end = edge_disks(state[0], state[1], lo, hi, geo[0], band, edge)
        e_step = step
        e_bound = bound
    _advect_range(state, lo, hi, dt)
    _fold_edges(state, edge, lo, end, geo, U)
    return end, False, e_step, e_bound


@njit(cache=True)
def drift_back_and_forth(x, y, vx, vy, dt, m):
    """``m`` drifts of every disk by the kernels' drift loop, ``dt`` alternating in sign.

    For timing the drift alone (``shearband bench dem --profile``): the disks go back and
    forth, so they stay where they are (to rounding).  The loop is the kernels' dense one
    (:func:`_advect_range`); the boundary test of the few edge disks (:mod:`.edges`) is not
    in it.

    Parameters
    ----------
    x, y, vx, vy : ndarray
        Positions (``d``; changed in place) and velocities (``U/2``).
    dt : float
        Time step (``2d/U``).
    m : int
        Drifts.
    """
    state = (x, y, vx, vy)
    for _ in range(m):
        _advect_range(state, 0, x.size, dt)
        dt = -dt


@njit(cache=True, inline="always")
def _fold_range(state, lo, hi, geo, U):
    """Apply the boundary maps (:func:`_fold`) to the disks ``lo .. hi-1`` outside the box."""
    for i in range(lo, hi):
        _fold_disk(state, i, geo, U)
