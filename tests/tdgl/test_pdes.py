"""HybridTDGL3/5: numba vs numpy right-hand sides, skipped terms, bad input."""

import numba
import numpy as np
import pde
import pytest

from shearband.tdgl import HybridTDGL3, HybridTDGL5, TDGLCoefficients, default_grid
from shearband.tdgl.pdes import make_fused_rhs


def test_numba_and_numpy_rhs_agree_and_numba_path_is_taken(coeffs, state2d):
    for cls in (HybridTDGL3, HybridTDGL5):
        eq = cls(coeffs)
        # py-pde's automatic backend choice picks numba (make_evolution_rate works)
        assert eq.determine_backend(state2d).name == "numba"
        rhs = eq.make_pde_rhs(state2d, backend="auto")
        assert isinstance(rhs, numba.core.registry.CPUDispatcher)
        eq.check_rhs_consistency(rhs, state2d, t=0.37, tol=1e-12)
        # the rhs is not trivially zero and the time dependence is seen
        r0, r1 = rhs(state2d.data, 0.0), rhs(state2d.data, 0.9)
        assert np.max(np.abs(r0 - r1)) > 1e-3


def test_one_dimensional_grid_gives_the_layering_equations(coeffs):
    grid = default_grid(32)
    z = grid.axes_coords[0]
    state = pde.ScalarField(grid, 0.2 * np.exp(1j * np.pi * z), dtype=complex)
    eq = HybridTDGL5(coeffs)
    rhs = eq.make_pde_rhs(state, backend="numba")
    eq.check_rhs_consistency(rhs, state, t=0.1, tol=1e-12)
    # Eq. (GL5_red) on a plane wave: (sigma - D k^2 (discrete) + beta|A|^2 + eps gamma|A|^4) A
    h = grid.discretization[0]
    lam = 1.0 - 0.05 * 4 / h**2 * np.sin(np.pi * h / 2) ** 2 - 0.04 - 0.1 * 2 * 0.04**2
    np.testing.assert_allclose(rhs(state.data, 0.1), lam * state.data, rtol=1e-12)


def test_vanishing_terms_are_not_compiled(state2d):
    c = TDGLCoefficients(
        sigma_c=1.0,
        D=0.1,
        beta_bar=-1.0,
        gamma_bar=-1.0,
        D1=0.2,
        D2=0.0,
        eps=2.0 / 189.0,
        kelvin="none",
    )
    rhs = make_fused_rhs(HybridTDGL3(c), state2d.grid)
    assert rhs.__name__ == "rhs_2d"
    assert rhs.terms == ("xi2", "zeta2", "cubic")
    c2 = c.replace(D2=0.05)
    assert make_fused_rhs(HybridTDGL3(c2), state2d.grid).terms == ("xi2", "mixed", "zeta2", "cubic")
    assert make_fused_rhs(HybridTDGL5(c2), state2d.grid).terms[-1] == "quintic"
    rhs1 = make_fused_rhs(HybridTDGL3(c2), default_grid(8))
    assert rhs1.__name__ == "rhs_1d"
    assert rhs1.terms == ("zeta2", "cubic")
    eq3, eq5 = HybridTDGL3(c2), HybridTDGL5(c2)
    assert not eq3.active_terms(state2d.grid)["quintic"]
    assert eq5.active_terms(state2d.grid)["quintic"]
    assert not eq5.active_terms(default_grid(8))["mixed"]


def test_finite_difference_symbols_match_the_stencils(coeffs, state2d):
    eq = HybridTDGL3(coeffs.replace(beta_bar=0.0))
    s_xx, s_xz, s_zz = eq.fourier_symbols(state2d.grid, "finite-difference")
    a = state2d.data
    sig, d1, d2, d = eq.linear_coefficients(0.2)
    lin = sig + d1 * s_xx + d2 * s_xz + d * s_zz
    ref = eq.evolution_rate(state2d, 0.2).data
    np.testing.assert_allclose(np.fft.ifftn(lin * np.fft.fftn(a)), ref, atol=1e-12)


def test_bad_input_gives_clear_errors(coeffs):
    eq = HybridTDGL3(coeffs)
    real = pde.ScalarField(default_grid((8, 8)), 1.0)
    with pytest.raises(TypeError, match="complex"):
        eq.solve(real, t_range=0.1, dt=0.01, solver="etdrk4", tracker=None)
    nonper = pde.CartesianGrid([[-1, 1], [-1, 1]], [8, 8], periodic=[True, False])
    with pytest.raises(ValueError, match="periodic"):
        eq.solve(pde.ScalarField(nonper, 1.0, dtype=complex), t_range=0.1, dt=0.01)
    polar = pde.PolarSymGrid(1.0, 8)
    with pytest.raises(TypeError, match="CartesianGrid"):
        eq.evolution_rate(pde.ScalarField(polar, 1.0, dtype=complex))
    ok = pde.ScalarField(default_grid((8, 8)), 1.0, dtype=complex)
    for dt in (0.0, -1e-3, float("nan")):
        with pytest.raises(ValueError, match="dt"):
            eq.solve(ok, t_range=0.1, dt=dt, solver="etdrk4", tracker=None)
    with pytest.raises(TypeError, match="TDGLCoefficients"):
        HybridTDGL3({"sigma_c": 1})


def test_builtin_solver_runs_the_compiled_rhs(coeffs, state2d):
    eq = HybridTDGL3(coeffs)
    res, info = eq.solve(
        state2d, t_range=0.05, dt=1e-3, solver="runge-kutta", tracker=None, ret_info=True
    )
    assert info["solver"]["backend"]["name"] == "numba"
    ref = eq.solve(
        state2d, t_range=0.05, dt=1e-3, solver="runge-kutta", backend="numpy", tracker=None
    )
    np.testing.assert_allclose(res.data, ref.data, rtol=1e-12, atol=1e-14)


def test_python_callable_coefficients_are_compiled_for_the_numba_rhs(state2d):
    import math

    c = TDGLCoefficients(
        sigma_c=1.0,
        D=0.1,
        beta_bar=-1.0,
        D1=lambda t: 0.1 + 0.05 * math.exp(-t),
        D2=0.02,
        eps=2.0 / 189.0,
        kelvin="none",
    )
    eq = HybridTDGL3(c)
    rhs = eq.make_pde_rhs(state2d, backend="numba")
    eq.check_rhs_consistency(rhs, state2d, t=0.7, tol=1e-12)
    with pytest.raises(ValueError, match="callable cannot be written to JSON"):
        c.to_json()
