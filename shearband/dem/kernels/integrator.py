"""The velocity-Verlet integrator: many time steps inside one compiled call.

:func:`advance_serial` runs ``nsteps`` steps (kicks, list rebuilds
by the rule of :mod:`.neighbours`, drift with the Lees-Edwards boundary maps of
:mod:`.geometry`, forces of :mod:`.forces`, the dashpot corrector); Python only regains control
for snapshots, observables, checkpoints and progress.

Integrator
----------
Velocity Verlet; the dashpot needs the velocity at the new time, which is predicted as
``w = v(t) + dt a(t)`` (equivalently ``v(t + dt/2) + dt/2 a(t)``) and corrected once with the
predicted forces (``corrector``).  This keeps the restitution error at ``dt = t_c/100``
below 1e-4 (``shearband bench dem --accuracy``).

Two threads
-----------
:func:`.team.advance_team` runs the same steps on two threads with the same bits (see there).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from .edges import EDGE_BAND_SKINS
from .forces import TC_STRIDE, _correct_contacts, _list_forced, _near_segment, class_range
from .geometry import lees_edwards_offset
from .meta import (
    FMETA_BOUND,
    FMETA_VCAP,
    META_BUILD_STEP,
    META_FAIL_STEP,
    META_LAST_REORDER,
    META_NPAIRS,
    STATUS_OK,
    STATUS_OVERLAP,
)
from .near import _near_refresh
from .neighbours import REORDER_CELL, build_list, list_still_valid, reorder_by_cell
from .steps import (
    _clear_block,
    _drift_with_maps,
    _kick_block,
    _take_corrected_block,
    _unmanaged_arrays,
)


class ParticleArrays(NamedTuple):
    """The particle state the kernels change in place (float64, ``ids`` int64, length N).

    ``x, y`` positions (``d``), ``vx, vy`` half-step velocities (``U/2``), ``fx, fy`` the
    contact forces at the current step, ``gx, gy`` a second force buffer (zero between
    calls), ``ids`` the particle id of each row (rows are reordered for locality).
    """

    x: np.ndarray
    y: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    fx: np.ndarray
    fy: np.ndarray
    gx: np.ndarray
    gy: np.ndarray
    ids: np.ndarray


class ListArrays(NamedTuple):
    """The neighbour list and the bookkeeping kept between calls (:mod:`.meta`).

    ``pair_i, pair_j`` (int32, a capacity that may grow: the kernel returns the arrays in
    use), ``cell_count`` (int32, ``nc^2 + 1``), ``cell_members`` (int32, N), ``meta``
    (int64, ``META_SIZE``), ``fmeta`` (float64, ``FMETA_SIZE``).
    """

    pair_i: np.ndarray
    pair_j: np.ndarray
    cell_count: np.ndarray
    cell_members: np.ndarray
    meta: np.ndarray
    fmeta: np.ndarray


class StepParameters(NamedTuple):
    """The fixed parameters of a run in the paper's units.

    ``dt`` (``2d/U``), ``box_length`` (``d``), ``shear_velocity`` (``U/2``), ``k_n``,
    ``eta_n`` and ``mass`` of the contact law, ``cutoff`` the list radius ``1 + skin``
    (``d``), ``overlap_bound`` (``d``), ``reorder_every`` (steps, 0: never), ``corrector``.
    """

    dt: float
    box_length: float
    shear_velocity: float
    k_n: float
    eta_n: float
    mass: float
    cutoff: float
    overlap_bound: float
    reorder_every: int
    corrector: bool


@njit(cache=True, nogil=True)
def advance_serial(particles, lists, params, step0, nsteps):
    """Advance the state by ``nsteps`` velocity-Verlet steps on one thread.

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
    dt, L, U, k_n, eta_n, mass, rc, overlap_bound, reorder_every, corrector = params
    pair_i_own, pair_j_own = lists.pair_i, lists.pair_j  # handed back unless the list grew
    views, list_views = _unmanaged_arrays(particles, lists)  # no reference counting
    x, y, vx, vy, fx, fy, gx, gy, ids = views
    pair_i, pair_j, cell_count, cell_members, meta, fmeta = list_views
    state = (x, y, vx, vy)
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
    tl_o = np.empty(2 * n, dtype=np.int32)
    tl_n = np.empty(2 * n, dtype=np.int32)
    tc_o = np.zeros(2 * TC_STRIDE, dtype=np.int64)
    tc_n = np.zeros(2 * TC_STRIDE, dtype=np.int64)
    hx = np.zeros(n)
    hy = np.zeros(n)
    cp = np.empty(max(pair_i.size, 1), dtype=np.int64)
    ncp = np.zeros(1, dtype=np.int64)
    # the near list (.near; step, bound, radius at its refresh), refreshed at the first pair
    # pass, and the edge list (.edges; end, stale, step, bound), refreshed at the first drift
    near = np.empty(max(pair_i.size, 1), dtype=np.int32)
    near_ends = np.zeros(3, dtype=np.int64)
    near_state = (0, 0.0, rc)
    near_stale = True
    edge_band = EDGE_BAND_SKINS * (rc - 1.0)
    edge = np.empty(n, dtype=np.int32)
    edges = (0, True, 0, 0.0)
    _list_forced(fo_x, fo_y, flag_o, tl_o, tc_o, split)
    swapped = False
    status = STATUS_OK
    for _it in range(nsteps):
        # -- step-count-determined reordering (canonical, hence reproducible)
        if reorder_every > 0 and step % reorder_every == 0 and meta[META_LAST_REORDER] != step:
            reorder_by_cell(x, y, vx, vy, fo_x, fo_y, ids, L, REORDER_CELL)
            _list_forced(fo_x, fo_y, flag_o, tl_o, tc_o, split)
            meta[META_LAST_REORDER] = step
            meta[META_BUILD_STEP] = -1
        # -- sparse kicks of the disks with a force: v(n+1/2) = (v(n-1/2) + dt/2 a) + dt/2 a,
        #    each kicked disk tested against the speed cap less the shear term (neighbours)
        vcap = fmeta[FMETA_VCAP]
        bound = fmeta[FMETA_BOUND]
        lim = vcap - eps * bound
        lim2 = lim * lim if lim > 0.0 else -1.0
        over_cap = 0
        for blk in range(2):
            over_cap += _kick_block(
                blk, (tl_o, tc_o, n), fo_x, fo_y, vx, vy, hdt, inv_m, (y, eps, half, lim2)
            )
        # -- rebuild if the bound after this step could break the rule (or no list)
        bound_next = bound + dt * vcap
        gamma_next = eps * ((step + 1 - meta[META_BUILD_STEP]) * dt)
        force_post = False
        if meta[META_BUILD_STEP] < 0 or not list_still_valid(bound_next, gamma_next, rc):
            s_now = lees_edwards_offset(step, dt, U, L)
            lst = (pair_i, pair_j, cell_count, cell_members, meta, fmeta)
            status, pair_i, pair_j = build_list(state, step, (L, s_now, U, rc), lst)
            if status != STATUS_OK:
                meta[META_FAIL_STEP] = step
                break
            near_stale = True
            edges = (edges[0], True, edges[2], edges[3])
            vcap = fmeta[FMETA_VCAP]
            bound = 0.0
            bound_next = dt * vcap
            over_cap = 0  # the fresh cap holds every speed after the kicks
            # a disk so fast that even a fresh list cannot cover one step: rebuild after it
            force_post = not list_still_valid(bound_next, eps * dt, rc)

        # -- dense drift (vectorised), then the boundary maps of the disks that left the box:
        #    the edge list's disks (.edges), or every disk after a speed-cap breach
        s_new = lees_edwards_offset(step + 1, dt, U, L)
        geo = (L, inv_L, s_new, y_top)
        edges = _drift_with_maps(
            state, 0, n, dt, geo, U, over_cap, edge, edges,
            (bound, bound_next, step, eps, edge_band),
        )  # fmt: skip
        step += 1
        fmeta[FMETA_BOUND] = bound_next

        if over_cap > 0 or force_post:  # the bound does not hold: rebuild at the new positions
            lst = (pair_i, pair_j, cell_count, cell_members, meta, fmeta)
            status, pair_i, pair_j = build_list(state, step, (L, s_new, U, rc), lst)
            if status != STATUS_OK:
                meta[META_BUILD_STEP] = -1
                meta[META_FAIL_STEP] = step
                break
            near_stale = True
            edges = (edges[0], True, edges[2], edges[3])

        # -- contact forces at the new positions, classes 0, 2, 1 (.forces: every disk's
        #    contacts in increasing partner index)
        npairs = meta[META_NPAIRS]
        tc_n[0] = 0
        tc_n[TC_STRIDE] = 0
        ncp[0] = 0
        if cp.size < pair_i.size:  # the list grew at a rebuild
            cp = np.empty(pair_i.size, dtype=np.int64)
            near = np.empty(pair_i.size, dtype=np.int32)
        refresh, near_state = _near_refresh(
            near_state, near_stale, fmeta[FMETA_BOUND], step, dt, eps, rc, fmeta[FMETA_VCAP]
        )
        near_stale = False
        rn = near_state[2]
        forces = (fo_x, fo_y, fn_x, fn_y)
        touched = (flag_n, tl_n, tc_n, n)
        law = (L, s_new, U, k_n, eta_n, hdt_inv_m)
        omax = 0.0
        for c in (0, 2, 1):
            p0, p1 = class_range(meta, c)
            o = _near_segment(
                state, forces, touched, (pair_i, pair_j, p0, p1),
                (near, near_ends, c, refresh, rn * rn), law, cp, ncp, -1,
            )  # fmt: skip
            omax = max(omax, o)
        # -- corrector: the dashpot again, with the velocities predicted from the new forces
        #    (w = v_half + dt/2 f_pred / m); same contacts (positions unchanged), same order
        if corrector:
            _correct_contacts(
                state, (fn_x, fn_y, hx, hy), cp, ncp[0], (pair_i, pair_j, npairs), law, 0
            )
            for blk in range(2):
                _take_corrected_block(blk, (tl_n, tc_n, n), fn_x, fn_y, hx, hy)
        # -- clear the old buffer sparsely, then swap old and new
        for blk in range(2):
            _clear_block(blk, (tl_o, tc_o, n), fo_x, fo_y, flag_o)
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
    if pair_i.size == pair_i_own.size:  # not grown: the caller's arrays, not the views
        return status, step, omax, pair_i_own, pair_j_own
    return status, step, omax, pair_i, pair_j


#: Fewest disks for which ``threads >= 2`` runs the two-thread kernel
#: (:func:`.team.advance_team`; below it the serial kernel runs: the same bits).  Set from a
#: measurement on an idle machine: ``shearband bench dem --raw --sizes ...`` prints the
#: smallest size from which two threads paid at every larger benchmarked size.
PARALLEL_MIN_PARTICLES: int = 8192


def effective_threads(threads: int, n: int) -> int:
    """Threads the kernel really uses for ``threads`` requested and ``n`` disks (1 or 2).

    Parameters
    ----------
    threads, n : int
        Threads requested, number of disks.

    Returns
    -------
    int
        1 below :data:`PARALLEL_MIN_PARTICLES` disks or for ``threads <= 1``, else 2 (the
        kernel splits the disks into two index blocks).
    """
    return 1 if threads <= 1 or n < PARALLEL_MIN_PARTICLES else 2
