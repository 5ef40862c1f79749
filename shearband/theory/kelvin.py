r"""Exact Kelvin (sheared-mode) amplitudes of the linearised hydrodynamics, stiff-safe.

A Fourier label :math:`(k, q_0)` of the scaled wavevector (:math:`\xi`, :math:`\zeta` units)
is sheared by the base flow: its lab wavevector is :math:`(k, q(\tau))` with
:math:`q(\tau) = q_0 - k \tau / \varepsilon` (:math:`dq_y/dt = -\varepsilon q_x` in the
paper's units, :math:`\tau = \varepsilon^2 t`).  Its four-component amplitude
:math:`a = (\delta\nu, \delta u, \delta w, \delta\theta)` obeys
:math:`da/d\tau = M_s(k, q(\tau)) a` with the scaled matrix
:math:`M_s = M(\varepsilon k, \varepsilon q)/\varepsilon^2` of
:func:`~shearband.theory.linear.linear_matrix`.

**The Kelvin amplitude** (one definition, used by the TDGL's exact operator, the theory
curve and the DEM comparison): the mode starts at :math:`\tau = 0` in the right eigenvector
of the least-stable branch of :math:`M_s(k, q_0)` (for a complex pair, the member with
:math:`\operatorname{Im} \sigma \ge 0`), and its scalar amplitude is the square root of its
acoustic energy

.. math::

    A_K(\tau) = \sqrt{E(a(\tau)) / E(a(0))},\qquad
    E(a) = \frac{p'(\nu_0)\theta_0}{\nu_0}|\delta\nu|^2
           + \nu_0 (|\delta u|^2 + |\delta w|^2) + \frac{\nu_0}{2\theta_0}|\delta\theta|^2

(:func:`energy_weights`).  :math:`E` is positive definite and the evolution is invertible,
so :math:`A_K > 0` for all :math:`\tau`: no zero crossing, a finite rate
:math:`r = d \ln A_K/d\tau = \operatorname{Re}(a^H W M_s a)/(a^H W a)` everywhere.  In this
norm the ideal acoustic part of :math:`M_s` (pressure gradient against compression) is skew,
so a sound wave does not make :math:`A_K` oscillate; :math:`E` changes only by dissipation,
conduction and the shear coupling (the non-normal transient growth).  A projection on a
fixed or instantaneous adjoint eigenvector, or a single field component, is not usable: the
system is real in the variables :math:`(\delta\nu, -i \delta u, -i \delta w, \delta\theta)`,
so those projections are real and cross zero hundreds of times per unit :math:`\tau`
(measured at :math:`\nu_0 = 0.18`, :math:`L = 189`).  For :math:`k = 0` the mode is an
eigenmode and :math:`A_K = \exp(\operatorname{Re} \sigma(q_0) \tau)` exactly.

**Integration** (:func:`kelvin_log_amplitude`): fourth-order Magnus steps
:math:`a \leftarrow \operatorname{expm}(\Omega) a` with two Gauss points per step,

.. math::

    \Omega = \frac{h}{2} (M_1 + M_2) + \frac{\sqrt{3}}{12} h^2 [M_2, M_1];

the step is chosen so that the label's lab wavenumber moves by at most ``dq`` per step.
:math:`\operatorname{expm}` is exact for a frozen matrix, so the stiff fast branches
(eigenvalues down to :math:`-10^7` per :math:`\tau` at :math:`|q| \sim 10^4`) cost nothing
in stability; after every step :math:`a` is renormalised to :math:`E(a) = 1` and
:math:`\ln A_K` is accumulated, so nothing under- or overflows however far the mode is
sheared away (:math:`\ln A_K` reaches :math:`-10^3` and below within :math:`\tau \sim 1` at
:math:`\varepsilon \sim 0.01`; the least-stable rate saturates at about :math:`-650` per
:math:`\tau` at large :math:`|q|` for :math:`\nu_0 = 0.18`, :math:`L = 189`: the mode is
sheared away, but at a finite rate, unlike the quadratic form's :math:`-D q^2`).
"""

from __future__ import annotations

import math
from typing import Any

import numba as nb
import numpy as np

from .base_state import BaseState
from .linear import matrix_coefficients

