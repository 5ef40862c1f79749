"""Contact forces of the linear spring-dashpot law, in a canonical summation order.

``f_n = k_n delta - eta_n delta_dot`` along the centre line (``delta = 1 - r``, paper
Sec. III A), frictionless.

Canonical arithmetic (bit reproducibility)
------------------------------------------
The force on a disk is the sum of its contact forces in increasing partner index: an order
fixed by the indices alone, independent of when the list was built, of how it is split and of
the number of threads.  Hence a run split into arbitrary chunks, or resumed from a checkpoint
(positions, half-step velocities, forces and the particle order at a step boundary), is
bit-identical to an uninterrupted one.

The half list holds pairs ``i < j``, sorted by ``(i, j)``, and is partitioned at a *split*
index ``S`` (``meta[META_SPLIT]``) into (0) pairs with both disks below ``S``, (1) pairs with
both at or above ``S``, (2) pairs across (``i < S <= j``), each class in list order.  The
kernels run class 0, class 2, class 1: a disk below ``S`` then gets its partners below ``S``
(class 0) before those above (class 2), a disk at or above ``S`` its partners below ``S``
(class 2) before those above (class 1), each in increasing index; the order of a single pass
over the sorted list, whatever ``S`` is.  The serial kernel splits at ``N/2``; the two-thread
kernel (:mod:`.team`) moves ``S`` at its list builds to balance its threads' work: thread 0
owns the disks below ``S`` (classes 0 and 2), thread 1 the others (classes 2 and 1), and each
adds only to its own disks, so classes 0 and 1 run concurrently and class 2 on both
threads.  Only contacting pairs contribute.

Contacts are rare in a granular gas, so the disks that get a force are recorded in sparse
per-block lists (``flag``, ``tl``, ``tc``) for the kicks and the clearing of the buffers, and
the kernels search each class through its near list (:mod:`.near`, :func:`_near_segment`):
the same contacts in the same order as a search of the whole class.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .geometry import _min_image
from .meta import META_NPAIRS, META_SEG1, META_SEG2
from .near import filter_contacts, near_contacts

#: Stride of the per-block counts of disks with a force: block ``b``'s count is
#: ``tc[b * TC_STRIDE]``, each on its own 128-byte line pair, since the two threads of the
#: team kernel write one each (a shared line would move between the cores at every write).
#: Block ``b``'s list itself is ``tl[b N:]`` (``tl`` holds ``2 N`` entries, so either block
#: may hold any number of disks, wherever the split lies).
TC_STRIDE: int = 16


@njit(cache=True, inline="always")
def class_range(meta, c):
    """The pairs ``[p0, p1)`` of pair class ``c`` of the list described by ``meta``.

    Parameters
    ----------
    meta : ndarray of int64
        The list's bookkeeping (:mod:`.meta`: the class ends and the number of pairs).
    c : int
        0, 1 or 2.

    Returns
    -------
    p0, p1 : int
    """
    seg1 = meta[META_SEG1]
    seg2 = meta[META_SEG2]
    if c == 0:
        return 0, seg1
    if c == 1:
        return seg1, seg2
    return seg2, meta[META_NPAIRS]


@njit(cache=True, inline="always")
def _touch(i, flag, tl, tc, split):
    """Record disk ``i`` in its block's list of disks with contact forces (once).

    Block 0 holds the disks below ``split``; block 1's list starts at ``tl[N]``.
    """
    if flag[i] == 0:
        flag[i] = 1
        if i < split:
            tl[tc[0]] = i
            tc[0] += 1
        else:
            tl[flag.size + tc[TC_STRIDE]] = i
            tc[TC_STRIDE] += 1


@njit(cache=True, inline="always")
def _touch_at(i, flag, tl, base, count):
    """:func:`_touch` with the block's list at ``tl[base:]`` and its count held by the caller."""
    if flag[i] == 0:
        flag[i] = 1
        tl[base + count] = i
        return count + 1
    return count


@njit(cache=True, inline="always")
def _contact_force(vx, vy, fo_x, fo_y, i, j, dx, dy, sh, r2, k_n, eta_n, hdt_inv_m):
    """Force on ``i`` from ``j`` in contact (``r2 < 1``): ``(f_x, f_y, delta)``.

    ``f_n = k_n delta - eta_n delta_dot`` along the centre line (``delta = 1 - r``), the
    dashpot with ``w = v_half + (dt/2) f_o / m``; ``sh`` is the image's velocity shift.
    """
    return _contact_force_of(
        (vx[i], vy[i], fo_x[i], fo_y[i]), (vx[j], vy[j], fo_x[j], fo_y[j]),
        dx, dy, sh, r2, k_n, eta_n, hdt_inv_m,
    )  # fmt: skip


