"""Amplitude statistics and the stability guard."""

import h5py
import numpy as np
import pde
import pytest

from shearband.tdgl import (
    AmplitudeStatisticsTracker,
    GuardTracker,
    HybridTDGL3,
    TDGLCoefficients,
    TDGLInstabilityError,
    default_grid,
    explicit_stability_limit,
)


def _plane_wave(grid, kx=1, kz=2, amp=0.5):
    x, z = grid.cell_coords[..., 0], grid.cell_coords[..., 1]
    return pde.ScalarField(grid, amp * np.exp(1j * np.pi * (kx * x + kz * z)), dtype=complex)


def test_statistics_of_a_plane_wave_are_exact(tmp_path):
    c = TDGLCoefficients(
        sigma_c=0.0, D=0.0, beta_bar=0.0, eps=2.0 / 189.0, kelvin="none"
    )  # A stays put
    grid = default_grid((8, 16))
    state = _plane_wave(grid)
    stats = AmplitudeStatisticsTracker(0.5, projection_times=[0.3])
    HybridTDGL3(c).solve(state, t_range=1.0, dt=0.1, solver="etdrk4", tracker=[stats])
    tab = stats.table
    np.testing.assert_allclose(tab["tau"], [0.0, 0.3, 0.5, 1.0], atol=1e-9)
    np.testing.assert_allclose(tab["mean_abs"], 0.5)
    np.testing.assert_allclose(tab["max_abs"], 0.5)
    np.testing.assert_allclose(tab["mean_abs2"], 0.25)
    np.testing.assert_allclose(tab["l2_norm"], np.sqrt(0.25 * 4.0))  # box area 4
    np.testing.assert_allclose(tab["k_xi"], np.pi)
    np.testing.assert_allclose(tab["k_zeta"], 2 * np.pi)
    proj = stats.projections
    assert proj["abarbar"].shape == (1, 16)
    np.testing.assert_allclose(proj["abarbar"], 0.0, atol=1e-15)  # xi-mean of e^{i pi xi} = 0
    stats.to_hdf5(tmp_path / "s.h5")
    with h5py.File(tmp_path / "s.h5") as fh:
        np.testing.assert_allclose(fh["tdgl_statistics/max_abs"][:], 0.5)
        assert fh["tdgl_statistics/projections/abarbar"].shape == (1, 16)
    info = stats.to_info()
    assert info["projections"]["abarbar"][0][0] == pytest.approx([0.0, 0.0], abs=1e-15)


def test_projection_is_the_xi_average():
    c = TDGLCoefficients(sigma_c=0.0, D=0.0, beta_bar=0.0, eps=2.0 / 189.0, kelvin="none")
    grid = default_grid((8, 8))
    x, z = grid.cell_coords[..., 0], grid.cell_coords[..., 1]
    a = np.exp(1j * np.pi * z) * (0.7 + 0.2 * np.cos(np.pi * x))
    stats = AmplitudeStatisticsTracker(1.0, projection_times=[0.0])
    HybridTDGL3(c).solve(
        pde.ScalarField(grid, a, dtype=complex),
        t_range=0.1,
        dt=0.1,
        solver="etdrk4",
        tracker=[stats],
    )
    np.testing.assert_allclose(stats.projections["abarbar"][0], 0.7 * np.exp(1j * np.pi * z[0]))