__all__ = [
    "adiabatic_rate",
    "energy_weights",
    "kelvin_decay_table",
    "kelvin_log_amplitude",
    "least_stable_mode",
    "scaled_matrix",
]


def energy_weights(base: BaseState) -> np.ndarray:
    r"""Diagonal weights :math:`W` of the acoustic energy :math:`E(a) = a^H W a` (raw fields).

    .. math::

        W = \operatorname{diag}\left(\frac{p'(\nu_0) \theta_0}{\nu_0}, \nu_0, \nu_0,
            \frac{\nu_0}{2 \theta_0}\right)

    for :math:`a = (\delta\nu, \delta u, \delta w, \delta\theta)` (:math:`u, w` in
    :math:`U/2`, :math:`\theta` in :math:`U^2/4`).  With these weights the pressure terms of
    the momentum equations and the compression terms of the density and temperature
    equations form a skew-Hermitian part of :math:`W M`.
    """
    c = base.closures
    nu0, th = base.nu0, base.theta0
    return np.array([c.pressure_derivative(nu0) * th / nu0, nu0, nu0, nu0 / (2.0 * th)])


def scaled_matrix(base: BaseState, kxi: Any, q: Any, coef: dict | None = None) -> np.ndarray:
    r""":math:`M_s(k, q) = M(\varepsilon k, \varepsilon q)/\varepsilon^2` (rates per :math:`\tau`).

    The shape is ``k.shape + (4, 4)``.

    Parameters
    ----------
    kxi, q : float or arrays (broadcast)
        Scaled lab wavevector (:math:`\xi` and :math:`\zeta` units).
    coef : dict, optional
        :func:`~shearband.theory.linear.matrix_coefficients` of ``base`` (computed if absent).
    """
    c = matrix_coefficients(base) if coef is None else coef
    eps = base.eps
    k = np.asarray(kxi, dtype=float)
    q = np.asarray(q, dtype=float)
    k, q = np.broadcast_arrays(k, q)
    k = k[..., None, None]
    q = q[..., None, None]
    m = (
        c["A0"] / eps**2
        + (k * c["Ax"] + q * c["Ay"]) / eps
        + k * k * c["Axx"]
        + k * q * c["Axy"]
        + q * q * c["Ayy"]
    )
    return m


def least_stable_mode(base: BaseState, kxi: Any, q: Any) -> tuple[np.ndarray, np.ndarray]:
    r"""Least-stable eigenvalue (per :math:`\tau`) and right eigenvector of :math:`M_s(k, q)`.

    For a complex pair the member with :math:`\operatorname{Im} \sigma \ge 0`; eigenvectors
    normalised to :math:`E(\phi) = 1` (:func:`energy_weights`).  Vectorised over broadcast
    ``kxi, q``.

    Parameters
    ----------
    base : BaseState
        Uniform shear state.
    kxi : array_like
        Scaled streamwise wavenumbers :math:`k` (in :math:`\xi` units).
    q : array_like
        Scaled cross-stream wavenumbers :math:`q` (in :math:`\zeta` units).

    Returns
    -------
    sigma : numpy.ndarray
        Complex eigenvalues per unit :math:`\tau`, of the broadcast shape.
    phi : numpy.ndarray
        Right eigenvectors of :math:`(\delta\nu, \delta u, \delta w, \delta\theta)`, shape
        ``broadcast + (4,)``.
    """
    m = scaled_matrix(base, kxi, q)
    ev, vr = np.linalg.eig(m)
    re = ev.real
    top = re.max(axis=-1, keepdims=True)
    tol = 1e-9 * np.maximum(1.0, np.abs(ev).max(axis=-1, keepdims=True))
    score = np.where(re >= top - tol, ev.imag, -np.inf)
    j = np.argmax(score, axis=-1)
    sigma = np.take_along_axis(ev, j[..., None], axis=-1)[..., 0]
    phi = np.take_along_axis(vr, j[..., None, None], axis=-1)[..., 0]
    w = energy_weights(base)
    norm = np.sqrt(np.einsum("...i,i,...i->...", phi.conj(), w, phi).real)
    return sigma, phi / norm[..., None]


