"""The half Verlet list (cell list, Lees-Edwards images) and the locality reordering.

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
every image, hence ``|sep(t)| >= sigma r_c - 2 max_i |A_i|``: the list holds every contact
(``|sep| < 1``) while ``2 max|A| < sigma(gamma) r_c - 1``.

``max|A|`` is bounded without storing reference positions.  A drift moves disk ``i`` by
``dt v_i`` (unfolded), so ``A_i`` grows by ``dt W_i`` with ``W_i = v_i - (eps (y_i(t_b) -
L/2), 0)``, the velocity relative to the streaming velocity at the disk's height *at the
build* (a boundary map changes ``v_x`` and that height by the same ``U_le``, so ``W_i`` is the
same in every image).  In a free flight ``v_i``, hence ``W_i``, is constant: only a kick
changes it.  With the peculiar (streaming-frame) velocity ``V_i = v_i - (eps (y_i - L/2), 0)``
at the kick, ``W_i = V_i + (eps A_y,i, 0)``, so ``|W_i| <= |V_i| + eps B`` with ``B`` the
bound at that time.  At a build the kernel fixes a speed cap ``V_cap`` (``1.05 max|V| +
0.005``; there ``W = V``) and then advances the scalar bound ``B <- B + dt V_cap``, ``B = 0``
at the build, so ``max|A| <= B`` as long as every kicked disk passed ``|V_i| + eps B <=
V_cap`` (tested in the kick, :func:`.steps._kick_block`; a non-finite speed fails).  It
rebuilds before a step whose bound would violate the rule, and immediately after the drift
when a kicked disk failed the test, or when even a fresh list cannot cover one step (``2 dt
V_cap`` above the margin).  So the rule is ``2 B + (1 - sigma(gamma)) r_c < skin``, the
sheared-boundary term being ``(1 - sigma) r_c ~ gamma r_c / 2``.  The build reports
non-finite or out-of-box positions as a blow-up.

The list is partitioned into the pair classes of :mod:`.forces` (canonical summation order).
Particles are reordered (cell order) only at steps ``n`` with ``n % reorder_every == 0``.
:func:`range_pairs` is the search for a range of disks: the serial build runs it over all
disks, the two-thread build (:mod:`.team_build`) over each thread's block.

"""

from __future__ import annotations

import math

import numpy as np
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
    STATUS_LIST_FULL,
    STATUS_NONFINITE,
    STATUS_OK,
)


@njit(cache=True, inline="always")
def _fill_cells(x, y, L, nc, cell_count, cell_members):
    """Counting sort of the disks into the ``nc x nc`` cells (members in ascending index).

    Leaves ``cell_count[c]`` the first member slot of cell ``c`` (``cell_count[nc^2] = N``).
    Returns False (and stops) at a position outside ``[0, L)`` or non-finite.
    """
    n = x.size
    inv_h = nc / L
    ncell = nc * nc
    for c in range(ncell + 1):
        cell_count[c] = 0
    for i in range(n):
        xi = x[i]
        yi = y[i]
        if not (xi >= 0.0 and xi < L and yi >= 0.0 and yi < L):
            return False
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
    return True


