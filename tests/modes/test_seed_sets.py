"""Independent seed sets of one point agree within their pooled errors, where the truth is known.

Synthetic seeded ensembles with a known slow rate: replicas of an Ornstein-Uhlenbeck process
started on its slow eigenvector (fast), and of the noisy 1D layering hydrodynamics started
from a density layer, as the DEM's seeded runs are (slow).  For ``k`` independent sets the
chi^2 of their rates about the weighted mean has ``k - 1`` degrees of freedom; the bounds are
its central 99.8 % interval, so a pooled error too small (or too large) by a third fails.
"""

import math

import numpy as np
import pytest
from scipy import stats
from scipy.linalg import solve_continuous_lyapunov

from shearband.modes.seed_sets import pooled_set_rates
from shearband.modes.seeded import FISHER_FACTOR, MODELS, fit_seeded
from shearband.modes.synthetic import hydrodynamic_generator, simulate_ou
from shearband.rates import PER_T

SLOW = -7e-4
G = hydrodynamic_generator(SLOW, -6e-3 + 0.037j, -1.1e-2, seed=1)
D = np.eye(4) * 1e-3


def _slow_start() -> np.ndarray:
    w, v = np.linalg.eig(G)
    x0 = np.real(v[:, np.argmin(np.abs(w - SLOW))])
    c = solve_continuous_lyapunov(G, -D)
    return 3 * x0 * np.sqrt(np.diag(c).real).max() / np.abs(x0).max()


def _ou_sets(k: int, replicas: int, seed: int) -> list:
    reps = simulate_ou(G, D, 5.0, 800, runs=k * replicas, x0=_slow_start(), seed=seed, real=True)
    return [
        fit_seeded(reps[i * replicas : (i + 1) * replicas], 5.0, t_min=0.0, models=MODELS[:1])
        for i in range(k)
    ]


def _chi2_bounds(dof: int) -> tuple[float, float]:
    return stats.chi2.ppf(0.001, dof) / dof, stats.chi2.ppf(0.999, dof) / dof


def test_pooled_errors_of_independent_ou_seed_sets_have_chi2_per_dof_near_one():
    sets = pooled_set_rates(_ou_sets(12, 8, seed=3))
    lo, hi = _chi2_bounds(sets.dof)
    assert sets.dof == 11 and lo < sets.chi2_dof < hi, sets.chi2_dof  # noqa: PT018
    # the combined rate and most sets cover the truth
    assert abs(sets.combined.value - SLOW) < 3 * sets.combined.err
    pulls = np.array([(r.value - SLOW) / r.err for r in sets.sets])
    assert np.sum(np.abs(pulls) < 2) >= stats.binom.ppf(0.005, pulls.size, 0.95)
    assert sets.combined.unit == PER_T
    assert sets.combined.n_replicas == 96


def test_the_pooled_error_is_the_per_replica_scatter_over_sqrt_r():
    results = _ou_sets(3, 6, seed=4)
    sets = pooled_set_rates(results)
    own = np.array(sets.jackknife_err)
    np.testing.assert_allclose([r.err for r in sets.sets], math.sqrt(np.mean(own**2)))
    assert [r.value for r in sets.sets] == [r.branches["slow"].rate.value for r in results]
    d = sets.to_dict()
    assert d["dof"] == 2
    assert d["chi2_dof"] == pytest.approx(sets.chi2 / 2)


def test_the_printed_seeded_error_is_the_jackknife_floored_at_c_times_the_fisher_error():
    reps = simulate_ou(G, D, 5.0, 300, runs=4, x0=_slow_start(), seed=7, real=True)
    res = fit_seeded(reps, 5.0, t_min=0.0, models=MODELS[:2])
    bare = fit_seeded(reps, 5.0, t_min=0.0, models=MODELS[:2], fisher_factor=0.0)
    assert res.chosen == bare.chosen  # the model choice does not depend on the floor
    for fit, fit0 in zip(res.fits, bare.fits, strict=True):
        for name, b in fit.branches.items():
            parts = {k: (re, im) for k, re, im in b.error_parts}
            assert set(parts) == {"jackknife", "fisher"}
            assert b.rate.err == max(parts["jackknife"][0], FISHER_FACTOR * parts["fisher"][0])
            assert b.frequency.err == max(parts["jackknife"][1], FISHER_FACTOR * parts["fisher"][1])
            assert fit0.branches[name].rate.err == parts["jackknife"][0]
            d = b.to_dict()
            assert d["rate_re_err"] == b.rate.err
            assert d["rate_re_err_jackknife"] == parts["jackknife"][0]
            assert d["rate_re_err_fisher"] == parts["fisher"][0]
    sets = pooled_set_rates([res, bare])
    jk = dict((k, a) for k, a, _ in res.branches["slow"].error_parts)["jackknife"]
    assert sets.jackknife_err == [jk, jk]  # the pools use the jackknife
    assert sets.printed_err == [res.branches["slow"].rate.err, bare.branches["slow"].rate.err]


