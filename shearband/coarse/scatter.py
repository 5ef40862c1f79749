"""Numba kernels of the Gaussian coarse graining (scatter to the grid, gather at particles).

Written by hand (not with a library) because the Lees-Edwards images need a per-row choice
of the x-shift, which no generic scatter/convolution routine offers; the cost is
``O(N (2 r_c/h)^2)``, independent of the number of grid cells beyond the output itself.

Conventions: box ``[0, L)^2``; a grid of ``nx x ny`` cells with centres ``(k + 1/2) h``;
the Lees-Edwards upper image of a particle is at ``(x + s, y + L)`` with ``v_x + U`` and
the lower one at ``(x - s, y - L)`` with ``v_x - U`` (``s`` the offset, velocities in ``U/2``,
``U = 2`` the shear velocity, :data:`IMAGE_VELOCITY`).  Arrays are structure-of-arrays float64.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..docstrings import fill_in_docstring
from ..units import SHEAR_VELOCITY

#: Velocity jump of the Lees-Edwards images (``U`` in ``U/2``; a compile-time constant).
IMAGE_VELOCITY: float = SHEAR_VELOCITY


@nb.njit(cache=True)
def sum_thread_grids(acc: np.ndarray) -> np.ndarray:
    """Sum the per-thread grids ``acc[t, c, i, j]`` into ``acc[0]`` (returned).

    Serial (memory bound, ~0.1 ms per channel at 256^2): one parallel region per deposit
    call, since each region costs a thread wake-up on a loaded machine.
    """
    out = acc[0]
    for t in range(1, acc.shape[0]):
        other = acc[t]
        for c in range(acc.shape[1]):
            for ii in range(acc.shape[2]):
                for jj in range(acc.shape[3]):
                    out[c, ii, jj] += other[c, ii, jj]
    return out


@nb.njit(cache=True, inline="always")
def _weights_1d(p, h, radius, width, out):
    """Sampled 1D Gaussian weights of a particle at ``p`` on cells of spacing ``h``.

    Fills ``out[:count]`` with ``exp(-d^2/w^2)`` for the consecutive (unwrapped) cells
    ``k0 .. k0 + count - 1`` with ``|d| <= radius``, ``d = (k + 1/2) h - p`` (the same test
    as the numpy reference, so both pick the same support).  Two exponentials per call:
    ``g(d + h) = g(d) r(d)`` with ``r(d + h) = r(d) exp(-2 h^2/w^2)`` (relative round-off
    ``~ count * 1e-16``).  Returns ``(k0, count, sum of weights)``.
    """
    k = int(math.floor((p - radius) / h - 0.5))
    k_end = int(math.floor((p + radius) / h - 0.5)) + 1
    while k <= k_end and abs((k + 0.5) * h - p) > radius:
        k += 1
    while k_end >= k and abs((k_end + 0.5) * h - p) > radius:
        k_end -= 1
    count = k_end - k + 1
    inv_w2 = 1.0 / (width * width)
    d = (k + 0.5) * h - p
    g = math.exp(-d * d * inv_w2)
    r = math.exp(-(2.0 * d * h + h * h) * inv_w2)
    c = math.exp(-2.0 * h * h * inv_w2)
    total = 0.0
    for a in range(count):
        out[a] = g
        total += g
        g *= r
        r *= c
    return k, count, total


@nb.njit(cache=True, inline="always")
def _deposit(acc, wx, kx, cx, wy, b0, b1, jj0, qc, nq):
    """Add ``wx[a] wy[b] qc[c]`` to ``acc[c, (kx + a) mod nx, jj0 + b - b0]``.

    The rows ``b0 .. b1 - 1`` of a segment map to the consecutive grid rows from ``jj0``.
    """
    nx = acc.shape[1]
    for a in range(cx):
        ii = (kx + a) % nx
        for c in range(nq):
            wa = wx[a] * qc[c]
            row = acc[c, ii]
            for b in range(b0, b1):
                row[jj0 + b - b0] += wa * wy[b]


@nb.njit(cache=True, parallel=True)
def scatter(
    x,
    y,
    q,
    jump,
    box_length,
    offset,
    nx,
    ny,
    radius,
    width,
    grid_norm,
    n_threads,
    vx,
    vy,
    nc,
    start,
    theta_col,
    bias_col,
):
    """Deposit particle quantities with the truncated Gaussian onto a periodic LE grid.

    Parameters
    ----------
    x, y : ndarray (N,)
        Positions in ``[0, L)`` (``d``).
    q : ndarray (N, nq)
        Quantity carried by each particle (column 0 is conventionally 1, the mass).
    jump : ndarray (nq,)
        Change of each quantity for the upper Lees-Edwards image (the lower gets
        ``-jump``); ``2`` for the ``v_x`` column, 0 elsewhere.
    box_length, offset : float
        ``L`` and the Lees-Edwards offset ``s`` in ``[0, L)``.
    nx, ny : int
        Grid cells per axis.
    radius, width : float
        Truncation half-width ``r_c`` and kernel width ``w`` (``d``).
    grid_norm : bool
        True: divide each particle's weights by their grid sum (exact mass); False: by
        ``sqrt(pi) w`` per axis (the continuous normalisation).
    n_threads : int
        Number of private accumulation grids (one per thread; race-free); particles are
        split into ``n_threads`` contiguous blocks.
    vx, vy, nc, start : arrays, int, array
        Velocities and the cell list of :func:`cell_sort` (particles in its order), used
        when ``theta_col`` or ``bias_col`` >= 0.
    theta_col, bias_col : int
        Columns of ``q`` filled here, per particle, with ``|v_i - u_DEM(z_i)|^2 / 2`` and
        the bias factor ``b_i = 1 - 2 a_ii + sum_j a_ij^2`` (-1: not wanted).  The gather
        of ``u_DEM(z_i)`` runs inside the same parallel region as the deposit (one thread
        wake-up per call).

    Returns
    -------
    ndarray (nq, nx, ny)
        ``sum_i q_ic psi(z_cell - z_i)`` in ``1/d^2`` times the units of ``q``.
    """
    n = x.shape[0]
    nq = q.shape[1]
    hx = box_length / nx
    hy = box_length / ny
    cmax_x = int(2.0 * radius / hx) + 4
    cmax_y = int(2.0 * radius / hy) + 4
    cont = math.sqrt(math.pi) * width
    inv_w2 = 1.0 / (width * width)
    acc = np.zeros((n_threads, nq, nx, ny))
    for t in nb.prange(n_threads):
        i0 = (n * t) // n_threads
        i1 = (n * (t + 1)) // n_threads
        wx0 = np.empty(cmax_x)
        wxi = np.empty(cmax_x)
        wy = np.empty(cmax_y)
        qc = np.empty(nq)
        qb = np.empty(nq)
        local = acc[t]
        for i in range(i0, i1):
            for c in range(nq):
                qb[c] = q[i, c]
            if theta_col >= 0 or bias_col >= 0:
                s0, s1, s2, s3 = _gather(
                    i, x, y, vx, vy, nc, start, box_length, offset, radius, inv_w2
                )
                if theta_col >= 0:
                    du = vx[i] - s1 / s0
                    dw = vy[i] - s2 / s0
                    qb[theta_col] = 0.5 * (du * du + dw * dw)
                if bias_col >= 0:
                    qb[bias_col] = 1.0 - 2.0 / s0 + s3 / (s0 * s0)
            ky, cy, sy = _weights_1d(y[i], hy, radius, width, wy)
            norm_y = sy * hy if grid_norm else cont
            for b in range(cy):
                wy[b] /= norm_y
            kx, cx, sx = _weights_1d(x[i], hx, radius, width, wx0)
            norm_x = sx * hx if grid_norm else cont
            for a in range(cx):
                wx0[a] /= norm_x
            # rows of the support inside the box, below it (j < 0) and above it (j >= ny)
            b_lo = min(max(-ky, 0), cy)
            b_hi = max(min(ny - ky, cy), b_lo)
            for c in range(nq):
                qc[c] = qb[c]
            if b_hi > b_lo:
                _deposit(local, wx0, kx, cx, wy, b_lo, b_hi, ky + b_lo, qc, nq)
            if b_lo > 0:
                # rows below the box see the particle's upper image (x + s, y + L), v_x + U
                xs = x[i] + offset
                if xs >= box_length:
                    xs -= box_length
                kxi, cxi, sxi = _weights_1d(xs, hx, radius, width, wxi)
                norm_x = sxi * hx if grid_norm else cont
                for a in range(cxi):
                    wxi[a] /= norm_x
                for c in range(nq):
                    qc[c] = qb[c] + jump[c]
                _deposit(local, wxi, kxi, cxi, wy, 0, b_lo, ky + ny, qc, nq)
            if b_hi < cy:
                # rows above the box see the lower image (x - s, y - L), v_x - U
                xs = x[i] - offset
                if xs < 0.0:
                    xs += box_length
                kxi, cxi, sxi = _weights_1d(xs, hx, radius, width, wxi)
                norm_x = sxi * hx if grid_norm else cont
                for a in range(cxi):
                    wxi[a] /= norm_x
                for c in range(nq):
                    qc[c] = qb[c] - jump[c]
                _deposit(local, wxi, kxi, cxi, wy, b_hi, cy, ky + b_hi - ny, qc, nq)
    return sum_thread_grids(acc)


@nb.njit(cache=True)
def _cell_list(x, y, box_length, nc):
    """Counting sort of particles into ``nc x nc`` cells ``cy * nc + cx``: ``(start, order)``."""
    n = x.shape[0]
    a = box_length / nc
    cell = np.empty(n, np.int64)
    counts = np.zeros(nc * nc + 1, np.int64)
    for i in range(n):
        cxi = min(int(x[i] / a), nc - 1)
        cyi = min(int(y[i] / a), nc - 1)
        cell[i] = cyi * nc + cxi  # row-major in y: the cells of one row are contiguous
        counts[cell[i] + 1] += 1
    for k in range(nc * nc):
        counts[k + 1] += counts[k]
    fill = counts[:-1].copy()
    order = np.empty(n, np.int64)
    for i in range(n):
        order[fill[cell[i]]] = i
        fill[cell[i]] += 1
    return counts, order


@nb.njit(cache=True, inline="always")
def _pair(xi, yi, xj, yj, shift, yoff, box_length, inv_l, radius, inv_w2):
    """Kernel weight ``g_ij`` of particle j's image ``(x_j + shift, y_j + yoff)`` (0 if cut)."""
    dx = xi - (xj + shift)
    dx -= box_length * math.floor(dx * inv_l + 0.5)
    dy = yi - (yj + yoff)
    if abs(dx) <= radius and abs(dy) <= radius:
        return math.exp(-(dx * dx + dy * dy) * inv_w2)
    return 0.0