@njit(cache=True, nogil=True)
def range_pairs(x, y, L, s, rc, lo, hi, pair_i, pair_j, cell_count, cell_members):
    """Append the listed partners ``j > i`` of the disks ``lo <= i < hi`` to the pair arrays.

    The cell list (``cell_count``, ``cell_members``) must be filled for the current
    positions (:func:`_fill_cells`).  Pairs are written from entry 0 on, ascending in
    ``(i, j)``.  The arguments are plain arrays and scalars (no tuples built in the loop: in
    a threaded caller each tuple of arrays would cost atomic reference counts on arrays both
    threads share).

    Parameters
    ----------
    x, y : ndarray
        Positions in ``[0, L)`` (units ``d``).
    L, s, rc : float
        Box side, Lees-Edwards offset and list cutoff (units ``d``).
    lo, hi : int
        The disks whose partners are listed.
    pair_i, pair_j : ndarray of int32
        Output arrays; their size is the capacity.
    cell_count, cell_members : ndarray of int32
        The filled cell list.

    Returns
    -------
    total : int
        Number of pairs found (the capacity needed if they did not fit).
    full : bool
        True if they did not fit (only counted from the first block that did not fit on).
    """
    nc = cell_grid_size(L, rc)
    inv_h = nc / L
    rc2 = rc * rc
    cap = pair_i.size
    total = 0
    lo6 = np.empty(6, dtype=np.int64)
    hi6 = np.empty(6, dtype=np.int64)
    ox = np.empty(6)
    oy = np.empty(6)
    lo = max(lo, 0)
    for i in range(lo, hi):
        xi = x[i]
        yi = y[i]
        cy = min(int(yi * inv_h), nc - 1)
        cx = min(int(xi * inv_h), nc - 1)
        if 0 < cx < nc - 1 and 0 < cy < nc - 1:
            # fast path (most disks): three unshifted rows, one column range, no images
            c0 = int(math.floor((xi - rc) * inv_h))
            c1 = int(math.floor((xi + rc) * inv_h))
            b0 = (cy - 1) * nc
            s0 = cell_count[b0 + c0]
            s1 = cell_count[b0 + nc + c0]
            s2 = cell_count[b0 + 2 * nc + c0]
            n0 = cell_count[b0 + c1 + 1] - s0
            n01 = n0 + cell_count[b0 + nc + c1 + 1] - s1
            ncand = n01 + cell_count[b0 + 2 * nc + c1 + 1] - s2
            first = total
            if total + ncand <= cap:
                # the three rows' candidate ranges as one loop (one loop exit to mispredict,
                # not three), each candidate's slot chosen without a branch
                d1 = s1 - s0 - n0
                d2 = s2 - s1 - (n01 - n0)
                for m in range(ncand):
                    k = s0 + m + (m >= n0) * d1 + (m >= n01) * d2
                    j = cell_members[np.uint64(k)]  # unsigned: no negative-index test
                    dx = xi - x[np.uint64(j)]
                    dy = yi - y[np.uint64(j)]
                    pair_j[np.uint64(total)] = j
                    pair_i[np.uint64(total)] = i
                    total += (j > i) & (dx * dx + dy * dy < rc2)
                for p in range(first + 1, total):
                    jj = pair_j[p]
                    q = p
                    while q > first and pair_j[q - 1] > jj:
                        pair_j[q] = pair_j[q - 1]
                        q -= 1
                    pair_j[q] = jj
            else:
                for r in range(3):
                    base = b0 + r * nc
                    for m in range(cell_count[base + c0], cell_count[base + c1 + 1]):
                        j = cell_members[m]
                        dx = xi - x[j]
                        dy = yi - y[j]
                        if j > i and dx * dx + dy * dy < rc2:
                            total += 1
                cap = 0
            continue
        # general path: up to 6 contiguous candidate ranges with exact image offsets (ox, oy)
        nr = 0
        ncand = 0
        for dyc in range(-1, 2):
            row = cy + dyc
            shift = 0.0
            ysh = 0.0
            if row == nc:  # upper image of the bottom row: (x + s, y + L)
                row = 0
                shift = s
                ysh = L
            elif row < 0:  # lower image of the top row: (x - s, y - L)
                row = nc - 1
                shift = -s
                ysh = -L
            c0 = int(math.floor((xi - shift - rc) * inv_h))
            c1 = int(math.floor((xi - shift + rc) * inv_h))
            c0m = c0  # fold into [0, nc) without an integer division
            kx = 0
            while c0m < 0:
                c0m += nc
                kx -= 1
            while c0m >= nc:
                c0m -= nc
                kx += 1
            c1m = c0m + (c1 - c0)
            base = row * nc
            lo6[nr] = cell_count[base + c0m]
            hi6[nr] = cell_count[base + min(c1m, nc - 1) + 1]
            ox[nr] = shift + kx * L
            oy[nr] = ysh
            ncand += hi6[nr] - lo6[nr]
            nr += 1
            if c1m >= nc:
                lo6[nr] = cell_count[base]
                hi6[nr] = cell_count[base + c1m - nc + 1]
                ox[nr] = shift + (kx + 1) * L
                oy[nr] = ysh
                ncand += hi6[nr] - lo6[nr]
                nr += 1
        first = total
        if total + ncand <= cap:
            # branch-free append of every candidate j > i within rc, then sort the block
            for r in range(nr):
                xo = xi - ox[r]
                yo = yi - oy[r]
                for m in range(lo6[r], hi6[r]):
                    j = cell_members[m]
                    dx = xo - x[j]
                    dy = yo - y[j]
                    pair_j[total] = j
                    pair_i[total] = i
                    total += (j > i) & (dx * dx + dy * dy < rc2)
            for p in range(first + 1, total):  # insertion sort by j (blocks are tiny)
                jj = pair_j[p]
                q = p
                while q > first and pair_j[q - 1] > jj:
                    pair_j[q] = pair_j[q - 1]
                    q -= 1
                pair_j[q] = jj
        else:  # out of capacity: only count, the caller grows the arrays
            for r in range(nr):
                for m in range(lo6[r], hi6[r]):
                    j = cell_members[m]
                    dx = xi - ox[r] - x[j]
                    dy = yi - oy[r] - y[j]
                    if j > i and dx * dx + dy * dy < rc2:
                        total += 1
            cap = 0  # everything after an overflow is counted only
    return total, cap == 0 or total > pair_i.size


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
    nc = cell_grid_size(L, rc)
    if not _fill_cells(x, y, L, nc, cell_count, cell_members):
        return STATUS_NONFINITE, 0
    total, full = range_pairs(x, y, L, s, rc, 0, n, pair_i, pair_j, cell_count, cell_members)
    if full:
        return STATUS_LIST_FULL, total
    return STATUS_OK, total


