"""Slow: the stability stress test of the explicit py-pde solvers (one (D1, D, dx) case) and
the guard's verdict on two resolved runs at two time steps."""

import pytest

from shearband.bench.tdgl import resolved_run_verdicts, stability_stress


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
        assert rec["last_stored_finite"]
        assert rec["last_stored_gridscale_fraction"] < 1e-9


@pytest.mark.slow
def test_resolved_runs_pass_the_guard_at_every_dt():
    # issue 11 section 5: 64x64 until 5 stopped at tau = 3.5 and 16x16 until 1 at 0.05 as
    # "spurious grid-scale growth", although dt = 0.001 gives the same states
    recs = resolved_run_verdicts()
    assert len(recs) == 8  # 2 cases x 2 dt x 2 operators (lab form, Lees-Edwards quadratic)
    for rec in recs:
        assert rec["stopped"] is None, rec
        assert rec["final_tau"] == pytest.approx(rec["until"])
        assert rec["max_guard_ratio"] < 1.2
        assert rec["state_difference"] < 1e-8  # the two dt give the same states
