"""ETDRK4 for the hybrid TDGL: weights, stage kernels and one step on Fourier coefficients.

The hybrid TDGL equations split into a linear part that is diagonal in Fourier space and a
local nonlinearity,

    dA_k/dtau = L_k(tau) A_k + N_k(A, tau),
    L_k(tau) = sigma_c + D1(tau) S_xixi(k) + D2(tau) S_xizeta(k) + D S_zetazeta(k),

with the symbols ``S`` of :func:`~shearband.tdgl.grid.fourier_symbols` (spectral, or those
of py-pde's second-order finite differences so that results compare with the built-in
solvers on the same discretisation).

Scheme
------
Cox-Matthews ETDRK4 in the Kassam-Trefethen form.  ``L`` depends on time through ``D1``,
``D2``; its integral over a step is :meth:`TimeCoefficient.integral
<shearband.tdgl.time_coefficients.TimeCoefficient.integral>` (exact for constants and
tables, adaptive quadrature otherwise).  With ``Lambda_k(s) = int_t^{t+s} L_k`` and the step
average ``Lbar = Lambda(h)/h`` the substitution ``A(t+s) = G(s) y(s)``,
``G(s) = exp(Lambda(s) - s Lbar)`` turns the step into ``y' = Lbar y + N(G y)/G`` with
constant ``Lbar`` and ``G(0) = G(h) = 1``, so standard ETDRK4 applies with one extra factor
``G(h/2)`` at the half-step stages.  The scheme is exact for the linear problem (each
Fourier mode is multiplied by ``exp(Lambda_k(h))``) and fourth order in ``h`` otherwise.
For constant ``D1``, ``D2``, ``G = 1`` and this is plain ETDRK4.

The weights ``f1 = h(phi1 - 3 phi2 + 4 phi3)``, ``f2 = h(phi2 - 2 phi3)``,
``f3 = h(4 phi3 - phi2)``, ``Q = (h/2) phi1(z/2)`` are computed per mode: a 30-term Taylor
series for ``|z| < 1`` and the Kassam-Trefethen closed forms otherwise (relative error
<= 1e-13, checked in the tests against 50-digit values and the contour integral
:func:`etdrk4_weights_contour`).  That is cheaper than the contour integral (one
exponential per mode instead of 32), which matters because time-dependent ``D1``, ``D2``
need new weights every step.

Backends (py-pde's names): ``numba`` runs the weights, the nonlinearity and the stage
combinations in small cached numba kernels; ``numpy`` runs the same arithmetic as numpy
array expressions and evaluates the nonlinearity with the equation's own
:meth:`~shearband.tdgl.pdes.HybridTDGLBase.nonlinear_term` (nothing of this module is
compiled).  Exception on both backends: with a Lees-Edwards operator (``kelvin`` not
``"none"``) the weights and ``Lambda_k`` come from the cached numba kernels of
:mod:`.kelvin_weights` (there is no numpy version: a per-mode window and panel count do not
vectorise, and a numpy loop over modes would cost seconds per step), so the numpy backend
then loads (or, on a cold cache, compiles) those kernels.  FFTs use
:mod:`scipy.fft` (``workers`` threads) on both: numba has no FFT in nopython mode
(``numpy.fft`` is not supported there; rocket-fft would be an extra dependency), and pocketfft
through scipy is as fast as it gets without FFTW.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import numba as nb
import numpy as np
import scipy.fft

from .kelvin_weights import kelvin_step_weights
from .phi import _TAYLOR_TERMS, _f123, _phi123

_logger = logging.getLogger(__name__)

#: an absent weight (no mid-step correction)
_EMPTY = np.empty(0)

__all__ = [
    "ETDRK4Stepper",
    "SpectralSplitPDE",
    "StepWeights",
    "etdrk4_weights",
    "etdrk4_weights_contour",
]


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
    mid-step correction ``G = exp(g1 sxx + g2 sxz)`` in one pass (flat arrays)."""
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


