"""Brute-force numpy reference of the coarse graining (all particles x all cells).

Evaluates the same definition as :func:`shearband.coarse.coarse_grain` by dense
broadcasting, independently of the numba scatter: every particle, every Lees-Edwards image
(``k = -1, 0, 1`` in y; upper image ``(x + s, y + L)`` with ``v_x + 2``) and every periodic
x-image (``m = -2 .. 2``) is weighted on every cell, with the square truncation mask
``|dx|, |dy| <= r_c``.  Cost ``O(N nx ny)`` time and ``O(chunk nx ny)`` memory; for tests
and benchmarks only.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

from .fields import FIELD_NAMES, IMAGE_VELOCITY, parse_fields
from .kernel import GaussianKernel

_IMAGES = (-1, 0, 1)
#: periodic x-images: a Lees-Edwards image at ``x + k s`` lies in ``(-L, 2L)``
_X_IMAGES = (-2, -1, 0, 1, 2)


def reference_particle_velocity(
    positions: np.ndarray,
    velocities: np.ndarray,
    box_length: float,
    offset: float,
    kernel: GaussianKernel,
    rows: np.ndarray | None = None,
    chunk: int = 256,
) -> np.ndarray:
    r"""Particle velocity and kernel sums by an all-pairs, all-images sum.

    With :math:`g_{ij} = e^{-|z_i - z_j|^2/w^2}` (truncated at the kernel radius) over all
    particles ``j`` and their Lees-Edwards images: :math:`u_{DEM}(z_i) = \sum_j g_{ij} v_j /
    S_1`, :math:`S_1 = \sum_j g_{ij}`, :math:`S_2 = \sum_j g_{ij}^2`.

    Parameters
    ----------
    positions, velocities : ndarray (N, 2)
        Disk centres in ``[0, L)`` (``d``) and lab-frame velocities (``U/2``).
    box_length : float
        Box side ``L`` in ``d``.
    offset : float
        Lees-Edwards offset of the upper image (``d``).
    kernel : GaussianKernel
        Width ``w`` and truncation radius.
    rows : ndarray of int, optional
        Indices ``i`` to evaluate (default all).
    chunk : int
        Rows per broadcast block.

    Returns
    -------
    ndarray (len(rows), 4)
        :math:`u_x, u_y` (``U/2``), :math:`S_1`, :math:`S_2`.
    """
    x, y = positions[:, 0], positions[:, 1]
    L, s, r = box_length, offset, kernel.radius
    rows = np.arange(len(x)) if rows is None else np.asarray(rows)
    out = np.empty((len(rows), 4))
    for c0 in range(0, len(rows), chunk):
        idx = rows[c0 : c0 + chunk]
        num = np.zeros((len(idx), 2))
        den = np.zeros(len(idx))
        den2 = np.zeros(len(idx))
        for k in _IMAGES:
            for m in _X_IMAGES:
                dx = x[idx, None] - (x[None, :] + k * s + m * L)
                dy = y[idx, None] - (y[None, :] + k * L)
                g = np.exp(-(dx**2 + dy**2) / kernel.width**2)
                g *= (np.abs(dx) <= r) & (np.abs(dy) <= r)
                den += g.sum(axis=1)
                den2 += (g * g).sum(axis=1)
                num[:, 0] += g @ (velocities[:, 0] + IMAGE_VELOCITY * k)
                num[:, 1] += g @ velocities[:, 1]
        out[c0 : c0 + chunk, :2] = num / den[:, None]
        out[c0 : c0 + chunk, 2] = den
        out[c0 : c0 + chunk, 3] = den2
    return out


def reference_coarse_grain(
    positions: np.ndarray,
    velocities: np.ndarray | None,
    *,
    box_length: float,
    offset: float,
    fields: str | Iterable[str] = FIELD_NAMES,
    shape: tuple[int, int] = (32, 32),
    width: float = 1.0,
    cutoff: float = 4.0,
    normalisation: str = "grid",
    chunk: int = 64,
    particles: slice | None = None,
) -> dict[str, np.ndarray]:
    """Dense numpy evaluation of Eqs. (cgdn), (cgvv), (cgtm) on cell centres.

    Parameters
    ----------
    positions, velocities, box_length, offset, fields, width, cutoff, normalisation
        As for :func:`shearband.coarse.coarse_grain` with arrays (lengths in ``d``,
        velocities in ``U/2``; ``offset`` required).
    shape : (int, int)
        Cells per axis.
    chunk : int
        Particles per broadcast block.
    particles : slice, optional
        Deposit only these particles, for timing a part of a large system; the particle
        velocities for ``theta`` are then still computed from all particles.

    Returns
    -------
    dict of str to ndarray (nx, ny)
    """
    names = parse_fields(fields)
    kernel = GaussianKernel(width, cutoff)
    pos = np.asarray(positions, dtype=float)
    vel = None if velocities is None else np.asarray(velocities, dtype=float)
    L = float(box_length)
    s = float(offset) % L
    nx, ny = shape
    hx, hy = L / nx, L / ny
    xc = (np.arange(nx) + 0.5) * hx
    yc = (np.arange(ny) + 0.5) * hy
    r, w = kernel.radius, kernel.width
    cont = math.sqrt(math.pi) * w
    sel = np.arange(len(pos))[particles if particles is not None else slice(None)]
    cols = [np.ones(len(sel))]
    jumps = [0.0]
    if any(n != "nu" for n in names):
        if vel is None:
            raise ValueError("velocities is required for the fields u, w and theta")
        cols += [vel[sel, 0], vel[sel, 1]]
        jumps += [IMAGE_VELOCITY, 0.0]
    if "theta" in names or "theta_bias" in names:
        assert vel is not None  # needed (and checked) above
        uv = reference_particle_velocity(pos, vel, L, s, kernel, rows=sel)
        cols.append(0.5 * ((vel[sel, 0] - uv[:, 0]) ** 2 + (vel[sel, 1] - uv[:, 1]) ** 2))
        cols.append(1.0 - 2.0 / uv[:, 2] + uv[:, 3] / uv[:, 2] ** 2)
        jumps += [0.0, 0.0]
    q = np.stack(cols, axis=1)
    jump = np.asarray(jumps)
    sums = np.zeros((len(jump), nx, ny))
    for c0 in range(0, len(sel), chunk):
        idx = sel[c0 : c0 + chunk]
        qi = q[c0 : c0 + chunk]
        px, py = pos[idx, 0], pos[idx, 1]
        gys, gxs = [], []
        for k in _IMAGES:
            dy = yc[None, :] - (py[:, None] + k * L)
            gys.append(np.exp(-(dy**2) / w**2) * (np.abs(dy) <= r))
            gx = np.zeros((len(idx), nx))
            for m in _X_IMAGES:
                dx = xc[None, :] - (px[:, None] + k * s + m * L)
                gx += np.exp(-(dx**2) / w**2) * (np.abs(dx) <= r)
            gxs.append(gx)
        if normalisation == "grid":
            zy = np.asarray(sum(g.sum(axis=1) for g in gys)) * hy
            zx = [g.sum(axis=1) * hx for g in gxs]
        else:
            zy = np.full(len(idx), cont)
            zx = [zy] * 3
        for k, gy, gx, z in zip(_IMAGES, gys, gxs, zx, strict=True):
            weight = (gx / z[:, None])[:, :, None] * (gy / zy[:, None])[:, None, :]
            qk = qi + k * jump[None, :]
            sums += np.tensordot(qk.T, weight, axes=(1, 0))
    out: dict[str, np.ndarray] = {}
    col = {"u": 1, "w": 2, "theta": 3, "theta_bias": 4}
    with np.errstate(invalid="ignore", divide="ignore"):
        for name in names:
            if name == "nu":
                out[name] = (math.pi / 4.0) * sums[0]
            else:
                out[name] = np.where(sums[0] > 0, sums[col[name]] / sums[0], np.nan)
    return out
