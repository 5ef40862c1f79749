"""Compiled Fourier mode sums of the particle densities (no grid, no coarse-graining kernel).

For ``N`` disks of mass ``m`` with positions ``(x_j, y_j)`` in ``[0, L)`` and full-step lab-frame
velocities ``v_j``, the *peculiar* velocity is :math:`V_j = v_j - \\epsilon' (y_j - L/2) e_x` with
:math:`\\epsilon' = U / L` (``U`` the speed of the upper Lees-Edwards image in :math:`U/2`, so
:math:`\\epsilon' = \\epsilon = 2 d / L` for the paper's ``U = 2``).  The four densities of a mode
are the per-particle sums

.. math::

    \\hat a(\\mathbf k) = \\frac{1}{N} \\sum_j f_j\\,
    e^{-i \\mathbf k \\cdot (\\mathbf r_j - \\mathbf c)}, \\qquad
    f_j \\in \\{1,\\; m V_{x,j},\\; m V_{y,j},\\; m |V_j|^2 / 2\\}

(number, peculiar x- and y-momentum, peculiar kinetic energy), :math:`c = (L/2, L/2)` the box
centre (the phase origin of :mod:`shearband.compare.amplitude`: :math:`e^{-i \\pi n \\zeta}` with
:math:`\\zeta = 2 y / L - 1`).

Layering modes (:func:`layering_mode_sums`): :math:`k = (0, 2 \\pi n / L)`, :math:`n = 1\\ldots M`.
These are the x-averaged densities; they are periodic under the Lees-Edwards image map (which shifts
``x`` only) and ``V`` is the same in every image, so positions folded into ``[0, L)`` give them
exactly.

Sheared (Kelvin) labels (:func:`kelvin_mode_sums`): a label ``(m, n)`` at strain
:math:`\\gamma = \\epsilon' t` (accumulated since ``t = 0``, *not* reduced modulo 1) is the lab
wavevector

.. math::

    \\mathbf k = \\left(\\frac{2\\pi m}{L},\\;
    \\frac{2\\pi n}{L} - \\frac{2\\pi m}{L}\\,\\gamma\\right),

the wavevector that the shear flow advects out of :math:`(2 \\pi m / L, 2 \\pi n / L)` at ``t = 0``.
Why it is Lees-Edwards periodic: the image of a disk above the box is at
:math:`(x + s, y + L)` with the offset :math:`s = U t - j L = \\gamma L - j L` for some integer
``j`` (``s`` is kept in ``[0, L)``); its phase changes by
:math:`k_x s + k_y L = (2 \\pi m / L)(\\gamma L - j L) + 2 \\pi n - 2 \\pi m \\gamma = 2 \\pi (n - m
j)`, a multiple of :math:`2 \\pi`; an image to the side (:math:`x + L`) changes it by :math:`2 \\pi
m`.  So every image of a disk contributes the same term, and the sum over the folded positions is
the sum over any images.  ``m = 0`` gives the layering modes.

All sums run serially in particle order (deterministic bits); the phase of mode ``n`` is built
by complex multiplication from that of mode 1 (one ``exp`` per disk and label family).
Cost: ``N = 8192``, ``M = 16`` takes about 0.45 ms (``tests/dem/test_modes_kernel.py``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["MODE_FIELDS", "kelvin_mode_sums", "layering_mode_sums", "layering_mode_sums_of_state"]

#: The four densities of a mode, in column order.
MODE_FIELDS: tuple[str, ...] = ("number", "momentum_x", "momentum_y", "energy")


#: Disks per block of :func:`_layering`: the phase chains of a block are independent, so the
#: accumulation loop that follows them vectorises (0.6 -> 0.45 ms at N = 8192, M = 16).
_BLOCK = 64


@njit(cache=True)
def _layering(x, y, vx, vy, fx, fy, hdt_inv_m, mass, L, U, modes):
    n = x.size
    out = np.zeros((modes, 4), dtype=np.complex128)
    if n == 0:
        return out
    eps = U / L
    half = 0.5 * L
    kappa = 2.0 * math.pi / L
    acc = np.zeros((8, modes))  # rows: re/im of number, m V_x, m V_y, m |V|^2 / 2
    pr = np.empty((_BLOCK, modes))
    pi_ = np.empty((_BLOCK, modes))
    w = np.empty((_BLOCK, 4))
    for j0 in range(0, n, _BLOCK):
        nb = min(_BLOCK, n - j0)
        for b in range(nb):
            j = j0 + b
            dy = y[j] - half
            wx = vx[j] + hdt_inv_m * fx[j] - eps * dy
            wy = vy[j] + hdt_inv_m * fy[j]
            w[b, 0] = 1.0
            w[b, 1] = mass * wx
            w[b, 2] = mass * wy
            w[b, 3] = 0.5 * mass * (wx * wx + wy * wy)
            c1 = math.cos(kappa * dy)
            s1 = -math.sin(kappa * dy)  # e^{-i k_1 (y - L/2)}
            cr = c1
            ci = s1
            for q in range(modes):  # e^{-i k_{q+1} (y - L/2)} by complex multiplication
                pr[b, q] = cr
                pi_[b, q] = ci
                nr = cr * c1 - ci * s1
                ci = cr * s1 + ci * c1
                cr = nr
        for b in range(nb):
            for f in range(4):
                wf = w[b, f]
                for q in range(modes):
                    acc[2 * f, q] += wf * pr[b, q]
                    acc[2 * f + 1, q] += wf * pi_[b, q]
    inv_n = 1.0 / n
    for q in range(modes):
        for f in range(4):
            out[q, f] = complex(acc[2 * f, q] * inv_n, acc[2 * f + 1, q] * inv_n)
    return out


def _columns(
    positions: np.ndarray, velocities: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``x, y, vx, vy`` of ``(N, 2)`` positions and velocities as contiguous float64 arrays."""
    pos = np.ascontiguousarray(positions, dtype=np.float64)
    vel = np.ascontiguousarray(velocities, dtype=np.float64)
    return (
        np.ascontiguousarray(pos[:, 0]),
        np.ascontiguousarray(pos[:, 1]),
        np.ascontiguousarray(vel[:, 0]),
        np.ascontiguousarray(vel[:, 1]),
    )


