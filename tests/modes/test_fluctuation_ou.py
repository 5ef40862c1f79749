"""Validation (a) of the fluctuation estimator: an OU process with a known 4x4 generator.

Coverage: over independent realisations the true eigenvalues lie within twice the stated
(bootstrap) errors about 95 % of the time.  The fast versions use 20 realisations of short
series; the slow ones 40 of long series.
"""

import numpy as np
import pytest
from scipy import stats

from shearband.modes.fluctuation import fluctuation_spectrum, lag_eigenvalues
from shearband.modes.synthetic import hydrodynamic_generator, ou_discretisation, simulate_ou

#: A real generator with the layering structure (rates of the DEM at L = 60, nu = 0.18)
TRUTH = {"slow": -7e-4, "acoustic": -6e-3 + 0.037j, "fourth": -1.1e-2}
G_REAL = hydrodynamic_generator(TRUTH["slow"], TRUTH["acoustic"], TRUTH["fourth"], seed=1)

#: A complex generator (no conjugate pairs): the estimator without the symmetry
EV_COMPLEX = np.array([-0.002 + 0.001j, -0.01 + 0.03j, -0.012 - 0.02j, -0.03 + 0.005j])
_B = np.eye(4) + 0.3 * (
    np.random.default_rng(5).standard_normal((4, 4))
    + 1j * np.random.default_rng(6).standard_normal((4, 4))
)
G_COMPLEX = _B @ np.diag(EV_COMPLEX) @ np.linalg.inv(_B)


def _binomial_floor(n, p=0.95, alpha=0.005):
    """Smallest count of hits a correct 2-sigma coverage reaches with probability 1 - alpha."""
    return int(stats.binom.ppf(alpha, n, p))


def test_exact_sampling_has_the_generators_propagator_and_stationary_noise():
    f, q = ou_discretisation(G_REAL, np.eye(4), 5.0)
    from scipy.linalg import expm

    np.testing.assert_allclose(f, expm(G_REAL * 5.0), atol=1e-12)
    # Q = C - F C F^H for the stationary covariance C
    from scipy.linalg import solve_continuous_lyapunov

    c = solve_continuous_lyapunov(G_REAL, -np.eye(4))
    np.testing.assert_allclose(q, c - f @ c @ f.conj().T, atol=1e-9)


def test_lag_eigenvalues_of_exact_correlations_are_the_generators():
    from scipy.linalg import expm, solve_continuous_lyapunov

    c0 = solve_continuous_lyapunov(G_REAL, -np.eye(4))
    for tau in (1.0, 30.0):
        lam = lag_eigenvalues(c0.real, (expm(G_REAL * tau) @ c0).real, tau)
        np.testing.assert_allclose(
            np.sort_complex(lam), np.sort_complex(np.linalg.eigvals(G_REAL)), rtol=1e-9
        )


def _coverage(generator, truth, realisations, steps, symmetrize, real):
    hits, total, z_all = 0, 0, []
    for r in range(realisations):
        x = simulate_ou(generator, np.eye(4) * 1e-3, 5.0, steps, runs=2, seed=100 + r, real=real)
        res = fluctuation_spectrum(list(x), 5.0, symmetrize=symmetrize, n_boot=200)
        for name, value in truth.items():
            b = res.branches[name]
            for part, err in ((b.rate.value - value.real, b.rate.err),) + (
                ((b.frequency.value - value.imag, b.frequency.err),) if b.frequency.err > 0 else ()
            ):
                z = part / err
                z_all.append(z)
                hits += abs(z) < 2
                total += 1
    return hits, total, np.array(z_all)


def test_fluctuation_estimator_recovers_a_real_generator_within_its_errors():
    hits, total, z = _coverage(G_REAL, TRUTH, 20, 8000, True, True)
    assert hits >= _binomial_floor(total)
    assert np.mean(np.abs(z) < 1) < 0.9  # the errors are not grossly inflated either


def test_fluctuation_estimator_names_the_branches_by_structure():
    x = simulate_ou(G_REAL, np.eye(4) * 1e-3, 5.0, 8000, runs=2, seed=3, real=True)
    res = fluctuation_spectrum(list(x), 5.0)
    assert set(res.branches) == {"slow", "acoustic", "fourth"}
    assert res.branches["acoustic"].frequency.value > 0
    assert res.branches["slow"].frequency.value == 0


def test_fluctuation_estimator_recovers_a_complex_generator_without_the_symmetry():
    truth = {f"complex{i + 1}": z for i, z in enumerate(sorted(EV_COMPLEX, key=lambda z: -z.real))}
    hits, total, _ = _coverage(G_COMPLEX, truth, 20, 8000, False, False)
    assert hits >= _binomial_floor(total)


def test_a_reference_lag_removes_the_bias_of_a_fast_non_hydrodynamic_part():
    """Densities = hydrodynamic OU + a fast independent part (like the kinetic part of the
    DEM's mode sums).  It adds to C(0), so log(C(tau) C(0)^-1)/tau is biased at every lag
    (no plateau within the lag range); with a reference lag past its decay, or the default
    tau_0 = tau, the estimate agrees with the truth."""
    x = simulate_ou(G_REAL, np.eye(4) * 1e-3, 5.0, 16000, runs=2, seed=11, real=True)
    fast = simulate_ou(-0.1 * np.eye(4), np.eye(4) * 0.02, 5.0, 16000, runs=2, seed=12, real=True)
    y = list(x + fast)
    lags = [1, 2, 3, 4, 6, 8, 12, 16, 24, 32]
    naive = fluctuation_spectrum(y, 5.0, lags=lags, reference_lag=0.0)
    b0 = naive.branches["slow"]
    assert "no_plateau" in b0.flags or abs(b0.rate.value - TRUTH["slow"]) > 3 * b0.rate.err
    res = fluctuation_spectrum(y, 5.0, lags=lags, reference_lag=60.0)
    assert res.reference_lag == 60.0
    for name, value in TRUTH.items():
        b = res.branches[name]
        assert abs(b.rate.value - value.real) < 3 * b.rate.err, name
    # the default, tau_0 = tau, also recovers the slow rate
    d = fluctuation_spectrum(y, 5.0, lags=lags).branches["slow"]
    assert abs(d.rate.value - TRUTH["slow"]) < 3 * d.rate.err


def test_fluctuation_refuses_bad_input():
    with pytest.raises(ValueError, match="interval"):
        fluctuation_spectrum(np.zeros((500, 4)), 0.0)
    with pytest.raises(ValueError, match="shape"):
        fluctuation_spectrum(np.zeros((500, 3)), 1.0)
    with pytest.raises(ValueError, match="too short"):
        fluctuation_spectrum(np.zeros((50, 4)), 1.0)


@pytest.mark.slow
def test_fluctuation_coverage_over_many_long_realisations():
    hits, total, z = _coverage(G_REAL, TRUTH, 40, 20000, True, True)
    assert hits >= _binomial_floor(total)
    assert 0.4 < np.mean(np.abs(z) < 1) < 0.9