@nb.njit(cache=True)
def _stage_ab(e2, u, q, n, g, out, out_g):
    """``out = e2 u + q n`` and ``out_g = g out`` (``g`` may be empty: then skipped)."""
    use_g = g.size > 0
    for i in range(u.size):
        v = e2[i] * u[i] + q[i] * n[i]
        out[i] = v
        if use_g:
            out_g[i] = g[i] * v


@nb.njit(cache=True)
def _stage_c(e2, a, q, nb_, n0, out):
    for i in range(a.size):
        out[i] = e2[i] * a[i] + q[i] * (2.0 * nb_[i] - n0[i])


@nb.njit(cache=True)
def _scale_inplace(x, g):
    if g.size > 0:
        for i in range(x.size):
            x[i] *= g[i]


@nb.njit(cache=True)
def _final(e, u, f1, n0, f2, na, nb_, f3, nc, out):
    for i in range(u.size):
        out[i] = e[i] * u[i] + f1[i] * n0[i] + 2.0 * f2[i] * (na[i] + nb_[i]) + f3[i] * nc[i]


@nb.njit(cache=True)
def _nonlinear_cubic(a, beta, out):
    for i in range(a.size):
        x = a[i]
        out[i] = beta * x * (x.real * x.real + x.imag * x.imag)


@nb.njit(cache=True)
def _nonlinear_quintic(a, beta, g5, out):
    for i in range(a.size):
        x = a[i]
        a2 = x.real * x.real + x.imag * x.imag
        out[i] = x * a2 * (beta + g5 * a2)


# --------------------------------------------------------------------------------------
# the same arithmetic as numpy array expressions (py-pde's numpy backend)
# --------------------------------------------------------------------------------------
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


class _NumpyKernels:
    """The stage kernels as numpy expressions (same signatures as the numba kernels)."""

    @staticmethod
    def weights(zh, h, e, e2, q, f1, f2, f3):
        e[:] = np.exp(zh)
        e2[:] = np.exp(0.5 * zh)
        f1[:], f2[:], f3[:] = _f123_numpy(zh, e, h)
        q[:] = 0.5 * h * _phi123_numpy(0.5 * zh)[0]

    @staticmethod
    def step_weights(base, sxx, sxz, c1, c2, g1, g2, h, e, e2, q, f1, f2, f3, g, ginv):
        z = h * (base + c1 * sxx + c2 * sxz)
        e2[:] = np.exp(0.5 * z)
        e[:] = e2 * e2
        f1[:], f2[:], f3[:] = _f123_numpy(z, e, h)
        q[:] = 0.5 * h * _phi123_numpy(0.5 * z)[0]
        g[:] = np.exp(g1 * sxx + g2 * sxz)
        ginv[:] = 1.0 / g

    @staticmethod
    def stage_ab(e2, u, q, n, g, out, out_g):
        out[:] = e2 * u + q * n
        if g.size > 0:
            out_g[:] = g * out

    @staticmethod
    def stage_c(e2, a, q, nb_, n0, out):
        out[:] = e2 * a + q * (2.0 * nb_ - n0)

    @staticmethod
    def scale_inplace(x, g):
        if g.size > 0:
            x *= g

    @staticmethod
    def final(e, u, f1, n0, f2, na, nb_, f3, nc, out):
        out[:] = e * u + f1 * n0 + 2.0 * f2 * (na + nb_) + f3 * nc


class _NumbaKernels:
    """The cached numba stage kernels of this module."""

    weights = staticmethod(_weights_kernel)
    step_weights = staticmethod(_step_weights_kernel)
    stage_ab = staticmethod(_stage_ab)
    stage_c = staticmethod(_stage_c)
    scale_inplace = staticmethod(_scale_inplace)
    final = staticmethod(_final)


