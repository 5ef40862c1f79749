"""Compiled DEM kernels: Lees-Edwards geometry, neighbour list, forces, velocity Verlet.

Everything here is numba-compiled (``cache=True``) and works on structure-of-arrays float64
state (``x, y, vx, vy, fx, fy``) in the paper's units (length ``d``, time ``2d/U``, velocity
``U/2``; the disk diameter and mass set the scales).  :data:`advance_serial` /
:data:`advance_parallel` run many time steps inside one compiled call; Python only regains
control for snapshots, checkpoints and progress.  The engine is hand-written (no library
offers a numba Lees-Edwards DEM with canonical, resumable arithmetic).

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
every image, hence ``|sep(t)| >= sigma r_c - 2 max_i |A_i|``: the list holds every contact
(``|sep| < 1``) while ``2 max|A| < sigma(gamma) r_c - 1``.

``max|A|`` is bounded without storing reference positions: a drift moves disk ``i`` by
``dt v_i`` (unfolded), and ``v_i - (eps (y_i(t_b) - L/2), 0) = V_i + (eps A_y,i, 0)`` with the
peculiar (streaming-frame) velocity ``V_i = v_i - (eps (y_i - L/2), 0)``, which is the same in
every image.  Hence ``|A_i(k+1)| <= |A_i(k)| + dt (|V_i| + eps |A_i(k)|)``.  At a build the
kernel fixes a speed cap ``V_cap`` (``1.1 max|V| + 0.01``) and advances the scalar bound
``B <- B + dt (V_cap + eps B)``, ``B = 0`` at the build, so ``max|A| <= B`` as long as every
``|V_i| <= V_cap``.  It rebuilds before a step whose bound would violate the rule, and
immediately when any drifted disk exceeds the cap (counted in the fused drift loop; a
non-finite speed counts too), or when even a fresh list cannot cover one step
(``2 dt V_cap`` above the margin).  So the rule is ``2 B + (1 - sigma(gamma)) r_c < skin``, the
sheared-boundary term being ``(1 - sigma) r_c ~ gamma r_c / 2``.  The build reports
non-finite or out-of-box positions as a blow-up.

Canonical arithmetic (bit reproducibility)
------------------------------------------
The particles are split by index into two blocks ``[0, N/2)`` and ``[N/2, N)``.  The half
list holds pairs ``i < j``, sorted by ``(i, j)`` and partitioned into (0) pairs inside block 0,
(1) pairs inside block 1, (2) pairs across the blocks; classes 0 and 1 touch disjoint disks
(so they can run concurrently, race-free), class 2 runs after them.  At the paper's densities
the pair loop is ~10 % of a step and a second parallel region per step costs more than it
saves (measured), so all classes currently run serially; the partition keeps that option
open without changing any bit.  Only contacting pairs
contribute.  So the force on a disk is its within-block contacts in increasing partner index
followed by its cross-block contacts in increasing partner index: an order fixed by the
indices alone, independent of when the list was built and of the number of threads.
Particles are reordered (cell order) only at steps ``n`` with ``n % reorder_every == 0``.
Hence a run split into arbitrary chunks, or resumed from a checkpoint (positions, half-step
velocities, forces and the particle order at a step boundary), is bit-identical to an
uninterrupted one.

Integrator
----------
Velocity Verlet; the dashpot needs the velocity at the new time, which is predicted as
``w = v(t) + dt a(t)`` (equivalently ``v(t + dt/2) + dt/2 a(t)``).  This keeps the
restitution error at ``dt = t_c/100`` below 1e-4 (``shearband bench dem --accuracy``).
"""

from __future__ import annotations

import math
import os
import types

# The parallel kernel has one OpenMP region per step.  Spinning worker threads (the GNU
# OpenMP default) stall for whole time slices on a shared machine (measured: 30x slower at
# load 5 on 2 cores); passive waiting keeps 2 threads on par with 1 there.  Only a default:
# export OMP_WAIT_POLICY=ACTIVE on an idle machine to compare.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

import numpy as np
from numba import njit, prange

#: Kernel status codes returned by the advance kernels and :func:`build_pair_list`.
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
META_SEG1 = 5  # end of the block-0 pairs
META_SEG2 = 6  # end of the block-1 pairs (cross-block pairs follow)
META_SIZE = 7