def test_guard_stops_on_nan_and_on_the_amplitude_bound():
    c = TDGLCoefficients(
        sigma_c=50.0, D=0.0, beta_bar=0.0, eps=2.0 / 189.0, kelvin="none"
    )  # exponential growth, e^50
    grid = default_grid((4, 4))
    state = pde.ScalarField(grid, 1.0, dtype=complex)
    guard = GuardTracker(0.1, bound=100.0)
    with pytest.raises(TDGLInstabilityError, match=r"tau = 0\.1.*exceeds the bound 100"):
        HybridTDGL3(c).solve(state, t_range=1.0, dt=0.01, solver="etdrk4", tracker=[guard])
    # exp(5000 tau) overflows between tau = 0.1 (1e217) and 0.15 (inf): a storage and
    # statistics interrupt, not a guard check, where the guard screens the state first
    fast = TDGLCoefficients(sigma_c=5000.0, D=0.0, beta_bar=0.0, eps=2.0 / 189.0, kelvin="none")
    storage = pde.MemoryStorage()
    stats = AmplitudeStatisticsTracker(0.05)
    guard = GuardTracker(0.1, bound=1e300)
    with np.errstate(all="ignore"), pytest.raises(TDGLInstabilityError, match=r"tau = 0.15: non-f"):
        HybridTDGL3(fast).solve(
            state,
            t_range=1.0,
            dt=0.01,
            solver="etdrk4",
            tracker=[stats, guard, storage.tracker(0.05)],
        )
    # nothing after the last clean state was recorded, whatever the order of the trackers
    assert np.all(np.isfinite(stats.table["max_abs"]))
    assert stats.table["tau"][-1] < 0.11
    assert len(storage)
    assert np.all(np.isfinite(storage.data))
    assert storage.times[-1] < 0.11


def test_a_nan_start_is_refused_before_anything_runs():
    c = TDGLCoefficients(sigma_c=1.0, D=0.1, beta_bar=-1.0, eps=2.0 / 189.0, kelvin="none")
    state = pde.ScalarField(default_grid((4, 4)), 1.0, dtype=complex)
    state.data[0, 0] = np.nan
    for tracker in (None, [GuardTracker(0.1)]):
        with pytest.raises(ValueError, match="NaN or infinite values in 1 of 16 cells"):
            HybridTDGL3(c).solve(state, t_range=1.0, dt=0.01, solver="etdrk4", tracker=tracker)


def test_guard_catches_euler_above_its_bound_before_the_stored_output_is_garbage():
    c = TDGLCoefficients(sigma_c=1.0, D=0.2, beta_bar=-1.0, D1=0.2, eps=2.0 / 189.0, kelvin="none")
    eq = HybridTDGL3(c)
    grid = default_grid((16, 16))
    rng = np.random.default_rng(1)
    state = _plane_wave(grid, 0, 1, 0.3)
    state.data += 1e-8 * (rng.normal(size=grid.shape) + 1j * rng.normal(size=grid.shape))
    bound = explicit_stability_limit(eq, grid, "euler")
    t_end = 300 * bound
    kw = dict(t_range=t_end, solver="euler", backend="numpy", adaptive=False)
    # below the bound: clean
    guard = GuardTracker(0.9 * bound, eq=eq, solver="euler")
    eq.solve(state, dt=0.9 * bound, tracker=[guard], **kw)
    assert guard.failure is None
    # 1.2x the bound: stopped, with a stable dt in the message and clean stored states
    dt = 1.2 * bound
    storage = pde.MemoryStorage()
    guard = GuardTracker(dt, eq=eq, solver="euler", dt=dt)
    with pytest.raises(TDGLInstabilityError, match=r"grid-scale growth.*stable dt estimate") as e:
        eq.solve(state, dt=dt, tracker=[guard, guard.storage_tracker(storage, 10 * dt)], **kw)
    assert f"{bound:.3g}" in str(e.value)
    assert guard.failure["tau"] < t_end
    last = storage[-1]
    ref = eq.solve(
        state,
        t_range=storage.times[-1],
        dt=0.01,
        solver="etdrk4",
        tracker=None,
        symbols="finite-difference",
    )
    assert np.max(np.abs(last.data - ref.data)) < 1e-4  # the stored output is not garbage


@pytest.mark.parametrize(
    ("shape", "until", "dts"), [((16, 16), 1.0, (0.01, 0.001)), ((64, 64), 5.0, (0.01,))]
)
def test_guard_verdict_on_a_resolved_run_does_not_depend_on_dt(shape, until, dts):
    # issue 11 section 5: no xi diffusion, so the cubic term itself feeds the xi grid scale;
    # the old guard stopped 16x16 at tau = 0.05 and 64x64 at tau = 3.5 for every dt
    from shearband.bench.tdgl import resolved_run_verdicts

    for rec in resolved_run_verdicts(cases=[(shape, until)], dts=dts):
        assert rec["stopped"] is None, rec
        assert rec["final_tau"] == pytest.approx(until)
        assert rec["max_guard_ratio"] < 1.0  # the bound of the equation holds in every check
        assert rec["state_difference"] < 1e-12


