r"""ETDRK4 weights for a time-dependent diagonal linear operator with an exact integrating factor.

For :math:`dA_k/d\tau = L_k(\tau) A_k + N_k` with
:math:`\Lambda_k(t_1, t_2) = \int_{t_1}^{t_2} L_k \, d\tau` known exactly (the Lees-Edwards
operators of :mod:`.operators`), one step :math:`[t, t + h]` is the Cox-Matthews ETDRK4
scheme with every :math:`\exp(L s)` replaced by the exact propagator
:math:`\exp(\Lambda(t + s_1, t + s_2))`:

.. math::

    a &= E_2 u + Q_1 N(u),\quad b = E_2 u + Q_1 N(a),\quad
    c = E_3 a + Q_2 (2 N(b) - N(u)),\\
    u(t+h) &= E u + f_1 N(u) + 2 f_2 (N(a) + N(b)) + f_3 N(c),

with :math:`E = e^{\Lambda(0, h)}`, :math:`E_2 = e^{\Lambda(0, h/2)}`,
:math:`E_3 = e^{\Lambda(h/2, h)}`, :math:`Q_1 = \int_0^{h/2} e^{\Lambda(s, h/2)} ds`,
:math:`Q_2 = \int_{h/2}^h e^{\Lambda(s, h)} ds` and
:math:`f_j = \int_0^h e^{\Lambda(s, h)} l_j(s/h) ds` for the quadratic Lagrange polynomials
:math:`l_1 = (1 - x)(1 - 2x)`, :math:`l_2 = x(1 - x)`, :math:`l_3 = x(2x - 1)` of the nodes
0, 1/2, 1 (for a constant :math:`L` these are Kassam-Trefethen's weights, and
:math:`E_3 = E_2`, :math:`Q_2 = Q_1`).  Every factor is :math:`\exp` of an integral of
:math:`L` over a *forward* interval, so nothing overflows when :math:`L` varies by many
orders within a step (the Lees-Edwards quadratic operator's
:math:`-D (p - k \tau/\varepsilon)^2` does: a step-average substitution :math:`A = G y` as
for the lab-frame :math:`D_1(\tau)`, :math:`D_2(\tau)` would need :math:`G \sim e^{380}` at
:math:`\tau \sim 1`, :math:`\varepsilon \sim 0.01` on a :math:`128^2` grid).  The scheme is
exact for the linear problem (each mode is multiplied by :math:`E`); its fourth order in
:math:`h` is measured in the tests.

Quadratic operator (kinds 0 and 1 of :func:`_dlam`, the cost that matters): in
:math:`v = t_\text{end} - s` the exponent of a half step is the cubic

.. math::

    \Lambda(t_\text{end} - v, t_\text{end}) = a v + b v^2 + c v^3

(for the spectral symbols :math:`a = \sigma_c - D q_e^2`,
:math:`b = -D q_e k/\varepsilon`, :math:`c = -D k^2/(3 \varepsilon^2)`, :math:`q_e` the lab
wavenumber at :math:`t_\text{end}`; written about :math:`t_\text{end}` there is no
cancellation of large :math:`t`, unlike :math:`\Lambda(s, t_\text{end})` evaluated as a
difference of times).  Since :math:`\operatorname{Re} L \le \operatorname{Re} \sigma_c`, the
kernel is cut at the first :math:`v` where
:math:`\operatorname{Re} \Lambda \le -c_\text{cut} - \max(0, \operatorname{Re} \sigma_c) w`
(:math:`c_\text{cut}` = ``WINDOW_CUT``; found by bisection on the monotone pieces of the
real cubic; the rest of the half step is below :math:`e^{-32}` relative), and the window is
integrated by Gauss-Legendre with 6, 12 or 24 nodes on 1 or more equal panels chosen from
the size of the exponent on each panel (:data:`PANEL_A`, :data:`PANEL_B`, :data:`PANEL_C`,
measured bounds).  Stiff, nearly exponential half steps
(:math:`-\operatorname{Re} a \, w \ge 45` and :math:`b`, :math:`c`,
:math:`\operatorname{Im} a` small on the scale :math:`1/|\operatorname{Re} a|`; most labels
once :math:`\tau/\varepsilon` is large) use 8-node Gauss-Laguerre in
:math:`y = -\operatorname{Re} a \, v` instead.  Labels with a constant rate (:math:`k = 0`)
use the Kassam-Trefethen closed forms.  With real :math:`\sigma_c` and :math:`D` every
exponential is real.  All in one cached numba loop without Python objects: :math:`256^2`
labels cost about 0.03-0.05 s per step on the shared 2-core machine at small :math:`\tau`,
about 0.02 s later (was 0.3-0.7 s with the adaptive quadrature below), and the weights agree
with a 6x refined quadrature to about :math:`10^{-11}` of their scale (:math:`|Q|`) (tests).

Exact Kelvin operator (kind 2, tabulated): per mode adaptive Gauss-Legendre quadrature on
pieces over which :math:`|\Lambda|` varies by at most :data:`PIECE_VARIATION` (16 nodes, or
6 where it varies by at most :data:`SMALL_VARIATION`); pieces whose kernel is below
:math:`e^{-40}` (round-off) at both ends are dropped.  Stiff modes (:math:`|\Lambda| > 200`
over a half step) whose exponent is linear to within 1/2 over the last :math:`40/|L|` use
20-node Gauss-Laguerre in :math:`y = |\operatorname{Re} L| (t_\text{end} - s)` instead.
(:math:`\Lambda(s, t_\text{end})` is evaluated from the two times, which loses digits at
late times for stiff labels: for the quadratic operator this path was off by up to about
:math:`10^{-4}` relative in :math:`Q` at :math:`\tau = 20`.)
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from .phi import _f123, _phi123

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


def _legendre_01(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Nodes and weights of the ``n``-point Gauss-Legendre rule on ``[0, 1]`` (contiguous)."""
    x, w = np.polynomial.legendre.leggauss(n)
    return np.ascontiguousarray(0.5 * (x + 1.0)), np.ascontiguousarray(0.5 * w)


