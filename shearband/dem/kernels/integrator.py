"""The velocity-Verlet integrator: many time steps inside one compiled call.

:data:`advance_serial` / :data:`advance_parallel` run ``nsteps`` steps (kicks, list rebuilds
by the rule of :mod:`.neighbours`, drift with the Lees-Edwards boundary maps of
:mod:`.geometry`, forces of :mod:`.forces`, the dashpot corrector); Python only regains control
for snapshots, observables, checkpoints and progress.

Integrator
----------
Velocity Verlet; the dashpot needs the velocity at the new time, which is predicted as
``w = v(t) + dt a(t)`` (equivalently ``v(t + dt/2) + dt/2 a(t)``) and corrected once with the
predicted forces (``corrector``).  This keeps the restitution error at ``dt = t_c/100``
below 1e-4 (``shearband bench dem --accuracy``).

Parallel forces
---------------
:data:`advance_parallel` runs the same steps with one parallel region (``prange``) a step
for the dense work: each thread drifts a contiguous range of disks into a second position
buffer (the speed-cap count per range, the boundary crossings listed per range) and tests a
contiguous range of the pair list on positions it drifts itself with the drift's arithmetic
(:func:`_drifted`), storing the force of each contact in pair order.  The region only reads
the state, so there is no race.  Serially after it: the velocity shifts of the disks that
crossed the sheared boundary, the buffer swap, and one pass adding the stored forces to the
disks in list order: the serial kernel's additions in the serial order, hence the same bits
for any thread count.  If the drift broke the speed cap the list is rebuilt at the new
positions (:func:`.neighbours.build_list_chunked`) and the stored forces are discarded: the
serial pair pass then runs on the new list (rare: a disk sped past the cap).  The corrector
runs in a region of its own from :data:`PARALLEL_MIN_CONTACTS` contacts on.
"""

from __future__ import annotations

import types
from typing import NamedTuple

import numba
import numpy as np
from numba import njit, prange

from .forces import (
    _contact_force,
    _contact_force_of,
    _correct_contacts,
    _list_forced,
    _pair_segment,
    _touch,
)
from .geometry import _min_image, lees_edwards_offset
from .meta import (
    FMETA_BOUND,
    FMETA_VCAP,
    META_BUILD_STEP,
    META_FAIL_STEP,
    META_LAST_REORDER,
    META_NPAIRS,
    META_SEG1,
    META_SEG2,
    STATUS_OK,
    STATUS_OVERLAP,
)
from .neighbours import build_list, build_list_chunked, list_still_valid, reorder_by_cell

#: The parallel (fused) code paths of :func:`_advance_impl` exist (False in the serial kernel).
_PARALLEL: bool = True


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


@njit(cache=True, inline="always")
def _build(state, step, geometry, lists, par, nchunks):
    """The list build, serial or (``par``) chunked: the same list and bookkeeping."""
    if par:
        return build_list_chunked(state, step, geometry, lists, nchunks)
    return build_list(state, step, geometry, lists)


@njit(cache=True, inline="always")
def _add_pair_force(ax, ay, i, j, fx, fy):
    """Add the force ``(fx, fy)`` on disk ``i`` to ``ax, ay`` and its reaction on ``j``."""
    ax[i] += fx
    ay[i] += fy
    ax[j] -= fx
    ay[j] -= fy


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
def _drifted(i, x, y, vx, vy, dt, geo, U):
    """Disk ``i`` after the drift and boundary map: ``(x, y, vx, outside, cross)``.

    The drift loop's arithmetic exactly (so the same bits), computed from the undrifted
    state ``x, y, vx, vy`` without writing it; ``geo`` as for :func:`_fold`.
    """
    inv_L = geo[1]
    vxh = vx[i]
    xi = x[i] + dt * vxh
    yi = y[i] + dt * vy[i]
    u = yi * inv_L
    w = xi * inv_L
    cross = 0.0
    outside = not (u >= 0.0 and u < 1.0 and w >= 0.0 and w < 1.0)
    if outside:
        xi, yi, cross = _fold(xi, yi, u, geo)
        vxh -= cross * U
    return xi, yi, vxh, outside, cross