#: Cell-list stencil half-width of the gather, in cells of side >= r_c / 2.
GATHER_REACH: int = 2


@nb.njit(cache=True)
@fill_in_docstring
def cell_sort(x, y, box_length, radius):
    r"""Cell list of the gather: ``(nc, start, order)``.

    Cells of side :math:`\ge r_c / 2` (``nc`` per side, row-major in y), so a 5 x 5 stencil
    covers the kernel support; ``nc = 1`` (all pairs) if the box holds fewer than five.
    ``order`` sorts the particles by cell (also a good spatial order for the deposit:
    consecutive particles touch the same grid rows, and each thread's contiguous block is
    a y-strip); cell ``k`` of the sorted arrays is ``start[k] .. start[k + 1] - 1``.

    Parameters
    ----------
    x, y : ndarray (N,)
        Disk centres in ``[0, L)`` (``d``).
    box_length : float
        {ARG_BOX_LENGTH}
    radius : float
        Truncation radius :math:`r_c` of the kernel (``d``).

    Returns
    -------
    nc : int
        Cells per side.
    start : ndarray of int64 (nc * nc + 1,)
        First sorted particle of each cell.
    order : ndarray of int64 (N,)
        The particles sorted by cell.
    """
    nc = int(box_length / (0.5 * radius))
    if nc < 2 * GATHER_REACH + 1:
        nc = 1
    start, order = _cell_list(x, y, box_length, nc)
    return nc, start, order


