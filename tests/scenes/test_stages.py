"""The real stage graph: planning by outputs, snapshot schedule, hashes of the config."""

import numpy as np

from shearband.scenes import load_scene, plan, stage_hashes
from shearband.scenes.graph import build_stages, group_taus, targets


def test_spectrum_only_scene_plans_theory_and_plots():
    s = load_scene("quick", {"outputs.figures": ["spectrum"], "outputs.report": False})
    assert plan(build_stages(s), targets(s)) == ["theory", "plots"]


def test_field_figure_needs_the_dem_fields_and_the_primary_tdgl_but_no_comparison():
    """fig2_fields has a TDGL row under each DEM field: the primary source's TDGL, nothing of
    the comparison or the calibration."""
    s = load_scene("quick", {"outputs.figures": ["fig2_fields"], "outputs.report": False})
    order = plan(build_stages(s), targets(s))
    assert set(order) == {"dem", "coarse", "theory", "history", "tdgl_theory", "plots"}
    assert order[-1] == "plots"


def test_full_scene_plans_every_source():
    s = load_scene("quick")
    order = plan(build_stages(s), targets(s))
    for name in (
        "dem",
        "history",
        "coarse",
        "theory",
        "calibrate",
        "tdgl_theory",
        "tdgl_calibrated",
        "reconstruction_theory",
        "compare",
        "plots",
        "report",
    ):
        assert name in order
    assert order.index("calibrate") < order.index("tdgl_calibrated")


def test_snapshot_groups_contain_the_compare_times_and_do_not_overlap():
    s = load_scene("quick")
    g = np.array(group_taus(s))
    for t in s.compare.taus:
        assert np.min(np.abs(g - t)) < 1e-12
    span = s.compare.samples * s.compare.sample_every * s.time_step() * s.box().eps ** 2
    assert np.all(np.diff(g) > span)


def test_plot_option_changes_only_the_plots_hash():
    a = stage_hashes(build_stages(load_scene("quick")))
    b = stage_hashes(build_stages(load_scene("quick", {"outputs.dpi": 50})))
    assert {k for k in a if a[k] != b[k]} == {"plots"}


def test_dem_option_changes_every_dependent_hash():
    a = stage_hashes(build_stages(load_scene("quick")))
    b = stage_hashes(build_stages(load_scene("quick", {"dem.seed": 7})))
    changed = {k for k in a if a[k] != b[k]}
    assert "dem" in changed
    assert "theory" not in changed
    assert "report" in changed


def test_stage_hashes_follow_the_code_each_stage_runs():
    """The DEM's hash covers its kernels but not the comparison (an edit of the scaling fit
    must not rerun a 30-minute DEM); the comparison's covers the scaling fit."""
    from shearband.scenes.fingerprint import code_modules

    st = build_stages(load_scene("quick"))
    dem = set(code_modules(st["dem"].func))
    assert {
        "shearband.dem.kernels",
        "shearband.dem.simulation",
        "shearband.scenes.stages.dem",
    } <= dem
    assert not any(m.startswith(("shearband.compare", "shearband.tdgl")) for m in dem)
    cmp = set(code_modules(st["compare"].func))
    assert {"shearband.compare.scaling", "shearband.compare.comparison"} <= cmp
    assert not any(m.startswith("shearband.dem") for m in cmp)
    tdgl = set(code_modules(st["tdgl_theory"].func))
    assert {"shearband.tdgl.spectral", "shearband.tdgl.pdes"} <= tdgl
