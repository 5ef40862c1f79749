"""Calibration recovers known coefficients from data the amplitude equation generated."""

import numpy as np
import pytest

from shearband.compare import (
    calibrate_amplitude,
    envelope_to_modes,
    integrate_amplitude,
)


def grid(n):
    return -1 + 2 * np.arange(n) / n


def test_uniform_cubic_matches_stuart_landau_closed_form():
    s, b, a0 = 1.2, -3.0, 0.1
    taus = np.linspace(0, 2, 5)
    out = integrate_amplitude(np.full(8, a0, complex), taus, sigma_c=s, D=0.3, beta_bar=b)
    exact = a0 * np.exp(s * taus) / np.sqrt(1 - b * a0**2 * (np.exp(2 * s * taus) - 1) / s)
    assert np.allclose(out[:, 3].real, exact, rtol=1e-8)


def test_linear_diffusion_of_a_fourier_mode_is_exact():
    z = grid(16)
    taus = np.array([0.0, 0.5])
    out = integrate_amplitude(np.exp(2j * np.pi * z), taus, sigma_c=0.2, D=0.05, beta_bar=0.0)
    rate = 0.2 - 0.05 * (2 * np.pi) ** 2
    assert np.allclose(out[1], np.exp(rate * 0.5) * np.exp(2j * np.pi * z), rtol=1e-8)


@pytest.mark.parametrize("quintic", [False, True])
def test_calibration_recovers_known_coefficients_to_1_percent(quintic):
    n = 16
    z = grid(n)
    env0 = 0.25 + 0.12 * np.exp(1j * np.pi * z) + 0.06 * np.exp(2j * np.pi * z)
    eps = 0.05
    if quintic:
        truth = {"sigma_c": 0.8, "D": 0.04, "beta_bar": 2.0, "gamma_bar": -30.0}
    else:
        truth = {"sigma_c": 1.5, "D": 0.06, "beta_bar": -4.0, "gamma_bar": None}
    taus = np.linspace(0.0, 3.0, 16)
    traj = integrate_amplitude(env0, taus, eps=eps, rtol=1e-12, atol=1e-14, **truth)
    scale = 0.4
    data = envelope_to_modes(traj, carrier_mode=1, scale=scale, modes=6)
    fit = ("sigma_c", "D", "beta_bar") + (("gamma_bar",) if quintic else ())
    start = {"sigma_c": 0.3, "D": 0.5, "beta_bar": -1.0 if not quintic else 0.5}
    if quintic:
        start["gamma_bar"] = -10.0
    cal = calibrate_amplitude(
        taus,
        data,
        carrier_mode=1,
        scale=scale,
        fit=fit,
        initial=start,
        fixed={"gamma_bar": None},
        eps=eps,
        n_grid=n,
    )
    for k in fit:
        assert cal.values[k] == pytest.approx(truth[k], rel=1e-2)
    assert cal.success


def test_noisy_calibration_gives_uncertainties_covering_the_truth():
    rng = np.random.default_rng(1)
    n = 16
    z = grid(n)
    env0 = 0.3 + 0.1 * np.exp(1j * np.pi * z)
    taus = np.linspace(0, 3, 16)
    truth = {"sigma_c": 1.0, "D": 0.05, "beta_bar": -3.0}
    data = envelope_to_modes(
        integrate_amplitude(env0, taus, **truth), carrier_mode=1, scale=0.5, modes=3
    )
    data[:, 1:] += 2e-3 * (
        rng.standard_normal(data[:, 1:].shape) + 1j * rng.standard_normal(data[:, 1:].shape)
    )
    cal = calibrate_amplitude(
        taus,
        data,
        carrier_mode=1,
        scale=0.5,
        fit_initial=True,
        initial={"sigma_c": 0.5, "D": 0.2, "beta_bar": -1.0},
    )
    for k, v in truth.items():
        assert 0 < cal.stderr[k]
        assert abs(cal.values[k] - v) < 5 * cal.stderr[k]


def test_bad_calibration_input_is_refused():
    with pytest.raises(ValueError, match="fit"):
        calibrate_amplitude(
            [0, 1, 2, 3], np.ones((4, 3), complex), carrier_mode=1, scale=1.0, fit=("alpha",)
        )
    with pytest.raises(ValueError, match="n_grid"):
        calibrate_amplitude(
            [0, 1, 2, 3], np.ones((4, 9), complex), carrier_mode=1, scale=1.0, n_grid=8
        )
