"""Coarse-grained stress fields: the kinetic stress and Goldhirsch's contact stress.

Fields (paper units, :math:`m (U/2)^2 / d^2`) of the pressure tensor ``P`` (momentum flux,
**compressive positive**: the sign of LAMMPS' ``compute pressure`` and of the DEM's
``pressure_tensor`` observable; Goldhirsch's stress ``sigma`` is ``-P``), on the periodic
Lees-Edwards grid of :mod:`shearband.coarse.fields`, with the truncated Gaussian ``psi`` of
:mod:`shearband.coarse.kernel`:

* contact part (Goldhirsch, *Granular Matter* 12, 239 (2010)):

  .. math:: P^c_{ab}(z) = \\sum_{\\text{contacts}} r_a f_b \\int_0^1
            \\psi(z - z_j - s\\, r)\\, ds,

  :math:`r = z_i - z_j` the Lees-Edwards minimum-image branch vector and ``f`` the force on
  ``i`` from ``j`` (contacts found from the positions with the trajectory's contact law,
  the dashpot from the velocities: :func:`find_contacts`);
* kinetic part, with one of two reference velocities:

  - ``"streaming"`` (default): :math:`P^k(z) = \\sum_i m V_i V_i \\psi(z - z_i)` with ``V_i`` the
    velocity relative to the linear streaming profile :math:`u = (U/L)(y - L/2)` (the DEM
    observable's, LAMMPS' ``temp/deform``'s and the base state's), the same in every
    image;
  - ``"local"``: Goldhirsch's :math:`P^k(z) = \\sum_i m (v_i - V(z))(v_i - V(z)) \\psi(z - z_i) =
    S_{ab} - S_a S_b / S_0` with :math:`S = \\sum_i m (1, v, v v) \\psi` over particles and their
    Lees-Edwards images (:math:`v_x \\pm  U`) and :math:`V = S_a / S_0` the coarse-grained velocity
    at the field point: exact local momentum balance for any mean flow, but like Eq. (cgtm) it is
    biased low when the kernel holds few disks.

The grid integral of the streaming kinetic part plus the contact part is :math:`L^2` times the
DEM's pressure tensor of the same frame to round-off (``normalisation="grid"``).

How the line integral is evaluated, and how accurately
------------------------------------------------------
In closed form: with :math:`p = z - z_j`, :math:`l = \\lvert r\\rvert`, :math:`s_0 = p.r / l^2` and
:math:`d^2 = \\lvert p\\rvert ^2 - (p.r)^2 / l^2`,

.. math:: \\int_0^1 \\psi(p - s r)\\, ds = \\frac{e^{-d^2/w^2}}{\\pi w^2}
          \\frac{\\sqrt{\\pi}\\, w}{2 l} \\left[\\operatorname{erf}\\frac{l (1 - s0)}{w}
          + \\operatorname{erf}\\frac{l s0}{w}\\right],

evaluated at every cell centre of the rectangle that holds the segment widened by the
truncation half-width ``r_c`` on every side (so every point of the segment keeps at least
its full square support: the truncation error is at most the point kernel's,
:math:`1 - \\operatorname{erf}(\\text{cutoff})^2`).  ``math.erf`` is accurate to a few ulp; the sum
of two erfs loses only absolute precision (``~1e-16`` of the peak) far beyond the segment's ends.
With ``normalisation="grid"`` each contact's sampled weights are divided by their grid sum, so its
total is exactly ``r (x) f`` (the analogue of the particles' grid normalisation; the point values
then differ from the continuous kernel by the sampling (aliasing) error of
:meth:`GaussianKernel.aliasing_error`); ``"continuous"`` keeps the closed form.

Lees-Edwards images: rows of a support below the box are deposited at the top with the
x-shift ``+s`` (the cell is seen through its lower image), rows above at the bottom with
``-s``, exactly as the particle scatter of :mod:`shearband.coarse.scatter`.
"""

