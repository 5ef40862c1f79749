"""Weakly nonlinear expansion: truncation convergence, conservation structure, manifold check."""

import math

import numpy as np
import pytest

from shearband.params import ContactLaw
from shearband.theory.base_state import BaseState
from shearband.theory.equations1d import SpectralDerivative, layering_rate
from shearband.theory.landau import landau_expansion

E_DEM = ContactLaw.from_u_units(500.0, 1.0).restitution
CASES = [
    (0.18, E_DEM, 2 / 189, "paper"),
    (0.268, E_DEM, 2 / 155, "enskog"),
    (0.46, E_DEM, 0.02, "paper"),
]


@pytest.mark.parametrize(("nu0", "e", "eps", "dis"), CASES)
def test_raising_harmonic_truncation_changes_beta_gamma_below_1e_6(nu0, e, eps, dis):
    base = BaseState(nu0, e, eps, dis)
    ref = landau_expansion(base, math.pi, n_harm=3)
    for n_harm, n_grid in ((4, 32), (5, 48), (6, 64)):
        r = landau_expansion(base, math.pi, n_harm=n_harm, n_grid=n_grid)
        assert abs(r.beta_t - ref.beta_t) < 1e-6 * abs(ref.beta_t)
        assert abs(r.gamma_t - ref.gamma_t) < 1e-6 * abs(ref.gamma_t)


def test_truncation_below_third_harmonic_misses_part_of_gamma():
    """The check above can fail: dropping the 3 q_c harmonic changes gamma at O(1)."""
    base = BaseState(0.18, E_DEM, 2 / 189)
    full = landau_expansion(base, math.pi, n_harm=3)
    cut = landau_expansion(base, math.pi, n_harm=2)
    assert cut.beta_t == pytest.approx(full.beta_t, rel=1e-10)
    assert abs(cut.gamma_t - full.gamma_t) > 0.1 * abs(full.gamma_t)


def test_coefficients_do_not_depend_on_the_cauchy_contour():
    base = BaseState(0.3, 0.8, 0.02)
    a = landau_expansion(base, math.pi, rho_rel=0.1, n_contour=32)
    b = landau_expansion(base, math.pi, rho_rel=0.03, n_contour=24)
    assert b.beta_t == pytest.approx(a.beta_t, rel=1e-9)
    assert b.gamma_t == pytest.approx(a.gamma_t, rel=1e-6)


@pytest.mark.parametrize(("nu0", "e", "eps", "dis"), CASES)
def test_invariant_constraints_agree_with_mean_mode_dynamics(nu0, e, eps, dis):
    """<nu w> = 0 and <nu u_d> = 0 fix the mean corrections consistently with Eq. (hy2)."""
    r = landau_expansion(BaseState(nu0, e, eps, dis), math.pi)
    assert r.mean_residual < 1e-9


def test_coefficients_are_real_for_the_stationary_layering_mode():
    r = landau_expansion(BaseState(0.26, E_DEM, 2 / 155), math.pi)
    assert abs(r.beta_t.imag) < 1e-9 * abs(r.beta_t.real)
    assert abs(r.gamma_t.imag) < 1e-7 * abs(r.gamma_t.real)


def test_projected_rate_on_the_expansion_manifold_is_the_landau_polynomial():
    """psi^H (harmonic-1 part of N(U(A))) = s A + beta A^3 + gamma A^5 + O(A^7)."""
    base = BaseState(0.46, E_DEM, 0.02)
    q = math.pi
    r = landau_expansion(base, q, n_harm=4)
    from shearband.theory.linear import critical_mode

    psi = critical_mode(base, q).psi
    k = base.eps * q
    n = 32
    length = 2 * math.pi / k
    y = np.arange(n) * length / n
    ddy = SpectralDerivative(n, length)
    u0 = np.array([base.nu0, 0, 0, base.theta0])[:, None]
    errs = []
    amps = (0.02, 0.01)
    for A in amps:
        U = np.repeat(u0.astype(complex), n, axis=1)
        for (p, qq), h in r.h.items():
            term = A ** (p + qq) * h[:, None] * np.exp(1j * (p - qq) * k * y)
            U += term if p == qq else term + np.conj(term)
        rate = layering_rate(U.real, base.closures, base.eps, ddy)
        proj = np.conj(psi) @ np.mean(rate * np.exp(-1j * k * y), axis=-1)
        landau = r.s * A + r.beta_t * A**3 + r.gamma_t * A**5
        errs.append(abs(proj - landau))
        # the quintic term matters at this amplitude: a cubic truncation is visibly worse
        assert errs[-1] < 0.1 * abs(r.gamma_t * A**5)
    # remainder O(A^7): halving A divides it by ~2^7
    assert errs[0] / errs[1] > 2**6
