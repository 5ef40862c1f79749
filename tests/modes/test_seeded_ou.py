"""Validation (a) of the seeded estimator: replicas of an OU process started off equilibrium.

The replica mean relaxes with the generator's eigenvalues; the fitted rates must cover the
truth within twice their jackknife errors in about 95 % of realisations (fast: 20
realisations of 8 replicas; slow: 40 of 16).
"""

import numpy as np
import pytest
from scipy import stats
from scipy.linalg import solve_continuous_lyapunov

from shearband.modes.branches import match_eigenvalues
from shearband.modes.seeded import MODELS, fit_seeded, matrix_pencil
from shearband.modes.synthetic import hydrodynamic_generator, simulate_ou

TRUTH = {"slow": -7e-4, "acoustic": -6e-3 + 0.037j, "fourth": -1.1e-2}
G = hydrodynamic_generator(TRUTH["slow"], TRUTH["acoustic"], TRUTH["fourth"], seed=1)
D = np.eye(4) * 1e-3
_C = solve_continuous_lyapunov(G, -D)
X0 = 5 * np.sqrt(np.diag(_C).real) * np.array([1, 0.5, -0.5, 1])


def _replicas(seed, runs=8, steps=1000):
    return simulate_ou(G, D, 5.0, steps, runs=runs, x0=X0, seed=seed, real=True)


def test_matrix_pencil_finds_the_rates_of_noise_free_exponentials():
    t = np.arange(400) * 2.0
    lam = np.array([-1e-3, -5e-3 + 0.04j, -5e-3 - 0.04j, -2e-2])
    amps = np.array([[1, 0.5], [0.3 + 0.2j, 0.1], [0.3 - 0.2j, 0.1], [0.7, -0.4]])
    y = np.exp(np.outer(t, lam)) @ amps
    got = match_eigenvalues(lam, matrix_pencil(y, 2.0, 4))
    np.testing.assert_allclose(got, lam, rtol=1e-6, atol=1e-12)


def test_seeded_fit_recovers_every_branch_of_a_clean_replica_mean():
    res = fit_seeded(_replicas(0, runs=16), 5.0, t_min=0.0)
    assert set(res.branches) == {"slow", "acoustic", "fourth"}
    for name, value in TRUTH.items():
        b = res.branches[name]
        assert abs(b.rate.value - value.real) < 4 * b.rate.err, name
    assert res.n_replicas == 16
    assert res.chosen == 2
    np.testing.assert_allclose(res.model_curve(), res.mean, atol=6 * res.mean_err.max())


def _coverage(realisations, runs):
    hits = total = 0
    reported = {k: 0 for k in TRUTH}
    for r in range(realisations):
        res = fit_seeded(_replicas(100 + r, runs=runs, steps=700), 5.0, t_min=0.0)
        for name, value in TRUTH.items():
            b = res.branches.get(name)
            if b is None or b.flags:
                continue
            reported[name] += 1
            parts = [(b.rate.value - value.real, b.rate.err)]
            if b.frequency.err > 0:
                parts.append((b.frequency.value - value.imag, b.frequency.err))
            for d, e in parts:
                hits += abs(d) < 2 * e
                total += 1
    return hits, total, reported


def test_seeded_estimator_covers_the_truth_within_its_errors():
    hits, total, reported = _coverage(20, 8)
    # the jackknife of 8 replicas has 7 degrees of freedom: 2-sigma coverage ~ 0.92
    assert hits >= stats.binom.ppf(0.005, total, 0.92)
    assert reported["slow"] == 20
    assert reported["acoustic"] >= 18


def test_seeded_estimator_reports_only_the_slow_branch_when_only_it_was_excited():
    """A start on the slow eigenvector: the other branches have no amplitude to resolve."""
    w, v = np.linalg.eig(G)
    x0 = 8 * np.real(v[:, np.argmin(np.abs(w - TRUTH["slow"]))])
    x0 *= np.sqrt(np.diag(_C).real).max() / np.abs(x0).max()
    reps = simulate_ou(G, D, 5.0, 1000, runs=8, x0=x0, seed=5, real=True)
    res = fit_seeded(reps, 5.0, t_min=0.0)
    assert "slow" in res.branches
    assert "fourth" not in res.branches
    assert abs(res.branches["slow"].rate.value - TRUTH["slow"]) < 4 * res.branches["slow"].rate.err


def test_seeded_fit_of_the_slow_model_only():
    res = fit_seeded(_replicas(3), 5.0, t_min=500.0, models=MODELS[:1])
    assert list(res.branches) == ["slow"]
    assert res.window[0] == 500.0


def test_seeded_fit_refuses_bad_input():
    with pytest.raises(ValueError, match="replicas"):
        fit_seeded(np.zeros((2, 100, 4)), 1.0)
    with pytest.raises(ValueError, match="shape"):
        fit_seeded(np.zeros((5, 100, 3)), 1.0)
    with pytest.raises(ValueError, match="window"):
        fit_seeded(np.zeros((5, 100, 4)), 1.0, t_min=95.0)


@pytest.mark.slow
def test_seeded_coverage_over_many_realisations_of_16_replicas():
    hits, total, reported = _coverage(40, 16)
    assert hits >= stats.binom.ppf(0.005, total, 0.93)
    assert reported["slow"] == 40
