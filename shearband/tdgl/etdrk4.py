r"""ETDRK4 for the hybrid TDGL: weights, stage kernels and one step on Fourier coefficients.

The hybrid TDGL equations split into a linear part that is diagonal in Fourier space and a
local nonlinearity,

.. math::

    \frac{dA_k}{d\tau} &= L_k(\tau) A_k + N_k(A, \tau), \\
    L_k(\tau) &= \sigma_c + D_1(\tau) S_{\xi\xi}(k) + D_2(\tau) S_{\xi\zeta}(k)
        + D S_{\zeta\zeta}(k),

with the symbols :math:`S` of :func:`~shearband.tdgl.grid.fourier_symbols` (spectral, or
those of py-pde's second-order finite differences so that results compare with the built-in
solvers on the same discretisation).

Scheme
------
Cox-Matthews ETDRK4 in the Kassam-Trefethen form.  :math:`L` depends on time through
:math:`D_1`, :math:`D_2`; its integral over a step is :meth:`TimeCoefficient.integral
<shearband.tdgl.time_coefficients.TimeCoefficient.integral>` (exact for constants and
tables, adaptive quadrature otherwise).  With :math:`\Lambda_k(s) = \int_t^{t+s} L_k` and
the step average :math:`\bar L = \Lambda(h)/h` the substitution :math:`A(t+s) = G(s) y(s)`,
:math:`G(s) = \exp(\Lambda(s) - s \bar L)` turns the step into
:math:`y' = \bar L y + N(G y)/G` with constant :math:`\bar L` and :math:`G(0) = G(h) = 1`, so
standard ETDRK4 applies with one extra factor :math:`G(h/2)` at the half-step stages.  The
scheme is exact for the linear problem (each Fourier mode is multiplied by
:math:`\exp(\Lambda_k(h))`) and fourth order in :math:`h` otherwise.  For constant
:math:`D_1`, :math:`D_2`, :math:`G = 1` and this is plain ETDRK4.

The weights

.. math::

    f_1 = h(\varphi_1 - 3 \varphi_2 + 4 \varphi_3), \quad
    f_2 = h(\varphi_2 - 2 \varphi_3), \quad
    f_3 = h(4 \varphi_3 - \varphi_2), \quad
    Q = \tfrac{h}{2} \varphi_1(z/2)

are computed per mode: a 30-term Taylor series for :math:`|z| < 1` and the Kassam-Trefethen
closed forms otherwise (relative error at most :math:`10^{-13}`, checked in the tests
against 50-digit values and the contour integral
:func:`~shearband.tdgl.etdrk4_tableau.etdrk4_weights_contour`).  That is cheaper than the
contour integral (one exponential per mode instead of 32), which matters because
time-dependent :math:`D_1`, :math:`D_2` need new weights every step.

Backends (py-pde's names): ``numba`` runs the weights, the nonlinearity and the stage
combinations in small cached numba kernels; ``numpy`` runs the same arithmetic as numpy
array expressions and evaluates the nonlinearity with the equation's own
:meth:`~shearband.tdgl.pdes.HybridTDGLBase.nonlinear_term` (nothing of this module is
compiled).  Exception on both backends: with a Lees-Edwards operator (``kelvin`` not
``"none"``) the weights and :math:`\Lambda_k` come from the cached numba kernels of
:mod:`.kelvin_weights` (there is no numpy version: a per-mode window and panel count do not
vectorise, and a numpy loop over modes would cost seconds per step), so the numpy backend
then loads (or, on a cold cache, compiles) those kernels.  FFTs use
:mod:`scipy.fft` (``workers`` threads) on both: numba has no FFT in nopython mode
(``numpy.fft`` is not supported there; rocket-fft would be an extra dependency), and pocketfft
through scipy is as fast as it gets without FFTW.

Layout: the weights and the tableau record :class:`StepWeights` are in
:mod:`.etdrk4_tableau`, the stage combinations and the nonlinearity (numba kernels and their
numpy twins) in :mod:`.etdrk4_stages`; this module holds the stepper and re-exports the
public names of the other two, so ``from shearband.tdgl.etdrk4 import ...`` keeps working.
"""

from __future__ import annotations

import logging
from typing import Any, Protocol, runtime_checkable

import numpy as np
import scipy.fft

from .etdrk4_stages import _nonlinear_cubic, _nonlinear_quintic, _NumbaKernels, _NumpyKernels
from .etdrk4_tableau import StepWeights, etdrk4_weights, etdrk4_weights_contour
from .kelvin_weights import kelvin_step_weights

_logger = logging.getLogger(__name__)

__all__ = [
    "ETDRK4Stepper",
    "SpectralSplitPDE",
    "StepWeights",
    "etdrk4_weights",
    "etdrk4_weights_contour",
]


@runtime_checkable
class SpectralSplitPDE(Protocol):
    """What the ETDRK4 stepper needs of an equation (the hybrid TDGL classes have it)."""

    coefficients: Any

    @property
    def quintic_coefficient(self) -> complex | float: ...

    def active_terms(self, grid: Any) -> dict[str, bool]: ...

    def fourier_symbols(self, grid: Any, kind: str = ...) -> tuple[Any, Any, Any]:
        r"""Fourier symbols of the derivatives on ``grid``.

        Parameters
        ----------
        grid : pde.CartesianGrid
            The periodic 1D or 2D grid in :math:`(\xi, \zeta)`.
        kind : {"spectral", "finite-difference"}
            Which symbols (:func:`~shearband.tdgl.grid.fourier_symbols`).

        Returns
        -------
        tuple
            :math:`(S_{\xi\xi}, S_{\xi\zeta}, S_{\zeta\zeta})`, of the grid's shape.
        """
        ...

    def nonlinear_term(self, data: np.ndarray) -> np.ndarray: ...


#: ``max |log G(h/2)|`` above which a warning says that D1/D2 vary strongly within a step.
LARGE_CORRECTION = 5.0


class ETDRK4Stepper:
    r"""ETDRK4 steps of ``eq`` on Fourier coefficients of states on ``grid``.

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
    horizon : float
        End of the exact Kelvin operator's tables, in :math:`\tau` (the run's end time).
    """

    def __init__(
        self,
        eq: SpectralSplitPDE,
        grid: Any,
        symbols: str,
        workers: int,
        info: dict[str, Any],
        backend: str = "numba",
        *,
        horizon: float = 1.0,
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
            self.kelvin_op = eq.kelvin_operator(grid, symbols, horizon=horizon)  # type: ignore[attr-defined]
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
        r"""The ETDRK4 weights for the step :math:`[t, t + h]`, cached if constant.

        Parameters
        ----------
        t : float
            Start of the step, in :math:`\tau`.
        h : float
            Step length, in :math:`\tau`.

        Returns
        -------
        StepWeights
            The weights of every Fourier mode.
        """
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
        r"""Return the Fourier coefficients one step :math:`h` after :math:`t` (units :math:`\tau`).

        ``state``, if given, is ``ifft(u_hat)`` as computed before (the state the previous step
        wrote): the first nonlinear evaluation then starts from it instead of transforming
        ``u_hat`` again (the same numbers, one FFT fewer).

        Parameters
        ----------
        u_hat : numpy.ndarray
            Fourier coefficients of the amplitude :math:`A` at ``t`` (complex, the grid's shape).
        t : float
            Start of the step, in :math:`\tau`.
        h : float
            Step length, in :math:`\tau`.
        state : numpy.ndarray, optional
            The real-space state ``ifft(u_hat)`` if already known.

        Returns
        -------
        numpy.ndarray
            The Fourier coefficients at :math:`t + h`.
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
