"""The coefficient record's eigenvector carries eps^(1/2) (A = eps^(1/2) Abar)."""

import math

import pytest

from shearband.theory.amplitude import compute_coefficients, record_eigenvector


def test_record_eigenvector_is_the_unit_one_times_the_root_of_eps():
    unit = {"nu": 1.0, "u": 0.3j, "w": -0.1j, "theta": -0.2}
    rec = record_eigenvector(unit, 0.04)
    assert rec == {k: 0.2 * v for k, v in unit.items()}
    assert rec["nu"] == math.sqrt(0.04)


def test_the_theory_record_eigenvector_is_the_scaled_unit_eigenvector():
    c = compute_coefficients(0.3, 0.905, 2 / 60.0)
    assert c.eigenvector_unit["nu"] == pytest.approx(1.0)
    assert c.eigenvector == record_eigenvector(c.eigenvector_unit, 2 / 60.0)