def test_guard_stops_runge_kutta_above_its_bound_by_its_own_criterion():
    # the ratio to what the equation allows: ~3.8 per check at 1.2x the euler bound, and
    # below 1.2 at 0.9x (above the floor), so the verdict tells the two apart
    c = TDGLCoefficients(sigma_c=1.0, D=0.2, beta_bar=-1.0, D1=0.2, eps=2.0 / 189.0, kelvin="none")
    eq = HybridTDGL3(c)
    grid = default_grid((16, 16))
    rng = np.random.default_rng(1)
    state = _plane_wave(grid, 0, 1, 0.3)
    state.data += 1e-6 * (rng.normal(size=grid.shape) + 1j * rng.normal(size=grid.shape))
    bound = explicit_stability_limit(eq, grid, "runge-kutta")
    kw = dict(t_range=200 * bound, solver="runge-kutta", backend="numpy", adaptive=False)
    guard = GuardTracker(0.9 * bound)
    eq.solve(state, dt=0.9 * bound, tracker=[guard], **kw)
    above = [h[2] for h in guard.history if h[1] > guard.floor]
    assert guard.failure is None
    assert not above or max(above) < 1.2
    guard = GuardTracker(1.2 * bound)
    with pytest.raises(TDGLInstabilityError, match="grew faster than the equation allows"):
        eq.solve(state, dt=1.2 * bound, tracker=[guard], **kw)
    assert min(h[2] for h in guard.history[-5:]) > 1.2


def test_guard_rejects_bad_parameters():
    with pytest.raises(ValueError, match="shell"):
        GuardTracker(shell=1.5)
    with pytest.raises(ValueError, match="growth"):
        GuardTracker(growth=1.0)


def test_guard_passes_a_resolved_lees_edwards_run_and_stops_an_unstable_dt():
    # the quadratic Lees-Edwards operator in its real-space form (D1 = D tau^2/eps^2 grows):
    # runge-kutta below its stability limit at the end of [2, 2.5] is resolved (judged checks
    # within the bound), 1.2x above the limit at its start it is unstable from the first step
    c = TDGLCoefficients(sigma_c=1.0, D=0.2, beta_bar=-1.0, eps=1.0, kelvin="quadratic")
    eq = HybridTDGL3(c)
    grid = default_grid((16, 16))
    rng = np.random.default_rng(2)
    state = _plane_wave(grid, 0, 1, 0.3)
    state.data += 1e-6 * (rng.normal(size=grid.shape) + 1j * rng.normal(size=grid.shape))
    span = (2.0, 2.5)
    kw = dict(t_range=span, solver="runge-kutta", backend="numpy", adaptive=False)
    low = 0.9 * explicit_stability_limit(eq, grid, "runge-kutta", span[1])
    guard = GuardTracker(low)
    eq.solve(state, dt=low, tracker=[guard], **kw)
    judged = [h[2] for h in guard.history if not np.isnan(h[2])]
    assert guard.failure is None and judged and max(judged) < 1.2, max(judged)  # noqa: PT018
    # the same run by etdrk4 (exact integrating factor) is judged clean as well
    guard = GuardTracker(0.01)
    eq.solve(state, dt=0.01, t_range=span, solver="etdrk4", tracker=[guard])
    judged = [h[2] for h in guard.history if not np.isnan(h[2])]
    assert guard.failure is None and (not judged or max(judged) < 1.2), max(judged)  # noqa: PT018
    high = 1.2 * explicit_stability_limit(eq, grid, "runge-kutta", span[0])
    guard = GuardTracker(high)
    with pytest.raises(TDGLInstabilityError, match="grew faster than the equation allows"):
        eq.solve(state, dt=high, tracker=[guard], **kw)
    assert guard.failure["tau"] < span[1]
