"""The small-k fit of a conserved mode (shearband.modes.dispersion_fit) and the theory's
own D_eff, onset and map fit (shearband.compare.stability_map)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from shearband.modes.dispersion_fit import banding_box, fit_dispersion, zero_crossing

#: k of the acceptance grid's boxes (n = 1..4 at L = 60, 1, 2 at L = 120, 1 at L = 240; 1/d)
MAP_K = np.array(
    [
        2 * math.pi * n / L
        for L, n in [(60, 1), (60, 2), (60, 3), (60, 4), (120, 1), (120, 2), (240, 1)]
    ]
)


def _binomial_ok(hits: int, trials: int, p: float) -> bool:
    """``hits`` is inside the central 99.9 % binomial interval for coverage ``p``."""
    lo, hi = stats.binom.ppf([0.0005, 0.9995], trials, p)
    return bool(lo <= hits <= hi)


def test_fit_recovers_exact_coefficients_without_noise() -> None:
    k = MAP_K
    s = -0.02 * k**2 - 30.0 * k**4
    fit = fit_dispersion(k, s, 1e-3 * np.abs(s))
    assert fit.terms == 2
    assert fit.d_eff == pytest.approx(0.02, rel=1e-9)
    assert fit.b4 == pytest.approx(30.0, rel=1e-9)
    assert fit.chi2 == pytest.approx(0.0, abs=1e-12)
    assert np.allclose(fit.predict(k), s)


@pytest.mark.parametrize("d_true", [0.02, -0.01])
def test_error_bars_cover_the_truth_over_noisy_realisations(d_true: float) -> None:
    rng = np.random.default_rng(20)
    k, b_true = MAP_K, 30.0
    s_true = -d_true * k**2 - b_true * k**4
    err = np.maximum(0.1 * np.abs(s_true), 1e-4)
    trials, hit_d, hit_b, hit_d2, chi2 = 400, 0, 0, 0, []
    for _ in range(trials):
        s = s_true + err * rng.standard_normal(k.size)
        fit = fit_dispersion(k, s, err, terms=2)
        hit_d += abs(fit.d_eff - d_true) <= fit.d_eff_err
        hit_d2 += abs(fit.d_eff - d_true) <= 2 * fit.d_eff_err
        hit_b += abs(fit.b4 - b_true) <= fit.b4_err
        chi2.append(fit.chi2_dof)
    assert _binomial_ok(hit_d, trials, 0.6827)
    assert _binomial_ok(hit_b, trials, 0.6827)
    assert _binomial_ok(hit_d2, trials, 0.9545)
    # the mean chi^2/dof of correctly weighted data is 1 (std of the mean ~ 0.7/sqrt(400))
    assert np.mean(chi2) == pytest.approx(1.0, abs=0.12)


def test_chi2_adds_the_k6_term_when_the_data_ask_for_it() -> None:
    rng = np.random.default_rng(3)
    k = MAP_K
    s_true = -0.01 * k**2 - 30.0 * k**4 + 400.0 * k**6
    err = 0.01 * np.abs(s_true)
    s = s_true + err * rng.standard_normal(k.size)
    fit = fit_dispersion(k, s, err)
    assert fit.terms == 3
    assert fit.c6 is not None
    assert abs(fit.c6 + 400.0) < 3 * fit.c6_err
    assert fit.p_value > 0.01
    plain = fit_dispersion(k, s_true * (1 + 0.01 * rng.standard_normal(k.size)), err)
    assert plain.terms == 3  # the same truth, another noise: still asks for it
    two = fit_dispersion(k, -0.01 * k**2 - 30.0 * k**4, err)
    assert two.terms == 2


def test_offset_check_sees_a_non_conserved_mode() -> None:
    rng = np.random.default_rng(4)
    k = MAP_K
    err = np.full(k.size, 1e-4)
    conserved = -0.02 * k**2 - 30.0 * k**4
    fit0 = fit_dispersion(k, conserved + err * rng.standard_normal(k.size), err)
    assert abs(fit0.offset) < 3.5 * fit0.offset_err
    gapped = conserved - 5e-3  # a mode that relaxes at k -> 0 is not a density mode
    fit1 = fit_dispersion(k, gapped + err * rng.standard_normal(k.size), err)
    assert abs(fit1.offset + 5e-3) < 3.5 * fit1.offset_err
    assert abs(fit1.offset) > 10 * fit1.offset_err


def test_banding_box_of_a_long_wave_instability() -> None:
    k = MAP_K
    s = 0.01 * k**2 - 30.0 * k**4  # D_eff = -0.01
    fit = fit_dispersion(k, s, 1e-4 * np.ones(k.size))
    box = banding_box(fit)
    assert box is not None
    assert box.k_c == pytest.approx(math.sqrt(0.01 / 30.0), rel=1e-6)
    assert box.l_min == pytest.approx(2 * math.pi / math.sqrt(0.01 / 30.0), rel=1e-6)
    assert box.l_min_err > 0
    stable = fit_dispersion(k, -0.01 * k**2 - 30.0 * k**4, 1e-4 * np.ones(k.size))
    assert banding_box(stable) is None


def test_zero_crossing_interpolates_and_states_a_bound() -> None:
    c = zero_crossing([0.4, 0.45, 0.5], [0.02, 0.01, -0.01], [0.001, 0.001, 0.001])
    assert c.x0 == pytest.approx(0.475)
    assert c.bracket == (0.45, 0.5)
    assert c.significant
    assert c.x0_err is not None
    assert 0 < c.x0_err < 0.01
    none = zero_crossing([0.4, 0.5], [0.02, 0.01], [0.001, 0.004])
    assert none.x0 is None
    assert "no sign change" in none.bound
    assert "0.5" in none.bound


def test_fit_refuses_bad_input() -> None:
    with pytest.raises(ValueError, match="rate_err"):
        fit_dispersion([0.1, 0.2], [-1.0, -2.0], [0.1, 0.0])
    with pytest.raises(ValueError, match="k ="):
        fit_dispersion([0.0, 0.2], [-1.0, -2.0], [0.1, 0.1])
    with pytest.raises(ValueError, match="points"):
        fit_dispersion([0.1], [-1.0], [0.1])
    with pytest.raises(ValueError, match="terms"):
        fit_dispersion([0.1, 0.2, 0.3], [-1.0, -2.0, -3.0], [0.1] * 3, terms=4)


# ------------------------------------------------------------------ the theory's own rates
@pytest.mark.parametrize("dissipation", ["paper", "enskog"])
def test_fit_of_the_theorys_small_k_rates_gives_its_longwave_onset(dissipation: str) -> None:
    """Derived check: D_eff fitted to the theory's own slow rates (small k) crosses zero at
    the printed/Enskog infinite-box onset 0.3225 (e = 0.905)."""
    from shearband.compare.stability_map import _s_of_k

    k = np.linspace(0.004, 0.03, 8)
    nus = [0.31, 0.32, 0.33]
    d, derr = [], []
    for nu in nus:
        s = _s_of_k(nu, 0.905, dissipation, k)
        fit = fit_dispersion(k, s, 1e-4 * np.abs(s))
        d.append(fit.d_eff)
        derr.append(fit.d_eff_err)
    c = zero_crossing(nus, d, derr)
    assert c.x0 == pytest.approx(0.3225, abs=1.5e-3)  # linear interpolation over 0.01


@pytest.mark.parametrize("dissipation", ["paper", "enskog"])
def test_theory_longwave_onset_is_the_documented_value(dissipation: str) -> None:
    from shearband.compare.stability_map import longwave_onset

    assert longwave_onset(0.905, dissipation, nu_range=(0.25, 0.40)) == pytest.approx(
        0.3225, abs=1e-4
    )


def test_map_fit_of_the_theory_resolves_its_onset_within_its_errors() -> None:
    """At the map's error target and k <= 0.11 / d the fit's bias on D_eff (from the
    truncated form) stays inside its statistical error: the onset comes out within two
    propagated errors of 0.3225."""
    from shearband.compare.stability_map import theory_map_fit

    pts = [(60, 1), (60, 2), (120, 1), (120, 2), (240, 1)]
    nus = np.linspace(0.26, 0.40, 8)
    fits = [theory_map_fit(nu, 0.905, "enskog", pts, k_max=0.11) for nu in nus]
    c = zero_crossing(nus, [f.d_eff for f in fits], [f.d_eff_err for f in fits])
    assert c.x0 is not None
    assert c.x0_err is not None
    assert abs(c.x0 - 0.3225) < 2 * c.x0_err