def etdrk4_weights(lin: np.ndarray, h: float) -> tuple[np.ndarray, ...]:
    """ETDRK4 weights ``(E, E2, Q, f1, f2, f3)`` for the diagonal operator ``lin``.

    Parameters
    ----------
    lin : ndarray (real or complex)
        Eigenvalues ``L_k`` of the linear operator (units ``1/tau``).
    h : float
        Time step (units ``tau``).
    """
    zh = np.ascontiguousarray(h * lin).ravel()
    out = [np.empty_like(zh) for _ in range(6)]
    _weights_kernel(zh, float(h), *out)
    return tuple(o.reshape(lin.shape) for o in out)


def etdrk4_weights_contour(lin: np.ndarray, h: float, m: int = 64) -> tuple[np.ndarray, ...]:
    """Reference weights from the Kassam-Trefethen contour integral (``m`` points on a
    unit circle around each ``h L_k``); used to test :func:`etdrk4_weights`."""
    lin = np.asarray(lin, dtype=complex)
    r = np.exp(2j * np.pi * (np.arange(1, m + 1) - 0.5) / m)  # full circle: complex L
    lr = h * lin[..., None] + r
    lr2 = 0.5 * h * lin[..., None] + r
    q = 0.5 * h * np.mean((np.exp(lr2) - 1) / lr2, axis=-1)
    f1 = h * np.mean((-4 - lr + np.exp(lr) * (4 - 3 * lr + lr**2)) / lr**3, axis=-1)
    f2 = h * np.mean((2 + lr + np.exp(lr) * (-2 + lr)) / lr**3, axis=-1)
    f3 = h * np.mean((-4 - 3 * lr - lr**2 + np.exp(lr) * (4 - lr)) / lr**3, axis=-1)
    return np.exp(h * lin), np.exp(0.5 * h * lin), q, f1, f2, f3


