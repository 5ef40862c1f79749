"""Eq. (err): both readings equal hand computations."""

import math

import numpy as np
import pytest

from shearband.compare import relative_error


def test_ratio_of_means_equals_hand_computation():
    dem = [np.array([1.0, 2.0]), np.array([3.0])]
    tdgl = [np.array([2.0, 2.0]), np.array([4.0])]
    # mean squared diff = (1 + 0 + 1)/3, mean squared model = (4 + 4 + 16)/3
    assert relative_error(dem, tdgl) == pytest.approx(math.sqrt(2.0 / 24.0), rel=1e-15)


def test_mean_of_ratios_equals_hand_computation():
    dem = np.array([[1.0, 2.0], [3.0, 5.0]])
    tdgl = np.array([[2.0, 2.0], [4.0, 4.0]])
    hand = math.sqrt((1 / 4 + 0 + 1 / 16 + 1 / 16) / 4)
    assert relative_error(dem, tdgl, "mean_of_ratios") == pytest.approx(hand, rel=1e-15)


def test_mean_of_ratios_diverges_at_a_zero_of_the_model():
    z = np.linspace(-1, 1, 5)
    assert math.isinf(relative_error(z + 0.1, z, "mean_of_ratios"))
    assert math.isfinite(relative_error(z + 0.1, z))


def test_identical_profiles_give_zero():
    x = np.linspace(0.1, 1, 7)
    assert relative_error(x, x) == 0.0


def test_bad_input_is_refused():
    with pytest.raises(ValueError, match="mean"):
        relative_error(np.ones(2), np.ones(2), "median")
    with pytest.raises(ValueError, match="points"):
        relative_error(np.ones(2), np.ones(3))
