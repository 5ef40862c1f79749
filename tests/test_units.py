"""Unit conversions: the paper's contact law gives the same physics in either unit system."""

import math

import pytest

from shearband import units


def test_restitution_is_invariant_under_unit_conversion():
    # e = exp(-pi / sqrt(2 m k / eta^2 - 1)) with k = 500 m U^2/d^2, eta = 1 m U/d
    e_u = math.exp(-math.pi / math.sqrt(2 * 500 / 1.0**2 - 1))
    k = units.spring_from_u_units(500.0)
    eta = units.damping_from_u_units(1.0)
    assert k == 2000.0
    assert eta == 2.0
    assert units.restitution_coefficient(k, eta) == pytest.approx(e_u, rel=1e-14)
    assert e_u == pytest.approx(0.905, abs=1e-3)


def test_contact_time_converts_between_time_units():
    # t_c in d/U from the U-unit constants equals twice t_c in 2d/U from paper-unit ones
    tc_u = units.contact_time(500.0, 1.0)  # in d/U
    tc_paper = units.contact_time(units.spring_from_u_units(500.0), units.damping_from_u_units(1.0))
    assert units.time_to_d_over_u(tc_paper) == pytest.approx(tc_u, rel=1e-14)
    assert units.time_from_d_over_u(tc_u) == pytest.approx(tc_paper, rel=1e-14)


def test_slow_time_round_trip():
    eps = units.shear_rate(189.0)
    assert eps == pytest.approx(2 / 189)
    assert units.tau_from_t(units.t_from_tau(20.0, eps), eps) == pytest.approx(20.0)
    # the paper's tau = 20 at L = 189 is ~1.8e5 time units 2d/U
    assert units.t_from_tau(20.0, eps) == pytest.approx(20 * (189 / 2) ** 2)


def test_spring_and_damping_inverse_conversions():
    assert units.spring_to_u_units(units.spring_from_u_units(123.0)) == 123.0
    assert units.damping_to_u_units(units.damping_from_u_units(0.7)) == 0.7


def test_slow_time_conversions_take_arrays_too():
    import numpy as np

    from shearband.units import t_from_tau, tau_from_t

    t = np.array([0.0, 100.0, 2500.0])
    np.testing.assert_allclose(tau_from_t(t, 0.02), [0.0, 0.04, 1.0], rtol=1e-15)
    np.testing.assert_allclose(t_from_tau(tau_from_t(t, 0.02), 0.02), t, rtol=1e-15)
