r"""The two-thread DEM kernel: the serial kernel's steps on two threads, the same bits.

:func:`advance_team` runs ``nsteps`` steps of :func:`.integrator.advance_serial` with the
work of each step split between two threads that run the whole step loop concurrently
(:func:`team_steps`, compiled ``nogil``; thread 0 is the calling thread, thread 1 a worker
thread of :mod:`concurrent.futures`) and meet at a spinning barrier (:mod:`.sync`) two or
three times a step instead of opening a parallel region.

Why the result is the serial kernel's, bit for bit
--------------------------------------------------
The serial kernel already splits the disks into two index blocks ``[0, N/2)`` and
``[N/2, N)`` and sums the forces in a canonical order (:mod:`.forces`): for a disk, its
contacts inside its block in list order, then its contacts across the blocks in list order.
Thread ``b`` owns block ``b`` and is the only one to write any of its disks' entries:

* it kicks, drifts and folds its own disks (the serial arithmetic, disk by disk);
* it evaluates the pairs inside its block (pair class ``b``), and then *every* cross-block
  pair (class 2, where ``i`` is in block 0 and ``j`` in block 1): both threads compute the
  same contact force from the same inputs, thread 0 adds it to ``i`` and thread 1 subtracts
  it from ``j``.  Each disk therefore receives exactly the serial kernel's additions in the
  serial order;
* its sparse lists (disks with a force, contacts for the corrector) are the serial
  kernel's per-block lists;
* decisions (rebuild, reorder, blow-up) depend only on values both threads compute
  identically, or on the two threads' partial results exchanged at a barrier (speed-cap
  breaches, largest overlap) and combined in a fixed order.

Barriers a step: after the drift (the pair pass reads every position), after the
predictor pass when a cross-block contact exists (the corrector reads the other block's
predicted force), and after the corrector (before a thread overwrites its forces and
positions, which the other one may still read).  A reorder (thread 0 permutes every array)
and a list build (:mod:`.team_build`) add their own.  If the list outgrows its arrays, thread
1 leaves and thread 0 finishes the call alone, which is the serial kernel.

Reproducibility rule: for two threads the result is bit-identical to the serial kernel (and
so to any mix of the two kernels over a run; ``tests/dem/test_team.py``).
"""

from __future__ import annotations

import atexit
from concurrent.futures import ThreadPoolExecutor
from typing import NamedTuple

import numpy as np
from numba import njit

from .balance import BALANCE_EVERY, balanced_split
from .edges import EDGE_BAND_SKINS
from .forces import (
    TC_STRIDE,
    _correct_contacts,
    _near_segment,
)
from .geometry import lees_edwards_offset
from .meta import (
    FMETA_BOUND,
    FMETA_VCAP,
    META_BUILD_STEP,
    META_FAIL_STEP,
    META_LAST_REORDER,
    META_NPAIRS,
    META_SEG1,
    META_SEG2,
    META_SPLIT,
    STATUS_OK,
    STATUS_OVERLAP,
)
from .near import _near_refresh
from .neighbours import REORDER_CELL, build_list, list_still_valid, reorder_by_cell
from .steps import (
    _clear_block,
    _drift_with_maps,
    _kick_block,
    _list_forced_block,
    _take_corrected_block,
    _unmanaged_arrays,
)
from .sync import SYNC_STRIDE, barrier, cycle_count, raise_abort, sync_size, unmanaged
from .team_build import (
    EXCHANGE_SIZE,
    TEAM_ABORTED,
    TEAM_GROW,
    team_build,
)

# values a thread posts on its own barrier line (sync[SYNC_STRIDE * (tid + 1) + k]) before a
# barrier, read by the other after it: the barrier's cache-line transfer carries them along.
# Each slot is written once a step, and another barrier lies between two writes of a slot.
_V_OVER_CAP = 1  # speed-cap breaches of the drift (int)
_V_OMAX = 2  # largest overlap of the pair pass (float, through a float64 view)
_V_BUSY = 3  # cycles of measured work since the last balancing (int)