from __future__ import annotations

import math
from typing import Any

import numba as nb
import numpy as np

from ..docstrings import fill_in_docstring
from ..params import ContactLaw
from .scatter import _deposit, _weights_1d, sum_thread_grids

__all__ = [
    "KINETIC_REFERENCES",
    "STRESS_FIELD_NAMES",
    "contact_stress",
    "find_contacts",
    "kinetic_stress",
    "stress_arrays",
]

#: The optional stress fields of the coarse graining (components of ``P``).
STRESS_FIELD_NAMES: tuple[str, ...] = ("sigma_xx", "sigma_xy", "sigma_yy")

#: Reference velocities of the kinetic stress (module docstring).
KINETIC_REFERENCES: tuple[str, ...] = ("streaming", "local")


@fill_in_docstring
def find_contacts(
    x: np.ndarray,
    y: np.ndarray,
    vx: np.ndarray,
    vy: np.ndarray,
    box_length: float,
    offset: float,
    contact: ContactLaw,
    shear_velocity: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    r"""Every contact of a frame with its branch vector, force and dissipated power.

    Pairs closer than ``d`` (overlapping disks) from the DEM's own Lees-Edwards cell list
    (:func:`shearband.dem.kernels.build_pair_list`), forces from its contact law
    (:func:`shearband.dem.kernels.stress.contact_list`:
    :math:`f = (k_n \delta - \eta_n v_n)\, n` with the frame's velocities).

    Parameters
    ----------
    x, y : ndarray (N,)
        Disk centres in ``[0, L)`` (``d``).
    vx, vy : ndarray (N,)
        Lab-frame velocities (:math:`U/2`).
    box_length : float
        {ARG_BOX_LENGTH}
    offset : float
        Lees-Edwards offset (``d``).
    contact : ContactLaw
        Stiffness, damping and mass of the trajectory.
    shear_velocity : float
        Velocity jump ``U`` of the Lees-Edwards images (:math:`U/2`, i.e. 2).

    Returns
    -------
    i, j : ndarray of int64
        The disks of each contact.
    geom : ndarray (K, 5)
        :math:`r_x, r_y, f_x, f_y, \eta_n v_n^2` (branch vector :math:`r_i - r_j` in ``d``, force on
        ``i`` in :math:`m (U/2)^2 / d`, power).
    """
    from ..dem.kernels import build_pair_list, cell_grid_size  # deferred: loads numba, scipy
    from ..dem.kernels.stress import contact_list  # deferred: loads numba, scipy

    n = x.size
    nc = cell_grid_size(box_length, 1.0)
    cap = max(64, 4 * n)
    while True:
        pi = np.empty(cap, dtype=np.int32)
        pj = np.empty(cap, dtype=np.int32)
        status, total = build_pair_list(
            x, y, box_length, offset, 1.0, pi, pj,
            np.zeros(nc * nc + 1, dtype=np.int32), np.zeros(n, dtype=np.int32),
        )  # fmt: skip
        if status == 1 and total > cap:  # STATUS_LIST_FULL: grow and retry
            cap = total + 64
            continue
        if status != 0:
            raise ValueError("positions: non-finite or outside the box")
        break
    return contact_list(
        x, y, vx, vy, pi, pj, total, box_length, offset, shear_velocity, contact.k_n,
        contact.eta_n,
    )  # fmt: skip


@nb.njit(cache=True, inline="always")
def _line_weight(px, py, rx, ry, inv_l, inv_w, pref):
    """Closed-form line integral of the Gaussian at ``p`` relative to the segment start."""
    l2 = rx * rx + ry * ry
    pr = px * rx + py * ry
    s0 = pr / l2
    d2 = px * px + py * py - pr * s0
    if d2 < 0.0:
        d2 = 0.0
    l_w = inv_w / inv_l  # l / w
    return (
        pref
        * math.exp(-d2 * inv_w * inv_w)
        * (math.erf(l_w * (1.0 - s0)) + math.erf(l_w * s0))
        * inv_l
    )


@nb.njit(cache=True, parallel=True)
def _contact_scatter(xs, ys, geom, L, s, nx, ny, radius, width, grid_norm, n_threads):
    """Deposit ``r_a f_b`` of each contact along its branch vector (module docstring).

    ``xs, ys`` are the contact's end point ``z_i`` (in the box), ``geom`` rows
    ``(r_x, r_y, f_x, f_y, ...)``.  Returns ``(3, nx, ny)``: xx, xy, yy.
    """
    k = xs.shape[0]
    hx = L / nx
    hy = L / ny
    mx = int((2.0 * radius + 1.5) / hx) + 4
    my = int((2.0 * radius + 1.5) / hy) + 4
    inv_w = 1.0 / width
    pref = 1.0 / (math.pi * width * width) * math.sqrt(math.pi) * width * 0.5
    acc = np.zeros((n_threads, 3, nx, ny))
    for t in nb.prange(n_threads):
        c0 = (k * t) // n_threads
        c1 = (k * (t + 1)) // n_threads
        buf = np.empty((mx, my))
        local = acc[t]
        for c in range(c0, c1):
            rx = geom[c, 0]
            ry = geom[c, 1]
            ax = xs[c] - rx  # segment start (j's image next to i), unwrapped
            ay = ys[c] - ry
            lo_y = min(ay, ys[c]) - radius
            hi_y = max(ay, ys[c]) + radius
            lo_x = min(ax, xs[c]) - radius
            hi_x = max(ax, xs[c]) + radius
            ky0 = int(math.ceil(lo_y / hy - 0.5))
            ky1 = int(math.floor(hi_y / hy - 0.5))
            inv_l = 1.0 / math.sqrt(rx * rx + ry * ry)
            total = 0.0
            # pass 1: weights (unwrapped rows; the x range shifted per image)
            for b in range(ky1 - ky0 + 1):
                ky = ky0 + b
                sx = 0.0
                if ky < 0:
                    sx = s
                elif ky >= ny:
                    sx = -s
                kx0 = int(math.ceil((lo_x + sx) / hx - 0.5))
                kx1 = int(math.floor((hi_x + sx) / hx - 0.5))
                py = (ky + 0.5) * hy - ay
                for a in range(kx1 - kx0 + 1):
                    px = (kx0 + a + 0.5) * hx - sx - ax
                    wgt = _line_weight(px, py, rx, ry, inv_l, inv_w, pref)
                    buf[a, b] = wgt
                    total += wgt
            norm = 1.0 / (total * hx * hy) if grid_norm else 1.0
            txx = rx * geom[c, 2] * norm
            txy = rx * geom[c, 3] * norm
            tyy = ry * geom[c, 3] * norm
            # pass 2: deposit into the target rows and columns
            for b in range(ky1 - ky0 + 1):
                ky = ky0 + b
                sx = 0.0
                jj = ky
                if ky < 0:
                    sx = s
                    jj = ky + ny
                elif ky >= ny:
                    sx = -s
                    jj = ky - ny
                kx0 = int(math.ceil((lo_x + sx) / hx - 0.5))
                kx1 = int(math.floor((hi_x + sx) / hx - 0.5))
                for a in range(kx1 - kx0 + 1):
                    ii = (kx0 + a) % nx
                    wgt = buf[a, b]
                    local[0, ii, jj] += wgt * txx
                    local[1, ii, jj] += wgt * txy
                    local[2, ii, jj] += wgt * tyy
    return sum_thread_grids(acc)


@nb.njit(cache=True, parallel=True)
def _kinetic_scatter(x, y, vx, vy, mass, L, s, U, local, nx, ny, radius, width, grid_norm, nt):
    r"""Deposit ``m (1, v_x, v_y, v_x v_x, v_x v_y, v_y v_y)`` per particle and image.

    ``local``: lab velocities with the image velocity :math:`v_x \pm  U` (Goldhirsch's field-point
    reference follows from the sums); else the velocities relative to the streaming
    profile (image invariant).  Returns ``(6, nx, ny)``.
    """
    n = x.shape[0]
    hx = L / nx
    hy = L / ny
    cmax_x = int(2.0 * radius / hx) + 4
    cmax_y = int(2.0 * radius / hy) + 4
    cont = math.sqrt(math.pi) * width
    eps = U / L
    acc = np.zeros((nt, 6, nx, ny))
    for t in nb.prange(nt):
        i0 = (n * t) // nt
        i1 = (n * (t + 1)) // nt
        wx0 = np.empty(cmax_x)
        wxi = np.empty(cmax_x)
        wy = np.empty(cmax_y)
        qc = np.empty(6)
        dest = acc[t]
        for i in range(i0, i1):
            ky, cy, sy = _weights_1d(y[i], hy, radius, width, wy)
            norm_y = sy * hy if grid_norm else cont
            for b in range(cy):
                wy[b] /= norm_y
            b_lo = min(max(-ky, 0), cy)
            b_hi = max(min(ny - ky, cy), b_lo)
            wyv = vy[i]
            for image in range(3):  # 0: home rows, 1: rows below (upper image), 2: above
                if image == 0:
                    if b_hi <= b_lo:
                        continue
                    xs = x[i]
                    shift = 0.0
                    r0, r1, row0 = b_lo, b_hi, ky + b_lo
                elif image == 1:
                    if b_lo <= 0:
                        continue
                    xs = x[i] + s
                    if xs >= L:
                        xs -= L
                    shift = U
                    r0, r1, row0 = 0, b_lo, ky + ny
                else:
                    if b_hi >= cy:
                        continue
                    xs = x[i] - s
                    if xs < 0.0:
                        xs += L
                    shift = -U
                    r0, r1, row0 = b_hi, cy, ky + b_hi - ny
                kx, cx, sx = _weights_1d(xs, hx, radius, width, wxi if image else wx0)
                w = wxi if image else wx0
                norm_x = sx * hx if grid_norm else cont
                for a in range(cx):
                    w[a] /= norm_x
                wxv = vx[i] + shift if local else vx[i] - eps * (y[i] - 0.5 * L)
                qc[0] = mass
                qc[1] = mass * wxv
                qc[2] = mass * wyv
                qc[3] = mass * wxv * wxv
                qc[4] = mass * wxv * wyv
                qc[5] = mass * wyv * wyv
                _deposit(dest, w, kx, cx, wy, r0, r1, row0, qc, 6)
    return sum_thread_grids(acc)


def kinetic_stress(
    x, y, vx, vy, *, box_length, offset, shape, radius, width, grid_norm, mass=1.0,
    reference="streaming", shear_velocity=2.0, n_threads=1,
) -> np.ndarray:  # fmt: skip
    """Kinetic stress ``(3, nx, ny)`` (xx, xy, yy) in :math:`m (U/2)^2/d^2` (module docstring).

    Parameters
    ----------
    x, y : ndarray (N,)
        Disk centres in ``[0, L)`` (``d``).
    vx, vy : ndarray (N,)
        Lab-frame velocities (:math:`U/2`).
    box_length, offset, shape, radius, width, grid_norm, n_threads
        As for :func:`contact_stress`.
    mass : float
        Disk mass ``m``.
    reference : {"streaming", "local"}
        Reference velocity (module docstring).
    shear_velocity : float
        ``U`` in :math:`U/2` (i.e. 2).

    Returns
    -------
    ndarray (3, nx, ny)

    Raises
    ------
    ValueError
        For an unknown ``reference``.
    """
    if reference not in KINETIC_REFERENCES:
        raise ValueError(
            f"kinetic_reference = {reference!r} is not one of {', '.join(KINETIC_REFERENCES)}"
        )
    nx, ny = shape
    S = _kinetic_scatter(
        x, y, vx, vy, float(mass), float(box_length), float(offset), float(shear_velocity),
        reference == "local", nx, ny, radius, width, grid_norm, n_threads,
    )  # fmt: skip
    if reference == "streaming":
        return S[3:6].copy()
    with np.errstate(invalid="ignore", divide="ignore"):
        inv = np.where(S[0] > 0.0, 1.0 / np.where(S[0] > 0.0, S[0], 1.0), 0.0)
    return np.stack([S[3] - S[1] * S[1] * inv, S[4] - S[1] * S[2] * inv, S[5] - S[2] * S[2] * inv])


@fill_in_docstring
def contact_stress(
    x, y, geom, *, box_length, offset, shape, radius, width, grid_norm, n_threads=1
) -> np.ndarray:
    """Contact stress ``(3, nx, ny)`` (xx, xy, yy) of contacts ending at ``(x, y)``.

    Parameters
    ----------
    x, y : ndarray (K,)
        Position of disk ``j`` of each contact (``d``).
    geom : ndarray (K, 5)
        Branch vector, force and power of each contact (:func:`find_contacts`).
    box_length : float
        {ARG_BOX_LENGTH}
    offset : float
        Lees-Edwards offset (``d``).
    shape : (int, int)
        Cells per axis.
    radius, width : float
        Truncation radius and width ``w`` of the kernel (``d``).
    grid_norm : bool
        Normalise every sampled kernel to 1 on the grid (``normalisation="grid"``).
    n_threads : int
        Private accumulation grids (threads).

    Returns
    -------
    ndarray (3, nx, ny)
        In :math:`m (U/2)^2 / d^2`, compressive positive.
    """
    nx, ny = shape
    if geom.shape[0] == 0:
        return np.zeros((3, nx, ny))
    return _contact_scatter(
        np.ascontiguousarray(x), np.ascontiguousarray(y), np.ascontiguousarray(geom),
        float(box_length), float(offset), nx, ny, radius, width, grid_norm, n_threads,
    )  # fmt: skip


def stress_arrays(
    x: np.ndarray,
    y: np.ndarray,
    vx: np.ndarray,
    vy: np.ndarray,
    *,
    box_length: float,
    offset: float,
    shape: tuple[int, int],
    radius: float,
    width: float,
    grid_norm: bool,
    contact: ContactLaw,
    reference: str = "streaming",
    shear_velocity: float = 2.0,
    n_threads: int = 1,
) -> dict[str, Any]:
    """Kinetic, contact and total stress fields of one frame, and its contacts.

    Parameters
    ----------
    x, y, vx, vy, box_length, offset, shape, radius, width, grid_norm
        As for :func:`kinetic_stress` and :func:`contact_stress` (``d``, :math:`U/2`).
    reference, shear_velocity, n_threads
        As for :func:`kinetic_stress`.
    contact : ContactLaw
        The trajectory's contact law (:func:`find_contacts`).

    Returns
    -------
    dict
        ``kinetic``, ``contact`` (``(3, nx, ny)``: xx, xy, yy) and ``n_contacts``.
    """
    ci, _, geom = find_contacts(x, y, vx, vy, box_length, offset, contact, shear_velocity)
    kin = kinetic_stress(
        x, y, vx, vy, box_length=box_length, offset=offset, shape=shape, radius=radius,
        width=width, grid_norm=grid_norm, mass=contact.mass, reference=reference,
        shear_velocity=shear_velocity, n_threads=n_threads,
    )  # fmt: skip
    con = contact_stress(
        x[ci], y[ci], geom, box_length=box_length, offset=offset, shape=shape, radius=radius,
        width=width, grid_norm=grid_norm, n_threads=n_threads,
    )  # fmt: skip
    return {"kinetic": kin, "contact": con, "n_contacts": int(ci.size)}
