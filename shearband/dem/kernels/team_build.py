"""The neighbour-list build of the two-thread kernel (:mod:`.team`): the serial list, exactly.

Each thread of the team calls :func:`team_build` at the same step.  Both sort the disks into
the cells (:func:`team_fill`: the serial counting sort's cell list, each thread sorting the
disks of its half of the cells); then each thread lists the partners of its own block of
disks (``[0, S)`` or ``[S, N)`` for the split ``S`` the team chose, :mod:`.forces`) with the
serial build's own search (:func:`.neighbours.range_pairs`) into its own buffer, counts them
per pair class and takes its speed maximum; after a second barrier both compute the same
class offsets (block 0's pairs of a class before block 1's: the serial stable partition) and
write their pairs into the shared list.  At ``S = N/2`` the list, the segment ends and the
speed cap are those of :func:`.neighbours.build_list`, entry for entry; at any ``S``, the
list is the serial one partitioned at ``S``.

If the list does not fit its arrays the build reports :data:`TEAM_GROW` to both threads
without writing anything; the team kernel then finishes the call on thread 0 alone, with the
serial build (which grows the arrays).
"""

from __future__ import annotations

import math

from numba import njit

from .geometry import cell_grid_size
from .meta import (
    FMETA_BOUND,
    FMETA_VCAP,
    META_BUILD_STEP,
    META_N_BUILDS,
    META_NPAIRS,
    META_SEG1,
    META_SEG2,
    META_SPLIT,
    STATUS_NONFINITE,
    STATUS_OK,
)
from .neighbours import range_pairs
from .sync import SYNC_STRIDE, barrier

#: Build status: the list outgrew its arrays (nothing written; finish on one thread).
TEAM_GROW: int = -2
#: Status of a call ended by the abort flag (the other thread raised).
TEAM_ABORTED: int = -1

# slots of the int64 exchange array (thread t's slot k at SYNC_STRIDE * (2 * k + t))
_X_FILL_OK = 0
_X_K0 = 1
_X_K1 = 2
_X_TOTAL = 3
_X_NEED = 4
_X_NAN = 6
# slots of the float64 exchange array
_F_VMAX2 = 0


@njit(cache=True, inline="always")
def _slot(k, t):
    """Index of thread ``t``'s slot ``k`` in an exchange array (one cache line pair each)."""
    return SYNC_STRIDE * (2 * k + t)


#: Length of the exchange arrays (eight slots of two threads).
EXCHANGE_SIZE: int = SYNC_STRIDE * 2 * 8


