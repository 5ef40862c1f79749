r"""The ETDRK4 weights per Fourier mode and the tableau record of one step.

:func:`etdrk4_weights` (and, for the stepper, the kernels :func:`_weights_kernel`,
:func:`_step_weights_kernel` and their numpy twins) compute the weights

.. math::

    E = e^{z}, \quad E_{1/2} = e^{z/2}, \quad Q = \tfrac{h}{2} \varphi_1(z/2), \quad
    f_1 = h(\varphi_1 - 3 \varphi_2 + 4 \varphi_3), \quad
    f_2 = h(\varphi_2 - 2 \varphi_3), \quad
    f_3 = h(4 \varphi_3 - \varphi_2)

of :math:`z = h L_k` (a 30-term Taylor series for :math:`|z| < 1`, the Kassam-Trefethen
closed forms otherwise; :func:`etdrk4_weights_contour` is the contour-integral reference of
the tests).  :class:`StepWeights` labels them for one step on every backend and operator;
the scheme is described in :mod:`shearband.tdgl.etdrk4`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba as nb
import numpy as np

from .phi import _TAYLOR_TERMS, _f123, _phi123

#: an absent weight (no mid-step correction)
_EMPTY = np.empty(0)

__all__ = ["StepWeights", "etdrk4_weights", "etdrk4_weights_contour"]


@nb.njit(cache=True)
def _weights_kernel(zh, h, e, e2, q, f1, f2, f3):
    """Fill ETDRK4 weights for ``zh = h * L`` (flat arrays; the f's from :func:`_f123`)."""
    for i in range(zh.size):
        z = zh[i]
        ez = np.exp(z)
        e[i] = ez
        e2[i] = np.exp(0.5 * z)
        f1[i], f2[i], f3[i] = _f123(z, ez, h)
        q1, _, _ = _phi123(0.5 * z)
        q[i] = 0.5 * h * q1


@nb.njit(cache=True)
def _step_weights_kernel(base, sxx, sxz, c1, c2, g1, g2, h, e, e2, q, f1, f2, f3, g, ginv):
    """Weights for the time-dependent operator ``Lbar = base + c1 sxx + c2 sxz`` and the
    mid-step correction ``G = exp(g1 sxx + g2 sxz)`` in one pass (flat arrays).
    """
    for i in range(base.size):
        z = h * (base[i] + c1 * sxx[i] + c2 * sxz[i])
        hz = 0.5 * z
        eh = np.exp(hz)
        ez = eh * eh
        e[i] = ez
        e2[i] = eh
        f1[i], f2[i], f3[i] = _f123(z, ez, h)
        if abs(hz) < 1.0:
            q1, _, _ = _phi123(hz)
            q[i] = 0.5 * h * q1
        else:
            q[i] = 0.5 * h * (eh - 1.0) / hz
        lg = g1 * sxx[i] + g2 * sxz[i]
        gi = np.exp(lg)
        g[i] = gi
        ginv[i] = 1.0 / gi


def _phi123_numpy(z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """phi_1, phi_2, phi_3 of an array (Taylor series for ``|z| < 1``, closed forms else)."""
    z = np.asarray(z)
    small = np.abs(z) < 1.0
    p = [np.zeros_like(z) for _ in range(3)]
    zs = z[small]
    if zs.size:
        acc = [np.zeros_like(zs) for _ in range(3)]
        term = np.ones_like(zs)
        fact = 1.0
        for n in range(_TAYLOR_TERMS):
            f1 = fact * (n + 1)
            f2 = f1 * (n + 2)
            f3 = f2 * (n + 3)
            acc[0] += term / f1
            acc[1] += term / f2
            acc[2] += term / f3
            term = term * zs
            fact *= n + 1
        for k in range(3):
            p[k][small] = acc[k]
    zl = z[~small]
    if zl.size:
        ez = np.exp(zl)
        p[0][~small] = (ez - 1.0) / zl
        p[1][~small] = (ez - 1.0 - zl) / (zl * zl)
        p[2][~small] = (ez - 1.0 - zl - 0.5 * zl * zl) / (zl * zl * zl)
    return p[0], p[1], p[2]


def _f123_numpy(z: np.ndarray, ez: np.ndarray, h: float) -> tuple[np.ndarray, ...]:
    """Array version of :func:`_f123`."""
    small = np.abs(z) < 1.0
    out = [np.empty_like(z) for _ in range(3)]
    if small.any():
        p1, p2, p3 = _phi123_numpy(z[small])
        out[0][small] = h * (p1 - 3.0 * p2 + 4.0 * p3)
        out[1][small] = h * (p2 - 2.0 * p3)
        out[2][small] = h * (4.0 * p3 - p2)
    big = ~small
    if big.any():
        zb, eb = z[big], ez[big]
        z3 = zb * zb * zb
        out[0][big] = h * (-4.0 - zb + eb * (4.0 - 3.0 * zb + zb * zb)) / z3
        out[1][big] = h * (2.0 + zb + eb * (zb - 2.0)) / z3
        out[2][big] = h * (-4.0 - 3.0 * zb - zb * zb + eb * (4.0 - zb)) / z3
    return out[0], out[1], out[2]


def etdrk4_weights(lin: np.ndarray, h: float) -> tuple[np.ndarray, ...]:
    r"""ETDRK4 weights ``(E, E2, Q, f1, f2, f3)`` for the diagonal operator ``lin``.

    Parameters
    ----------
    lin : ndarray (real or complex)
        Eigenvalues ``L_k`` of the linear operator (units :math:`1/\tau`).
    h : float
        Time step (units ``tau``).
    """
    zh = np.ascontiguousarray(h * lin).ravel()
    out = [np.empty_like(zh) for _ in range(6)]
    _weights_kernel(zh, float(h), *out)
    return tuple(o.reshape(lin.shape) for o in out)


def etdrk4_weights_contour(lin: np.ndarray, h: float, m: int = 64) -> tuple[np.ndarray, ...]:
    r"""Reference weights from the Kassam-Trefethen contour integral.

    The integral takes ``m`` points on a unit circle around each :math:`h L_k`; used to test
    :func:`etdrk4_weights`.

    Parameters
    ----------
    lin : numpy.ndarray
        The linear rates :math:`L_k` per unit :math:`\tau` (complex).
    h : float
        Step length, in :math:`\tau`.
    m : int
        Number of contour points.

    Returns
    -------
    tuple of numpy.ndarray
        :math:`e^{h L}`, :math:`e^{h L/2}`, :math:`Q`, :math:`f_1`, :math:`f_2`, :math:`f_3`, of
        the shape of ``lin``.
    """
    lin = np.asarray(lin, dtype=complex)
    r = np.exp(2j * np.pi * (np.arange(1, m + 1) - 0.5) / m)  # full circle: complex L
    lr = h * lin[..., None] + r
    lr2 = 0.5 * h * lin[..., None] + r
    q = 0.5 * h * np.mean((np.exp(lr2) - 1) / lr2, axis=-1)
    f1 = h * np.mean((-4 - lr + np.exp(lr) * (4 - 3 * lr + lr**2)) / lr**3, axis=-1)
    f2 = h * np.mean((2 + lr + np.exp(lr) * (-2 + lr)) / lr**3, axis=-1)
    f3 = h * np.mean((-4 - 3 * lr - lr**2 + np.exp(lr) * (4 - lr)) / lr**3, axis=-1)
    return np.exp(h * lin), np.exp(0.5 * h * lin), q, f1, f2, f3


@dataclass(frozen=True)
class StepWeights:
    """The ETDRK4 tableau of one step :math:`[t, t + h]`: weights per Fourier mode (flat arrays).

    :meth:`ETDRK4Stepper.advance <shearband.tdgl.etdrk4.ETDRK4Stepper.advance>` combines
    them, on every backend and for every operator,
    as (``N`` the nonlinearity in Fourier space, ``u`` the coefficients at ``t``)

    .. math::

        a &= E_{1/2} u + Q\\, N(u), \\qquad
        b = E_{1/2} u + Q\\, N(G a) / G, \\\\
        c &= E^c_{1/2} a + Q^c \\left(2 N(G b) / G - N(u)\\right), \\\\
        u(t + h) &= E u + f_1 N(u) + 2 f_2 \\left(N(G a)/G + N(G b)/G\\right)
                    + f_3 N(c)

    (Cox-Matthews ETDRK4 in the Kassam-Trefethen form; module docstring).  Without a
    mid-step correction ``g`` and ``g_inv`` are empty (``G = 1``); for the diagonal
    operators stage ``c`` uses the half-step weights of ``a`` and ``b``, the Lees-Edwards
    operators give it its own (:func:`~shearband.tdgl.kelvin_weights.kelvin_step_weights`).
    """

    #: full-step factor ``exp(Lambda(h))``
    e: np.ndarray
    #: half-step factor and weight ``(h/2) phi_1`` of stages ``a`` and ``b``
    e_half: np.ndarray
    q_half: np.ndarray
    #: the same for stage ``c``
    e_half_c: np.ndarray
    q_half_c: np.ndarray
    #: final-combination weights ``h (phi_1 - 3 phi_2 + 4 phi_3)``, ``h (phi_2 - 2 phi_3)``,
    #: ``h (4 phi_3 - phi_2)``
    f1: np.ndarray
    f2: np.ndarray
    f3: np.ndarray
    #: mid-step correction ``G(h/2)`` and its inverse (empty: none)
    g: np.ndarray
    g_inv: np.ndarray

    @classmethod
    def diagonal(
        cls,
        e: np.ndarray,
        e_half: np.ndarray,
        q_half: np.ndarray,
        f1: np.ndarray,
        f2: np.ndarray,
        f3: np.ndarray,
        g: np.ndarray = _EMPTY,
        g_inv: np.ndarray = _EMPTY,
    ) -> StepWeights:
        r"""Weights of a diagonal operator (stage :math:`c` shares the half-step weights).

        Parameters
        ----------
        e : numpy.ndarray
            Full-step factor :math:`e^{\Lambda(h)}`.
        e_half : numpy.ndarray
            Half-step factor :math:`E_{1/2}`.
        q_half : numpy.ndarray
            Half-step weight :math:`Q = (h/2) \varphi_1`.
        f1, f2, f3 : numpy.ndarray
            Final-combination weights :math:`f_1, f_2, f_3` (in :math:`\tau`).
        g, g_inv : numpy.ndarray
            Mid-step correction :math:`G(h/2)` and its inverse (empty: none).

        Returns
        -------
        StepWeights
            The tableau, with stage :math:`c` using the weights of :math:`a` and :math:`b`.
        """
        return cls(e, e_half, q_half, e_half, q_half, f1, f2, f3, g, g_inv)

    @classmethod
    def lees_edwards(
        cls,
        e: np.ndarray,
        e_half: np.ndarray,
        e_half_c: np.ndarray,
        q_half: np.ndarray,
        q_half_c: np.ndarray,
        f1: np.ndarray,
        f2: np.ndarray,
        f3: np.ndarray,
    ) -> StepWeights:
        r"""Weights of a Lees-Edwards operator.

        The arguments come in the order of
        :func:`~shearband.tdgl.kelvin_weights.kelvin_step_weights`.

        Parameters
        ----------
        e : numpy.ndarray
            Full-step factor :math:`e^{\Lambda(h)}`.
        e_half, e_half_c : numpy.ndarray
            Half-step factors of stages :math:`a, b` and of stage :math:`c`.
        q_half, q_half_c : numpy.ndarray
            Half-step weights of stages :math:`a, b` and of stage :math:`c` (in :math:`\tau`).
        f1, f2, f3 : numpy.ndarray
            Final-combination weights :math:`f_1, f_2, f_3` (in :math:`\tau`).

        Returns
        -------
        StepWeights
            The tableau, without mid-step correction (:math:`G = 1`).
        """
        return cls(e, e_half, q_half, e_half_c, q_half_c, f1, f2, f3, _EMPTY, _EMPTY)