def _laguerre(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Nodes and weights of the ``n``-point Gauss-Laguerre rule (contiguous)."""
    x, w = np.polynomial.laguerre.laggauss(n)
    return np.ascontiguousarray(x), np.ascontiguousarray(w)


_GL_X, _GL_W = _legendre_01(16)
_GS_X, _GS_W = _legendre_01(6)
_LAG_X, _LAG_W = _laguerre(20)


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
    (``l_j`` of ``x = (s - x0)/h``), adaptive; results added to ``res[0..3]``.
    """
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


# --------------------------------------------------------------------------------------
# the polynomial operators (kinds 0 and 1): windowed Gauss-Legendre, no adaptivity
# --------------------------------------------------------------------------------------
#: The kernel is cut where ``Re Lambda(s, t_end) < -WINDOW_CUT - max(0, Re sigma_c) w``: the
#: rest of the half step contributes below ``e^{-WINDOW_CUT} ~ 5e-15`` relative.
WINDOW_CUT = 32.0
#: Largest ``|A|``, ``|B|``, ``|C|`` of an exponent ``A x + B x^2 + C x^3`` (``x`` in
#: ``[-1, 1]``, any complex phase) that one 24-node Gauss-Legendre panel integrates to a
#: relative error ~1e-13 (measured); a panel takes ``|A|/PANEL_A + |B|/PANEL_B + |C|/PANEL_C
#: <= 1`` (12 nodes: 5, 2.5, 1; 6 nodes: 0.8 with ``|B| + |C| <= 0.02``).
PANEL_A, PANEL_B, PANEL_C = 18.0, 12.0, 8.0

_G12_X, _G12_W = _legendre_01(12)
_LAG8_X, _LAG8_W = _laguerre(8)
_G24_X, _G24_W = _legendre_01(24)


@nb.njit(cache=True, inline="always")
def _cubic(a, b, c, v):
    return v * (a + v * (b + v * c))


@nb.njit(cache=True, inline="always")
def _add_node(r0, r1, r2, r3, ker, x):
    """The four half-step integrals plus one node's kernel ``ker`` (times the Lagrange weights).

    ``x`` is the node's place in the step, in units of ``h``; the weights are the quadratic
    Lagrange basis at ``x``.
    """
    return (
        r0 + ker,
        r1 + ker * ((1.0 - x) * (1.0 - 2.0 * x)),
        r2 + ker * (x * (1.0 - x)),
        r3 + ker * (x * (2.0 * x - 1.0)),
    )


@nb.njit(cache=True)
def _window(ar, br, cr, w, cut):
    """First ``v`` in ``(0, w]`` where ``ar v + br v^2 + cr v^3 <= -cut`` (``w`` if none).

    The real part is monotone between the roots of its derivative; the crossing is found
    by bisection on the first monotone piece that reaches ``-cut`` (to within 1/2 in the
    exponent, which is all the cut needs).
    """
    # the roots of ar + 2 br v + 3 cr v^2 in (0, w)
    r1 = w
    r2 = w
    if cr != 0.0:
        disc = br * br - 3.0 * ar * cr
        if disc > 0.0:
            sq = math.sqrt(disc)
            x1 = (-br - sq) / (3.0 * cr)
            x2 = (-br + sq) / (3.0 * cr)
            if x1 > x2:
                x1, x2 = x2, x1
            if 0.0 < x1 < w:
                r1 = x1
                r2 = x2 if x2 < w else w
            elif 0.0 < x2 < w:
                r1 = x2
    elif br != 0.0:
        x1 = -ar / (2.0 * br)
        if 0.0 < x1 < w:
            r1 = x1
    lo = 0.0
    for seg in range(3):
        hi = r1 if seg == 0 else (r2 if seg == 1 else w)
        if hi <= lo:
            continue
        if _cubic(ar, br, cr, hi) <= -cut:
            a = lo
            b = hi
            for _ in range(200):
                m = 0.5 * (a + b)
                f = _cubic(ar, br, cr, m)
                if f > -cut:
                    a = m
                elif f < -cut - 0.5:
                    b = m
                else:
                    return m
                if b - a <= 1e-15 * hi:
                    break
            return b
        lo = hi
    return w


@nb.njit(cache=True)
def _poly_half(a, b, c, grow, w, tb, t, h, refine):
    """Integrals over the half step ``[tb - w, tb]`` of ``exp(Lambda(s, tb)) g(s)`` for
    ``g = 1, l1, l2, l3`` (``l_j`` of ``x = (s - t)/h``) with ``Lambda = a v + b v^2 + c v^3``,
    ``v = tb - s``: Gauss-Legendre (6, 12 or 24 nodes, panels of variation <= 36) on the
    window where the kernel is above ``e^{-WINDOW_CUT}``.
    """
    lam = -a.real
    if lam * w >= 45.0:
        # stiff and nearly exponential: Gauss-Laguerre in y = lam v, exact for the kernel
        # e^{-y} times the quadratic l_j, accurate while e^{R} (R = b v^2 + c v^3 + i Im(a) v)
        # stays smooth over the nodes (y <= 23): error ~ 8! (|b|/lam^2)^8 < 1e-17
        dev = 529.0 * abs(b) / (lam * lam) + 12167.0 * abs(c) / (lam * lam * lam)
        if dev + 23.0 * abs(a.imag) / lam <= 1.0:
            r0 = r1 = r2 = r3 = 0.0 * a
            for j in range(_LAG8_X.size):
                v = _LAG8_X[j] / lam
                ker = np.exp(_cubic(a, b, c, v) + lam * v) * (_LAG8_W[j] / lam)
                r0, r1, r2, r3 = _add_node(r0, r1, r2, r3, ker, (tb - v - t) / h)
            return r0, r1, r2, r3
    cut = WINDOW_CUT + max(0.0, grow) * w
    vs = _window(a.real, b.real, c.real, w, cut)
    # the exponent on [0, vs] about its midpoint, as A x + B x^2 + C x^3 of x in [-1, 1]
    hm = 0.5 * vs
    sa = abs((a + hm * (2.0 * b + 3.0 * c * hm)) * hm)
    sb = abs((b + 3.0 * c * hm) * hm * hm)
    sc = abs(c * hm * hm * hm)
    if refine == 1 and sa / 0.8 + (sb + sc) / 0.02 <= 1.0:
        gx, gw, panels = _GS_X, _GS_W, 1
    elif refine == 1 and sa / 5.0 + sb / 2.5 + sc / 1.0 <= 1.0:
        gx, gw, panels = _G12_X, _G12_W, 1
    else:
        r24 = sa / PANEL_A + sb / PANEL_B + sc / PANEL_C
        gx, gw, panels = _G24_X, _G24_W, refine * max(1, int(math.ceil(r24)))
    r0 = r1 = r2 = r3 = 0.0 * a
    pw = vs / panels
    for m in range(panels):
        v0 = m * pw
        for j in range(gx.size):
            v = v0 + pw * gx[j]
            ker = np.exp(_cubic(a, b, c, v)) * (pw * gw[j])
            r0, r1, r2, r3 = _add_node(r0, r1, r2, r3, ker, (tb - v - t) / h)
    return r0, r1, r2, r3


@nb.njit(cache=True, inline="always")
def _poly_coefs(i, tb, kind, sig, dd, eps, tl, tr, ac):
    """``(a, b, c)`` of ``Lambda(tb - v, tb) = a v + b v^2 + c v^3`` of mode ``i``."""
    if kind == 0:
        kap = tl[i] / eps
        qb = tr[i] - kap * tb
        return sig - dd * (qb * qb), -dd * (qb * kap), -dd * (kap * kap) / 3.0
    n = ac.size // 3
    sxx = ac[i]
    sxz = ac[n + i]
    szz = ac[2 * n + i]
    y = tb / eps
    return (
        sig + dd * (szz - 2.0 * sxz * y + sxx * y * y),
        dd * ((sxz - sxx * y) / eps),
        dd * (sxx / (3.0 * eps * eps)),
    )


@nb.njit(cache=True)
def _poly_weights(t, h, kind, sig, dd, eps, tl, tr, ac, refine, e, e2, e3, q1, q2, f1, f2, f3):
    """ETDRK4 weights of the polynomial operators (kinds 0 and 1), one fused loop.

    ``sig, dd`` are real (then every weight is real and only real exponentials are taken)
    or complex.  Labels with a constant rate (``b = c = 0``: ``k = 0`` for kind 0) get the
    Kassam-Trefethen closed forms of :mod:`.etdrk4`.
    """
    w = 0.5 * h
    ta = t + w
    tb = t + h
    grow = sig.real
    for i in range(e.size):
        a1, b1, c1 = _poly_coefs(i, ta, kind, sig, dd, eps, tl, tr, ac)
        a2, b2, c2 = _poly_coefs(i, tb, kind, sig, dd, eps, tl, tr, ac)
        if b1 == 0.0 and c1 == 0.0 and b2 == 0.0 and c2 == 0.0:
            z = h * a2
            ez = np.exp(z)
            eh = np.exp(0.5 * z)
            e[i] = ez
            e2[i] = eh
            e3[i] = eh
            fa, fb, fc = _f123(z, ez, h)
            f1[i] = fa
            f2[i] = fb
            f3[i] = fc
            p1, _, _ = _phi123(0.5 * z)
            q1[i] = 0.5 * h * p1
            q2[i] = 0.5 * h * p1
            continue
        lam_a = _cubic(a1, b1, c1, w)  # Lambda(t, t + h/2)
        lam_b = _cubic(a2, b2, c2, w)  # Lambda(t + h/2, t + h)
        eb = np.exp(lam_b)
        e[i] = np.exp(lam_a + lam_b)
        e2[i] = np.exp(lam_a)
        e3[i] = eb
        s0, s1, s2, s3 = _poly_half(a1, b1, c1, grow, w, ta, t, h, refine)
        q1[i] = s0
        u0, u1, u2, u3 = _poly_half(a2, b2, c2, grow, w, tb, t, h, refine)
        q2[i] = u0
        f1[i] = s1 * eb + u1
        f2[i] = s2 * eb + u2
        f3[i] = s3 * eb + u3


def kelvin_step_weights(
    args: tuple, t: float, h: float, n: int, refine: int = 1
) -> tuple[np.ndarray, ...]:
    r"""The ETDRK4 weights of a Lees-Edwards operator for the step :math:`[t, t + h]`.

    Parameters
    ----------
    args : tuple
        ``(kind, fp, ip, tab_lam, tab_rate, ad_c, ad_r)`` of an operator
        (:meth:`~shearband.tdgl.operators.KelvinOperator.kernel_args`).
    t : float
        Start of the step, in :math:`\tau`.
    h : float
        Step length, in :math:`\tau`.
    n : int
        Number of Fourier modes.
    refine : int
        Multiplier of the number of 24-node panels of the quadratic operator's windowed
        quadrature (tests only).

    Returns
    -------
    tuple of numpy.ndarray
        :math:`E, E_2, E_3, Q_1, Q_2, f_1, f_2, f_3`, flat arrays of ``n`` modes (the
        :math:`Q` and :math:`f` in :math:`\tau`), real for the quadratic operator with real
        :math:`\sigma_c`, :math:`D`, complex otherwise.
    """
    kind, fp = args[0], args[1]
    if kind in (0, 1):
        sig, dd = complex(fp[0], fp[1]), complex(fp[2], fp[3])
        real = sig.imag == 0 and dd.imag == 0
        out = tuple(np.empty(n, dtype=float if real else complex) for _ in range(8))
        s_: float | complex = sig.real if real else sig
        d_: float | complex = dd.real if real else dd
        _poly_weights(  # type: ignore[call-arg]
            float(t), float(h), kind, s_, d_, float(fp[4]), *args[3:6], int(refine), *out
        )
        return out
    out = tuple(np.empty(n, dtype=complex) for _ in range(8))
    _kelvin_weights(float(t), float(h), *args, _GL_X, _GL_W, *out)  # type: ignore[call-arg]
    return out


@nb.njit(cache=True)
def _log_factors(t1, t2, kind, fp, ip, tl, tr, ac, ar, out):
    for i in range(out.size):
        out[i] = _dlam(i, t1, t2, kind, fp, ip, tl, tr, ac, ar)


def log_factors(args: tuple, t1: float, t2: float, n: int) -> np.ndarray:
    r""":math:`\Lambda_k(t_1, t_2)` of every mode (flat complex array).

    Parameters
    ----------
    args : tuple
        ``(kind, fp, ip, tab_lam, tab_rate, ad_c, ad_r)`` of an operator
        (:meth:`~shearband.tdgl.operators.KelvinOperator.kernel_args`).
    t1, t2 : float
        Limits of the integral, in :math:`\tau`.
    n : int
        Number of Fourier modes.

    Returns
    -------
    numpy.ndarray
        :math:`\Lambda_k(t_1, t_2) = \int_{t_1}^{t_2} L_k \, d\tau` (dimensionless), flat complex
        array of ``n`` modes.
    """
    out = np.empty(n, dtype=complex)
    _log_factors(float(t1), float(t2), *args, out)  # type: ignore[call-arg]
    return out
