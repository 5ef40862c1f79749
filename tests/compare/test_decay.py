"""Band rates with honest errors: unbiased near the noise, errors from the replicas' scatter."""

import math

import numpy as np
import pytest

from shearband.compare import fit_rate
from shearband.rates import PER_TAU


def replicas(r, rate=-0.3, a0=0.2, noise=0.02, seed=0):
    taus = np.linspace(0, 6, 25)
    rng = np.random.default_rng(seed)
    return taus, a0 * np.exp(rate * taus) + noise * rng.standard_normal((r, taus.size))


def test_the_rate_of_an_exact_exponential_is_exact():
    t = np.linspace(0.5, 6, 12)
    f = fit_rate(t, 0.3 * np.exp(-0.25 * (t - 0.5)), start_tau=0.5)
    assert f.rate.value == pytest.approx(-0.25, rel=1e-9)
    assert f.amplitude == pytest.approx(0.3)
    assert f.rate.n_replicas == 1
    assert f.rate.estimator == "fit covariance"
    assert f.rate.unit == PER_TAU
    assert f.rate.window == (0.5, 6.0)


def test_replica_errors_cover_the_truth_at_the_stated_rate():
    """Over many independent sets of 4 replicas the pull (rate - truth) / stderr has unit RMS
    (to within its sampling error) and the rate is unbiased although the signal decays into
    the noise (the log of 2|c| would be biased there)."""
    pulls, rates = [], []
    for seed in range(200):
        t, y = replicas(4, seed=seed)
        f = fit_rate(t, y, start_tau=0.0)
        assert f.rate.estimator == "replica scatter"
        assert f.rate.n_replicas == 4
        pulls.append((f.rate.value + 0.3) / f.rate.err)
        rates.append(f.rate.value)
    assert abs(np.mean(rates) + 0.3) < 0.01
    # the t-distribution with 3 dof has RMS sqrt(3); the scatter-based stderr is unbiased in
    # variance, so the median |pull| is that of t_3 (0.765)
    assert 0.6 < np.median(np.abs(pulls)) < 0.95


def test_no_band_above_noise_is_not_fitted_and_says_so():
    t = np.linspace(0, 6, 25)
    y = 0.01 * np.random.default_rng(1).standard_normal((4, t.size))
    f = fit_rate(t, y, noise=0.05)
    assert not f.fitted
    assert f.reason == "not fitted: no band above noise"
    assert math.isnan(f.rate.value)
    assert f.relative_error == math.inf


def test_too_few_points_are_not_fitted():
    f = fit_rate([0.0, 1.0, 2.0, 3.0], [1.0, 0.5, 0.25, 0.125], start_tau=2.5)
    assert not f.fitted
    assert "1 points" in f.reason


def test_the_fit_writes_its_old_keys():
    t = np.linspace(0.5, 6, 12)
    d = fit_rate(t, 0.3 * np.exp(-0.25 * (t - 0.5)), start_tau=0.5).to_dict()
    assert list(d) == [
        "rate", "stderr", "amplitude", "tau_from", "tau_to", "n_points", "n_replicas",
        "method", "replica_rates", "reason",
    ]  # fmt: skip
    assert d["tau_from"] == 0.5
    assert d["n_points"] == 12
    assert d["method"] == "fit covariance"


def test_amplitude_at_rate_recovers_the_amplitude_of_an_exact_exponential():
    from shearband.compare.decay import amplitude_at_rate

    tau = np.linspace(0.0, 3.0, 31)
    for a0, rate, t0 in ((0.42, -1.3, 0.5), (2e-3, 0.8, 0.0), (-0.1, -0.2, 1.7)):
        y = a0 * np.exp(rate * (tau - t0))
        y[tau < t0 - 0.05] = 1e3  # points before the window do not count
        assert amplitude_at_rate(tau, y, rate, t0) == pytest.approx(a0, rel=1e-13)


def test_amplitude_at_rate_is_the_least_squares_solution_for_the_fixed_rate():
    from shearband.compare.decay import amplitude_at_rate

    rng = np.random.default_rng(3)
    tau = np.linspace(0.0, 2.0, 41)
    y = 0.3 * np.exp(-0.9 * tau) + 0.02 * rng.standard_normal(tau.size)
    keep = tau >= 0.4
    basis = np.exp(-0.9 * (tau[keep] - 0.4))[:, None]
    (ref,), *_ = np.linalg.lstsq(basis, y[keep], rcond=None)
    assert amplitude_at_rate(tau, y, -0.9, 0.4) == pytest.approx(ref, rel=1e-12)
    assert np.isnan(amplitude_at_rate(tau, y, -0.9, 5.0))  # no point in the window