# indices into the float64 ``fmeta`` array
FMETA_VCAP = 0  # speed cap V_cap fixed at the last build (units U/2)
FMETA_BOUND = 1  # bound B on the non-affine displacement since the last build (units d)
FMETA_SIZE = 2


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
    lo = np.empty(6, dtype=np.int64)
    hi = np.empty(6, dtype=np.int64)
    ox = np.empty(6)
    oy = np.empty(6)
    for i in range(n):
        xi = x[i]
        yi = y[i]
        cy = min(int(yi * inv_h), nc - 1)
        cx = min(int(xi * inv_h), nc - 1)
        if 0 < cx < nc - 1 and 0 < cy < nc - 1:
            # fast path (most disks): three unshifted rows, one column range, no images
            c0 = int(math.floor((xi - rc) * inv_h))
            c1 = int(math.floor((xi + rc) * inv_h))
            b0 = (cy - 1) * nc
            ncand = (
                cell_count[b0 + c1 + 1]
                - cell_count[b0 + c0]
                + cell_count[b0 + nc + c1 + 1]
                - cell_count[b0 + nc + c0]
                + cell_count[b0 + 2 * nc + c1 + 1]
                - cell_count[b0 + 2 * nc + c0]
            )
            first = total
            if total + ncand <= cap:
                for r in range(3):
                    base = b0 + r * nc
                    for m in range(cell_count[base + c0], cell_count[base + c1 + 1]):
                        j = cell_members[m]
                        dx = xi - x[j]
                        dy = yi - y[j]
                        pair_j[total] = j
                        pair_i[total] = i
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
            lo[nr] = cell_count[base + c0m]
            hi[nr] = cell_count[base + min(c1m, nc - 1) + 1]
            ox[nr] = shift + kx * L
            oy[nr] = ysh
            ncand += hi[nr] - lo[nr]
            nr += 1
            if c1m >= nc:
                lo[nr] = cell_count[base]
                hi[nr] = cell_count[base + c1m - nc + 1]
                ox[nr] = shift + (kx + 1) * L
                oy[nr] = ysh
                ncand += hi[nr] - lo[nr]
                nr += 1
        first = total
        if total + ncand <= cap:
            # branch-free append of every candidate j > i within rc, then sort the block
            for r in range(nr):
                xo = xi - ox[r]
                yo = yi - oy[r]
                for m in range(lo[r], hi[r]):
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
                for m in range(lo[r], hi[r]):
                    j = cell_members[m]
                    dx = xi - ox[r] - x[j]
                    dy = yi - oy[r] - y[j]
                    if j > i and dx * dx + dy * dy < rc2:
                        total += 1
            cap = 0  # everything after an overflow is counted only
    if cap == 0 or total > pair_i.size:
        return STATUS_LIST_FULL, total
    return STATUS_OK, total


@njit(cache=True)
def build_list(
    x, y, vx, vy, step, L, s, U, rc, pair_i, pair_j, cell_count, cell_members, meta, fmeta
):
    """Build the block-partitioned half list and reset the displacement bound.

    Grows the pair arrays if needed (returned), partitions the pairs into the classes of the
    module docstring (stable, so each class stays sorted by ``(i, j)``), records the segment
    ends, the build step and the speed cap ``1.1 max|V| + 0.01`` (``V`` the peculiar
    velocity from ``vx, vy``) in ``meta``/``fmeta``.

    Returns
    -------
    status : int
        ``STATUS_OK`` or ``STATUS_NONFINITE``.
    pair_i, pair_j : ndarray of int32
    """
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
    meta[META_BUILD_STEP] = step
    meta[META_N_BUILDS] += 1
    fmeta[FMETA_VCAP] = 1.05 * math.sqrt(vmax2) + 0.005
    fmeta[FMETA_BOUND] = 0.0
    return STATUS_OK, pair_i, pair_j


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
def list_still_valid(bound: float, gamma: float, rc: float) -> bool:
    """The rebuild rule ``2 B < sigma(gamma) r_c - 1`` (module docstring)."""
    sigma = math.sqrt(1.0 + 0.25 * gamma * gamma) - 0.5 * gamma
    return 2.0 * bound < sigma * rc - 1.0


