"""Refactorings change no result: the short DEM trajectory and the quick scene's report.json
equal the stored copies made before the re-layering (see ``reference.py`` for how and when
they may be regenerated)."""

from __future__ import annotations

import json
import math

import numpy as np

from tests.regression import reference


def test_short_dem_trajectory_is_bit_identical_to_the_stored_copy(tmp_path):
    frames = reference.dem_frames(tmp_path)
    with np.load(reference.DEM_COPY) as stored:
        assert sorted(stored.files) == sorted(frames)
        for key, value in frames.items():
            np.testing.assert_array_equal(value, stored[key], err_msg=key)


def test_quick_scene_report_numbers_equal_the_stored_copy(tmp_path):
    stored = json.loads(reference.QUICK_COPY.read_text())
    stored = {k: (float("nan") if v is None else v) for k, v in stored.items()}
    fresh = reference.flatten(reference.quick_report(tmp_path))
    bad = reference.numbers_differ(fresh, stored)
    assert not bad, "\n".join(bad[:40])


def test_the_comparison_would_see_a_changed_number():
    a = {"x": 1.0, "y": float("nan"), "s": "text"}
    assert reference.numbers_differ(a, dict(a)) == []
    assert reference.numbers_differ(a, {**a, "x": 1.0 + 1e-6})
    assert reference.numbers_differ(a, {**a, "x": "1.0"})
    assert reference.numbers_differ(a, {**a, "s": "other"}) == []  # prose may be reworded
    assert reference.numbers_differ(a, {"x": 1.0, "s": "text"})
    assert math.isnan(reference.flatten({"v": None})["v"])