@njit(cache=True, inline="always")
def _contact_force_of(a, b, dx, dy, sh, r2, k_n, eta_n, hdt_inv_m):
    """:func:`_contact_force` of two disks given as ``(vx, vy, fo_x, fo_y)`` tuples ``a, b``."""
    dvx = (a[0] + hdt_inv_m * a[2]) - (b[0] + hdt_inv_m * b[2]) + sh
    dvy = (a[1] + hdt_inv_m * a[3]) - (b[1] + hdt_inv_m * b[3])
    r = math.sqrt(r2)
    delta = 1.0 - r
    vn = (dvx * dx + dvy * dy) / r
    fn = (k_n * delta - eta_n * vn) / r
    return fn * dx, fn * dy, delta


@njit(cache=True, nogil=True)
def find_contacts(x, y, pair_i, pair_j, p0, p1, L, s, cp, nq):
    """Append the pairs ``p0 .. p1-1`` in contact (``r < 1``) to ``cp`` from entry ``nq`` on.

    The hot loop of the pair pass (contacts are a few in a thousand listed pairs), a function
    of its own so that it keeps every array in a register, with unsigned indices (no
    negative-index test): about 2.5 ns a pair, against 5 for the same loop inlined into the
    step with the contact forces in its branch.  Same minimum image as the forces.

    Parameters
    ----------
    x, y : ndarray
        Positions in ``[0, L)`` (``d``).
    pair_i, pair_j : ndarray of int32
        The pair list.
    p0, p1 : int
        The pairs searched.
    L, s : float
        Box side and Lees-Edwards offset (``d``).
    cp : ndarray of int64
        Output: the contacting pairs' indices, ascending.
    nq : int
        Entries of ``cp`` already in use.

    Returns
    -------
    int
        Entries of ``cp`` in use.
    """
    half = 0.5 * L
    pis = pair_i[p0:p1]
    pjs = pair_j[p0:p1]
    for k in range(p1 - p0):
        i = np.uint64(pis[k])
        j = np.uint64(pjs[k])
        dx, dy, _ = _min_image(x[i] - x[j], y[i] - y[j], 0.0, L, half, s, 0.0)
        if dx * dx + dy * dy < 1.0:
            cp[nq] = p0 + k
            nq += 1
    return nq


@njit(cache=True, inline="always")
def _pair_segment(state, forces, touched, pairs, law, cp, ncp, side):
    """Contact forces of pairs ``p0 .. p1-1`` added to ``fn``; returns the largest overlap.

    Arguments (tuples, unpacked at once): ``state = (x, y, vx, vy)``, ``forces = (fo_x, fo_y,
    fn_x, fn_y)`` (the old forces, for the predicted velocities, and the buffer summed into),
    ``touched = (flag, tl, tc, stride)`` (the sparse lists of disks with a force, block
    ``b``'s at ``tl[b stride:]``),
    ``pairs = (pair_i, pair_j, p0, p1, c)`` (the pairs of class ``c``), ``law = (L, s, U,
    k_n, eta_n, hdt_inv_m)``; ``cp`` and ``ncp`` collect the contacting pairs.  The search is
    :func:`find_contacts`, the forces :func:`_segment_forces`.
    """
    x, y, _, _ = state
    pair_i, pair_j, p0, p1, c = pairs
    L, s = law[0], law[1]
    q0 = ncp[0]
    nq = find_contacts(x, y, pair_i, pair_j, p0, p1, L, s, cp, q0)
    ncp[0] = nq
    return _segment_forces(
        state, forces, _class_blocks(touched, c), (pair_i, pair_j), law, (cp, q0, nq), side
    )


@njit(cache=True, inline="always")
def _class_blocks(touched, c):
    """``touched = (flag, tl, tc, stride)`` with the blocks of class ``c``'s disks ``i, j``."""
    flag, tl, tc, stride = touched
    return (flag, tl, tc, stride, 1 if c == 1 else 0, 0 if c == 0 else 1)