def layering_mode_sums(
    positions: np.ndarray,
    velocities: np.ndarray,
    box_length: float,
    modes: int,
    shear_velocity: float = 2.0,
    mass: float = 1.0,
) -> np.ndarray:
    r"""Layering-mode sums ``a_n``, :math:`n = 1\ldots \text{modes}`, of one frame (module
    docstring).

    Parameters
    ----------
    positions : ndarray (N, 2)
        Disk centres in ``[0, L)`` (units ``d``).
    velocities : ndarray (N, 2)
        Full-step lab-frame velocities (units :math:`U/2`, streaming profile included).
    box_length : float
        ``L`` (units ``d``).
    modes : int
        Highest mode ``M`` (>= 1).
    shear_velocity : float
        Speed of the upper image ``U`` (units :math:`U/2`; the paper's value is 2).
    mass : float
        Disk mass (units ``m``).

    Returns
    -------
    ndarray (modes, 4) complex
        Row :math:`n - 1`: number, ``m V_x``, ``m V_y`` and :math:`m \lvert V\rvert ^2 / 2` sums
        divided by ``N`` (dimensionless, :math:`U/2`, :math:`U/2`, :math:`U^2/4`; mass ``m``).
    """
    x, y, vx, vy = _columns(positions, velocities)
    zero = np.zeros(x.size)
    return _layering(
        x, y, vx, vy, zero, zero, 0.0, float(mass), float(box_length), float(shear_velocity),
        int(modes),
    )  # fmt: skip


@njit(cache=True)
def layering_mode_sums_of_state(x, y, vx, vy, fx, fy, hdt, inv_m, mass, L, U, modes):
    """:func:`layering_mode_sums` of the DEM kernels' state (half-step velocities, forces).

    The full-step velocity is :math:`v = v_{half} + (dt/2) f / m`, as in
    ``Simulation.velocities_now``; no temporary arrays.

    Parameters
    ----------
    x, y, vx, vy, fx, fy : ndarray (N,)
        Positions (``d``), half-step velocities (:math:`U/2`) and forces.
    hdt, inv_m, mass : float
        :math:`dt/2` (:math:`2d/U`), :math:`1/m` and :math:`m`.
    L, U : float
        Box side (``d``) and shear velocity (:math:`U/2`).
    modes : int
        Highest mode (>= 1).

    Returns
    -------
    ndarray (modes, 4) complex
        As :func:`layering_mode_sums`.
    """
    return _layering(x, y, vx, vy, fx, fy, hdt * inv_m, mass, L, U, modes)