@njit(cache=True, inline="always")
def _touch(i, flag, tl, tc, split):
    """Record disk ``i`` in its block's list of disks with contact forces (once)."""
    if flag[i] == 0:
        flag[i] = 1
        if i < split:
            tl[tc[0]] = i
            tc[0] += 1
        else:
            tl[split + tc[1]] = i
            tc[1] += 1


@njit(cache=True, inline="always")
def _contact_force(vx, vy, fo_x, fo_y, i, j, dx, dy, sh, r2, k_n, eta_n, hdt_inv_m):
    """Force on ``i`` from ``j`` in contact (``r2 < 1``): ``(f_x, f_y, delta)``.

    ``f_n = k_n delta - eta_n delta_dot`` along the centre line (``delta = 1 - r``), the
    dashpot with ``w = v_half + (dt/2) f_o / m``; ``sh`` is the image's velocity shift.
    """
    dvx = (vx[i] + hdt_inv_m * fo_x[i]) - (vx[j] + hdt_inv_m * fo_x[j]) + sh
    dvy = (vy[i] + hdt_inv_m * fo_y[i]) - (vy[j] + hdt_inv_m * fo_y[j])
    r = math.sqrt(r2)
    delta = 1.0 - r
    vn = (dvx * dx + dvy * dy) / r
    fn = (k_n * delta - eta_n * vn) / r
    return fn * dx, fn * dy, delta


@njit(cache=True, inline="always")
def _pair_segment(
    x,
    y,
    vx,
    vy,
    fo_x,
    fo_y,
    fn_x,
    fn_y,
    flag,
    tl,
    tc,
    split,
    pair_i,
    pair_j,
    p0,
    p1,
    L,
    s,
    U,
    k_n,
    eta_n,
    hdt_inv_m,
    cp,
    ncp,
):
    """Contact forces of pairs ``p0 .. p1-1`` added to ``fn``; returns the largest overlap.

    ``f_n = k_n delta - eta_n delta_dot`` along the centre line (``delta = 1 - r``, paper
    Sec. III A) with the predicted velocities ``w = v_half + (dt/2) f_old / m``.  Disks that
    get a force are recorded (``flag``, ``tl``, ``tc``) so kicks and clearing stay sparse;
    the contacting pairs are appended to ``cp`` (count ``ncp[0]``) for the corrector.
    """
    half = 0.5 * L
    omax = 0.0
    for p in range(p0, p1):
        i = pair_i[p]
        j = pair_j[p]
        dx = x[i] - x[j]
        dy = y[i] - y[j]
        dx, dy, sh = _min_image(dx, dy, 0.0, L, half, s, U)
        r2 = dx * dx + dy * dy
        if r2 < 1.0:
            cx, cy, delta = _contact_force(
                vx, vy, fo_x, fo_y, i, j, dx, dy, sh, r2, k_n, eta_n, hdt_inv_m
            )
            fn_x[i] += cx
            fn_y[i] += cy
            fn_x[j] -= cx
            fn_y[j] -= cy
            _touch(i, flag, tl, tc, split)
            _touch(j, flag, tl, tc, split)
            cp[ncp[0]] = p
            ncp[0] += 1
            if delta > omax:
                omax = delta
    return omax


@njit(cache=True, inline="always")
def _correct_contacts(
    x, y, vx, vy, fp_x, fp_y, fc_x, fc_y, cp, ncp, pair_i, pair_j, L, s, U, k_n, eta_n, hdt_inv_m
):
    """Corrector pass: the contacts ``cp[:ncp]`` again, with ``w = v_half + (dt/2) f_pred / m``.

    Same pairs in the same (canonical) order as the predictor pass, so the sums per disk keep
    their order; forces go to ``fc``.
    """
    half = 0.5 * L
    for q in range(ncp):
        p = cp[q]
        i = pair_i[p]
        j = pair_j[p]
        dx, dy, sh = _min_image(x[i] - x[j], y[i] - y[j], 0.0, L, half, s, U)
        r2 = dx * dx + dy * dy
        cx, cy, _ = _contact_force(vx, vy, fp_x, fp_y, i, j, dx, dy, sh, r2, k_n, eta_n, hdt_inv_m)
        fc_x[i] += cx
        fc_y[i] += cy
        fc_x[j] -= cx
        fc_y[j] -= cy


