"""Power calculation of seeded designs (shearband.modes.power), on synthetic data."""

from __future__ import annotations

import math

import numpy as np
import pytest

from shearband.modes.power import (
    cubic_amplitude,
    fisher_covariance,
    harmonic_ratio,
    noise_power,
    replicas_needed,
    template_error,
)


def _ar1(rng, shape, phi: float, sd_e: float) -> np.ndarray:
    x = np.zeros(shape)
    e = rng.normal(0.0, sd_e, shape)
    x[..., 0] = e[..., 0] / math.sqrt(1 - phi**2)
    for k in range(1, shape[-1]):
        x[..., k] = phi * x[..., k - 1] + e[..., k]
    return x


def test_replicas_for_five_sigma_are_25_times_the_squared_noise_to_signal() -> None:
    assert replicas_needed(1.0, 1.0) == 25
    assert replicas_needed(-2.0, 1.0) == 7  # ceil(6.25)
    assert replicas_needed(10.0, 1.0) == 2  # a scatter needs two
    with pytest.raises(ValueError, match="signal"):
        replicas_needed(0.0, 1.0)
    with pytest.raises(ValueError, match="error_per_replica"):
        replicas_needed(1.0, -1.0)


def test_noise_power_of_an_ar1_process_is_its_low_frequency_spectrum() -> None:
    rng = np.random.default_rng(3)
    phi, sd_e, dt = 0.9, 0.01, 5.0
    x = _ar1(rng, (200, 2000), phi, sd_e)
    got = noise_power(x, dt)
    truth = dt * sd_e**2 / (1 - phi) ** 2  # S = dt sum_l C(l) of the AR(1)
    assert got["variance"] == pytest.approx(sd_e**2 / (1 - phi**2), rel=0.03)
    assert got["power"] == pytest.approx(truth, rel=0.08)  # cut at the first zero crossing
    with pytest.raises(ValueError, match="residuals"):
        noise_power(np.zeros(10), dt)


def test_template_error_predicts_the_replica_scatter_of_a_template_fit() -> None:
    rng = np.random.default_rng(4)
    dt, phi, sd_e = 5.0, 0.8, 0.01
    t = np.arange(800) * dt
    g = np.exp(-t / 1000.0)
    noise = _ar1(rng, (400, t.size), phi, sd_e)
    c_hat = ((0.5 * g + noise) @ g) / (g @ g)
    pred = template_error(g, dt, dt * sd_e**2 / (1 - phi) ** 2)
    assert c_hat.mean() == pytest.approx(0.5, abs=3 * pred / math.sqrt(400))
    assert c_hat.std(ddof=1) == pytest.approx(pred, rel=0.12)  # 400 replicas: 3.5 % sd


def test_fisher_covariance_of_a_straight_line_is_the_least_squares_covariance() -> None:
    dt, sd = 2.0, 0.3
    t = np.arange(50) * dt
    cov = fisher_covariance(lambda th: th[0] + th[1] * t, [1.0, 0.5], dt, sd**2 * dt)
    x = np.stack([np.ones_like(t), t], axis=1)
    assert cov == pytest.approx(sd**2 * np.linalg.inv(x.T @ x), rel=1e-6)


def test_cubic_amplitude_solves_its_equation() -> None:
    from scipy.integrate import solve_ivp

    t = np.linspace(0.0, 3000.0, 31)
    s, beta, a0 = -7e-4, -0.5, 0.1
    ode = solve_ivp(lambda _, a: s * a + beta * a**3, (0.0, 3000.0), [a0], t_eval=t,
                    rtol=1e-11, atol=1e-14)  # fmt: skip
    assert cubic_amplitude(t, s, beta, a0) == pytest.approx(ode.y[0], rel=1e-7)
    assert cubic_amplitude(t, s, 0.0, a0) == pytest.approx(a0 * np.exp(s * t))


def test_harmonic_ratio_recovers_the_ratio_of_synthetic_replicas_with_its_error() -> None:
    rng = np.random.default_rng(5)
    dt, sd = 5.0, 0.017
    t = np.arange(600) * dt
    a1 = 0.15 * np.exp(-7e-4 * t)
    reps = 64
    m1 = a1 + rng.normal(0, sd, (reps, t.size)) + 1j * rng.normal(0, sd, (reps, t.size))
    m2 = 1.4 * a1**2 + rng.normal(0, sd, (reps, t.size)) + 1j * rng.normal(0, sd, (reps, t.size))
    h = harmonic_ratio(m1, m2)
    assert abs(h["value"] - 1.4) < 3 * h["err"]
    assert abs(h["quadrature"]) < 3 * h["quadrature_err"]
    pred = template_error(np.abs(h["template"]), dt, sd**2 * dt)  # white noise: S = sd^2 dt
    assert h["sd_per_replica"] == pytest.approx(pred, rel=0.3)  # 64 replicas: 9 % sd
    with pytest.raises(ValueError, match="R >= 2"):
        harmonic_ratio(m1[:1], m2[:1])


@pytest.mark.slow
def test_layering_hydrodynamics_drives_the_slaved_second_harmonic_of_the_expansion() -> None:
    """LayeringHydro1D from a density layer (nu_0 = 0.18, L = 60, a = 0.3, paper closures):
    a_2 / a_1^2 tends to nu_0 h_20 of the amplitude expansion (the power calculation's
    predicted harmonic ratio), within 1 % once the n = 2 mode has relaxed."""
    from shearband.theory.base_state import BaseState
    from shearband.theory.hydro1d import LayeringHydro1D, mode_amplitude, run_layering, zeta_grid
    from shearband.theory.landau import landau_expansion

    nu = 0.18
    base = BaseState(nu, 0.9054, 2.0 / 60.0, "paper")
    expected = (nu * landau_expansion(base, math.pi, max_order=3).h[(2, 0)][0]).real
    eq = LayeringHydro1D(base)
    grid = zeta_grid(32)
    state = eq.base_state(grid)
    state.data[0] = nu * (1.0 + 0.3 * np.cos(math.pi * grid.axes_coords[0]))
    _, states = run_layering(base, state, 3.0, n_out=30)
    m1 = np.array([mode_amplitude(s, 1) for s in states])
    m2 = np.array([mode_amplitude(s, 2) for s in states])
    ratio = (nu * m2 / m1**2).real
    assert ratio[0] == pytest.approx(0.0, abs=1e-9)  # no harmonic at the start
    assert ratio[-1] == pytest.approx(expected, rel=0.01)