class TeamWork(NamedTuple):
    """The arrays the two threads of a call share besides the state (one call's scratch).

    ``sync`` (:func:`.sync.sync_size`), ``xi`` / ``xf`` the int64 / float64 exchange arrays,
    ``flag_a, flag_b`` (int8, N), ``tl_a, tl_b`` (int32, 2N) and ``tc_a, tc_b`` (int64,
    ``2 TC_STRIDE``) the sparse lists of disks with a force (old and new), ``hx, hy`` the
    corrector's buffer (N, zero), ``cps`` (int64, ``(2, capacity)``) and ``ncps`` (int64) each
    block's contacts, ``bi, bj`` (int32, ``(2, capacity)``) each thread's build buffer,
    ``count1`` (int32, cells + 1) and ``key`` (int32, N) the cell sort's scratch.
    """

    sync: np.ndarray
    xi: np.ndarray
    xf: np.ndarray
    flag_a: np.ndarray
    flag_b: np.ndarray
    tl_a: np.ndarray
    tl_b: np.ndarray
    tc_a: np.ndarray
    tc_b: np.ndarray
    hx: np.ndarray
    hy: np.ndarray
    cps: np.ndarray
    ncps: np.ndarray
    bi: np.ndarray
    bj: np.ndarray
    count1: np.ndarray
    key: np.ndarray


def team_work(n: int, capacity: int, cells: int) -> TeamWork:
    """Fresh scratch arrays for a call on ``n`` disks and a pair list of ``capacity`` entries.

    Parameters
    ----------
    n : int
        Number of disks.
    capacity : int
        Size of the pair arrays.
    cells : int
        Number of cells of the cell list (``cell_count`` has one more entry).

    Returns
    -------
    TeamWork
    """
    cap = max(int(capacity), 1)
    return TeamWork(
        sync=np.zeros(sync_size(2), dtype=np.int64),
        xi=np.zeros(EXCHANGE_SIZE, dtype=np.int64),
        xf=np.zeros(EXCHANGE_SIZE),
        flag_a=np.zeros(n, dtype=np.int8),
        flag_b=np.zeros(n, dtype=np.int8),
        tl_a=np.empty(2 * n, dtype=np.int32),
        tl_b=np.empty(2 * n, dtype=np.int32),
        tc_a=np.zeros(2 * TC_STRIDE, dtype=np.int64),
        tc_b=np.zeros(2 * TC_STRIDE, dtype=np.int64),
        hx=np.zeros(n),
        hy=np.zeros(n),
        cps=np.empty((2, cap), dtype=np.int64),
        ncps=np.zeros(2 * 16, dtype=np.int64),
        bi=np.empty((2, cap), dtype=np.int32),
        bj=np.empty((2, cap), dtype=np.int32),
        count1=np.empty(int(cells) + 1, dtype=np.int32),
        key=np.empty(n, dtype=np.int32),
    )


@njit(cache=True, inline="always")
def _build(state, step, geometry, lists, team, buffers, generation, solo, split):
    """The list build of a step: on both threads, or on thread 0 alone (``solo``).

    A team build that outgrows the arrays (:data:`.team_build.TEAM_GROW`) sends thread 1 away
    (the caller returns) and makes thread 0 ``solo``, which then builds with the serial
    build (growing the arrays; split at ``N/2``).  Returns ``(status, generation, pair_i,
    pair_j, (seg1, seg2, npairs, vcap), solo, split)``.
    """
    pair_i, pair_j, _, _, meta, fmeta = lists
    st = STATUS_OK
    built = (0, 0, 0, 0.0)
    if not solo:
        st, generation, seg1, seg2, npairs, vcap = team_build(
            state, step, geometry, lists, team, buffers, generation, split
        )
        built = (seg1, seg2, npairs, vcap)
        if st == TEAM_GROW:
            if team[0] == 1:
                return st, generation, pair_i, pair_j, built, solo, split
            solo = True
    if solo:
        st, pair_i, pair_j = build_list(state, step, geometry, lists)
        built = (meta[META_SEG1], meta[META_SEG2], meta[META_NPAIRS], fmeta[FMETA_VCAP])
        split = meta[META_SPLIT]
    return st, generation, pair_i, pair_j, built, solo, split