@njit(cache=True, inline="always")
def _near_segment(state, forces, touched, pairs, near_list, law, cp, ncp, side):
    """:func:`_pair_segment` through the near list (:mod:`.near`): the same contacts.

    ``pairs = (pair_i, pair_j, p0, p1)``, ``near_list = (near, ends, c, refresh, rn2)``: the
    near pairs of class ``c`` (pairs ``p0 .. p1-1``) are ``near[p0:ends[c]]``; with
    ``refresh`` they are filtered anew from the class's pairs (:func:`.near.filter_contacts`,
    radius ``sqrt(rn2)``), else searched (:func:`.near.near_contacts`).
    """
    x, y, _, _ = state
    pair_i, pair_j, p0, p1 = pairs
    near, ends, c, refresh, rn2 = near_list
    L, s = law[0], law[1]
    q0 = ncp[0]
    if refresh:
        nq, ends[c] = filter_contacts(x, y, pair_i, pair_j, p0, p1, L, s, cp, q0, near, rn2)
    else:
        nq = near_contacts(x, y, pair_i, pair_j, near, p0, ends[c], L, s, cp, q0)
    ncp[0] = nq
    return _segment_forces(
        state, forces, _class_blocks(touched, c), (pair_i, pair_j), law, (cp, q0, nq), side
    )


@njit(cache=True, inline="always")
def _segment_forces(state, forces, touched, pairs, law, contacts, side):
    """The contact forces of the contacts ``cp[q0:nq]`` (pair indices) added to ``fn``.

    ``pairs = (pair_i, pair_j)``, ``contacts = (cp, q0, nq)``; the other arguments as for
    :func:`_pair_segment`, but ``touched = (flag, tl, tc, stride, bi, bj)`` names the blocks
    of the pairs' disks ``i`` and ``j`` (the class: ``(c, c)`` for class ``c < 2``, ``(0, 1)``
    for the cross-block class).  Returns the largest overlap.

    ``f_n = k_n delta - eta_n delta_dot`` along the centre line (``delta = 1 - r``, paper
    Sec. III A) with the predicted velocities ``w = v_half + (dt/2) f_old / m``.  Disks that
    get a force are recorded (``flag``, ``tl``, ``tc``) so kicks and clearing stay sparse;
    the blocks' counts live in registers during the loop (a count in memory, read after each
    write, chains the contacts' iterations), and ``side`` names the counts written back.
    ``side``: -1 adds each force to both disks; 0 only to ``i``, 1 only (negated) to ``j``
    (the cross-block pairs of the two-thread kernel, each thread its own block's disk).
    """
    x, y, vx, vy = state
    fo_x, fo_y, fn_x, fn_y = forces
    flag, tl, tc, stride, bi, bj = touched
    pair_i, pair_j = pairs
    cp, q0, nq = contacts
    L, s, U, k_n, eta_n, hdt_inv_m = law
    half = 0.5 * L
    same = bi == bj
    base_i = bi * stride
    base_j = bj * stride
    ti = tc[bi * TC_STRIDE]
    tj = tc[bj * TC_STRIDE]
    omax = 0.0
    for q in range(nq - q0):  # the contacts in list order: the sums of the fused loop
        p = cp[q0 + q]
        i = pair_i[p]
        j = pair_j[p]
        dx, dy, sh = _min_image(x[i] - x[j], y[i] - y[j], 0.0, L, half, s, U)
        r2 = dx * dx + dy * dy
        cx, cy, delta = _contact_force(
            vx, vy, fo_x, fo_y, i, j, dx, dy, sh, r2, k_n, eta_n, hdt_inv_m
        )
        if side != 1:
            fn_x[i] += cx
            fn_y[i] += cy
            ti = _touch_at(i, flag, tl, base_i, ti)
            if same:
                tj = ti
        if side != 0:
            fn_x[j] -= cx
            fn_y[j] -= cy
            tj = _touch_at(j, flag, tl, base_j, tj)
            if same:
                ti = tj
        if delta > omax:
            omax = delta
    if side != 1:
        tc[bi * TC_STRIDE] = ti
    if side != 0:
        tc[bj * TC_STRIDE] = tj
    return omax