@njit(cache=True, nogil=True)
def team_fill(x, y, L, nc, cells, team, generation):
    """The serial cell list (:func:`.neighbours._fill_cells`) built by both threads.

    Thread ``t`` notes the cell of each disk of its block in ``key``; after a barrier each
    thread sorts every disk whose cell lies in its half of the cells (thread 0 cells
    ``[0, C/2)``, thread 1 the rest): it counts them per cell, turns the counts into the
    cells' first member slots (thread 1 after the disks of thread 0's cells, which it counts
    too), and places them, scanning the disks in ascending index.  So each thread writes
    only its own cells' entries of ``cell_count`` and ``cell_members`` (no count or slot
    array moves between the cores), and both end as the serial ones, entry for entry.

    Parameters
    ----------
    x, y : ndarray
        Positions (``d``).
    L : float
        Box side (``d``).
    nc : int
        Cells per side.
    cells : (cell_count, cell_members, count1, key)
        The shared cell list (int32, ``nc^2 + 1`` and N) and the team's scratch (int32,
        ``nc^2 + 1``: each thread's insertion points for its cells; N: the disks' cells).
    team : (tid, sync, xi, xf)
        As for :func:`team_build`.
    generation : int
        The last barrier number passed.

    Returns
    -------
    status : int
        ``STATUS_OK``, ``STATUS_NONFINITE`` (a position outside ``[0, L)`` or non-finite) or
        :data:`TEAM_ABORTED`.
    generation : int
        The last barrier number passed.
    """
    cell_count, cell_members, count1, key = cells
    tid, sync, xi, _ = team
    n = x.size
    split = n // 2
    inv_h = nc / L
    ncell = nc * nc
    i0 = 0 if tid == 0 else split
    i1 = split if tid == 0 else n
    ok = True
    for i in range(i0, i1):
        xi_ = x[i]
        yi_ = y[i]
        if not (xi_ >= 0.0 and xi_ < L and yi_ >= 0.0 and yi_ < L):
            ok = False
            break
        cx = min(int(xi_ * inv_h), nc - 1)
        cy = min(int(yi_ * inv_h), nc - 1)
        key[i] = cy * nc + cx
    xi[_slot(_X_FILL_OK, tid)] = 1 if ok else 0
    generation += 1
    if not barrier(sync, tid, 2, generation):
        return TEAM_ABORTED, generation
    if xi[_slot(_X_FILL_OK, 0)] == 0 or xi[_slot(_X_FILL_OK, 1)] == 0:
        return STATUS_NONFINITE, generation
    # -- this thread's cells [c0, c1): counts, first member slots, members
    half = ncell // 2
    c0 = 0 if tid == 0 else half
    c1 = half if tid == 0 else ncell
    for c in range(c0, c1):
        cell_count[c] = 0
    keys = key[:n]
    below = 0  # disks in the cells before c0 (thread 0's, for thread 1)
    for k in range(n):
        c = keys[k]
        if c < c0:
            below += 1
        elif c < c1:
            cell_count[c] += 1
    run = below
    for c in range(c0, c1):
        m = cell_count[c]
        cell_count[c] = run
        count1[c] = run
        run += m
    for k in range(n):
        c = keys[k]
        if c >= c0 and c < c1:
            cell_members[count1[c]] = k
            count1[c] += 1
    if tid == 1:
        cell_count[ncell] = n
    generation += 1
    if not barrier(sync, tid, 2, generation):
        return TEAM_ABORTED, generation
    return STATUS_OK, generation


