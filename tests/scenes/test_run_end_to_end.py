"""`shearband run` end to end on a CI-sized seeded scene (real stages, ~1 min cold)."""

import json
from pathlib import Path

import numpy as np
import pytest

from shearband.compare import REPORT_KEYS
from shearband.scenes import load_scene
from shearband.scenes.run import run_scene

TINY_SCENE = Path(__file__).with_name("tiny.toml")


PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def first_run(tmp_path_factory):
    base = tmp_path_factory.mktemp("tiny")
    scene = load_scene(TINY_SCENE)
    out = base / "run"
    results = run_scene(scene, out, progress=False, say=lambda msg: None)
    return scene, out, results


def test_report_has_every_key_and_valid_figures(first_run):
    import matplotlib.image as mpimg

    scene, out, _results = first_run
    rep = json.loads((out / "report.json").read_text())
    assert set(REPORT_KEYS) <= set(rep)
    assert rep["scene"] == "tiny"
    assert "DEM" in rep["amplitude_history"]
    assert rep["theory_band_statement"]
    assert rep["dem_band_statement"]
    assert set(rep["stage_seconds"]) >= {"dem", "coarse", "theory", "compare"}
    for name in scene.outputs.figures:
        png = out / "figures" / f"{name}.png"
        assert png.read_bytes()[:8] == PNG_SIGNATURE
        assert mpimg.imread(png).ndim == 3
    assert (out / "report.md").read_text().startswith("# shearband report")
    for f in ("nu", "u"):
        assert np.isfinite(rep["err_table"]["theory"][f])


def test_a_finished_run_leaves_no_lock_files(first_run):
    _, out, _ = first_run
    assert not list(out.rglob("*.lock"))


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


def test_every_field_file_of_the_run_opens_with_py_pde(first_run):
    """Every field result of a scene is a py-pde storage file, indexed in fields.json."""
    import pde

    scene, out, results = first_run
    index = json.loads((out / "fields.json").read_text())
    listed = {out / e["path"] for e in index["files"]}
    wanted = {results[s].workdir for s in ("coarse", "tdgl_theory", "compare")}
    on_disk = {p for d in wanted for p in d.glob("*.h5") if p.name != "trajectory.h5"}
    assert on_disk <= listed
    kinds = {e["name"] for e in index["files"]}
    assert {"fields", "profiles", "profiles_stderr", "projections", "reconstruction"} <= kinds
    for path in listed:
        with pde.FileStorage(path, write_mode="readonly") as storage:
            assert len(storage) >= 1
            first = storage[0]
            assert isinstance(first.grid, pde.CartesianGrid)
            info = storage.info
            assert info["scene"] == "tiny"
            assert "paper units" in info["units"]
            assert len(info["tau"]) == len(storage)
            np.testing.assert_allclose(np.asarray(storage.times), info["tau"])
    profiles = out / next(e["path"] for e in index["files"] if e["name"] == "profiles")
    with pde.FileStorage(profiles, write_mode="readonly") as storage:
        fc = storage[len(storage) - 1]
    assert [f.label for f in fc] == list(scene.coarse.fields)
    assert fc.grid.axes_bounds[0] == (0.0, 1.0)  # the half zeta grid of Eqs. barnu-baruy
    fc.plot(action="close")  # py-pde draws it


def test_plan_says_which_stages_are_cached(first_run, tmp_path):
    from shearband.scenes.commands import plan_text
    from shearband.scenes.graph import build_stages, targets
    from shearband.scenes.planner import plan

    scene, out, _ = first_run
    stages = build_stages(scene, progress=False)
    order = plan(stages, targets(scene))
    done = plan_text(stages, order, out).splitlines()
    assert all(" cached " in ln for ln in done[1:-1]), done
    fresh = plan_text(stages, order, tmp_path / "new").splitlines()
    assert all(" to run " in ln for ln in fresh[1:-1]), fresh
    assert fresh[-1] == f"0 cached, {len(order)} to run"


def test_report_puts_the_measured_slow_rate_beside_the_fitted_one(first_run):
    """report.json has the theory-free slow rate of mode 1 (a rate with its error, or the
    reason in words) and report.md a line with it next to the fitted band rate, never nan."""
    import math

    scene, out, _ = first_run
    rep = json.loads((out / "report.json").read_text())
    m = rep["dem_measured_slow_rate"]
    assert m["mode"] == 1
    assert m["units"].startswith("1/tau")
    if m["resolved"]:
        assert math.isfinite(m["rate"])
        assert 0 < m["stderr"] < 0.5 * abs(m["rate"])
        # per tau = per (2d/U) / eps^2
        assert m["rate"] == pytest.approx(m["rate_t"] / scene.box().eps ** 2, rel=1e-12)
        assert m["method"]
    else:
        assert m["note"].startswith(("not resolved", "not measured"))
    md = (out / "report.md").read_text()
    line = next(s for s in md.splitlines() if s.startswith("- **DEM measured slow rate"))
    assert "nan" not in line.lower()
    assert "fitted to the band amplitude" in line
    assert "Theory with measured closures: not computed" in md  # no theory.rheology given


def test_a_rheology_file_adds_the_measured_closures_and_reruns_only_them(first_run, tmp_path):
    from tests.scenes.test_closures import enskog_rheology

    scene, out, _ = first_run
    path = enskog_rheology(tmp_path / "rheo.json")
    res = run_scene(
        scene.with_overrides({"theory.rheology": str(path)}), out, progress=False,
        say=lambda msg: None,
    )  # fmt: skip
    # the closures table, and the hydrodynamics gains its measured run: it, the comparison
    # that reads it and what shows the comparison rerun; the DEM, theory and TDGL do not
    rerun = sorted(k for k, r in res.items() if not r.cached)
    assert rerun == ["closures", "compare", "hydro", "plots", "report"]
    rep = json.loads((out / "report.json").read_text())
    assert rep["hydro"]["closures"] == ["paper", "enskog", "measured"]  # hydro.closures
    tab = rep["theory_closures"]
    assert set(tab) >= {"paper", "enskog", "measured", "measured_closures"}
    assert tab["measured"]["sigma_c"] == pytest.approx(tab["enskog"]["sigma_c"], rel=1e-6)
    assert "| quantity | paper | enskog | measured |" in (out / "report.md").read_text()