@njit(cache=True, inline="always")
def _correct_contacts(state, forces, cp, ncp, pairs, law, side):
    """Corrector pass: the contacts ``cp[:ncp]`` again, with ``w = v_half + (dt/2) f_pred / m``.

    ``state``, ``law`` as for :func:`_pair_segment`, ``forces = (fp_x, fp_y, fc_x, fc_y)``:
    the predicted forces and the buffer the corrected ones go to.  Same pairs in the same
    (canonical) order as the predictor pass, so the sums per disk keep their order.
    ``pairs = (pair_i, pair_j, seg2)``: a contact ``p < seg2`` updates both disks; from
    ``seg2`` on (the cross-block pairs of the two-thread kernel) only disk ``i`` (``side``
    0) or ``j`` (``side`` 1).  The serial kernel passes ``seg2`` past every pair.
    """
    x, y, vx, vy = state
    fp_x, fp_y, fc_x, fc_y = forces
    pair_i, pair_j, seg2 = pairs
    L, s, U, k_n, eta_n, hdt_inv_m = law
    half = 0.5 * L
    for q in range(ncp):
        p = cp[q]
        i = pair_i[p]
        j = pair_j[p]
        dx, dy, sh = _min_image(x[i] - x[j], y[i] - y[j], 0.0, L, half, s, U)
        r2 = dx * dx + dy * dy
        cx, cy, _ = _contact_force(vx, vy, fp_x, fp_y, i, j, dx, dy, sh, r2, k_n, eta_n, hdt_inv_m)
        if p < seg2 or side == 0:
            fc_x[i] += cx
            fc_y[i] += cy
        if p < seg2 or side == 1:
            fc_x[j] -= cx
            fc_y[j] -= cy


@njit(cache=True)
def pair_forces(
    x, y, vx, vy, fo_x, fo_y, fn_x, fn_y, pair_i, pair_j, meta, L, s, U, k_n, eta_n, hdt_inv_m
):
    """All contact forces in the canonical order (serial; classes 0, 2, 1); the largest overlap.

    Parameters
    ----------
    x, y, vx, vy : ndarray (N,)
        Positions in ``[0, L)`` (``d``) and half-step velocities (``U/2``).
    fo_x, fo_y : ndarray (N,)
        The old forces, for the predicted velocities :math:`w = v + (dt/2) f_{old} / m`.
    fn_x, fn_y : ndarray (N,)
        The buffer the new forces are summed into.
    pair_i, pair_j, meta : ndarray
        The partitioned pair list and its segment ends (:mod:`.meta`).
    L, s, U : float
        Box side, Lees-Edwards offset (``d``) and shear velocity (``U/2``).
    k_n, eta_n : float
        Spring and dashpot of the contact law.
    hdt_inv_m : float
        :math:`(dt/2)/m` (``dt`` in ``2d/U``).

    Returns
    -------
    float
        The largest overlap (``d``).
    """
    n = x.size
    flag = np.zeros(n, dtype=np.int8)
    tl = np.empty(2 * n, dtype=np.int32)
    tc = np.zeros(2 * TC_STRIDE, dtype=np.int64)
    cp = np.empty(max(pair_i.size, 1), dtype=np.int64)
    ncp = np.zeros(1, dtype=np.int64)
    omax = 0.0
    for seg in (0, 2, 1):
        p0, p1 = class_range(meta, seg)
        o = _pair_segment(
            (x, y, vx, vy),
            (fo_x, fo_y, fn_x, fn_y),
            (flag, tl, tc, n),
            (pair_i, pair_j, p0, p1, seg),
            (L, s, U, k_n, eta_n, hdt_inv_m),
            cp,
            ncp,
            -1,
        )
        omax = max(omax, o)
    return omax


@njit(cache=True)
def _list_forced(fx, fy, flag, tl, tc, split):
    """Rebuild the sparse list of disks with a non-zero force (ascending, per block)."""
    n = fx.size
    tc[0] = 0
    tc[TC_STRIDE] = 0
    for i in range(n):
        flag[i] = 0
        if fx[i] != 0.0 or fy[i] != 0.0:
            _touch(i, flag, tl, tc, split)


@njit(cache=True)
def contact_statistics(x, y, pair_i, pair_j, npairs, L, s):
    """Number of contacts (pairs with overlap > 0) and the largest overlap (units ``d``).

    Parameters
    ----------
    x, y : ndarray (N,)
        Positions in ``[0, L)`` (``d``).
    pair_i, pair_j : ndarray of int32
        A pair list holding every contact.
    npairs : int
        Its entries in use.
    L, s : float
        Box side and Lees-Edwards offset (``d``).

    Returns
    -------
    count : int
    max_overlap : float
    """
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
