"""Slow: the stability stress test of the explicit py-pde solvers (one (D1, D, dx) case)."""

import pytest

from shearband.bench.tdgl import stability_stress


@pytest.mark.slow
def test_largest_clean_dt_lies_between_the_linear_bounds_and_the_guard_catches_1_2x():
    for rec in stability_stress(
        d1_values=(0.2,), d_values=(0.05,), sizes=(16,), steps_at_bound=1000
    ):
        assert "failed" not in rec, rec
        # the clean dt is bracketed by the linear bound without and with the nonlinear
        # stiffness of the saturated state (|A| = 1)
        assert 0.99 * rec["bound_at_saturation"] <= rec["dt_clean"] <= 1.01 * rec["linear_bound"]
        assert rec["guard_caught_1.2x"]
        assert rec["last_stored_finite"] and rec["last_stored_gridscale_fraction"] < 1e-9
