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
        assert cal.stderr[k] > 0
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


def _decaying(seed, replicas=4, amp=0.1, noise=0.01):
    """Replica-mean modes of a small decaying band (the quick scene's situation) and noise."""
    taus = np.linspace(0, 3, 13)
    rng = np.random.default_rng(seed)
    truth = {"sigma_c": -0.3, "D": 0.1, "beta_bar": -1.0, "gamma_bar": None}
    base = envelope_to_modes(
        integrate_amplitude(np.full(16, amp, complex), taus, **truth),
        carrier_mode=1,
        scale=0.5,
        modes=3,
    )
    reps = np.stack([base.copy() for _ in range(replicas)])
    reps[:, :, 1:] += noise * (
        rng.standard_normal(reps[:, :, 1:].shape) + 1j * rng.standard_normal(reps[:, :, 1:].shape)
    )
    return taus, reps.mean(axis=0), noise / np.sqrt(replicas), truth


PRIOR_CENTRE = {"sigma_c": -0.4, "D": 0.13, "beta_bar": -0.7}


def test_a_coefficient_the_data_do_not_see_stays_at_the_theory_value_and_is_flagged():
    """|Abar|^2 ~ 0.04 makes beta_bar |Abar|^2 invisible in the noise: beta_bar is not
    determined; sigma_c is, and its interval covers the truth."""
    from shearband.compare import Prior, calibrate_determined

    taus, data, sigma, truth = _decaying(1)
    cal = calibrate_determined(
        taus,
        data,
        fit=("sigma_c", "D", "beta_bar"),
        theory={**PRIOR_CENTRE, "gamma_bar": None},
        prior=Prior.relative(PRIOR_CENTRE, 1.0),
        carrier_mode=1,
        scale=0.5,
        noise=sigma,
        n_grid=16,
        fit_initial=True,
    )
    assert cal.success
    assert "beta_bar" in cal.undetermined
    assert "sigma_c" in cal.determined
    # a uniform envelope (the pure band mode) tells nothing about D: its modulation is noise
    assert "D" in cal.undetermined
    assert "no modulation above noise" in cal.reasons["D"]
    assert cal.values["beta_bar"] == PRIOR_CENTRE["beta_bar"]
    lo, hi = cal.interval("sigma_c")
    assert lo < truth["sigma_c"] < hi
    # the screening interval of beta_bar is wider than half the prior's: that is the verdict
    blo, bhi = cal.screening["beta_bar"]
    assert not (0.5 * (bhi - blo) <= 0.5 * 0.7)


def test_the_calibration_does_not_depend_on_where_it_starts():
    """With the prior the optimum is unique: two starts give the same numbers (no result
    depends on where an optimiser happened to stop)."""
    from shearband.compare import Prior

    taus, data, sigma, _ = _decaying(1)
    kw = dict(
        fit=("sigma_c", "D", "beta_bar"),
        prior=Prior.relative(PRIOR_CENTRE, 1.0),
        carrier_mode=1,
        scale=0.5,
        noise=sigma,
        n_grid=16,
        profiles=False,
    )
    a = calibrate_amplitude(taus, data, initial={"sigma_c": 0.5, "D": 1.0, "beta_bar": 5.0}, **kw)
    b = calibrate_amplitude(taus, data, **kw)
    assert a.converged
    assert b.converged
    for k in kw["fit"]:
        assert a.values[k] == pytest.approx(b.values[k], rel=1e-5, abs=1e-9), k


def test_a_fit_stopped_by_its_evaluation_cap_is_not_a_result():
    from shearband.compare import Prior

    taus, data, sigma, _ = _decaying(2)
    cal = calibrate_amplitude(
        taus,
        data,
        carrier_mode=1,
        scale=0.5,
        prior=Prior.relative(PRIOR_CENTRE, 1.0),
        initial={"sigma_c": 0.5, "D": 1.0, "beta_bar": 5.0},
        noise=sigma,
        n_grid=16,
        max_nfev=2,
    )
    assert not cal.converged
    assert not cal.success
    assert cal.determined == ()
    assert "did not converge" in cal.message


def test_profile_likelihood_interval_matches_the_gaussian_one_for_a_linear_problem():
    """sigma_c of a pure exponential with Gaussian noise: the profile's Delta chi^2 = 1 interval
    is the parameter's standard error (the profile is a parabola)."""
    taus, data, sigma, _ = _decaying(4, amp=0.3, noise=0.002)
    cal = calibrate_amplitude(
        taus,
        data,
        fit=("sigma_c",),
        fixed={"D": 0.1, "beta_bar": -1.0, "gamma_bar": None},
        carrier_mode=1,
        scale=0.5,
        noise=sigma,
        n_grid=16,
        fit_initial=True,
    )
    p = cal.profiles["sigma_c"]
    lo, hi = p.low, p.high
    assert abs((cal.values["sigma_c"] - lo) - (hi - cal.values["sigma_c"])) < 0.05 * (hi - lo)
