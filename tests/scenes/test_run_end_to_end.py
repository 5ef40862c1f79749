"""`shearband run` end to end on a CI-sized seeded scene (real stages, ~1 min cold)."""

import json

import numpy as np
import pytest

from shearband.compare import REPORT_KEYS
from shearband.scenes import load_scene
from shearband.scenes.commands import run_scene

TINY = """
[scene]
name = "tiny"
description = "CI-sized seeded scene"
[dem]
n = 200
area_fraction = 0.3
seed = 2
initial = "seeded"
seed_amplitude = 0.3
until_tau = 0.5
[compare]
taus = [0.0, 0.25, 0.5]
samples = 3
sample_every = 20
history_points = 6
[coarse]
grid = 16
[tdgl]
grid = [4, 16]
dt = 0.01
until_tau = 2.0
projections = 41
allow_unbounded = true
[calibration]
modes = 2
[outputs]
dpi = 40
"""

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def first_run(tmp_path_factory):
    base = tmp_path_factory.mktemp("tiny")
    path = base / "tiny.toml"
    path.write_text(TINY)
    scene = load_scene(path)
    out = base / "run"
    results = run_scene(scene, out, progress=False, say=lambda msg: None)
    return scene, out, results


def test_report_has_every_key_and_valid_figures(first_run):
    import matplotlib.image as mpimg

    scene, out, results = first_run
    rep = json.loads((out / "report.json").read_text())
    assert set(REPORT_KEYS) <= set(rep)
    assert rep["scene"] == "tiny"
    assert "DEM" in rep["amplitude_history"]
    assert rep["theory_band_statement"] and rep["dem_band_statement"]
    assert set(rep["stage_seconds"]) >= {"dem", "coarse", "theory", "compare"}
    for name in scene.outputs.figures:
        png = out / "figures" / f"{name}.png"
        assert png.read_bytes()[:8] == PNG_SIGNATURE
        assert mpimg.imread(png).ndim == 3
    assert (out / "report.md").read_text().startswith("# shearband report")
    for f in ("nu", "u"):
        assert np.isfinite(rep["err_table"]["theory"][f])


def test_rerun_does_no_stage_work(first_run):
    scene, out, _ = first_run
    again = run_scene(scene, out, progress=False, say=lambda msg: None)
    assert all(r.cached for r in again.values())


def test_plot_option_reruns_only_plotting(first_run):
    scene, out, _ = first_run
    changed = scene.with_overrides({"outputs.dpi": 30})
    res = run_scene(changed, out, progress=False, say=lambda msg: None)
    assert [k for k, r in res.items() if not r.cached] == ["plots"]


def test_other_scene_in_same_directory_is_refused(first_run):
    scene, out, _ = first_run
    other = scene.with_overrides({"scene.name": "other"})
    with pytest.raises(ValueError, match="holds a run of scene 'tiny'"):
        run_scene(other, out, progress=False, say=lambda msg: None)
