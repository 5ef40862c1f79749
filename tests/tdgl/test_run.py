"""run_tdgl: the one TDGL run set-up of the command and the scene stage."""

from __future__ import annotations

import h5py
import numpy as np
import pde
import pytest

from shearband.tdgl import (
    AmplitudeStatisticsTracker,
    GuardTracker,
    HybridTDGL5,
    TDGLCoefficients,
    default_grid,
    initial_state,
    run_tdgl,
)


@pytest.fixture
def coeffs():
    return TDGLCoefficients(
        sigma_c=12.0, D=1.0, beta_bar=-12.0, gamma_bar=-5.0, eps=0.01, kelvin="none"
    )


def test_white_start_state_is_the_scene_stages_noise():
    grid = default_grid((6, 10))
    rng = np.random.default_rng(7)
    expect = 0.02 * (rng.standard_normal((6, 10)) + 1j * rng.standard_normal((6, 10)))
    np.testing.assert_array_equal(initial_state(grid, "white", 0.02, 7).data, expect)
    smooth = initial_state(grid, "noise", 0.01, 0).data
    assert np.sqrt(np.mean(np.abs(smooth) ** 2)) == pytest.approx(0.01)
    assert np.all(initial_state(grid, "uniform", 0.3).data == 0.3)
    with pytest.raises(ValueError, match="kind"):
        initial_state(grid, "dem")
    with pytest.raises(ValueError, match="seed"):
        initial_state(grid, "noise", 0.01, -1)


def test_run_equals_the_hand_built_run_of_the_scene_stage(coeffs):
    # the set-up of scenes/stages.py::_tdgl before it calls run_tdgl: same numbers
    grid = default_grid((8, 16))
    state = initial_state(grid, "white", 0.01, 3)
    tau0, until, dt = 0.0, 0.6, 0.005
    proj = list(np.linspace(tau0, until, 4))
    snaps = [0.2, 0.4]
    res = run_tdgl(
        coeffs,
        state,
        t_range=(tau0, until),
        dt=dt,
        order=5,
        statistics_interval=(until - tau0) / 50,
        projection_times=proj,
        storage_interrupts=snaps,
        guard_interval=10 * dt,
        guard_bound=1e3,
    )
    eq = HybridTDGL5(coeffs)
    stats = AmplitudeStatisticsTracker(interrupts=(until - tau0) / 50, projection_times=proj)
    guard = GuardTracker(interrupts=dt * 10, bound=1e3)
    storage = pde.MemoryStorage()
    eq.solve(
        state,
        t_range=(tau0, until),
        dt=dt,
        solver="etdrk4",
        tracker=[guard, stats, guard.storage_tracker(storage, snaps)],
    )
    assert res.ok
    assert res.stopped is None
    assert res.path is None
    for key in ("tau", "abarbar"):
        np.testing.assert_array_equal(res.projections[key], stats.projections[key])
    np.testing.assert_array_equal(np.asarray(res.storage.data), np.asarray(storage.data))
    np.testing.assert_allclose(res.storage.times, snaps)
    np.testing.assert_array_equal(res.table["max_abs"], stats.table["max_abs"])
    assert res.info["solver"]["backend"]["name"] == "numba"


def test_run_writes_a_file_storage_with_the_statistics(coeffs, tmp_path):
    out = tmp_path / "a.h5"
    state = initial_state(default_grid(16), "noise", 0.01, 0)
    res = run_tdgl(coeffs, state, t_range=0.5, dt=0.005, info={"note": "x"}, out=out)
    assert res.path == out
    assert res.partial_path is None
    st = pde.FileStorage(out, write_mode="readonly")
    assert len(st) == 101
    assert st.info["note"] == "x"
    with h5py.File(out) as fh:
        assert fh["tdgl_statistics/tau"].shape == (101,)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.h5"]


def test_an_interrupted_run_raises_and_writes_no_file(coeffs, tmp_path, monkeypatch):
    """py-pde's Controller turns a KeyboardInterrupt in its time loop into a normal return
    (the state reached, as if the run had finished); the run must raise it instead."""
    real = AmplitudeStatisticsTracker.handle

    def handle(self, field, t):  # Ctrl-C arrives while the run is at tau = 0.2
        if t >= 0.2:
            raise KeyboardInterrupt
        return real(self, field, t)

    monkeypatch.setattr(AmplitudeStatisticsTracker, "handle", handle)
    state = initial_state(default_grid(16), "noise", 0.01, 0)
    with pytest.raises(KeyboardInterrupt, match=r"tau = 0\.2\d* of 0\.5"):
        run_tdgl(coeffs, state, t_range=0.5, dt=0.005, out=tmp_path / "a.h5")
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(KeyboardInterrupt):
        run_tdgl(coeffs, state, t_range=0.5, dt=0.005)


def test_run_refuses_bad_input_before_anything_is_written(coeffs, tmp_path):
    grid = default_grid(8)
    ok = initial_state(grid, "noise", 0.01, 0)
    out = tmp_path / "a.h5"
    bad_start = ok.copy()
    bad_start.data[3] = np.nan
    cases = [
        (dict(state=bad_start), "NaN or infinite"),
        (dict(state=initial_state(grid, "uniform", 2e3)), "above the guard bound 1000"),
        (dict(t_range=np.inf), "t_range = inf"),
        (dict(t_range=(1.0, 0.5)), "start < end"),
        (dict(dt=np.nan), "dt = nan"),
        (dict(solver="nope"), "solver 'nope' is not a py-pde solver"),
        (dict(order=4), "order = 4"),
        (dict(projection_times=[np.nan]), "projection_times"),
    ]
    for change, match in cases:
        kw = dict(state=ok, t_range=0.1, dt=0.01, out=out) | change
        state = kw.pop("state")
        with pytest.raises(ValueError, match=match):
            run_tdgl(coeffs, state, **kw)
    assert not list(tmp_path.iterdir())