def test_the_fisher_error_of_a_decay_in_white_noise_is_its_scatter():
    """White noise has no slow, long-correlated part: there the noise model is complete and
    the Fisher error alone is the sets' scatter (within the 16 % precision of 20 sets)."""
    rng = np.random.default_rng(2)
    t = np.arange(0.0, 200.0, 1.0)
    signal = np.zeros((t.size, 4), complex)
    signal[:, 0] = np.exp(-0.02 * t)
    rates, fisher = [], []
    for _ in range(20):
        reps = signal + 0.05 * (rng.standard_normal((8, t.size, 4))
                                + 1j * rng.standard_normal((8, t.size, 4)))  # fmt: skip
        b = fit_seeded(reps, 1.0, t_min=0.0, models=MODELS[:1]).branches["slow"]
        rates.append(b.rate.value)
        fisher.append(dict((k, a) for k, a, _ in b.error_parts)["fisher"])
    ratio = np.std(rates, ddof=1) / np.sqrt(np.mean(np.square(fisher)))
    assert 0.65 < ratio < 1.4, ratio
    assert abs(np.mean(rates) + 0.02) < 4 * np.std(rates, ddof=1) / math.sqrt(20)


def test_fit_seeded_refuses_a_negative_fisher_factor():
    reps = simulate_ou(G, D, 5.0, 100, runs=3, x0=_slow_start(), seed=8, real=True)
    with pytest.raises(ValueError, match=r"fisher_factor = -1\.0 is outside the valid range"):
        fit_seeded(reps, 5.0, t_min=0.0, fisher_factor=-1.0)


def test_pooled_sets_refuse_a_single_set():
    with pytest.raises(ValueError, match="seed set"):
        pooled_set_rates(_ou_sets(1, 4, seed=5))


@pytest.mark.slow
def test_seed_sets_of_the_noisy_layering_hydrodynamics_agree_and_cover_its_slow_rate():
    """Eight sets of eight replicas of ``LayeringHydro1D`` (nu_0 = 0.18, L = 60, paper
    closures, noise 1e-6) from a density layer ``a = 0.05`` at the base temperature, fitted
    as the DEM's seeded runs are (model choice, window from ``tau = 0.03``, about 27 2d/U);
    the truth is the slow eigenvalue of the linear layering matrix (per tau)."""
    from shearband.modes.branches import name_branches
    from shearband.modes.series import symmetric_basis
    from shearband.theory import BaseState, layering_spectrum
    from shearband.theory.hydro1d import LayeringHydro1D, run_noisy_layering, zeta_grid

    base = BaseState(0.18, 0.9054, 2.0 / 60.0, "paper")
    slow = name_branches(layering_spectrum(base, math.pi))["slow"].real
    eq = LayeringHydro1D(base, noise=1e-6, rng=np.random.default_rng(11))
    grid = zeta_grid(8)
    start = eq.mode_state(grid, np.array([1.0, 0, 0, 0]), 1, base.nu0 * 0.05 / 2)
    _, data = run_noisy_layering(eq, start, 3.0 / abs(slow), 0.01, realisations=64)
    modes = symmetric_basis((data * np.exp(-1j * math.pi * grid.axes_coords[0])).mean(-1))
    sets = pooled_set_rates(
        [fit_seeded(modes[8 * i : 8 * (i + 1)], 0.01, t_min=0.03) for i in range(8)]
    )
    lo, hi = _chi2_bounds(sets.dof)
    assert lo < sets.chi2_dof < hi, sets.chi2_dof
    assert lo < sets.chi2_dof_printed < hi, sets.chi2_dof_printed  # one set's printed error
    assert abs(sets.combined.value - slow) < 3 * sets.combined.err


@pytest.mark.slow
def test_printed_errors_of_single_hydrodynamic_sets_cover_the_known_slow_rate():
    """32 sets of 8 replicas of the noisy layering hydrodynamics (as above, another seed):
    each set's printed error (jackknife floored at FISHER_FACTOR x Fisher) covers the truth
    as often as a standard error should (counts within the binomial 99 % range), and the
    jackknife/Fisher ratio the floor rests on is the DEM's within a factor 1.5."""
    from shearband.modes.branches import name_branches
    from shearband.modes.series import symmetric_basis
    from shearband.theory import BaseState, layering_spectrum
    from shearband.theory.hydro1d import LayeringHydro1D, run_noisy_layering, zeta_grid

    base = BaseState(0.18, 0.9054, 2.0 / 60.0, "paper")
    slow = name_branches(layering_spectrum(base, math.pi))["slow"].real
    eq = LayeringHydro1D(base, noise=1e-6, rng=np.random.default_rng(13))
    grid = zeta_grid(8)
    start = eq.mode_state(grid, np.array([1.0, 0, 0, 0]), 1, base.nu0 * 0.05 / 2)
    _, data = run_noisy_layering(eq, start, 3.0 / abs(slow), 0.01, realisations=256)
    modes = symmetric_basis((data * np.exp(-1j * math.pi * grid.axes_coords[0])).mean(-1))
    ests = [
        fit_seeded(modes[8 * i : 8 * (i + 1)], 0.01, t_min=0.03).branches["slow"] for i in range(32)
    ]
    pull = np.array([abs(b.rate.value - slow) / b.rate.err for b in ests])
    within1, within2 = int(np.sum(pull < 1)), int(np.sum(pull < 2))
    assert stats.binom.ppf(0.005, 32, 0.6827) <= within1 <= stats.binom.ppf(0.995, 32, 0.6827)
    assert within2 >= stats.binom.ppf(0.005, 32, 0.9545), within2
    parts = [dict((k, a) for k, a, _ in b.error_parts) for b in ests]
    kappa = math.sqrt(np.mean([(p["jackknife"] / p["fisher"]) ** 2 for p in parts]))
    assert FISHER_FACTOR / 1.5 < kappa < 1.5 * FISHER_FACTOR, kappa