def adiabatic_rate(base: BaseState, kxi: Any, q: Any) -> np.ndarray:
    r""":math:`\operatorname{Re} \sigma` of the least-stable branch of :math:`M_s(k, q)`.

    Per unit :math:`\tau`, vectorised.

    Parameters
    ----------
    base, kxi, q
        As in :func:`least_stable_mode` (``kxi`` and ``q`` broadcast).

    Returns
    -------
    numpy.ndarray
        :math:`\operatorname{Re} \sigma` per unit :math:`\tau`, of the broadcast shape.
    """
    return least_stable_mode(base, kxi, q)[0].real


@nb.njit(cache=True)
def _expm4(om):
    """``exp(om)`` of a 4x4 complex matrix: scaling and squaring with a degree-16 Taylor
    polynomial (relative error ~1e-16 after scaling to norm <= 1/2).
    """
    nrm = 0.0
    for j in range(4):
        col = 0.0
        for i in range(4):
            col += abs(om[i, j])
        nrm = max(nrm, col)
    s = 0
    if nrm > 0.5:
        s = int(math.ceil(math.log2(nrm / 0.5)))
    x = om / (2.0**s)
    out = np.eye(4, dtype=np.complex128)
    term = np.eye(4, dtype=np.complex128)
    for n in range(1, 17):
        term = (term @ x) / n
        out = out + term
    for _ in range(s):
        out = out @ out
    return out


@nb.njit(cache=True)
def _scaled(coef, eps, k, q):
    """``M_s(k, q)`` from the stacked coefficient matrices (A0, Ax, Ay, Axx, Axy, Ayy)."""
    return (
        coef[0] / (eps * eps)
        + (k * coef[1] + q * coef[2]) / eps
        + k * k * coef[3]
        + k * q * coef[4]
        + q * q * coef[5]
    )


@nb.njit(cache=True)
def _energy_rate(a, w, m):
    """``Re(a^H W M a)`` for an E-normalised ``a``."""
    v = m @ a
    acc = 0.0
    for i in range(4):
        acc += w[i] * (a[i].real * v[i].real + a[i].imag * v[i].imag)
    return acc


@nb.njit(cache=True)
def _magnus_run(coef, eps, kxi, q0, a, t0, h, n, w, lam, out_lam, out_rate):
    """``n`` Magnus-4 steps of ``h`` from ``t0`` for every label (in place on ``a``, ``lam``);
    if ``out_lam`` has ``n + 1`` columns the node values are written to columns 1..n.
    """
    g = math.sqrt(3.0) / 6.0
    c12 = math.sqrt(3.0) / 12.0
    store = out_lam.shape[1] == n + 1
    for lab in range(kxi.size):
        k = kxi[lab]
        av = a[lab].copy()
        ll = lam[lab]
        for i in range(n):
            t = t0 + i * h
            m1 = _scaled(coef, eps, k, q0[lab] - k * (t + (0.5 - g) * h) / eps)
            m2 = _scaled(coef, eps, k, q0[lab] - k * (t + (0.5 + g) * h) / eps)
            om = 0.5 * h * (m1 + m2) + c12 * h * h * (m2 @ m1 - m1 @ m2)
            av = _expm4(om) @ av
            e = 0.0
            for j in range(4):
                e += w[j] * (av[j].real * av[j].real + av[j].imag * av[j].imag)
            nrm = math.sqrt(e)
            ll += math.log(nrm)
            av = av / nrm
            if store:
                out_lam[lab, i + 1] = ll
                mq = _scaled(coef, eps, k, q0[lab] - k * (t + h) / eps)
                out_rate[lab, i + 1] = _energy_rate(av, w, mq)
        a[lab] = av
        lam[lab] = ll


def _stacked(base: BaseState) -> np.ndarray:
    c = matrix_coefficients(base)
    return np.ascontiguousarray(
        np.stack([c[k] for k in ("A0", "Ax", "Ay", "Axx", "Axy", "Ayy")]).astype(complex)
    )


def _rates_now(base, coef, kf, qf, a, t, w):
    m = scaled_matrix(base, kf, qf - kf * t / base.eps, coef)
    return np.einsum("ni,i,nij,nj->n", a.conj(), w, m, a).real


