"""When a measured rate counts as resolved."""

import math

from shearband.modes.seeded import RESOLVED_FRACTION, rate_resolved


def test_a_rate_is_resolved_when_its_error_is_below_the_fraction_of_its_size():
    assert rate_resolved(-0.4, 0.99 * RESOLVED_FRACTION * 0.4)
    assert not rate_resolved(-0.4, RESOLVED_FRACTION * 0.4)  # the bound itself is not
    assert rate_resolved(0.4, 0.1)  # the sign does not matter


def test_a_rate_or_error_that_is_not_finite_is_not_resolved():
    assert not rate_resolved(math.nan, 0.1)
    assert not rate_resolved(-0.4, math.nan)
    assert not rate_resolved(-math.inf, 0.1)
    assert not rate_resolved(0.0, 0.0)