@njit(cache=True)
def pair_forces(
    x, y, vx, vy, fo_x, fo_y, fn_x, fn_y, pair_i, pair_j, meta, L, s, U, k_n, eta_n, hdt_inv_m
):
    """All contact forces in the canonical order (serial); returns the largest overlap."""
    n = x.size
    split = n // 2
    flag = np.zeros(n, dtype=np.int8)
    tl = np.empty(n, dtype=np.int32)
    tc = np.zeros(2, dtype=np.int64)
    cp = np.empty(max(pair_i.size, 1), dtype=np.int64)
    ncp = np.zeros(1, dtype=np.int64)
    omax = 0.0
    for seg in range(3):
        p0 = 0 if seg == 0 else meta[META_SEG1 + seg - 1]
        p1 = meta[META_SEG1 + seg] if seg < 2 else meta[META_NPAIRS]
        o = _pair_segment(
            x,
            y,
            vx,
            vy,
            fo_x,
            fo_y,
            fn_x,
            fn_y,
            flag,
            tl,
            tc,
            split,
            pair_i,
            pair_j,
            p0,
            p1,
            L,
            s,
            U,
            k_n,
            eta_n,
            hdt_inv_m,
            cp,
            ncp,
        )
        omax = max(omax, o)
    return omax


@njit(cache=True)
def _list_forced(fx, fy, flag, tl, tc, split):
    """Rebuild the sparse list of disks with a non-zero force (ascending, per block)."""
    n = fx.size
    tc[0] = 0
    tc[1] = 0
    for i in range(n):
        flag[i] = 0
        if fx[i] != 0.0 or fy[i] != 0.0:
            _touch(i, flag, tl, tc, split)


