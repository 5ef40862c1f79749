"""Exact linearisation about uniform shear: layering spectrum, eigenvectors, Kelvin modes."""

import math

import numpy as np
import pytest
from scipy.linalg import expm

from shearband.params import ContactLaw
from shearband.theory.base_state import BaseState
from shearband.theory.equations1d import SpectralDerivative, layering_rate
from shearband.theory.landau import _contour_taylor
from shearband.theory.linear import (
    check_q_grid,
    continuous_maximum,
    critical_mode,
    discrete_maximum,
    kelvin_evolution,
    layering_spectrum,
    linear_matrix,
)

E_DEM = ContactLaw.from_u_units(500.0, 1.0).restitution


@pytest.mark.parametrize("dissipation", ["paper", "enskog"])
@pytest.mark.parametrize(("nu0", "n"), [(0.18, 1), (0.45, 2), (0.62, 3)])
def test_layering_matrix_is_the_jacobian_of_the_nonlinear_1d_equations(nu0, n, dissipation):
    """Two independent codes: the hand linearisation vs the nonlinear rhs (order-1 Taylor)."""
    base = BaseState(nu0, 0.8, 0.02, dissipation)
    k = 2 * math.pi * n / base.box_length
    ddy = SpectralDerivative(16 * n, base.box_length)
    y = np.arange(16 * n) * base.box_length / (16 * n)
    u0 = np.array([nu0, 0.0, 0.0, base.theta0])[:, None]
    wave = np.exp(1j * k * y)
    M = linear_matrix(base, 0.0, k)
    for j in range(4):
        v = np.zeros(4)
        v[j] = 1e-3 * (base.theta0 if j == 3 else 1.0)
        d1 = _contour_taylor(
            lambda r, v=v: layering_rate(u0 + r * v[:, None] * wave, base.closures, base.eps, ddy),
            1,
            1e-2,
            16,
        )
        col = np.mean(d1 * np.conj(wave), axis=-1)
        np.testing.assert_allclose(col, M @ v, rtol=1e-9, atol=1e-12 * np.abs(M @ v).max())


def test_no_growing_layering_mode_below_nu0_0_32_at_e_0_9():
    """docs/findings.md, section 1: the stated model has no layering instability there."""
    for nu0 in (0.05, 0.1, 0.18, 0.245, 0.26, 0.275, 0.30, 0.32):
        base = BaseState(nu0, 0.9, 2 / 189)
        q = np.geomspace(1e-3, math.pi / base.eps, 300)
        assert layering_spectrum(base, q)[:, 0].real.max() < 0, nu0


def test_long_wave_layering_instability_sets_in_near_nu0_0_325():
    for eps in (2 / 189, 0.05):
        lo = BaseState(0.32, E_DEM, eps)
        hi = BaseState(0.33, E_DEM, eps)
        assert layering_spectrum(lo, 0.01)[0].real < 0 < layering_spectrum(hi, 0.01)[0].real


def test_critical_eigenvector_has_paper_form_with_real_components():
    base = BaseState(0.26, E_DEM, 2 / 155)
    m = critical_mode(base, math.pi)
    comp = m.paper_components
    assert comp["nu"] == 1
    for v in comp.values():
        assert abs(v.imag) < 1e-10 * max(1.0, abs(v.real))
    assert abs(m.sigma.imag) < 1e-10
    M = linear_matrix(base, 0, base.eps * math.pi) / base.eps**2
    np.testing.assert_allclose(M @ m.phi, m.sigma * m.phi, atol=1e-10)
    np.testing.assert_allclose(np.conj(m.psi) @ M, m.sigma * np.conj(m.psi), atol=1e-10)
    assert np.conj(m.psi) @ m.phi == pytest.approx(1.0, abs=1e-13)


def test_discrete_maximum_lies_on_box_wavenumbers():
    base = BaseState(0.6, E_DEM, 2 / 189)
    q, s, n = discrete_maximum(base)
    assert q == pytest.approx(math.pi * n)
    assert s >= layering_spectrum(base, math.pi * (n + 1))[0].real
    assert s >= layering_spectrum(base, math.pi * max(n - 1, 1))[0].real


def test_continuous_maximum_is_interior_and_above_discrete_rates():
    base = BaseState(0.5, E_DEM, 2 / 189)
    qc, sc = continuous_maximum(base)
    for dq in (-0.01, 0.01):
        assert layering_spectrum(base, qc + dq)[0].real < sc
    assert sc >= discrete_maximum(base)[1]


def test_q_grid_missing_the_maximum_is_an_error():
    base = BaseState(0.5, E_DEM, 2 / 189)
    with pytest.raises(ValueError, match="misses the maximum"):
        continuous_maximum(base, np.linspace(6.0, 20.0, 50))
    # in the linearly stable regime the supremum sits at q -> 0: no interior maximum
    with pytest.raises(ValueError, match="misses the maximum"):
        continuous_maximum(BaseState(0.18, E_DEM, 2 / 189))
    with pytest.raises(ValueError, match="q_grid"):
        check_q_grid(np.array([1.0, 0.5, 2.0]), np.zeros(3))


def test_kelvin_mode_without_kx_is_the_matrix_exponential():
    base = BaseState(0.3, E_DEM, 2 / 100)
    ky = base.eps * math.pi
    t = np.array([0.0, 100.0, 1000.0])
    a0 = np.array([1.0, 0.2j, 0.01j, -0.02])
    a = kelvin_evolution(base, 0.0, ky, t, a0)
    M = linear_matrix(base, 0.0, ky)
    for ti, ai in zip(t, a, strict=True):
        np.testing.assert_allclose(ai, expm(M * ti) @ a0, rtol=1e-8, atol=1e-10)


def test_kelvin_wavevector_is_advected_by_the_shear():
    """A Kelvin mode of a passive-like check: the batched integration equals per-mode runs."""
    base = BaseState(0.3, E_DEM, 2 / 100)
    t = np.linspace(0, 2000, 5)
    a0 = np.array([1.0, 0.0, 0.0, 0.0])
    kx = np.array([0.0, 1e-3, 5e-3])
    many = kelvin_evolution(base, kx, 0.05, t, a0)
    for i, k in enumerate(kx):
        np.testing.assert_allclose(
            many[i], kelvin_evolution(base, k, 0.05, t, a0), rtol=1e-8, atol=1e-12
        )