def _advance_impl(particles, lists, params, step0, nsteps, nchunks):
    """Advance the state by ``nsteps`` velocity-Verlet steps starting at step ``step0``.

    Arguments: ``particles`` (:class:`ParticleArrays`), ``lists`` (:class:`ListArrays`),
    ``params`` (:class:`StepParameters`), the step number ``step0``, ``nsteps`` and
    ``nchunks``: 1 evaluates the pair forces in one fused serial pass; more splits the pair
    list into ``nchunks`` contiguous ranges evaluated concurrently (``prange``), each storing
    its contacts' forces in pair order, which one serial pass then adds to the disks in list
    order (see "Parallel forces" in the module docstring: the same bits for any ``nchunks``).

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
    x, y, vx, vy, fx, fy, gx, gy, ids = particles
    pair_i, pair_j, cell_count, cell_members, meta, fmeta = lists
    dt, L, U, k_n, eta_n, mass, rc, overlap_bound, reorder_every, corrector = params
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
    par = _PARALLEL and nchunks > 1  # a constant False in the serial kernel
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
    # the chunked (parallel) pair pass: the contact forces in pair order, per chunk
    cfx = np.empty(max(pair_i.size, 1) if par else 1)
    cfy = np.empty_like(cfx)
    chunk_n = np.zeros(max(nchunks, 1), dtype=np.int64)
    chunk_o = np.zeros(max(nchunks, 1))
    # the fused (parallel) drift: drifted positions, boundary crossings and cap counts
    x0, y0 = x, y
    xn = np.empty(n if par else 1)
    yn = np.empty_like(xn)
    wrap = np.empty(n if par else 1, dtype=np.int64)
    wcross = np.empty(wrap.size)
    chunk_oc = np.zeros(max(nchunks, 1), dtype=np.int64)
    chunk_w = np.zeros(max(nchunks, 1), dtype=np.int64)
    pswap = False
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
            lst = (pair_i, pair_j, cell_count, cell_members, meta, fmeta)
            status, pair_i, pair_j = _build(state, step, (L, s_now, U, rc), lst, par, nchunks)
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
        fused = False
        if par:
            # one parallel region a step: each thread drifts a range of disks into (xn, yn)
            # and runs a range of the pair pass on positions it drifts itself, with the same
            # arithmetic (:func:`_drifted`); the state is only read, so there is no race.
            # Discarded (the serial pair pass below runs instead) if the list is rebuilt after it.
            if cp.size < pair_i.size:
                cp = np.empty(pair_i.size, dtype=np.int64)
            if cfx.size < pair_i.size:
                cfx = np.empty(pair_i.size)
                cfy = np.empty(pair_i.size)
            npairs = meta[META_NPAIRS]
            geo = (L, inv_L, s_new, y_top)
            for t in prange(nchunks):
                i0 = (n * t) // nchunks
                nw = i0
                oc = 0
                for i in range(i0, (n * (t + 1)) // nchunks):
                    vp = vx[i] - eps * (y[i] - half)
                    if not (vp * vp + vy[i] * vy[i] <= vcap2):
                        oc += 1
                    xi, yi, _, out, cross = _drifted(i, x, y, vx, vy, dt, geo, U)
                    if out:
                        wrap[nw] = i
                        wcross[nw] = cross
                        nw += 1
                    xn[i] = xi
                    yn[i] = yi
                chunk_oc[t] = oc
                chunk_w[t] = nw - i0
                c0 = (npairs * t) // nchunks
                kq = c0
                om = 0.0
                for p in range(c0, (npairs * (t + 1)) // nchunks):
                    pi_ = pair_i[p]
                    pj_ = pair_j[p]
                    xa, ya, vxa, _, _ = _drifted(pi_, x, y, vx, vy, dt, geo, U)
                    xb, yb, vxb, _, _ = _drifted(pj_, x, y, vx, vy, dt, geo, U)
                    ddx, ddy, dsh = _min_image(xa - xb, ya - yb, 0.0, L, half, s_new, U)
                    rr2 = ddx * ddx + ddy * ddy
                    if rr2 < 1.0:
                        fcx, fcy, dlt = _contact_force_of(
                            (vxa, vy[pi_], fo_x[pi_], fo_y[pi_]),
                            (vxb, vy[pj_], fo_x[pj_], fo_y[pj_]),
                            ddx, ddy, dsh, rr2, k_n, eta_n, hdt_inv_m,
                        )  # fmt: skip
                        cp[kq] = p
                        cfx[kq] = fcx
                        cfy[kq] = fcy
                        kq += 1
                        if dlt > om:
                            om = dlt
                chunk_n[t] = kq - c0
                chunk_o[t] = om
            # serial: the boundary maps' velocity shifts, then the drifted buffers take over
            for t in range(nchunks):
                over_cap += chunk_oc[t]
                i0 = (n * t) // nchunks
                for q in range(i0, i0 + chunk_w[t]):
                    vx[wrap[q]] -= wcross[q] * U
            x, xn = xn, x
            y, yn = yn, y
            state = (x, y, vx, vy)
            pswap = not pswap
            fused = True
        if not par:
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
                xi, yi, cross = _fold(xi, yi, u, (L, inv_L, s_new, y_top))
                x[i] = xi
                y[i] = yi
                vx[i] -= cross * U
        step += 1
        fmeta[FMETA_BOUND] = bound_next

        if over_cap > 0 or force_post:  # the bound does not hold: rebuild at the new positions
            lst = (pair_i, pair_j, cell_count, cell_members, meta, fmeta)
            status, pair_i, pair_j = _build(state, step, (L, s_new, U, rc), lst, par, nchunks)
            if status != STATUS_OK:
                meta[META_BUILD_STEP] = -1
                meta[META_FAIL_STEP] = step
                break
            fused = False  # the new list's pairs: the pair pass below

        # -- contact forces at the new positions: block 0, block 1, then cross-block pairs
        seg1 = meta[META_SEG1]
        seg2 = meta[META_SEG2]
        npairs = meta[META_NPAIRS]
        tc_n[0] = 0
        tc_n[1] = 0
        ncp[0] = 0
        if cp.size < pair_i.size:  # the list grew at a rebuild
            cp = np.empty(pair_i.size, dtype=np.int64)
        forces = (fo_x, fo_y, fn_x, fn_y)
        touched = (flag_n, tl_n, tc_n, split)
        law = (L, s_new, U, k_n, eta_n, hdt_inv_m)
        omax = 0.0
        if not fused:  # the serial kernel, or the list was rebuilt after the fused region
            o01 = 0.0
            for blk in range(2):
                p0 = 0 if blk == 0 else seg1
                p1 = seg1 if blk == 0 else seg2
                o = _pair_segment(state, forces, touched, (pair_i, pair_j, p0, p1), law, cp, ncp)
                o01 = max(o01, o)
            o2 = _pair_segment(state, forces, touched, (pair_i, pair_j, seg2, npairs), law, cp, ncp)
            omax = max(o01, o2)
        else:
            # serial, sparse: add the forces in list order, exactly the fused pass's sums;
            # compact the contact list for the corrector
            nq = 0
            for t in range(nchunks):
                c0 = (npairs * t) // nchunks
                for q in range(c0, c0 + chunk_n[t]):
                    p = cp[q]
                    i = pair_i[p]
                    j = pair_j[p]
                    _add_pair_force(fn_x, fn_y, i, j, cfx[q], cfy[q])
                    _touch(i, flag_n, tl_n, tc_n, split)
                    _touch(j, flag_n, tl_n, tc_n, split)
                    cp[nq] = p
                    nq += 1
                omax = max(omax, chunk_o[t])
            ncp[0] = nq
        # -- corrector: the dashpot again, with the velocities predicted from the new forces
        #    (w = v_half + dt/2 f_pred / m); same contacts (positions unchanged), same order
        if corrector:
            nq = ncp[0]
            if par and nq >= PARALLEL_MIN_CONTACTS:
                if cfx.size < nq:  # the list grew at a rebuild after the fused region
                    cfx = np.empty(pair_i.size)
                    cfy = np.empty(pair_i.size)
                for t in prange(nchunks):
                    c0 = (nq * t) // nchunks
                    c1 = (nq * (t + 1)) // nchunks
                    for q in range(c0, c1):
                        p = cp[q]
                        pi_ = pair_i[p]
                        pj_ = pair_j[p]
                        ddx, ddy, dsh = _min_image(
                            x[pi_] - x[pj_], y[pi_] - y[pj_], 0.0, L, half, s_new, U
                        )
                        rr2 = ddx * ddx + ddy * ddy
                        fcx, fcy, _ = _contact_force(
                            vx, vy, fn_x, fn_y, pi_, pj_, ddx, ddy, dsh, rr2, k_n, eta_n,
                            hdt_inv_m,
                        )  # fmt: skip
                        cfx[q] = fcx
                        cfy[q] = fcy
                for q in range(nq):
                    p = cp[q]
                    _add_pair_force(hx, hy, pair_i[p], pair_j[p], cfx[q], cfy[q])
            else:
                _correct_contacts(state, (fn_x, fn_y, hx, hy), cp, nq, pair_i, pair_j, law)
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
    if pswap:  # the current positions live in the fused drift's buffers: copy back
        x0[:] = x
        y0[:] = y
    if swapped:  # the current forces live in the second buffer: copy back, clear it
        for i in range(n):
            fx[i] = fo_x[i]
            fy[i] = fo_y[i]
            fo_x[i] = 0.0
            fo_y[i] = 0.0
    return status, step, omax, pair_i, pair_j


@njit(cache=True)
def advance_serial(particles, lists, params, step0, nsteps):
    """``nsteps`` velocity-Verlet steps on one thread (:func:`_advance_impl`, fused pair pass).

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

    Returns
    -------
    status, step : int
        ``STATUS_OK`` or why the run stopped (:mod:`.meta`), and the step reached.
    max_overlap : float
        Largest overlap seen (``d``).
    pair_i, pair_j : ndarray of int32
        The pair arrays in use (they may have grown).
    """
    return _advance_serial_impl(particles, lists, params, step0, nsteps, 1)


def advance_parallel(particles, lists, params, step0, nsteps):
    """``nsteps`` steps on numba's current thread count (``numba.set_num_threads``).

    The drift, the pair pass and (with many contacts) the corrector run in ``prange`` loops,
    the pair list split into one contiguous range per thread; the result is bit-identical to
    :func:`advance_serial` for any thread count (module docstring).  Returns as
    :func:`advance_serial`.

    Parameters
    ----------
    particles, lists, params, step0, nsteps
        As for :func:`advance_serial`.
    """
    return _advance_parallel_impl(particles, lists, params, step0, nsteps, numba.get_num_threads())


#: Fewest contacts for which the parallel kernel evaluates the corrector concurrently (below
#: it one thread does it: a parallel region costs a few microseconds).
PARALLEL_MIN_CONTACTS: int = 2048

#: Fewest disks for which a thread count > 1 runs the parallel kernel (below it the serial
#: kernel runs: the same bits).  The parallel kernel opens one OpenMP region a step (the drift
#: fused with the pair pass; a second one only after a rebuild forced by the speed cap, and
#: for the corrector from PARALLEL_MIN_CONTACTS contacts) and its chunked list build and
#: contact bookkeeping cost more work than the serial kernel's on one core; a step of the
#: serial kernel takes ~2 ns a disk (docs/dem.md, "Where a particle-step goes"), so below a
#: few thousand disks the region start eats the gain.  The value is set from a measurement
#: on an idle machine: ``shearband bench dem --raw --sizes 4096,8192,16384,32768,65536``
#: prints the smallest size from which 2 threads paid at every larger benchmarked size.
PARALLEL_MIN_PARTICLES: int = 65536


def effective_threads(threads: int, n: int) -> int:
    """Threads the kernel really uses for ``threads`` requested and ``n`` disks.

    Parameters
    ----------
    threads, n : int
        Threads requested, number of disks.

    Returns
    -------
    int
    """
    return 1 if threads <= 1 or n < PARALLEL_MIN_PARTICLES else int(threads)


def _clone(func, suffix: str, **constants: object):
    """Copy of ``func`` under another qualified name (so both jit variants get own caches).

    ``constants`` replace module globals in the copy (numba freezes globals at compile time,
    so ``_PARALLEL=False`` removes the parallel code from the serial kernel).
    """
    f = types.FunctionType(
        func.__code__, {**func.__globals__, **constants}, func.__name__ + suffix, func.__defaults__
    )
    f.__qualname__ = func.__qualname__ + suffix
    f.__module__ = func.__module__
    f.__doc__ = func.__doc__
    return f


_advance_parallel_impl = njit(cache=True, parallel=True)(_clone(_advance_impl, "_parallel"))
_advance_serial_impl = njit(cache=True)(_clone(_advance_impl, "_serial", _PARALLEL=False))
