"""Refactorings change no result: the short DEM trajectory and the quick scene's report.json
equal the stored copies made before the re-layering (see ``reference.py`` for how and when
they may be regenerated)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tests.regression import reference


def test_short_dem_trajectory_is_bit_identical_to_the_stored_copy(tmp_path):
    frames = reference.dem_frames(tmp_path)
    with np.load(reference.DEM_COPY) as stored:
        assert sorted(stored.files) == sorted(frames)
        for key, value in frames.items():
            np.testing.assert_array_equal(value, stored[key], err_msg=key)


#: numba threads of the quick-scene run: the coarse graining's per-thread partial sums are
#: grouped by numba's thread count, so the run pins it (to 2, CI's cores, where numba allows
#: it) instead of taking whatever an earlier test in the same worker left (the DEM replicas
#: run serial kernels in spawned workers; OpenBLAS's thread count moves no leaf).
QUICK_THREADS = 2


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    """The quick scene's report.json (one run for the tests of this module)."""
    import numba

    before = numba.get_num_threads()
    numba.set_num_threads(min(QUICK_THREADS, numba.config.NUMBA_NUM_THREADS))
    try:
        return reference.quick_report(tmp_path_factory.mktemp("quick"))
    finally:
        numba.set_num_threads(before)


def test_quick_scene_report_equals_the_stored_copy(quick):
    """Every number within the tolerance measured between environments
    (``reference.TOLERANCES`` states the measurement), every non-prose string equal."""
    stored = reference.load_copy(reference.QUICK_COPY)
    fresh = reference.flatten(quick)
    bad = reference.leaves_differ(fresh, stored)
    assert not bad, "\n".join(bad[:40])


def test_quick_scene_resolves_the_measured_slow_rate_beside_the_band_rate(quick):
    """The quick scene's four seeded replicas resolve the n = 1 slow rate (per tau): a
    negative rate with a finite error below the resolution threshold, measured inside the
    run, and within two combined errors of the rate fitted to the band amplitude (the same
    replicas, another estimator)."""
    from shearband.modes.seeded import RESOLVED_FRACTION

    m = quick["dem_measured_slow_rate"]
    assert m["mode"] == 1
    assert m["n_replicas"] == 4
    assert m["resolved"] is True
    assert m["note"] is None
    assert m["method"] == "seeded estimator over 4 replicas (jackknife error)"
    assert math.isfinite(m["rate"])
    assert m["rate"] < 0
    assert 0 < m["stderr"] < RESOLVED_FRACTION * abs(m["rate"])
    assert 0 <= m["window_tau"][0] < m["window_tau"][1] <= 6.0  # dem.until_tau of the scene
    band = quick["amplitude_history"]["DEM"]
    assert abs(m["rate"] - band["rate"]) < 2 * math.hypot(m["stderr"], band["rate_stderr"])


def test_the_comparison_would_see_a_changed_number_or_name():
    a = {"x": 1.0, "y": float("nan"), "regime": "supercritical", "notes/0": "text", "ok": True}
    assert reference.leaves_differ(a, dict(a)) == []
    assert reference.leaves_differ(a, {**a, "x": 1.0 + 1e-7}) == []  # within 1e-6
    assert reference.leaves_differ(a, {**a, "x": 1.0 + 1e-5})
    assert reference.leaves_differ(a, {**a, "x": "1.0"})
    assert reference.leaves_differ(a, {**a, "ok": False})
    assert reference.leaves_differ(a, {**a, "ok": 1})  # a flag is not a number
    assert reference.leaves_differ(a, {**a, "regime": "subcritical"})  # a name is compared
    assert reference.leaves_differ(a, {**a, "notes/0": "other"}) == []  # prose may be reworded
    assert reference.leaves_differ(a, {k: v for k, v in a.items() if k != "y"})
    assert math.isnan(reference.flatten({"v": None})["v"])


def test_the_stderr_leaves_alone_get_the_wider_tolerance():
    assert reference.tolerance("scaling_factors/theory/stderr/zeta_star/theta/3") == (4e-5, 1e-15)
    assert reference.tolerance("dem_measured_slow_rate/stderr") == (4e-5, 1e-15)
    assert reference.tolerance("calibration/screening_intervals/beta_bar/1") == (4e-5, 1e-15)
    assert reference.tolerance("amplitude_history/DEM/rate") == (1e-6, 1e-15)
    assert reference.tolerance("coefficients/theory/D1_table/5") == (1e-6, 1e-15)


def test_every_string_leaf_of_the_stored_copy_is_compared_or_named_prose():
    """The prose list names only sentences: the copy's labels (regime, fitted parameter
    names, operator, sources, methods, units) are compared."""
    stored = reference.load_copy(reference.QUICK_COPY)
    strings = {k for k, v in stored.items() if isinstance(v, str)}
    compared = {k for k in strings if not reference.is_prose(k)}
    for key in (
        "regime",
        "coefficients/theory/regime",
        "coefficients/calibrated/kelvin",
        "calibration/fitted/0",
        "calibration/undetermined/0",
        "coefficient_sources/1",
        "dem_measured_slow_rate/method",
        "amplitude_history/DEM/rate_method",
    ):
        assert key in compared, key
    assert all(len(stored[k].split()) >= 4 for k in strings - compared)  # sentences
    assert len(compared) >= 25