@njit(cache=True, nogil=True)
def team_steps(particles, lists, params, step0, nsteps, tid, nthreads, work, balance=True):
    """Thread ``tid``'s part of ``nsteps`` steps of the serial kernel (module docstring).

    Both threads call it with the same state at the same time (:func:`advance_team`).

    Parameters
    ----------
    particles : ParticleArrays
        The shared state (``d``, ``U/2``), advanced in place.
    lists : ListArrays
        The shared neighbour list and bookkeeping; thread 0 alone writes ``meta``/``fmeta``.
    params : StepParameters
        The run's fixed parameters.
    step0, nsteps : int
        The current step and the number of steps to run.
    tid : int
        0 or 1.
    nthreads : int
        2, or 1: thread 0 runs both blocks without barriers (the serial kernel's steps).
    work : TeamWork
        The call's shared scratch (:func:`team_work`).
    balance : bool
        Move the split at each list build to even out the threads' measured work
        (:mod:`.balance`); False: split at ``N/2`` (the same bits either way).

    Returns
    -------
    status : int
        As :func:`.integrator.advance_serial`, or :data:`.team_build.TEAM_ABORTED`; thread 1
        returns :data:`.team_build.TEAM_GROW` when it left a call that thread 0 finished.
    step : int
        The step reached.
    max_overlap : float
        Largest overlap at the last force evaluation (``d``).
    pair_i, pair_j : ndarray of int32
        The pair arrays in use (thread 0's are authoritative).
    """
    dt, L, U, k_n, eta_n, mass, rc, overlap_bound, reorder_every, corrector = params
    sync, xi, xf, flag_o, flag_n, tl_o, tl_n, tc_o, tc_n, hx, hy, cps, ncps, bi, bj, count1, key = (
        work
    )
    # every array both threads touch, as views without reference counting (sync.unmanaged):
    # the step loop's tuples, slices and swaps then move no shared cache line
    pair_i_own, pair_j_own = lists.pair_i, lists.pair_j  # handed back unless the list grew
    views, list_views = _unmanaged_arrays(particles, lists)
    x, y, vx, vy, fx, fy, gx, gy, ids = views
    pair_i, pair_j, cell_count, cell_members, meta, fmeta = list_views
    sync, xi, xf = unmanaged(sync), unmanaged(xi), unmanaged(xf)
    flag_o, flag_n = unmanaged(flag_o), unmanaged(flag_n)
    tl_o, tl_n = unmanaged(tl_o), unmanaged(tl_n)
    tc_o, tc_n, hx, hy = unmanaged(tc_o), unmanaged(tc_n), unmanaged(hx), unmanaged(hy)
    cps, ncps, bi, bj = unmanaged(cps), unmanaged(ncps), unmanaged(bi), unmanaged(bj)
    count1, key = unmanaged(count1), unmanaged(key)
    syncf = sync.view(np.float64)  # the float values posted on the barrier lines
    state = (x, y, vx, vy)
    n = x.size
    half = 0.5 * L
    hdt = 0.5 * dt
    inv_m = 1.0 / mass
    hdt_inv_m = hdt * inv_m
    inv_L = 1.0 / L
    y_top = np.nextafter(L, 0.0)
    eps = U / L
    team = (tid, sync, xi, xf)
    # the bookkeeping, read once; from here on thread 0 alone writes meta and fmeta
    build_step = meta[META_BUILD_STEP]
    last_reorder = meta[META_LAST_REORDER]
    seg1 = meta[META_SEG1]
    seg2 = meta[META_SEG2]
    npairs = meta[META_NPAIRS]
    vcap = fmeta[FMETA_VCAP]
    bound = fmeta[FMETA_BOUND]
    # the split of the list's pair classes (.forces): thread 0 owns the disks below it
    split = meta[META_SPLIT]
    if build_step < 0 or split <= 0 or split >= n:
        split = n // 2
    busy = 0  # cycles of measured work since the last balancing (BALANCE_EVERY)
    fail_step = -1
    # this thread's own near list (.near) and edge list (.edges), as in the serial kernel;
    # private arrays: their reference counts stay on this core
    near = np.empty(max(pair_i.size, 1), dtype=np.int32)
    near_ends = np.zeros(3, dtype=np.int64)
    near_state = (0, 0.0, rc)
    near_stale = True
    edge_band = EDGE_BAND_SKINS * (rc - 1.0)
    edge = np.empty(n, dtype=np.int32)
    edges = (0, True, 0, 0.0)
    gen = 1
    solo = nthreads == 1  # thread 0 alone (or thread 1 left): both blocks on this thread
    if not solo and not barrier(sync, tid, 2, gen):
        return TEAM_ABORTED, step0, 0.0, pair_i_own, pair_j_own
    b_lo = 0 if solo else tid
    b_hi = 2 if solo else tid + 1
    fo_x, fo_y, fn_x, fn_y = fx, fy, gx, gy
    for b in range(b_lo, b_hi):
        _list_forced_block(b, split, fo_x, fo_y, flag_o, tl_o, tc_o)
    step = step0
    omax = 0.0
    swapped = False
    status = STATUS_OK
    for _it in range(nsteps):
        # -- step-count-determined reordering: thread 0 permutes, between two barriers
        if reorder_every > 0 and step % reorder_every == 0 and last_reorder != step:
            if not solo:
                gen += 1
                if not barrier(sync, tid, 2, gen):
                    status = TEAM_ABORTED
                    break
            if tid == 0:
                reorder_by_cell(x, y, vx, vy, fo_x, fo_y, ids, L, REORDER_CELL)
            if not solo:
                gen += 1
                if not barrier(sync, tid, 2, gen):
                    status = TEAM_ABORTED
                    break
            for b in range(b_lo, b_hi):
                _list_forced_block(b, split, fo_x, fo_y, flag_o, tl_o, tc_o)
            last_reorder = step
            build_step = -1
        # -- sparse kicks of this thread's disks with a force, tested against the speed cap
        lim = vcap - eps * bound
        lim2 = lim * lim if lim > 0.0 else -1.0
        over_cap = 0
        for b in range(b_lo, b_hi):
            over_cap += _kick_block(
                b, (tl_o, tc_o, n), fo_x, fo_y, vx, vy, hdt, inv_m, (y, eps, half, lim2)
            )
        # -- rebuild if the bound after this step could break the rule (or no list)
        bound_next = bound + dt * vcap
        gamma_next = eps * ((step + 1 - build_step) * dt)
        force_post = False
        if build_step < 0 or not list_still_valid(bound_next, gamma_next, rc):
            old_split = split
            if not solo:  # balance: the split that evens out the threads' measured work
                sync[SYNC_STRIDE * (tid + 1) + _V_BUSY] = busy  # on the barrier's line
                gen += 1
                if not barrier(sync, tid, 2, gen):
                    status = TEAM_ABORTED
                    break
                b0 = sync[SYNC_STRIDE + _V_BUSY]
                b1 = sync[2 * SYNC_STRIDE + _V_BUSY]
                split = balanced_split(split, n, b0, b1) if balance else n // 2
                busy = 0
            geometry = (L, lees_edwards_offset(step, dt, U, L), U, rc)
            lst = (pair_i, pair_j, cell_count, cell_members, meta, fmeta)
            st, gen, pair_i, pair_j, built, solo, split = _build(
                state, step, geometry, lst, team, (bi, bj, count1, key), gen, solo, split
            )
            if st == TEAM_GROW:  # thread 1 leaves; thread 0 went on alone
                return TEAM_GROW, step, 0.0, pair_i_own, pair_j_own
            seg1, seg2, npairs, vcap = built
            b_lo = 0 if solo else tid
            b_hi = 2 if solo else tid + 1
            if st != STATUS_OK:
                status = st
                if st != TEAM_ABORTED:
                    fail_step = step
                break
            build_step = step
            near_stale = True
            edges = (edges[0], True, edges[2], edges[3])
            if split != old_split:  # this thread's disks changed: list their old forces
                for b in range(b_lo, b_hi):
                    _list_forced_block(b, split, fo_x, fo_y, flag_o, tl_o, tc_o)
            bound = 0.0
            bound_next = dt * vcap
            over_cap = 0  # the fresh cap holds every speed after the kicks
            # a disk so fast that even a fresh list cannot cover one step: rebuild after it
            force_post = not list_still_valid(bound_next, eps * dt, rc)
        # -- drift of this thread's disks, boundary maps
        measure = not solo and step % BALANCE_EVERY == 0
        t_start = cycle_count() if measure else 0
        s_new = lees_edwards_offset(step + 1, dt, U, L)
        lo = 0 if b_lo == 0 else split
        hi = split if b_hi == 1 else n
        geo = (L, inv_L, s_new, y_top)
        edges = _drift_with_maps(
            state, lo, hi, dt, geo, U, over_cap, edge, edges,
            (bound, bound_next, step, eps, edge_band),
        )  # fmt: skip
        if not solo:
            if measure:
                busy += cycle_count() - t_start
            sync[SYNC_STRIDE * (tid + 1) + _V_OVER_CAP] = over_cap  # on the barrier's line
            gen += 1
            if not barrier(sync, tid, 2, gen):
                status = TEAM_ABORTED
                break
            over_cap = sync[SYNC_STRIDE + _V_OVER_CAP] + sync[2 * SYNC_STRIDE + _V_OVER_CAP]
        step += 1
        bound = bound_next
        post_built = over_cap > 0 or force_post
        t_mid = cycle_count() if measure else 0

        if post_built:  # the bound does not hold: rebuild at the new positions
            geometry = (L, s_new, U, rc)
            lst = (pair_i, pair_j, cell_count, cell_members, meta, fmeta)
            st, gen, pair_i, pair_j, built, solo, split = _build(
                state, step, geometry, lst, team, (bi, bj, count1, key), gen, solo, split
            )
            if st == TEAM_GROW:  # thread 1 leaves; thread 0 went on alone
                return TEAM_GROW, step, 0.0, pair_i_own, pair_j_own
            seg1, seg2, npairs, vcap = built
            b_lo = 0 if solo else tid
            b_hi = 2 if solo else tid + 1
            if st != STATUS_OK:
                status = st
                if st != TEAM_ABORTED:
                    fail_step = step
                    build_step = -1
                break
            build_step = step
            near_stale = True
            edges = (edges[0], True, edges[2], edges[3])
            bound = 0.0
            if not solo:  # the other block's pairs must be in the list before the pair pass
                gen += 1
                if not barrier(sync, tid, 2, gen):
                    status = TEAM_ABORTED
                    break

        # -- predictor: this block's pairs, then its side of every cross-block pair
        forces = (fo_x, fo_y, fn_x, fn_y)
        touched = (flag_n, tl_n, tc_n, n)
        law = (L, s_new, U, k_n, eta_n, hdt_inv_m)
        if cps.shape[1] < pair_i.size:  # solo after the list grew
            cps = np.empty((2, pair_i.size), dtype=np.int64)
        if near.size < pair_i.size:  # the list grew
            near = np.empty(pair_i.size, dtype=np.int32)
        refresh, near_state = _near_refresh(near_state, near_stale, bound, step, dt, eps, rc, vcap)
        near_stale = False
        rn = near_state[2]
        omax = 0.0
        ncross = 0
        for b in range(b_lo, b_hi):
            tc_n[b * TC_STRIDE] = 0
        own = 0 if solo else tid  # the contacts go to cps[own]
        cnt = ncps[16 * own : 16 * own + 1]
        cnt[0] = 0
        # the classes in the canonical order (.forces): solo 0, 2, 1 (each pair to both
        # disks); thread 0 classes 0 and 2, thread 1 classes 2 and 1, the cross pairs of
        # class 2 on both threads, each adding to its own disk
        for k in range(3 if solo else 2):
            c = (0 if k == 0 else 2 if k == 1 else 1) if solo else 2 * k if tid == 0 else 2 - k
            side = -1 if solo or c != 2 else tid
            p0 = 0 if c == 0 else (seg1 if c == 1 else seg2)
            p1 = seg1 if c == 0 else (seg2 if c == 1 else npairs)
            q0 = cnt[0]
            o = _near_segment(
                state, forces, touched, (pair_i, pair_j, p0, p1),
                (near, near_ends, c, refresh, rn * rn), law, cps[own], cnt, side,
            )  # fmt: skip
            omax = max(omax, o)
            if c == 2:
                ncross = cnt[0] - q0
        # -- corrector: the dashpot again with w = v_half + dt/2 f_pred / m, own disks only
        if corrector:
            if ncross > 0 and not solo:  # a cross contact reads the other block's f_pred
                if measure and not post_built:  # the wait is not this thread's work
                    busy += cycle_count() - t_mid
                gen += 1
                if not barrier(sync, tid, 2, gen):
                    status = TEAM_ABORTED
                    break
                t_mid = cycle_count() if measure else 0
            # a contact before ``mine`` adds to both disks, one after it to this thread's
            mine = npairs if solo else seg2
            _correct_contacts(
                state, (fn_x, fn_y, hx, hy), cps[own], cnt[0], (pair_i, pair_j, mine), law, own
            )
        if measure and not post_built:
            busy += cycle_count() - t_mid
        if not solo:  # every read of the other block's forces and positions is done
            syncf[SYNC_STRIDE * (tid + 1) + _V_OMAX] = omax
            gen += 1
            if not barrier(sync, tid, 2, gen):
                status = TEAM_ABORTED
                break
            omax = max(syncf[SYNC_STRIDE + _V_OMAX], syncf[2 * SYNC_STRIDE + _V_OMAX])
        for b in range(b_lo, b_hi):
            if corrector:
                _take_corrected_block(b, (tl_n, tc_n, n), fn_x, fn_y, hx, hy)
            _clear_block(b, (tl_o, tc_o, n), fo_x, fo_y, flag_o)  # the old buffer
        fo_x, fo_y, fn_x, fn_y = fn_x, fn_y, fo_x, fo_y
        flag_o, flag_n = flag_n, flag_o
        tl_o, tl_n = tl_n, tl_o
        tc_o, tc_n = tc_n, tc_o
        swapped = not swapped
        if not (omax <= overlap_bound):
            fail_step = step
            status = STATUS_OVERLAP
            break
    if swapped and status != TEAM_ABORTED:
        lo = 0 if b_lo == 0 else split
        hi = split if b_hi == 1 else n
        for i in range(lo, hi):
            fx[i] = fo_x[i]
            fy[i] = fo_y[i]
            fo_x[i] = 0.0
            fo_y[i] = 0.0
    if tid == 0 and status != TEAM_ABORTED:
        meta[META_LAST_REORDER] = last_reorder
        meta[META_BUILD_STEP] = build_step
        fmeta[FMETA_BOUND] = bound
        if fail_step >= 0:
            meta[META_FAIL_STEP] = fail_step
    if pair_i.size == pair_i_own.size:  # not grown: the views of the caller's arrays
        return status, step, omax, pair_i_own, pair_j_own
    return status, step, omax, pair_i, pair_j


