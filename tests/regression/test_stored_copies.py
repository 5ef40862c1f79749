"""Refactorings change no result: the short DEM trajectory and the quick scene's report.json
equal the stored copies made before the re-layering (see ``reference.py`` for how and when
they may be regenerated)."""

from __future__ import annotations

import json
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


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    """The quick scene's report.json (one run for the tests of this module)."""
    return reference.quick_report(tmp_path_factory.mktemp("quick"))


def test_quick_scene_report_numbers_equal_the_stored_copy(quick):
    stored = json.loads(reference.QUICK_COPY.read_text())
    stored = {k: (float("nan") if v is None else v) for k, v in stored.items()}
    fresh = reference.flatten(quick)
    bad = reference.numbers_differ(fresh, stored)
    assert not bad, "\n".join(bad[:40])


def test_quick_scene_report_has_the_measured_slow_rate_with_its_error(quick):
    """The four replicas' seeded estimate of the n = 1 slow rate, per tau, beside the fitted
    band rate: a finite rate with a finite error, or the reason in words."""
    m = quick["dem_measured_slow_rate"]
    assert m["mode"] == 1 and m["n_replicas"] == 4
    if m["resolved"]:
        assert math.isfinite(m["rate"]) and math.isfinite(m["stderr"]) and m["stderr"] > 0
        assert m["method"].startswith("seeded estimator over 4 replicas")
    else:
        assert m["note"].startswith("not resolved")


def test_the_comparison_would_see_a_changed_number():
    a = {"x": 1.0, "y": float("nan"), "s": "text"}
    assert reference.numbers_differ(a, dict(a)) == []
    assert reference.numbers_differ(a, {**a, "x": 1.0 + 1e-6})
    assert reference.numbers_differ(a, {**a, "x": "1.0"})
    assert reference.numbers_differ(a, {**a, "s": "other"}) == []  # prose may be reworded
    assert reference.numbers_differ(a, {"x": 1.0, "s": "text"})
    assert math.isnan(reference.flatten({"v": None})["v"])