@njit(cache=True)
def build_list(state, step, geometry, lists):
    """Build the block-partitioned half list and reset the displacement bound.

    Arguments: ``state = (x, y, vx, vy)``, the current ``step``, ``geometry = (L, s, U, rc)``
    (box side, Lees-Edwards offset, shear velocity, list cutoff) and ``lists = (pair_i,
    pair_j, cell_count, cell_members, meta, fmeta)`` (:class:`.integrator.ListArrays`).

    Grows the pair arrays if needed (returned), partitions the pairs into the classes of the
    module docstring (stable, so each class stays sorted by ``(i, j)``), records the segment
    ends, the build step and the speed cap :math:`1.05 \\max|V| + 0.005` (:math:`V` the
    peculiar velocity from ``vx, vy``) in ``meta``/``fmeta``.

    Parameters
    ----------
    state : (x, y, vx, vy)
        Positions in ``[0, L)`` (``d``) and velocities (``U/2``).
    step : int
        The current step.
    geometry : (L, s, U, rc)
        Box side, Lees-Edwards offset (``d``), shear velocity (``U/2``), list cutoff (``d``).
    lists : tuple
        ``(pair_i, pair_j, cell_count, cell_members, meta, fmeta)``.

    Returns
    -------
    status : int
        ``STATUS_OK`` or ``STATUS_NONFINITE``.
    pair_i, pair_j : ndarray of int32
    """
    x, y, vx, vy = state
    L, s, U, rc = geometry
    pair_i, pair_j, cell_count, cell_members, meta, fmeta = lists
    n = x.size
    while True:
        status, total = build_pair_list(x, y, L, s, rc, pair_i, pair_j, cell_count, cell_members)
        if status == STATUS_LIST_FULL:
            size = total + total // 4 + 64
            pair_i = np.empty(size, dtype=np.int32)
            pair_j = np.empty(size, dtype=np.int32)
            continue
        break
    if status != STATUS_OK:
        return status, pair_i, pair_j
    split = n // 2
    ti = np.empty(total, dtype=np.int32)
    tj = np.empty(total, dtype=np.int32)
    k = 0
    for cls in range(3):
        for p in range(total):
            i = pair_i[p]
            j = pair_j[p]
            c = 0 if j < split else (1 if i >= split else 2)
            if c == cls:
                ti[k] = i
                tj[k] = j
                k += 1
        if cls == 0:
            meta[META_SEG1] = k
        elif cls == 1:
            meta[META_SEG2] = k
    for p in range(total):
        pair_i[p] = ti[p]
        pair_j[p] = tj[p]
    eps = U / L
    vmax2 = 0.0
    for i in range(n):
        vxp = vx[i] - eps * (y[i] - 0.5 * L)
        v2 = vxp * vxp + vy[i] * vy[i]
        if not (v2 <= vmax2):
            vmax2 = v2
    if not (vmax2 < 1e300):
        return STATUS_NONFINITE, pair_i, pair_j
    meta[META_NPAIRS] = total
    meta[META_SPLIT] = split
    meta[META_BUILD_STEP] = step
    meta[META_N_BUILDS] += 1
    fmeta[FMETA_VCAP] = 1.05 * math.sqrt(vmax2) + 0.005
    fmeta[FMETA_BOUND] = 0.0
    return STATUS_OK, pair_i, pair_j