_POOL: list[ThreadPoolExecutor] = []


def _worker() -> ThreadPoolExecutor:
    if not _POOL:
        pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="shearband-dem")
        atexit.register(pool.shutdown, wait=False)
        _POOL.append(pool)
    return _POOL[0]


def _second_thread(
    particles, lists, params, step0: int, nsteps: int, work: TeamWork, balance: bool
):
    """Thread 1's part; any failure (even before its first barrier) releases thread 0."""
    try:
        return team_steps(particles, lists, params, step0, nsteps, 1, 2, work, balance)
    except BaseException:
        raise_abort(work.sync)
        raise


def advance_team(particles, lists, params, step0: int, nsteps: int, balance: bool = True):
    """``nsteps`` steps of :func:`.integrator.advance_serial` on two threads, the same bits.

    Parameters
    ----------
    particles : ParticleArrays
        The state (``d``, ``U/2``), advanced in place.
    lists : ListArrays
        The neighbour list and its bookkeeping, updated in place.
    params : StepParameters
        The run's fixed parameters.
    step0, nsteps : int
        The current step and the number of steps to run.
    balance : bool
        Balance the threads' work by moving the split (:mod:`.balance`); False keeps it at
        ``N/2`` (for measuring what the balancing gives; the same bits).

    Returns
    -------
    tuple
        As :func:`.integrator.advance_serial`: status, step, largest overlap, pair arrays.
    """
    work = team_work(particles.x.size, lists.pair_i.size, lists.cell_count.size - 1)
    balance = bool(balance)
    future = _worker().submit(
        _second_thread, particles, lists, params, step0, nsteps, work, balance
    )
    try:
        result = team_steps(particles, lists, params, step0, nsteps, 0, 2, work, balance)
    except BaseException:
        raise_abort(work.sync)
        future.exception()
        raise
    try:
        other = future.result()
    except BaseException:
        raise_abort(work.sync)
        raise
    if result[0] == TEAM_ABORTED or other[0] == TEAM_ABORTED:  # pragma: no cover - defensive
        raise RuntimeError("the two-thread DEM kernel was aborted by its other thread")
    return result


def advance_team_solo(particles, lists, params, step0: int, nsteps: int):
    """:func:`team_steps` on one thread (both blocks, no barrier): the serial kernel's bits.

    Parameters
    ----------
    particles, lists, params, step0, nsteps
        As for :func:`advance_team`.

    Returns
    -------
    tuple
        As :func:`advance_team`.
    """
    work = team_work(particles.x.size, lists.pair_i.size, lists.cell_count.size - 1)
    return team_steps(particles, lists, params, step0, nsteps, 0, 1, work)