@njit(cache=True, nogil=True)
def team_build(state, step, geometry, lists, team, buffers, generation, split):
    """Build the block-partitioned half list on a team of two threads (module docstring).

    Parameters
    ----------
    state : (x, y, vx, vy)
        Positions in ``[0, L)`` (``d``) and velocities (``U/2``), shared.
    step : int
        The current step.
    geometry : (L, s, U, rc)
        Box side, Lees-Edwards offset (``d``), shear velocity (``U/2``), list cutoff (``d``).
    lists : tuple
        ``(pair_i, pair_j, cell_count, cell_members, meta, fmeta)``, shared; thread 0 alone
        writes ``meta`` and ``fmeta``.
    team : (tid, sync, xi, xf)
        This thread's index, the sync array and the int64 / float64 exchange arrays.
    buffers : (bi, bj, count1, key)
        int32 arrays of shape ``(2, capacity)``: each thread's own pair buffer; the cell
        sort's scratch (:func:`team_fill`).
    generation : int
        The last barrier number passed.
    split : int
        The split of the pair classes (:mod:`.forces`; ``0 < split < N``): thread 0 lists
        the partners of the disks below it, thread 1 the others.

    Returns
    -------
    status : int
        ``STATUS_OK``, ``STATUS_NONFINITE``, :data:`TEAM_GROW` or :data:`TEAM_ABORTED`.
    generation : int
        The last barrier number passed.
    seg1, seg2, npairs : int
        The segment ends and the number of pairs.
    vcap : float
        The new speed cap (``U/2``).
    """
    x, y, vx, vy = state
    L, s, U, rc = geometry
    pair_i, pair_j, cell_count, cell_members, meta, fmeta = lists
    tid, sync, xi, xf = team
    bi, bj, count1, key = buffers
    n = x.size
    nc = cell_grid_size(L, rc)
    st, generation = team_fill(
        x, y, L, nc, (cell_count, cell_members, count1, key), team, generation
    )
    if st != STATUS_OK:
        return st, generation, 0, 0, 0, 0.0
    eps = U / L
    # -- this thread's block: partners, counts per class, speed maximum (the serial rule)
    out_i = bi[tid]
    out_j = bj[tid]
    i0 = 0 if tid == 0 else split
    i1 = split if tid == 0 else n
    tot, full = range_pairs(x, y, L, s, rc, i0, i1, out_i, out_j, cell_count, cell_members)
    k0 = 0
    k1 = 0
    if not full:
        for p in range(tot):
            if out_i[p] >= split:
                k1 += 1
            elif out_j[p] < split:
                k0 += 1
    a = 0.0
    seen = False
    for i in range(i0, i1):
        vxp = vx[i] - eps * (y[i] - 0.5 * L)
        v2 = vxp * vxp + vy[i] * vy[i]
        if v2 != v2:
            seen = True
        if not (v2 <= a):
            a = v2
    xi[_slot(_X_K0, tid)] = k0
    xi[_slot(_X_K1, tid)] = k1
    xi[_slot(_X_TOTAL, tid)] = tot
    xi[_slot(_X_NEED, tid)] = tot if full else 0
    xi[_slot(_X_NAN, tid)] = 1 if seen else 0
    xf[_slot(_F_VMAX2, tid)] = a
    generation += 1
    if not barrier(sync, tid, 2, generation):
        return TEAM_ABORTED, generation, 0, 0, 0, 0.0
    # -- both threads: the same offsets (class by class, block by block)
    total = xi[_slot(_X_TOTAL, 0)] + xi[_slot(_X_TOTAL, 1)]
    if xi[_slot(_X_NEED, 0)] > 0 or xi[_slot(_X_NEED, 1)] > 0 or total > pair_i.size:
        return TEAM_GROW, generation, 0, 0, 0, 0.0
    c0 = (xi[_slot(_X_K0, 0)], xi[_slot(_X_K0, 1)])
    c1 = (xi[_slot(_X_K1, 0)], xi[_slot(_X_K1, 1)])
    t0 = (xi[_slot(_X_TOTAL, 0)], xi[_slot(_X_TOTAL, 1)])
    seg1 = c0[0] + c0[1]
    seg2 = seg1 + c1[0] + c1[1]
    o0 = 0 if tid == 0 else c0[0]
    o1 = seg1 + (0 if tid == 0 else c1[0])
    o2 = seg2 + (0 if tid == 0 else t0[0] - c0[0] - c1[0])
    for p in range(tot):
        i = out_i[p]
        j = out_j[p]
        if j < split:
            pair_i[o0] = i
            pair_j[o0] = j
            o0 += 1
        elif i >= split:
            pair_i[o1] = i
            pair_j[o1] = j
            o1 += 1
        else:
            pair_i[o2] = i
            pair_j[o2] = j
            o2 += 1
    # -- the speed cap: the blocks' maxima combined in block order with the serial rule
    vmax2 = 0.0
    for t in range(2):
        if (t == 0 and split == 0) or (t == 1 and n == split):
            continue
        vm = xf[_slot(_F_VMAX2, t)]
        if xi[_slot(_X_NAN, t)] != 0 or not (vm <= vmax2):
            vmax2 = vm
    if not (vmax2 < 1e300):
        return STATUS_NONFINITE, generation, 0, 0, 0, 0.0
    vcap = 1.05 * math.sqrt(vmax2) + 0.005
    if tid == 0:
        meta[META_SEG1] = seg1
        meta[META_SEG2] = seg2
        meta[META_NPAIRS] = total
        meta[META_SPLIT] = split
        meta[META_BUILD_STEP] = step
        meta[META_N_BUILDS] += 1
        fmeta[FMETA_VCAP] = vcap
        fmeta[FMETA_BOUND] = 0.0
    return STATUS_OK, generation, seg1, seg2, total, vcap