def _advance_impl(
    x,
    y,
    vx,
    vy,
    fx,
    fy,
    gx,
    gy,
    ids,
    pair_i,
    pair_j,
    cell_count,
    cell_members,
    meta,
    fmeta,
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
    corrector,
):
    """Advance the state by ``nsteps`` velocity-Verlet steps starting at step ``step0``.

    State convention at a step boundary ``n``: ``x, y`` positions, ``vx, vy`` the half-step
    velocities ``v(t_n - dt/2)``, ``fx, fy`` the contact forces at ``t_n``; the velocity at
    ``t_n`` is *defined* as ``v = vx + (dt/2) fx / m`` (this is what snapshots store).  Arrays
    are modified in place; ``gx, gy`` are a second force buffer, zero on entry and on return.
    The pair list, ``meta`` and ``fmeta`` (``META_*``, ``FMETA_*``; set
    ``meta[META_BUILD_STEP] = -1`` to force a build) persist between calls.

    Contacts are rare in a granular gas, so the kicks and the clearing of force buffers run
    over the sparse list of disks that have a force; the dense per-step work is the drift.

    The dashpot needs the velocity at ``t_{n+1}``, which velocity Verlet only knows after the
    forces.  The predictor ``w = v(n+1/2) + (dt/2) f(n) / m`` leaves a dissipation error of
    +1.0 % per collision at ``t_c/20`` (mean over impact parameters); with ``corrector`` the
    forces are evaluated a second time with ``w = v(n+1/2) + (dt/2) f_pred(n+1) / m`` (same
    contacts, same canonical order), which brings it to -0.1 % (docs/dem.md).

    Returns
    -------
    status : int
        ``STATUS_OK``, or ``STATUS_NONFINITE`` / ``STATUS_OVERLAP`` (blow-up at
        ``meta[META_FAIL_STEP]``; the state is then invalid).
    step : int
        The step reached.
    max_overlap : float
        Largest overlap at the last force evaluation (units ``d``).
    pair_i, pair_j : ndarray of int32
        The pair arrays (new, larger ones if the list outgrew the old ones).
    """
    n = x.size
    split = n // 2
    half = 0.5 * L
    hdt = 0.5 * dt
    inv_m = 1.0 / mass
    hdt_inv_m = hdt * inv_m
    inv_L = 1.0 / L
    y_top = np.nextafter(L, 0.0)
    eps = U / L
    step = step0
    omax = 0.0
    fo_x, fo_y, fn_x, fn_y = fx, fy, gx, gy
    flag_o = np.zeros(n, dtype=np.int8)
    flag_n = np.zeros(n, dtype=np.int8)
    tl_o = np.empty(n, dtype=np.int32)
    tl_n = np.empty(n, dtype=np.int32)
    tc_o = np.zeros(2, dtype=np.int64)
    tc_n = np.zeros(2, dtype=np.int64)
    hx = np.zeros(n)
    hy = np.zeros(n)
    cp = np.empty(max(pair_i.size, 1), dtype=np.int64)
    ncp = np.zeros(1, dtype=np.int64)
    _list_forced(fo_x, fo_y, flag_o, tl_o, tc_o, split)
    swapped = False
    status = STATUS_OK
    for _it in range(nsteps):
        # -- step-count-determined reordering (canonical, hence reproducible)
        if reorder_every > 0 and step % reorder_every == 0 and meta[META_LAST_REORDER] != step:
            reorder_by_cell(x, y, vx, vy, fo_x, fo_y, ids, L, rc)
            _list_forced(fo_x, fo_y, flag_o, tl_o, tc_o, split)
            meta[META_LAST_REORDER] = step
            meta[META_BUILD_STEP] = -1
        # -- sparse kicks of the disks with a force: v(n+1/2) = (v(n-1/2) + dt/2 a) + dt/2 a
        for blk in range(2):
            base = blk * split
            for q in range(tc_o[blk]):
                i = tl_o[base + q]
                axi = fo_x[i] * inv_m
                ayi = fo_y[i] * inv_m
                vx[i] = (vx[i] + hdt * axi) + hdt * axi
                vy[i] = (vy[i] + hdt * ayi) + hdt * ayi
        # -- rebuild if the bound after this step could break the rule (or no list)
        vcap = fmeta[FMETA_VCAP]
        bound_next = fmeta[FMETA_BOUND] + dt * (vcap + eps * fmeta[FMETA_BOUND])
        gamma_next = eps * ((step + 1 - meta[META_BUILD_STEP]) * dt)
        force_post = False
        if meta[META_BUILD_STEP] < 0 or not list_still_valid(bound_next, gamma_next, rc):
            s_now = lees_edwards_offset(step, dt, U, L)
            status, pair_i, pair_j = build_list(
                x,
                y,
                vx,
                vy,
                step,
                L,
                s_now,
                U,
                rc,
                pair_i,
                pair_j,
                cell_count,
                cell_members,
                meta,
                fmeta,
            )
            if status != STATUS_OK:
                meta[META_FAIL_STEP] = step
                break
            vcap = fmeta[FMETA_VCAP]
            bound_next = dt * vcap
            # a disk so fast that even a fresh list cannot cover one step: rebuild after it
            force_post = not list_still_valid(bound_next, eps * dt, rc)
        vcap2 = vcap * vcap

        # -- dense drift + speed-cap check + out-of-box count (vectorised), then a rare
        #    serial pass applying the boundary maps to the disks that left the box
        s_new = lees_edwards_offset(step + 1, dt, U, L)
        over_cap = 0
        outside = 0
        for i in prange(n):
            vxh = vx[i]
            vyh = vy[i]
            yi = y[i]
            vp = vxh - eps * (yi - half)
            if not (vp * vp + vyh * vyh <= vcap2):
                over_cap += 1
            xi = x[i] + dt * vxh
            yi = yi + dt * vyh
            u = yi * inv_L
            w = xi * inv_L
            if not (u >= 0.0 and u < 1.0 and w >= 0.0 and w < 1.0):
                outside += 1
            x[i] = xi
            y[i] = yi
        if outside > 0:
            for i in range(n):
                xi = x[i]
                yi = y[i]
                u = yi * inv_L
                w = xi * inv_L
                if u >= 0.0 and u < 1.0 and w >= 0.0 and w < 1.0:
                    continue
                cross = np.floor(u)  # +1 left through the top, -1 through the bottom
                yi -= cross * L
                xi -= cross * s_new
                yi = min(max(yi, 0.0), y_top)
                xi -= L * np.floor(xi * inv_L)
                xi = min(max(xi, 0.0), y_top)
                x[i] = xi
                y[i] = yi
                vx[i] -= cross * U
        step += 1
        fmeta[FMETA_BOUND] = bound_next

        if over_cap > 0 or force_post:  # the bound does not hold: rebuild at the new positions
            status, pair_i, pair_j = build_list(
                x,
                y,
                vx,
                vy,
                step,
                L,
                s_new,
                U,
                rc,
                pair_i,
                pair_j,
                cell_count,
                cell_members,
                meta,
                fmeta,
            )
            if status != STATUS_OK:
                meta[META_BUILD_STEP] = -1
                meta[META_FAIL_STEP] = step
                break

        # -- contact forces at the new positions: block 0, block 1, then cross-block pairs
        seg1 = meta[META_SEG1]
        seg2 = meta[META_SEG2]
        tc_n[0] = 0
        tc_n[1] = 0
        ncp[0] = 0
        if cp.size < pair_i.size:  # the list grew at a rebuild
            cp = np.empty(pair_i.size, dtype=np.int64)
        o01 = 0.0
        for blk in range(2):  # serial: a second parallel region per step costs more
            p0 = 0 if blk == 0 else seg1
            p1 = seg1 if blk == 0 else seg2
            o = _pair_segment(
                x,
                y,
                vx,
                vy,
                fo_x,
                fo_y,
                fn_x,
                fn_y,
                flag_n,
                tl_n,
                tc_n,
                split,
                pair_i,
                pair_j,
                p0,
                p1,
                L,
                s_new,
                U,
                k_n,
                eta_n,
                hdt_inv_m,
                cp,
                ncp,
            )
            o01 = max(o01, o)
        o2 = _pair_segment(
            x,
            y,
            vx,
            vy,
            fo_x,
            fo_y,
            fn_x,
            fn_y,
            flag_n,
            tl_n,
            tc_n,
            split,
            pair_i,
            pair_j,
            seg2,
            meta[META_NPAIRS],
            L,
            s_new,
            U,
            k_n,
            eta_n,
            hdt_inv_m,
            cp,
            ncp,
        )
        omax = max(o01, o2)
        # -- corrector: the dashpot again, with the velocities predicted from the new forces
        #    (w = v_half + dt/2 f_pred / m); same contacts (positions unchanged), same order
        if corrector:
            _correct_contacts(
                x,
                y,
                vx,
                vy,
                fn_x,
                fn_y,
                hx,
                hy,
                cp,
                ncp[0],
                pair_i,
                pair_j,
                L,
                s_new,
                U,
                k_n,
                eta_n,
                hdt_inv_m,
            )
            for blk in range(2):
                base = blk * split
                for q in range(tc_n[blk]):
                    i = tl_n[base + q]
                    fn_x[i] = hx[i]
                    fn_y[i] = hy[i]
                    hx[i] = 0.0
                    hy[i] = 0.0
        # -- clear the old buffer sparsely, then swap old and new
        for blk in range(2):
            base = blk * split
            for q in range(tc_o[blk]):
                i = tl_o[base + q]
                fo_x[i] = 0.0
                fo_y[i] = 0.0
                flag_o[i] = 0
        fo_x, fo_y, fn_x, fn_y = fn_x, fn_y, fo_x, fo_y
        flag_o, flag_n = flag_n, flag_o
        tl_o, tl_n = tl_n, tl_o
        tc_o, tc_n = tc_n, tc_o
        swapped = not swapped
        if not (omax <= overlap_bound):
            meta[META_FAIL_STEP] = step
            status = STATUS_OVERLAP
            break
    if swapped:  # the current forces live in the second buffer: copy back, clear it
        for i in range(n):
            fx[i] = fo_x[i]
            fy[i] = fo_y[i]
            fo_x[i] = 0.0
            fo_y[i] = 0.0
    return status, step, omax, pair_i, pair_j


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
def brute_force_forces(x, y, wx, wy, L, s, U, k_n, eta_n):
    """All-pairs reference for the contact forces (O(N^2); tests only).

    Sums each disk's contacts in the kernel's canonical order: partners in its own index block
    ascending, then partners in the other block ascending (module docstring).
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