def kelvin_log_amplitude(
    base: BaseState,
    kxi: Any,
    q0: Any,
    taus: Any,
    *,
    dq: float = 0.1,
    max_step: float = 2e-3,
    start: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    r""":math:`\ln A_K(\tau)` and the rate :math:`d \ln A_K/d\tau` of Kelvin labels.

    The Kelvin amplitude :math:`A_K` is defined in the module docstring.

    Parameters
    ----------
    base : BaseState
    kxi, q0 : float or arrays (broadcast)
        Scaled wavevector of each label at :math:`\tau = 0` (:math:`\xi`, :math:`\zeta` units).
    taus : array
        Increasing output times, ``taus[0] >= 0`` (units :math:`\tau`).
    dq : float
        Largest change of a label's lab wavenumber per Magnus step (:math:`\zeta` units); the
        step is :math:`\min(h_\text{max}, \delta q \, \varepsilon / \max |k|)`.
    max_step : float
        Largest step :math:`h_\text{max}` (units :math:`\tau`).
    start : array (..., 4), optional
        Start vectors (default: the least-stable eigenvector at ``(k, q0)``).

    Returns
    -------
    (lam, rate) : arrays of shape ``broadcast(kxi, q0).shape + (len(taus),)``
        :math:`\lambda = \ln A_K` (:math:`A_K(0) = 1`) and :math:`d\lambda/d\tau` (per
        :math:`\tau`).
    """
    if not (math.isfinite(dq) and dq > 0):
        raise ValueError(f"dq = {dq!r} is outside the valid range (0, inf)")
    taus = np.asarray(taus, dtype=float)
    if taus.ndim != 1 or taus.size == 0 or taus[0] < 0 or np.any(np.diff(taus) < 0):
        raise ValueError("taus must be a non-empty increasing 1D array of times >= 0")
    k, q = np.broadcast_arrays(np.asarray(kxi, dtype=float), np.asarray(q0, dtype=float))
    shape = k.shape
    kf, qf = k.ravel().copy(), q.ravel().copy()
    w = energy_weights(base)
    coef = matrix_coefficients(base)
    stacked = _stacked(base)
    if start is None:
        _, a = least_stable_mode(base, kf, qf)
    else:
        a = np.broadcast_to(np.asarray(start, dtype=complex), kf.shape + (4,)).copy()
        a = a / np.sqrt(np.einsum("ni,i,ni->n", a.conj(), w, a).real)[:, None]
    lam = np.zeros(kf.size)
    kmax = float(np.max(np.abs(kf))) if kf.size else 0.0
    hmax = max_step if kmax == 0 else min(max_step, dq * base.eps / kmax)
    out_l = np.empty((kf.size, taus.size))
    out_r = np.empty((kf.size, taus.size))
    a = np.ascontiguousarray(a, dtype=complex)
    none = np.empty((0, 0))
    t = 0.0
    for j, tj in enumerate(taus):
        if tj > t:
            n = max(1, math.ceil((tj - t) / hmax))
            _magnus_run(stacked, base.eps, kf, qf, a, t, (tj - t) / n, n, w, lam, none, none)
            t = float(tj)
        out_l[:, j] = lam
        out_r[:, j] = _rates_now(base, coef, kf, qf, a, t, w)
    return out_l.reshape(shape + (taus.size,)), out_r.reshape(shape + (taus.size,))


def kelvin_node_table(
    base: BaseState,
    kxi: float,
    q0: np.ndarray,
    t_end: float,
    *,
    dq: float = 0.1,
    max_step: float = 2e-3,
) -> tuple[float, np.ndarray, np.ndarray]:
    r""":math:`\ln A_K` and its rate on the uniform Magnus grid of one :math:`k` row (for the TDGL).

    The grid is :math:`\tau = j h`, :math:`j = 0, \dots, n`, with :math:`n h \ge \tau_\text{end}`.

    Parameters
    ----------
    base : BaseState
        Uniform shear state.
    kxi : float
        Scaled streamwise wavenumber :math:`k` of the row (in :math:`\xi` units).
    q0 : numpy.ndarray
        Initial scaled cross-stream wavenumbers :math:`q_0` (in :math:`\zeta` units).
    t_end : float
        End of the table, in :math:`\tau`.
    dq : float
        Largest change of :math:`q` per step (limits :math:`h` to
        :math:`\delta q \, \varepsilon / |k|`).
    max_step : float
        Largest step :math:`h`, in :math:`\tau`.

    Returns
    -------
    h : float
        The step, in :math:`\tau`.
    lam : numpy.ndarray
        :math:`\ln A_K`, shape :math:`(\operatorname{len}(q_0), n + 1)`.
    rate : numpy.ndarray
        :math:`d \ln A_K / d\tau` per unit :math:`\tau`, same shape.
    """
    q0 = np.asarray(q0, dtype=float).ravel()
    kf = np.full(q0.size, float(kxi))
    hmax = max_step if kxi == 0 else min(max_step, dq * base.eps / abs(kxi))
    n = max(1, math.ceil(t_end / hmax))
    h = t_end / n
    w = energy_weights(base)
    coef = matrix_coefficients(base)
    _, a = least_stable_mode(base, kf, q0)
    a = np.ascontiguousarray(a, dtype=complex)
    lam = np.zeros(q0.size)
    out_l = np.zeros((q0.size, n + 1))
    out_r = np.empty((q0.size, n + 1))
    out_r[:, 0] = _rates_now(base, coef, kf, q0, a, 0.0, w)
    _magnus_run(_stacked(base), base.eps, kf, q0, a, 0.0, h, n, w, lam, out_l, out_r)
    return h, out_l, out_r


def kelvin_decay_table(
    base: BaseState, kr: float, q0: np.ndarray, horizon: float, dq: float, dead: float
) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
    r"""Exact :math:`\ln A_K` tables of the labels ``(kr, q0)`` on one Magnus grid.

    Each table ends once it has decayed below :math:`e^{-\text{dead}}` (the exact Lees-Edwards
    operator of the TDGL).

    Parameters
    ----------
    base : BaseState
    kr : float
        Scaled :math:`k` of the row (:math:`\xi` units, > 0).
    q0 : array (C,)
        Scaled :math:`q` of the labels at :math:`\tau = 0` (:math:`\zeta` units).
    horizon : float
        End of the tables (units :math:`\tau`).
    dq : float
        Largest change of a label's lab wavenumber per Magnus step (:math:`\zeta` units).
    dead : float
        A label's table ends once :math:`\ln A_K < -\text{dead}`.

    Returns
    -------
    (h, lam, rate, ends)
        The Magnus step :math:`h` (in :math:`\tau`), :math:`\ln A_K` and its rate (per
        :math:`\tau`) at :math:`\tau = j h` (arrays (C, n + 1)), and ``ends[c]``, the last node
        index of label ``c``.
    """
    eps = base.eps
    hmax = min(2e-3, dq * eps / kr)
    n = max(1, math.ceil(horizon / hmax))
    h = horizon / n
    ncol = q0.size
    w = energy_weights(base)
    coef = matrix_coefficients(base)
    stacked = _stacked(base)
    kf = np.full(ncol, kr)
    _, a = least_stable_mode(base, kf, q0)
    a = np.ascontiguousarray(a, dtype=complex)
    lam = np.zeros(ncol)
    out_l = np.zeros((ncol, n + 1))
    out_r = np.zeros((ncol, n + 1))
    out_r[:, 0] = _rates_now(base, coef, kf, q0, a, 0.0, w)
    ends = np.full(ncol, n, dtype=np.int64)
    alive = np.arange(ncol)
    chunk = max(1, int(round(0.01 / h)))
    j = 0
    while j < n and alive.size:
        m = min(chunk, n - j)
        sub_l = np.zeros((alive.size, m + 1))
        sub_r = np.zeros((alive.size, m + 1))
        aa = np.ascontiguousarray(a[alive])
        ll = lam[alive].copy()
        _magnus_run(stacked, eps, kf[alive], q0[alive], aa, j * h, h, m, w, ll, sub_l, sub_r)
        out_l[alive, j + 1 : j + m + 1] = sub_l[:, 1:]
        out_r[alive, j + 1 : j + m + 1] = sub_r[:, 1:]
        a[alive], lam[alive] = aa, ll
        j += m
        gone = ll < -dead
        ends[alive[gone]] = j
        alive = alive[~gone]
    return h, out_l, out_r, ends