@njit(cache=True)
def _kelvin(x, y, vx, vy, mass, L, U, labels_m, labels_n, strain):
    n = x.size
    k = labels_m.size
    out = np.zeros((k, 4), dtype=np.complex128)
    if n == 0:
        return out
    eps = U / L
    half = 0.5 * L
    kappa = 2.0 * math.pi / L
    acc_r = np.zeros((k, 4))
    acc_i = np.zeros((k, 4))
    kx = np.empty(k)
    ky = np.empty(k)
    for q in range(k):
        kx[q] = kappa * labels_m[q]
        ky[q] = kappa * labels_n[q] - kappa * labels_m[q] * strain
    for j in range(n):
        dx = x[j] - half
        dy = y[j] - half
        wx = vx[j] - eps * dy
        wy = vy[j]
        px = mass * wx
        py = mass * wy
        en = 0.5 * mass * (wx * wx + wy * wy)
        for q in range(k):
            ph = kx[q] * dx + ky[q] * dy
            cr = math.cos(ph)
            ci = -math.sin(ph)
            acc_r[q, 0] += cr
            acc_i[q, 0] += ci
            acc_r[q, 1] += px * cr
            acc_i[q, 1] += px * ci
            acc_r[q, 2] += py * cr
            acc_i[q, 2] += py * ci
            acc_r[q, 3] += en * cr
            acc_i[q, 3] += en * ci
    inv_n = 1.0 / n
    for q in range(k):
        for f in range(4):
            out[q, f] = complex(acc_r[q, f] * inv_n, acc_i[q, f] * inv_n)
    return out


def kelvin_mode_sums(
    positions: np.ndarray,
    velocities: np.ndarray,
    box_length: float,
    labels: np.ndarray,
    strain: float,
    shear_velocity: float = 2.0,
    mass: float = 1.0,
) -> np.ndarray:
    r"""Mode sums at sheared (Kelvin) labels ``(m, n)`` and strain ``gamma`` (module docstring).

    Parameters
    ----------
    positions, velocities : ndarray (N, 2)
        As in :func:`layering_mode_sums` (positions folded into ``[0, L)``, any
        Lees-Edwards offset: the sum does not depend on which image holds a disk).
    box_length : float
        ``L`` (units ``d``).
    labels : array of int, shape (K, 2)
        ``(m, n)`` per row: lab wavevector :math:`(2 \pi m / L, 2 \pi n / L - 2 \pi m \gamma / L)`.
    strain : float
        :math:`\gamma = \epsilon' t` accumulated since ``t = 0`` (:math:`\epsilon' = U / L`; ``t``
        in :math:`2d/U`); the Lees-Edwards offset of the frame is ``(gamma L) mod L``.
    shear_velocity, mass : float
        As in :func:`layering_mode_sums`.

    Returns
    -------
    ndarray (K, 4) complex
        Number, ``m V_x``, ``m V_y``, :math:`m \lvert V\rvert ^2/2` sums divided by ``N`` per label;
        labels ``(0, n)`` equal row :math:`n - 1` of :func:`layering_mode_sums`.

    Raises
    ------
    ValueError
        If ``labels`` is not an integer array of shape (K, 2).
    """
    lab = np.asarray(labels)
    if lab.ndim != 2 or lab.shape[1] != 2 or not np.issubdtype(lab.dtype, np.integer):
        raise ValueError(f"labels must be an integer array of shape (K, 2), got {lab!r}")
    x, y, vx, vy = _columns(positions, velocities)
    return _kelvin(
        x,
        y,
        vx,
        vy,
        float(mass),
        float(box_length),
        float(shear_velocity),
        np.ascontiguousarray(lab[:, 0], dtype=np.float64),
        np.ascontiguousarray(lab[:, 1], dtype=np.float64),
        float(strain),
    )