@nb.njit(cache=True, inline="always")
def _gather(i, x, y, vx, vy, nc, start, box_length, offset, radius, inv_w2):
    """Kernel sums at particle ``i`` over all particles and Lees-Edwards images.

    Returns ``(S1, sum g v_x, sum g v_y, S2)`` with ``g_ij = exp(-|z_i - z_j|^2/w^2)``,
    ``S1 = sum_j g_ij``, ``S2 = sum_j g_ij^2``.  Particles must be in :func:`cell_sort`
    order.
    """
    n = x.shape[0]
    inv_l = 1.0 / box_length
    half = 0.5 * box_length
    xi = x[i]
    yi = y[i]
    s0 = 0.0
    s1 = 0.0
    s2 = 0.0
    s3 = 0.0
    reach = GATHER_REACH
    if nc == 1:
        for j in range(n):
            dy = yi - y[j]
            shift = 0.0
            yoff = 0.0
            vjump = 0.0
            if dy > half:  # j seen through its upper image
                shift = offset
                yoff = box_length
                vjump = IMAGE_VELOCITY
            elif dy < -half:  # j seen through its lower image
                shift = -offset
                yoff = -box_length
                vjump = -IMAGE_VELOCITY
            g = _pair(xi, yi, x[j], y[j], shift, yoff, box_length, inv_l, radius, inv_w2)
            s0 += g
            s1 += g * (vx[j] + vjump)
            s2 += g * vy[j]
            s3 += g * g
        return s0, s1, s2, s3
    a = box_length / nc
    cyi = min(int(yi / a), nc - 1)
    for dcy in range(-reach, reach + 1):
        cy = cyi + dcy
        shift = 0.0
        yoff = 0.0
        vjump = 0.0
        xc = xi
        if cy < 0:  # cells at the top, seen through their lower image
            cy += nc
            shift = -offset
            yoff = -box_length
            vjump = -IMAGE_VELOCITY
            xc = xi + offset
        elif cy >= nc:  # cells at the bottom, seen through their upper image
            cy -= nc
            shift = offset
            yoff = box_length
            vjump = IMAGE_VELOCITY
            xc = xi - offset
        xc -= box_length * math.floor(xc * inv_l)
        cxi = min(int(xc / a), nc - 1)
        row = cy * nc
        # the cells cxi - reach .. cxi + reach of this row, as <= 2 contiguous runs
        c0 = cxi - reach
        c1 = cxi + reach
        if c0 < 0:
            lo0, hi0 = start[row], start[row + c1 + 1]
            lo1, hi1 = start[row + nc + c0], start[row + nc]
        elif c1 >= nc:
            lo0, hi0 = start[row + c0], start[row + nc]
            lo1, hi1 = start[row], start[row + c1 - nc + 1]
        else:
            lo0, hi0 = start[row + c0], start[row + c1 + 1]
            lo1, hi1 = 0, 0
        for run in range(2):
            lo = lo0 if run == 0 else lo1
            hi = hi0 if run == 0 else hi1
            for m in range(lo, hi):
                g = _pair(xi, yi, x[m], y[m], shift, yoff, box_length, inv_l, radius, inv_w2)
                if g > 0.0:
                    s0 += g
                    s1 += g * (vx[m] + vjump)
                    s2 += g * vy[m]
                    s3 += g * g
    return s0, s1, s2, s3


@nb.njit(cache=True)
def ratios(sums, mass_col, num_col, out):
    """``out = sums[num_col] / sums[mass_col]``, NaN where the mass is 0.

    Parameters
    ----------
    sums : ndarray (channels, nx, ny)
        Deposited channels.
    mass_col, num_col : int
        Channels of the denominator (mass) and the numerator.
    out : ndarray (nx, ny)
        Written in place.
    """
    nx, ny = out.shape
    for ii in range(nx):
        for jj in range(ny):
            m = sums[mass_col, ii, jj]
            out[ii, jj] = sums[num_col, ii, jj] / m if m > 0.0 else np.nan
