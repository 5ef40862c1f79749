"""The one rate result: units stated and converted, bad units and estimators refused."""

import math

import pytest

from shearband.rates import ESTIMATORS, PER_T, PER_TAU, Rate


def test_a_rate_per_t_is_the_rate_per_tau_times_eps_squared():
    r = Rate(-2e-4, 1e-5, PER_T, "seeded", (20.0, 400.0), 100, 8)
    eps = 2.0 / 60.0
    t = r.in_unit(PER_TAU, eps)
    assert t.unit == PER_TAU
    assert t.value == pytest.approx(-2e-4 / eps**2)
    assert t.err == pytest.approx(1e-5 / eps**2)
    assert t.window == pytest.approx((20.0 * eps**2, 400.0 * eps**2))
    assert (t.n_points, t.n_replicas, t.estimator) == (100, 8, "seeded")
    back = t.in_unit(PER_T, eps)
    assert back.value == pytest.approx(r.value)
    assert back.window == pytest.approx(r.window)
    assert r.in_unit(PER_T, eps) is r


def test_the_relative_error_of_a_missing_rate_is_infinite():
    assert Rate(-2.0, 0.5, PER_TAU, "fit covariance").relative_error == 0.25
    none = Rate(math.nan, math.nan, PER_TAU, "none")
    assert not none.measured
    assert none.relative_error == math.inf


def test_a_rate_refuses_an_unknown_unit_estimator_or_eps():
    with pytest.raises(ValueError, match="unit"):
        Rate(1.0, 0.1, "1/s", "seeded")
    with pytest.raises(ValueError, match="estimator"):
        Rate(1.0, 0.1, PER_T, "guess")
    with pytest.raises(ValueError, match="eps"):
        Rate(1.0, 0.1, PER_T, "seeded").in_unit(PER_TAU, 0.0)
    assert "seeded" in ESTIMATORS
    assert "fluctuation" in ESTIMATORS