#: Cell side of the locality reordering (``d``; the cells are the smallest of side >= it):
#: fixed, not the list cutoff, so the row order, hence the summation order of the forces
#: on a disk with three or more contacts, does not depend on the skin.
REORDER_CELL: float = 1.1


@njit(cache=True)
def reorder_by_cell(x, y, vx, vy, fx, fy, ids, L, rc):
    """Permute all particle arrays in place into cell order (row-major cells, stable).

    Improves memory locality of the neighbour gathers; changes nothing physical.

    Parameters
    ----------
    x, y, vx, vy, fx, fy : ndarray (N,)
        Positions (``d``), velocities (``U/2``) and forces, permuted in place.
    ids : ndarray of int64 (N,)
        Particle ids, permuted along.
    L, rc : float
        Box side and list cutoff (``d``; cells have side :math:`\\ge r_c`).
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
def list_still_valid(bound: float, gamma: float, rc: float) -> bool:
    r"""The rebuild rule :math:`2 B < \sigma(\gamma)\, r_c - 1` (module docstring).

    Parameters
    ----------
    bound : float
        The displacement bound :math:`B` (``d``).
    gamma : float
        Strain since the build, :math:`\gamma = \epsilon (t - t_b)`.
    rc : float
        List cutoff :math:`r_c` (``d``).

    Returns
    -------
    bool
        True while the list still holds every contact.
    """
    sigma = math.sqrt(1.0 + 0.25 * gamma * gamma) - 0.5 * gamma
    return 2.0 * bound < sigma * rc - 1.0


@njit(cache=True)
def speeds_within_cap(y, vx, vy, L, U, vcap, bound):
    r"""Whether every disk passes the kick's speed test :math:`|V_i| + \epsilon B \le V_{cap}`.

    The rebuild rule (module docstring) tests only kicked disks, which holds for velocities
    that only the kernels change; a state changed between kernel calls (a velocity written
    by hand) is checked here once a call: if a disk fails (or a speed is not finite) the
    engine has the list rebuilt at the call's first step, where the build reports a
    non-finite state.

    Parameters
    ----------
    y, vx, vy : ndarray
        Heights (``d``) and half-step velocities (``U/2``).
    L, U : float
        Box side (``d``) and shear velocity (``U/2``).
    vcap, bound : float
        The list's speed cap (``U/2``) and displacement bound (``d``).

    Returns
    -------
    bool
    """
    eps = U / L
    half = 0.5 * L
    lim = vcap - eps * bound
    lim2 = lim * lim if lim > 0.0 else -1.0
    ok = True
    for i in range(y.size):
        vp = vx[i] - eps * (y[i] - half)
        ok &= vp * vp + vy[i] * vy[i] <= lim2
    return ok
