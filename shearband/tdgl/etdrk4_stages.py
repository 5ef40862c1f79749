r"""The ETDRK4 stage combinations and the TDGL nonlinearity, as numba kernels and numpy twins.

One step of :class:`~shearband.tdgl.etdrk4.ETDRK4Stepper` combines the weights of a
:class:`~shearband.tdgl.etdrk4_tableau.StepWeights` record with the nonlinearity
:math:`N(A) = \bar\beta A |A|^2 + g_5 A |A|^4` (in Fourier space) through the kernels here:
:class:`_NumbaKernels` (small cached numba kernels, py-pde's ``numba`` backend) and
:class:`_NumpyKernels` (the same arithmetic as numpy array expressions, the ``numpy``
backend).  Both have the same signatures, so the stepper is written once.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from .etdrk4_tableau import (
    _f123_numpy,
    _phi123_numpy,
    _step_weights_kernel,
    _weights_kernel,
)

__all__: list[str] = []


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
    """The cached numba kernels: the weights of :mod:`.etdrk4_tableau`, the stages here."""

    weights = staticmethod(_weights_kernel)
    step_weights = staticmethod(_step_weights_kernel)
    stage_ab = staticmethod(_stage_ab)
    stage_c = staticmethod(_stage_c)
    scale_inplace = staticmethod(_scale_inplace)
    final = staticmethod(_final)
