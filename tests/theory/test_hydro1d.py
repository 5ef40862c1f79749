"""Direct simulation of the 1D layering equations (py-pde) against the linear and
weakly nonlinear theory."""

import itertools
import math

import numpy as np
import pytest

from shearband.params import ContactLaw
from shearband.theory.base_state import BaseState
from shearband.theory.hydro1d import (
    LayeringHydro1D,
    mode_amplitude,
    run_layering,
    zeta_grid,
)
from shearband.theory.landau import landau_expansion
from shearband.theory.linear import critical_mode

E_DEM = ContactLaw.from_u_units(500.0, 1.0).restitution


def _projected_amplitude(state, psi, n=1):
    """psi^H of the n-th Fourier coefficients of all four fields (= A in the gauge used)."""
    coeffs = np.array([mode_amplitude(state, n, i) for i in range(4)])
    return complex(np.conj(psi) @ coeffs)


@pytest.mark.parametrize(
    ("nu0", "L", "n"),
    [(0.18, 189.0, 1), (0.5, 189.0, 1), (0.268, 155.0, 2)],
)
def test_single_mode_growth_rate_matches_layering_eigenvalue_within_1_percent(nu0, L, n):
    base = BaseState(nu0, E_DEM, 2 / L)
    mode = critical_mode(base, math.pi * n)
    eq = LayeringHydro1D(base)
    grid = zeta_grid(32)
    a0 = 1e-6
    state = eq.mode_state(grid, mode.phi, n, a0)
    tau_end = min(2.0, 0.5 / abs(mode.sigma.real))
    times, states = run_layering(base, state, tau_end, n_out=2)
    a = _projected_amplitude(states[-1], mode.psi, n)
    a_start = _projected_amplitude(states[0], mode.psi, n)
    rate = math.log(abs(a) / abs(a_start)) / (times[-1] - times[0])
    assert rate == pytest.approx(mode.sigma.real, rel=0.01)


def test_pde_conserves_mass_and_momentum():
    base = BaseState(0.3, 0.8, 0.05)
    eq = LayeringHydro1D(base)
    grid = zeta_grid(32)
    rng = np.random.default_rng(1)
    state = eq.base_state(grid)
    z = grid.axes_coords[0]
    state.data[0] += 0.02 * np.cos(math.pi * z) + 0.01 * np.sin(2 * math.pi * z + 0.3)
    state.data[1] += 0.01 * np.sin(math.pi * z)
    state.data[2] += 0.002 * rng.standard_normal(32)
    state.data[2] -= np.mean(state.data[0] * state.data[2]) / np.mean(state.data[0])
    state.data[1] -= np.mean(state.data[0] * state.data[1]) / np.mean(state.data[0])
    _, states = run_layering(base, state, 0.5, n_out=1)
    s0, s1 = states[0].data, states[-1].data
    assert np.mean(s1[0]) == pytest.approx(np.mean(s0[0]), rel=1e-9)
    assert abs(np.mean(s1[0] * s1[2])) < 1e-9
    assert abs(np.mean(s1[0] * s1[1])) < 1e-9


def _landau(base):
    lan = landau_expansion(base, math.pi)
    return lan.s.real, lan.beta_t.real, lan.gamma_t.real


def _saturated(nu0, L, e=E_DEM, n_grid=16):
    base = BaseState(nu0, e, 2 / L)
    mode = critical_mode(base, math.pi)
    s, b, g = _landau(base)
    cubic = math.sqrt(-s / b)
    quintic = math.sqrt((-b - math.sqrt(b * b - 4 * g * s)) / (2 * g))
    eq = LayeringHydro1D(base)
    state = eq.mode_state(zeta_grid(n_grid), mode.phi, 1, 0.05 * cubic)
    _, states = run_layering(base, state, 14 / mode.sigma.real, n_out=2)
    return abs(_projected_amplitude(states[-1], mode.psi)), cubic, quintic, mode.sigma.real


def _check_supercritical(points, L, e=E_DEM, n_grid=16):
    errs = []
    for nu0 in points:
        amp, cubic, quintic, sigma = _saturated(nu0, L, e, n_grid)
        assert sigma > 0
        errs.append(abs(amp / cubic - 1))
        assert errs[-1] < 0.05, (nu0, amp, cubic)
        # the quintic Landau polynomial accounts for the remaining difference
        assert amp == pytest.approx(quintic, rel=2e-3)
    assert all(a > b for a, b in itertools.pairwise(errs))


def test_saturated_amplitude_matches_sqrt_sigma_over_beta_and_improves_towards_onset():
    """Supercritical point at the DEM's e = 0.905 in L = 100 (beta_bar ~ -0.028):
    sigma_c ~ 3.0e-3 and 0.9e-3."""
    _check_supercritical((0.46, 0.452), 100.0)


@pytest.mark.slow
def test_saturated_amplitude_converges_to_landau_prediction_finer_grid():
    _check_supercritical((0.46, 0.455, 0.452), 100.0, n_grid=32)
    # (at nu0 = 0.43, sigma_c = 3.8e-3, the cubic estimate is 5.4 % off: not yet "near onset")
    _check_supercritical((0.425, 0.423, 0.422), 40.0, e=0.7, n_grid=32)


def _threshold_run(base, factor, tau_end):
    mode = critical_mode(base, math.pi)
    s, b, g = _landau(base)
    roots = np.roots([g, b, s])
    threshold = math.sqrt(min(roots[roots.real > 0].real))
    state = LayeringHydro1D(base).mode_state(zeta_grid(16), mode.phi, 1, factor * threshold)
    _, states = run_layering(base, state, tau_end, n_out=1)
    return abs(_projected_amplitude(states[-1], mode.psi)) / threshold


def test_subcritical_threshold_amplitude_matches_quintic_equation():
    """L = 189, nu0 = 0.36: sigma_c = -3.0e-4 < 0, beta_bar > 0, gamma_bar < 0; the
    unstable root of sigma + beta x + gamma x^2 separates decay from growth."""
    base = BaseState(0.36, E_DEM, 2 / 189)
    s, b, g = _landau(base)
    assert s < 0 < b
    assert g < 0
    assert _threshold_run(base, 0.97, 3000.0) < 0.97
    assert _threshold_run(base, 1.03, 3000.0) > 1.03


def test_layering_pde_runs_under_py_pde_solver_like_run_layering():
    base = BaseState(0.3, 0.8, 0.05)
    eq = LayeringHydro1D(base)
    grid = zeta_grid(16)
    mode = critical_mode(base, math.pi)
    state = eq.mode_state(grid, mode.phi, 1, 1e-4)
    out = eq.solve(
        state.copy(),
        t_range=0.2,
        solver="scipy",
        method="BDF",
        rtol=1e-9,
        atol=1e-13,
        backend="numpy",
        tracker=None,
    )
    _, states = run_layering(base, state, 0.2, n_out=1, rtol=1e-9, atol=1e-13)
    np.testing.assert_allclose(out.data, states[-1].data, rtol=1e-6, atol=1e-10)
