r"""Weakly nonlinear (Stuart-Watson / centre-manifold) expansion of the 1D layering equations.

The layering solution near the least stable mode :math:`k = \varepsilon q` is written as a
power series in the complex amplitude :math:`A` (:math:`t` time, raw fields):

.. math::

    U &= U_0 + \sum_{p,q} A^p \bar A^q h_{pq} e^{i (p - q) k y},
        \qquad h_{10} = \phi, \quad h_{01} = \bar\phi, \\
    \frac{dA}{dt} &= s A + \tilde\beta A |A|^2 + \tilde\gamma A |A|^4 + \dots

with :math:`\phi` the right eigenvector normalised to :math:`\delta\nu = 1` (so
:math:`\delta\nu = A e^{iky} + \text{c.c.}` at first order), :math:`s = \varepsilon^2 \sigma`
and :math:`\tilde\beta`, :math:`\tilde\gamma` the attributes ``beta_t``, ``gamma_t`` of
:class:`LandauExpansion`.  Substituting into :math:`dU/dt = N(U)` and collecting
:math:`A^p \bar A^q` gives, for each :math:`(p, q)`,

.. math::

    [(p s + q \bar s) - L_n] h_{pq} = F_{pq}
        - \sum_{j \ge 1} [(p-j) c_j + (q-j) \bar c_j] h_{p-j,q-j}

(:math:`n = p - q`, :math:`L_n` the linear matrix at wavenumber :math:`n k`,
:math:`c_0 = s`, :math:`c_1 = \tilde\beta`, :math:`c_2 = \tilde\gamma`; :math:`F_{pq}` the
nonlinear part of :math:`N` at that monomial).  At the resonant harmonic :math:`n = 1` the
unknown :math:`c_j` is fixed by solvability with the adjoint :math:`\psi` under the gauge
:math:`\psi^H h_{j+1,j} = 0`: :math:`\tilde\beta = \psi^H F_{21}`,
:math:`\tilde\gamma = \psi^H F_{32}`.  This is the amplitude expansion of Stuart and Watson
with the frequency shifts :math:`p s + q \bar s` kept (exact for the amplitude dynamics at
the actual parameters; it reduces to the centre-manifold normal form at :math:`s = 0`).

Mean (:math:`n = 0`) corrections: :math:`L_0` is singular (mass, :math:`x`- and
:math:`y`-momentum are conserved), so the :math:`\nu`, :math:`u`, :math:`w` means of
:math:`h_{pp}` are fixed by the invariants :math:`\langle \nu \rangle = \nu_0`,
:math:`\langle \nu w \rangle = 0` and :math:`\langle \nu u_d \rangle = 0`
(:math:`d\langle \nu u_d \rangle/dt = -\varepsilon \langle \nu w \rangle`), the
:math:`\theta` mean by the energy equation.

The nonlinear terms :math:`F_{pq}` are computed numerically, without symbolic algebra: with
:math:`A = r` real the phase of :math:`A` is a translation in :math:`y`, so the monomial
:math:`A^p \bar A^q` is the unique term of order :math:`r^{p+q}` in harmonic :math:`p-q`.
The full nonlinear right-hand side (:func:`~shearband.theory.equations1d.layering_rate`) is
evaluated on a pseudo-spectral grid for complex :math:`r` on a circle, and the Taylor
coefficients in :math:`r` are extracted by a discrete Cauchy integral (FFT over the circle;
aliasing :math:`O((\rho/R)^M)`), then projected on the harmonics by an FFT in :math:`y`.
The harmonic truncation ``n_harm`` drops :math:`h_{pq}` with :math:`p - q > n_\text{harm}`:
the quintic coefficient needs ``n_harm >= 3``; larger values change nothing.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field

import numpy as np

from .base_state import BaseState
from .equations1d import SpectralDerivative, layering_rate
from .linear import critical_mode, linear_matrix

logger = logging.getLogger(__name__)


@dataclass(frozen=True)
class LandauExpansion:
    r"""Result of :func:`landau_expansion` (time :math:`t` in :math:`2d/U`, raw fields).

    Attributes
    ----------
    s : complex
        Linear rate :math:`s = \varepsilon^2 \sigma` of the mode, per unit :math:`2d/U`.
    beta_t, gamma_t : complex
        Cubic and quintic coefficients of :math:`dA/dt` with
        :math:`\delta\nu = A e^{i k y} + \text{c.c.}` at first order.
    h : dict
        The harmonic corrections :math:`h_{pq}` (4-vectors, :math:`p \ge q`).
    mean_residual : float
        Largest residual of the mean-:math:`u`/:math:`w` dynamics under the invariant
        constraints (a self-check of the conservation structure; about 0 when
        :math:`\operatorname{Re} s \ne 0`).
    """

    s: complex
    beta_t: complex
    gamma_t: complex
    h: dict = field(repr=False)
    mean_residual: float = 0.0


def _contour_taylor(func, order: int, rho: float, n_contour: int) -> np.ndarray:
    """Taylor coefficient of ``r^order`` of the array-valued analytic ``func(r)``."""
    j = np.arange(n_contour)
    z = np.exp(2j * np.pi * j / n_contour)
    acc: np.ndarray | float = 0.0
    for zj in z:
        acc = acc + func(rho * zj) * zj ** (-order)
    return np.asarray(acc) / (n_contour * rho**order)


def landau_expansion(
    base: BaseState,
    q: float,
    n_harm: int = 3,
    n_grid: int = 32,
    n_contour: int = 32,
    rho_rel: float = 0.05,
    max_order: int = 5,
    h20_scale: float = 1.0,
) -> LandauExpansion:
    r"""Stuart-Watson expansion of the layering equations about the mode at ``q``.

    Parameters
    ----------
    base : BaseState
        Uniform shear state.
    q : float
        Scaled wavenumber of the mode (:math:`\zeta` units; the box allows :math:`\pi n`).
    n_harm : int
        Highest harmonic :math:`n q` kept in the expansion (>= 2 for :math:`\beta`, >= 3 for
        :math:`\gamma`).
    n_grid : int
        Pseudo-spectral points per wavelength :math:`2 \pi/(\varepsilon q)`.
    n_contour : int
        Points on the Cauchy circle.
    rho_rel : float
        Radius of the circle relative to the amplitude at which the first-order
        perturbation would reach :math:`\nu_0`, :math:`0.7 - \nu_0` or :math:`\theta_0`.
    max_order : int
        3 (:math:`\beta` only) or 5 (:math:`\beta` and :math:`\gamma`).
    h20_scale : float
        Factor on the second harmonic :math:`h_{20}` before the higher orders are solved
        (1: the expansion itself).  :math:`\tilde\beta` is linear in :math:`h_{20}`, so this
        gives the cubic coefficient of a layer whose second harmonic is measured to be
        ``h20_scale`` times the expansion's (:mod:`shearband.compare.measured_coefficients`).

    Returns
    -------
    LandauExpansion
    """
    if n_harm < 1:
        raise ValueError(f"n_harm = {n_harm} is outside the valid range [1, inf)")
    if max_order not in (3, 5):
        raise ValueError(f"max_order = {max_order} is not one of (3, 5)")
    eps = base.eps
    clo = base.closures
    k = eps * q
    length = 2.0 * math.pi / k
    ddy = SpectralDerivative(n_grid, length)
    y = np.arange(n_grid) * length / n_grid
    mode = critical_mode(base, q)
    s = mode.sigma * eps**2
    phi, psi = mode.phi, mode.psi
    u0 = np.array([base.nu0, 0.0, 0.0, base.theta0])[:, None]
    harm = {n: np.exp(1j * n * k * y) for n in range(-max_order, max_order + 1)}
    h: dict[tuple[int, int], np.ndarray] = {(1, 0): phi.astype(complex)}
    c = {0: s}
    scale = min(base.nu0, 0.7 - base.nu0, base.theta0 / max(abs(phi[3]), 1e-300))
    rho = rho_rel * scale / max(abs(phi[0]), 1.0)

    def field_of(r):
        f = np.zeros((4, n_grid), dtype=complex)
        for (p, qq), v in h.items():
            m = p + qq
            n = p - qq
            f += r**m * v[:, None] * harm[n]
            if n != 0:
                f += r**m * np.conj(v)[:, None] * harm[-n]
        return f

    def harmonic(arr, n):
        return np.mean(arr * np.conj(harm[n]), axis=-1)

    L0 = linear_matrix(base, 0.0, 0.0)
    mean_res = 0.0
    for m in range(2, max_order + 1):
        rate_m = _contour_taylor(
            lambda r: layering_rate(u0 + field_of(r), clo, eps, ddy), m, rho, n_contour
        )
        new = {}
        for n in range(m, -1, -2):
            p, qq = (m + n) // 2, (m - n) // 2
            if n > n_harm:
                continue
            F = harmonic(rate_m, n)
            known = np.zeros(4, dtype=complex)
            unknown_c = None
            for j in range(1, qq + 1):
                key = (p - j, qq - j)
                if key == (1, 0):
                    unknown_c = j
                    continue
                if key not in h:  # (0, 0) or a truncated harmonic
                    continue
                cj = c[j]
                known += ((p - j) * cj + (qq - j) * np.conj(cj)) * h[key]
            shift = p * s + qq * np.conj(s)
            Ln = linear_matrix(base, 0.0, n * k)
            rhs = F - known
            if unknown_c is not None:
                # bordered system: [(shift - L) h + c phi = rhs, psi^H h = 0]
                B = np.zeros((5, 5), dtype=complex)
                B[:4, :4] = shift * np.eye(4) - Ln
                B[:4, 4] = phi
                B[4, :4] = np.conj(psi)
                sol = np.linalg.solve(B, np.concatenate([rhs, [0.0]]))
                c[unknown_c] = sol[4]
                new[(p, qq)] = sol[:4]
            elif n == 0:
                # invariants fix the nu, u, w means; energy row gives theta
                prod_nw = _contour_taylor(
                    lambda r: harmonic(field_of(r)[0] * field_of(r)[2], 0), m, rho, n_contour
                )
                prod_nu = _contour_taylor(
                    lambda r: harmonic(field_of(r)[0] * field_of(r)[1], 0), m, rho, n_contour
                )
                hv = np.zeros(4, dtype=complex)
                hv[2] = -prod_nw / base.nu0
                hv[1] = -prod_nu / base.nu0
                hv[3] = (rhs[3] + L0[3, :3] @ hv[:3]) / (shift - L0[3, 3])
                res = (shift * np.eye(4) - L0) @ hv - rhs
                scale_r = max(abs(rhs).max(), abs(L0[1, 2] * hv[2]), 1e-300)
                if abs(s.real) > 0:
                    mean_res = max(mean_res, float(abs(res[1:3]).max() / scale_r))
                new[(p, qq)] = hv.real.astype(complex)
            else:
                new[(p, qq)] = np.linalg.solve(shift * np.eye(4) - Ln, rhs)
        if m == max_order:
            break
        h.update(new)
        if m == 2 and h20_scale != 1.0 and (2, 0) in h:
            h[(2, 0)] = h20_scale * h[(2, 0)]
    beta = c.get(1, np.nan)
    gamma = c.get(2, np.nan) if max_order >= 5 else np.nan
    return LandauExpansion(
        s=complex(s), beta_t=complex(beta), gamma_t=complex(gamma), h=h, mean_residual=mean_res
    )