# --------------------------------------------------------------------------------------
# one step
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class StepWeights:
    """The ETDRK4 tableau of one step ``[t, t + h]``: weights per Fourier mode (flat arrays).

    :meth:`ETDRK4Stepper.advance` combines them, on every backend and for every operator,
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
        """Weights of a diagonal operator (stage ``c`` shares the half-step weights)."""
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
        """Weights of a Lees-Edwards operator, in the order of
        :func:`~shearband.tdgl.kelvin_weights.kelvin_step_weights`."""
        return cls(e, e_half, q_half, e_half_c, q_half_c, f1, f2, f3, _EMPTY, _EMPTY)


@runtime_checkable
class SpectralSplitPDE(Protocol):
    """What the ETDRK4 stepper needs of an equation (the hybrid TDGL classes have it)."""

    coefficients: Any

    @property
    def quintic_coefficient(self) -> complex | float: ...

    def active_terms(self, grid: Any) -> dict[str, bool]: ...

    def fourier_symbols(self, grid: Any, kind: str = ...) -> tuple[Any, Any, Any]: ...

    def nonlinear_term(self, data: np.ndarray) -> np.ndarray: ...


#: ``max |log G(h/2)|`` above which a warning says that D1/D2 vary strongly within a step.
LARGE_CORRECTION = 5.0


class ETDRK4Stepper:
    """ETDRK4 steps of ``eq`` on Fourier coefficients of states on ``grid``.

    Parameters
    ----------
    eq : SpectralSplitPDE
        The equation (``HybridTDGL3`` or ``HybridTDGL5``).
    grid : CartesianGrid
        Its periodic grid.
    symbols : {"spectral", "finite-difference"}
        Fourier symbols of the derivatives.
    workers : int
        Threads of scipy.fft.
    info : dict
        The solver's info dict; ``max_log_correction`` is updated in it.
    backend : {"numba", "numpy"}
        Where the weights, stage combinations and nonlinearity run (see the module docstring;
        the Lees-Edwards weights are numba on both).
    """

    def __init__(
        self,
        eq: SpectralSplitPDE,
        grid: Any,
        symbols: str,
        workers: int,
        info: dict[str, Any],
        backend: str = "numba",
    ) -> None:
        if backend not in ("numba", "numpy"):
            raise NotImplementedError(
                f"the etdrk4 stepper runs on the numba and numpy backends, not on `{backend}`"
            )
        self.eq = eq
        self.info = info
        self.workers = int(workers)
        self.backend = backend
        self.kernels: Any = _NumbaKernels if backend == "numba" else _NumpyKernels
        c = eq.coefficients
        act = eq.active_terms(grid)
        s_xx, s_xz, s_zz = eq.fourier_symbols(grid, symbols)
        self.s_xx = s_xx if act["xi2"] else None
        self.s_xz = s_xz if act["mixed"] else None
        base = complex(c.sigma_c) + complex(c.D) * s_zz if act["zeta2"] else complex(c.sigma_c)
        base = np.broadcast_to(base, grid.shape).copy()
        if np.all(base.imag == 0):
            base = np.ascontiguousarray(base.real)
        self.base = base
        self.d1, self.d2 = c.D1, c.D2
        self.time_dependent = (self.s_xx is not None and not c.D1.is_constant) or (
            self.s_xz is not None and not c.D2.is_constant
        )
        self.beta = complex(c.beta_bar)
        self.g5 = complex(eq.quintic_coefficient)
        self.has_nonlinear = act["cubic"] or act["quintic"]
        self._cache_key: Any = None
        self._const_cache: dict[float, StepWeights] = {}
        self._weights: StepWeights | None = None
        self._nl_buf = np.empty(grid.shape, dtype=complex)
        self.shape = grid.shape
        self._warned = False
        zeros = np.zeros(self.base.size)
        self._sxx_flat = zeros if self.s_xx is None else np.ascontiguousarray(self.s_xx).ravel()
        self._sxz_flat = zeros if self.s_xz is None else np.ascontiguousarray(self.s_xz).ravel()
        self._max_sxx = float(np.max(np.abs(self._sxx_flat)))
        self._max_sxz = float(np.max(np.abs(self._sxz_flat)))
        if self.time_dependent:  # constant D1/D2 enter the base operator
            for sym, coef, attr in ((self.s_xx, c.D1, "_sxx_flat"), (self.s_xz, c.D2, "_sxz_flat")):
                if sym is not None and coef.is_constant:
                    self.base = self.base + float(coef(0.0)) * sym
                    setattr(self, attr, zeros)
            if np.iscomplexobj(self.base):
                self.base = np.ascontiguousarray(self.base)
        # the Lees-Edwards operators: exact integrating factor, weights of .kelvin_weights
        self.kelvin_op = None
        if getattr(eq, "kelvin", "none") != "none":
            self.kelvin_op = eq.kelvin_operator(grid, symbols)  # type: ignore[attr-defined]
            self.time_dependent = True

    def fft(self, a: np.ndarray) -> np.ndarray:
        """Fourier coefficients of a state (scipy.fft, unnormalised)."""
        return scipy.fft.fftn(a, workers=self.workers)

    def ifft(self, a: np.ndarray) -> np.ndarray:
        """The state of Fourier coefficients."""
        return scipy.fft.ifftn(a, workers=self.workers)

    def _nonlinear_hat(self, u_hat: np.ndarray) -> np.ndarray:
        return self._nonlinear_of(np.ascontiguousarray(self.ifft(u_hat)))

    def _nl_of_state(self, state: np.ndarray) -> np.ndarray:
        return self._nonlinear_of(np.ascontiguousarray(state)).ravel()

    def _nonlinear_of(self, a: np.ndarray) -> np.ndarray:
        """``fft(N(a))`` of a state ``a`` (the nonlinearity in Fourier space)."""
        if self.backend == "numpy":
            return self.fft(self.eq.nonlinear_term(a))
        out = self._nl_buf
        if self.g5 != 0:
            _nonlinear_quintic(a.ravel(), self.beta, self.g5, out.ravel())
        else:
            _nonlinear_cubic(a.ravel(), self.beta, out.ravel())
        return self.fft(out)

    def _note_correction(self, m: float) -> None:
        if m > self.info.get("max_log_correction", 0.0):
            self.info["max_log_correction"] = m
        if m > LARGE_CORRECTION and not self._warned:
            self._warned = True
            _logger.warning(
                "etdrk4: max |log G(h/2)| = %.3g: D1/D2 change strongly within one step at the "
                "highest wavenumbers; consider a smaller dt",
                m,
            )

    def weights(self, t: float, h: float) -> StepWeights:
        """The ETDRK4 weights for the step ``[t, t + h]``, cached if constant."""
        if not self.time_dependent and h in self._const_cache:
            return self._const_cache[h]
        key = (t, h)
        if key == self._cache_key and self._weights is not None:
            return self._weights
        n = self.base.size
        w: StepWeights
        if self.kelvin_op is not None:
            w = StepWeights.lees_edwards(
                *kelvin_step_weights(self.kelvin_op.kernel_args(), t, h, n)
            )
            self._cache_key, self._weights = key, w
            return w
        k = self.kernels
        if not self.time_dependent:
            lbar = self.base.ravel().copy()
            for sym, coef in ((self.s_xx, self.d1), (self.s_xz, self.d2)):
                if sym is not None:
                    lbar = lbar + float(coef(t)) * sym.ravel()
            zh = np.ascontiguousarray(h * lbar)
            w6 = [np.empty_like(zh) for _ in range(6)]
            k.weights(zh, float(h), *w6)
            w = StepWeights.diagonal(*w6)
        else:
            c = [0.0, 0.0]
            gl = [0.0, 0.0]
            for j, coef in enumerate((self.d1, self.d2)):
                full = coef.integral(t, t + h)
                c[j] = full / h
                gl[j] = coef.integral(t, t + 0.5 * h) - 0.5 * full
            base = self.base.ravel()
            dtype = np.result_type(base.dtype, np.float64)
            w8 = [np.empty(n, dtype=dtype) for _ in range(8)]
            k.step_weights(
                base, self._sxx_flat, self._sxz_flat, c[0], c[1], gl[0], gl[1], float(h), *w8
            )
            w = StepWeights.diagonal(*w8)
            self._note_correction(max(abs(gl[0]) * self._max_sxx, abs(gl[1]) * self._max_sxz))
        if not self.time_dependent:
            if len(self._const_cache) > 8:
                self._const_cache.clear()
            self._const_cache[h] = w
        self._cache_key, self._weights = key, w
        return w

    def advance(
        self, u_hat: np.ndarray, t: float, h: float, state: np.ndarray | None = None
    ) -> np.ndarray:
        """Return the Fourier coefficients one step ``h`` after ``t`` (units ``tau``).

        ``state``, if given, is ``ifft(u_hat)`` as computed before (the state the previous
        step wrote): the first nonlinear evaluation then starts from it instead of
        transforming ``u_hat`` again (the same numbers, one FFT fewer).
        """
        w = self.weights(t, h)
        k = self.kernels
        shape = u_hat.shape
        u = np.ascontiguousarray(u_hat).ravel()
        if not self.has_nonlinear:
            return (w.e * u).reshape(shape)
        n0 = self._nl(u) if state is None else self._nl_of_state(state)
        corrected = w.g.size > 0
        a = np.empty_like(u)
        ga = np.empty_like(u) if corrected else a
        k.stage_ab(w.e_half, u, w.q_half, n0, w.g, a, ga)
        na = self._nl(ga)
        k.scale_inplace(na, w.g_inv)
        b = np.empty_like(u)
        gb = np.empty_like(u) if corrected else b
        k.stage_ab(w.e_half, u, w.q_half, na, w.g, b, gb)
        nb_ = self._nl(gb)
        k.scale_inplace(nb_, w.g_inv)
        c = np.empty_like(u)
        k.stage_c(w.e_half_c, a, w.q_half_c, nb_, n0, c)
        nc = self._nl(c)
        out = np.empty_like(u)
        k.final(w.e, u, w.f1, n0, w.f2, na, nb_, w.f3, nc, out)
        return out.reshape(shape)

    def _nl(self, flat_hat: np.ndarray) -> np.ndarray:
        return self._nonlinear_hat(flat_hat.reshape(self.shape)).ravel()
