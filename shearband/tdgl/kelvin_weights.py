"""ETDRK4 weights for a time-dependent diagonal linear operator with an exact integrating factor.

For ``dA_k/dtau = L_k(tau) A_k + N_k`` with ``Lambda_k(t1, t2) = int_{t1}^{t2} L_k`` known
exactly (the Lees-Edwards operators of :mod:`.operators`), one step ``[t, t + h]`` is the
Cox-Matthews ETDRK4 scheme with every ``exp(L s)`` replaced by the exact propagator
``exp(Lambda(t + s1, t + s2))``:

.. math::

    a &= E_2 u + Q_1 N(u),\\quad b = E_2 u + Q_1 N(a),\\quad
    c = E_3 a + Q_2 (2 N(b) - N(u)),\\\\
    u(t+h) &= E u + f_1 N(u) + 2 f_2 (N(a) + N(b)) + f_3 N(c),

with ``E = e^{Lambda(0, h)}``, ``E_2 = e^{Lambda(0, h/2)}``, ``E_3 = e^{Lambda(h/2, h)}``,
``Q_1 = int_0^{h/2} e^{Lambda(s, h/2)} ds``, ``Q_2 = int_{h/2}^h e^{Lambda(s, h)} ds`` and
``f_j = int_0^h e^{Lambda(s, h)} l_j(s/h) ds`` for the quadratic Lagrange polynomials
``l_1 = (1 - x)(1 - 2x)``, ``l_2 = x(1 - x)``, ``l_3 = x(2x - 1)`` of the nodes 0, 1/2, 1
(for a constant ``L`` these are Kassam-Trefethen's weights, and ``E_3 = E_2``,
``Q_2 = Q_1``).  Every factor is ``exp`` of an integral of ``L`` over a *forward* interval,
so nothing overflows when ``L`` varies by many orders within a step (the Lees-Edwards
quadratic operator's ``-D (p - k tau/eps)^2`` does: a step-average substitution
``A = G y`` as for the lab-frame ``D1(tau)``, ``D2(tau)`` would need ``G ~ e^{380}`` at
``tau ~ 1``, ``eps ~ 0.01`` on a 128^2 grid).  The scheme is exact for the linear problem
(each mode is multiplied by ``E``); its fourth order in ``h`` is measured in the tests.

The integrals are computed per mode by adaptive Gauss-Legendre quadrature (8 nodes) on
pieces over which ``|Lambda|`` varies by at most :data:`PIECE_VARIATION` (16 nodes, or 6
where it varies by at most :data:`SMALL_VARIATION`; relative error < 1e-14); pieces whose
kernel is below ``e^{-40}`` (round-off) at both ends are dropped.  Stiff modes (``|Lambda|
> 200`` over a half step) whose exponent is linear to within 1/2 over the last ``40/|L|``
use 20-node Gauss-Laguerre in ``y = |Re L| (t_end - s)`` instead.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

__all__ = ["PIECE_VARIATION", "kelvin_step_weights"]

#: Largest ``|Lambda|`` over one quadrature piece: 16-node Gauss-Legendre (error < 1e-14);
#: pieces with ``|Lambda| <= SMALL_VARIATION`` use 6 nodes (error < 1e-14).
PIECE_VARIATION = 16.0
SMALL_VARIATION = 1.5
#: Kernel values below ``exp(NEGLIGIBLE)`` at both ends of a piece are dropped (below
#: round-off relative to the kernel's value 1 at the end of the interval).
NEGLIGIBLE = -40.0
#: ``|Re Lambda|`` over a half step above which a mode is treated as stiff (Gauss-Laguerre).
STIFF = 200.0

_GL_X, _GL_W = np.polynomial.legendre.leggauss(16)
_GL_X = np.ascontiguousarray(0.5 * (_GL_X + 1.0))  # nodes on [0, 1]
_GL_W = np.ascontiguousarray(0.5 * _GL_W)
_GS_X, _GS_W = np.polynomial.legendre.leggauss(6)
_GS_X = np.ascontiguousarray(0.5 * (_GS_X + 1.0))
_GS_W = np.ascontiguousarray(0.5 * _GS_W)
_LAG_X, _LAG_W = np.polynomial.laguerre.laggauss(20)
_LAG_X = np.ascontiguousarray(_LAG_X)
_LAG_W = np.ascontiguousarray(_LAG_W)


@nb.njit(cache=True)
def _hermite(y0, y1, d0, d1, s):
    """Cubic Hermite interpolant on [0, 1] (``d0, d1`` are derivatives times the width)."""
    s2 = s * s
    s3 = s2 * s
    return (
        (2 * s3 - 3 * s2 + 1) * y0
        + (s3 - 2 * s2 + s) * d0
        + (-2 * s3 + 3 * s2) * y1
        + (s3 - s2) * d1
    )


@nb.njit(cache=True)
def _table_value(lam, rate, off, h, n, t):
    """``Lambda(t)`` of one label from its node table (``t`` in [0, n h])."""
    x = t / h
    j = int(math.floor(x))
    if j >= n:
        j = n - 1
    if j < 0:
        j = 0
    s = x - j
    return _hermite(lam[off + j], lam[off + j + 1], rate[off + j] * h, rate[off + j + 1] * h, s)


@nb.njit(cache=True)
def _adiabatic_c(cc, rr, off, n, u0, du, qs, q):
    """``C(q) = int R dq`` of one ``|k|`` row on its asinh grid (linear beyond the ends)."""
    u = math.asinh(q / qs)
    x = (u - u0) / du
    if x <= 0.0:
        return cc[off] + rr[off] * (q - qs * math.sinh(u0))
    if x >= n:
        return cc[off + n] + rr[off + n] * (q - qs * math.sinh(u0 + n * du))
    j = int(math.floor(x))
    if j >= n:
        j = n - 1
    s = x - j
    ua = u0 + j * du
    ub = ua + du
    da = rr[off + j] * qs * math.cosh(ua) * du
    db = rr[off + j + 1] * qs * math.cosh(ub) * du
    return _hermite(cc[off + j], cc[off + j + 1], da, db, s)


@nb.njit(cache=True, inline="always")
def _dlam(i, t1, t2, kind, fp, ip, tab_lam, tab_rate, ad_c, ad_r):
    """``Lambda_i(t1, t2) = int_{t1}^{t2} L_i`` of mode ``i`` (complex).

    ``kind`` 0: the quadratic Lees-Edwards operator with spectral symbols, ``fp`` =
    ``(sigma_re, sigma_im, D_re, D_im, eps)``, ``ip`` unused, per-mode ``tab_lam = k``,
    ``tab_rate = p``.  ``kind`` 1: the same with general (finite-difference) symbols
    ``ad_c = (s_xx, s_xz, s_zz)`` per mode (stacked).  ``kind`` 2: the exact Kelvin
    operator (see :class:`~shearband.tdgl.operators.ExactKelvinOperator.kernel_args`).
    """
    h = t2 - t1
    if kind == 0:
        sig = complex(fp[0], fp[1])
        dd = complex(fp[2], fp[3])
        eps = fp[4]
        k = tab_lam[i]
        p = tab_rate[i]
        q1 = p - k * t1 / eps
        q2 = p - k * t2 / eps
        return sig * h - dd * (h * (q1 * q1 + q1 * q2 + q2 * q2) / 3.0)
    if kind == 1:
        sig = complex(fp[0], fp[1])
        dd = complex(fp[2], fp[3])
        eps = fp[4]
        n = ad_c.size // 3
        sxx = ad_c[i]
        sxz = ad_c[n + i]
        szz = ad_c[2 * n + i]
        d2 = h * (t2 + t1)
        d3 = h * (t2 * t2 + t1 * t2 + t1 * t1)
        return sig * h + dd * (szz * h - sxz * d2 / eps + sxx * d3 / (3.0 * eps * eps))
    # kind 2: exact Kelvin operator
    # fp: (eps, qs, u0, du) ; ip per mode blocks: see kernel_args
    nm = ip[0]
    eps = fp[0]
    qs = fp[1]
    u0 = fp[2]
    du = fp[3]
    k = fp[4 + i]
    q0 = fp[4 + nm + i]
    r0 = fp[4 + 2 * nm + i]
    th = fp[4 + 3 * nm + i]  # exact-table horizon of the mode (0: none)
    th_h = fp[4 + 4 * nm + i]  # node spacing of its table
    if k == 0.0:
        return complex(r0 * h, 0.0)
    out = 0.0
    a = t1
    if a < th:
        b = min(t2, th)
        off = ip[1 + i]
        nn = ip[1 + nm + i]
        out += _table_value(tab_lam, tab_rate, off, th_h, nn, b) - _table_value(
            tab_lam, tab_rate, off, th_h, nn, a
        )
        a = b
    if a < t2:
        sg = 1.0 if k > 0 else -1.0
        ak = abs(k)
        row_off = ip[1 + 2 * nm + i]
        row_n = ip[1 + 3 * nm + i]
        qa = sg * (q0 - k * a / eps)
        qb = sg * (q0 - k * t2 / eps)
        ca = _adiabatic_c(ad_c, ad_r, row_off, row_n, u0, du, qs, qa)
        cb = _adiabatic_c(ad_c, ad_r, row_off, row_n, u0, du, qs, qb)
        out += (eps / ak) * (ca - cb)
    return complex(out, 0.0)


@nb.njit(cache=True)
def _half_integrals(i, ta, tb, h, x0, kind, fp, ip, tl, tr, ac, ar, gx, gw, res, stack_a, stack_b):
    """Integrals over ``[ta, tb]`` of ``exp(Lambda(s, tb)) g(s)`` for ``g = 1, l1, l2, l3``
    (``l_j`` of ``x = (s - x0)/h``), adaptive; results added to ``res[0..3]``."""
    whole = _dlam(i, ta, tb, kind, fp, ip, tl, tr, ac, ar)
    if whole.real < -STIFF:
        # stiff: the kernel decays within a small fraction of the interval from tb; if
        # Lambda(tb - x, tb) is linear in x there to within 1/2, Gauss-Laguerre in
        # y = lambda x (lambda = -Re L(tb)) is exact up to the smooth remainder
        dx = (tb - ta) * 1e-7
        lrate = _dlam(i, tb - dx, tb, kind, fp, ip, tl, tr, ac, ar) / dx
        lam = -lrate.real
        if lam * (tb - ta) > STIFF:
            xfar = -NEGLIGIBLE / lam
            dev = _dlam(i, tb - xfar, tb, kind, fp, ip, tl, tr, ac, ar) - lrate * xfar
            if abs(dev) < 0.5:
                for j in range(_LAG_X.size):
                    x = _LAG_X[j] / lam
                    if x >= tb - ta:
                        continue
                    s = tb - x
                    ker = np.exp(_dlam(i, s, tb, kind, fp, ip, tl, tr, ac, ar) + lam * x)
                    ker = ker * (_LAG_W[j] / lam)
                    xx = (s - x0) / h
                    res[0] += ker
                    res[1] += ker * ((1.0 - xx) * (1.0 - 2.0 * xx))
                    res[2] += ker * (xx * (1.0 - xx))
                    res[3] += ker * (xx * (2.0 * xx - 1.0))
                return
    top = 0
    stack_a[0] = ta
    stack_b[0] = tb
    top = 1
    width0 = tb - ta
    while top > 0:
        top -= 1
        a = stack_a[top]
        b = stack_b[top]
        var = _dlam(i, a, b, kind, fp, ip, tl, tr, ac, ar)
        if abs(var) > PIECE_VARIATION and (b - a) > width0 * 1e-15 and top < 198:
            xa = _dlam(i, a, tb, kind, fp, ip, tl, tr, ac, ar).real
            xb = _dlam(i, b, tb, kind, fp, ip, tl, tr, ac, ar).real if b < tb else 0.0
            if xa < NEGLIGIBLE and xb < NEGLIGIBLE:
                continue
            m = 0.5 * (a + b)
            stack_a[top] = a
            stack_b[top] = m
            stack_a[top + 1] = m
            stack_b[top + 1] = b
            top += 2
            continue
        w = b - a
        small = abs(var) <= SMALL_VARIATION
        nodes = _GS_X.size if small else gx.size
        for j in range(nodes):
            s = a + w * (_GS_X[j] if small else gx[j])
            wj = _GS_W[j] if small else gw[j]
            ker = np.exp(_dlam(i, s, tb, kind, fp, ip, tl, tr, ac, ar)) * (w * wj)
            x = (s - x0) / h
            res[0] += ker
            res[1] += ker * ((1.0 - x) * (1.0 - 2.0 * x))
            res[2] += ker * (x * (1.0 - x))
            res[3] += ker * (x * (2.0 * x - 1.0))


@nb.njit(cache=True)
def _kelvin_weights(t, h, kind, fp, ip, tl, tr, ac, ar, gx, gw, e, e2, e3, q1, q2, f1, f2, f3):
    res = np.zeros(4, dtype=np.complex128)
    stack_a = np.empty(200)
    stack_b = np.empty(200)
    for i in range(e.size):
        lam_full = _dlam(i, t, t + h, kind, fp, ip, tl, tr, ac, ar)
        lam_a = _dlam(i, t, t + 0.5 * h, kind, fp, ip, tl, tr, ac, ar)
        lam_b = _dlam(i, t + 0.5 * h, t + h, kind, fp, ip, tl, tr, ac, ar)
        e[i] = np.exp(lam_full)
        e2[i] = np.exp(lam_a)
        eb = np.exp(lam_b)
        e3[i] = eb
        res[:] = 0.0
        _half_integrals(
            i, t, t + 0.5 * h, h, t, kind, fp, ip, tl, tr, ac, ar, gx, gw, res, stack_a, stack_b
        )
        q1[i] = res[0]
        g1 = res[1] * eb
        g2 = res[2] * eb
        g3 = res[3] * eb
        res[:] = 0.0
        _half_integrals(
            i, t + 0.5 * h, t + h, h, t, kind, fp, ip, tl, tr, ac, ar, gx, gw, res, stack_a, stack_b
        )
        q2[i] = res[0]
        f1[i] = g1 + res[1]
        f2[i] = g2 + res[2]
        f3[i] = g3 + res[3]


def kelvin_step_weights(args: tuple, t: float, h: float, n: int) -> tuple[np.ndarray, ...]:
    """``(E, E2, E3, Q1, Q2, f1, f2, f3)`` (flat complex arrays of ``n`` modes) for the step
    ``[t, t + h]``; ``args`` = ``(kind, fp, ip, tab_lam, tab_rate, ad_c, ad_r)`` of an
    operator (:meth:`~shearband.tdgl.operators.KelvinOperator.kernel_args`)."""
    out = tuple(np.empty(n, dtype=complex) for _ in range(8))
    _kelvin_weights(float(t), float(h), *args, _GL_X, _GL_W, *out)  # type: ignore[call-arg]
    return out


@nb.njit(cache=True)
def _log_factors(t1, t2, kind, fp, ip, tl, tr, ac, ar, out):
    for i in range(out.size):
        out[i] = _dlam(i, t1, t2, kind, fp, ip, tl, tr, ac, ar)


def log_factors(args: tuple, t1: float, t2: float, n: int) -> np.ndarray:
    """``Lambda_k(t1, t2)`` of every mode (flat complex array)."""
    out = np.empty(n, dtype=complex)
    _log_factors(float(t1), float(t2), *args, out)  # type: ignore[call-arg]
    return out
