"""The hydro stage on the CI-sized scene: its storage files, mass, record and planning."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from shearband.io import dumps, read_field_metadata
from shearband.scenes import load_scene
from shearband.scenes.graph import build_stages
from shearband.scenes.results import StageContext
from shearband.scenes.stages.hydro import HydroConfig, hydro_stage
from shearband.scenes.stages.outputs import HydroOutput

TINY = Path(__file__).with_name("tiny.toml")


@pytest.fixture(scope="module")
def tiny():
    return load_scene(TINY, {"hydro.grid": 16, "hydro.points": 11})


@pytest.fixture(scope="module")
def run(tiny, tmp_path_factory):
    cfg = HydroConfig.from_scene(tiny)
    wd = tmp_path_factory.mktemp("hydro")
    return cfg, hydro_stage(cfg, {}, wd, ctx=StageContext(progress=False, scene="tiny")), wd


def test_hydro_config_starts_from_the_scenes_seeded_band(tiny):
    cfg = HydroConfig.from_scene(tiny)
    box = tiny.box()
    assert cfg.closures == ("paper", "enskog")  # no theory.rheology: no measured closures
    assert cfg.left_out == (("measured", "the scene names no theory.rheology file"),)
    assert (cfg.nu0, cfg.eps, cfg.amplitude, cfg.mode) == (box.area_fraction, box.eps, 0.3, 1)
    assert cfg.times[0] == 0.0
    assert cfg.times[-1] == tiny.until_tau()
    assert {0.25, 0.5} <= set(cfg.times)  # the compare times are stored exactly
    assert len(cfg.times) == len(set(cfg.times)) == 11
    assert cfg.theta_start == pytest.approx(2 * 0.05**2)  # the DEM's velocity noise


def test_hydro_stage_stores_profiles_that_conserve_mass_at_every_time(tiny, run):
    """The x-averaged nu integrates to nu_0 L at every stored time (L in d)."""
    cfg, out, wd = run
    assert set(out.files) == {"paper", "enskog"}
    box = tiny.box()
    for closure, path in out.files.items():
        assert path == wd / f"profiles_{closure}.h5"
        meta = read_field_metadata(path)
        assert meta.quantities == ("nu", "u", "w", "theta")
        assert meta.time == "tau"
        s = out.profiles(closure)
        np.testing.assert_allclose(s.times, cfg.times)
        assert s.info["closures"] == closure
        for fc in s.collections():
            nu = fc["nu"].data
            dy = box.box_length / nu.size
            assert float(np.sum(nu) * dy) == pytest.approx(cfg.nu0 * box.box_length, rel=1e-12)
        zeta = s.fields[0].grid.axes_coords[0]
        first = s.collections()[0]
        np.testing.assert_allclose(first["nu"].data, cfg.nu0 * (1 + 0.3 * np.cos(np.pi * zeta)))
        np.testing.assert_allclose(first["u"].data, zeta)  # the full u: shear, no deviation
        assert np.all(first["theta"].data == pytest.approx(0.5 * cfg.theta_start))  # Eq. (cgtm)
        assert out.theta0[closure] > 0
    # the band decays in both, faster with the printed dissipation (sigma_c more negative)
    wave = np.exp(-1j * np.pi * zeta)
    amp = {c: abs(np.mean(out.profiles(c).collections()[-1]["nu"].data * wave)) for c in out.files}
    assert amp["paper"] < amp["enskog"] < 0.5 * 0.3 * cfg.nu0


def test_hydro_output_round_trips_through_its_record(run):
    _cfg, out, wd = run
    back = HydroOutput.from_record(json.loads(dumps(out.to_record(), sort_keys=True)), Path(wd))
    assert back == out
    assert back.closures == ["paper", "enskog"]  # the scene's order survives sorted keys
    assert set(out.field_files()) == {"profiles_paper", "profiles_enskog"}


def test_hydro_is_planned_before_compare_and_left_out_with_no_closures(tiny):
    st = build_stages(tiny, progress=False)
    assert st["hydro"].deps == ()
    assert "hydro" in st["compare"].deps
    assert "hydro" in st["report"].deps
    off = build_stages(load_scene(TINY, {"hydro.closures": []}), progress=False)
    assert "hydro" not in off
    assert "hydro" not in off["compare"].deps


def test_random_start_runs_the_hydrodynamics_from_the_noise_level(tiny):
    scene = load_scene(TINY, {"dem.initial": "random", "dem.seed_amplitude": 0.0})
    cfg = HydroConfig.from_scene(scene)
    assert cfg.amplitude == pytest.approx(math.sqrt(math.pi / scene.dem.n))


def test_measured_closures_of_enskog_data_run_the_enskog_hydrodynamics(tmp_path):
    """With ``theory.rheology`` the measured closures run too; a rheology document whose
    measured functions are Table I with the Enskog dissipation gives the Enskog profiles."""
    from tests.scenes.test_closures import enskog_rheology, tiny_with

    enskog_rheology(tmp_path / "rheo.json")
    scene = load_scene(
        tiny_with(tmp_path, "rheo.json"),
        {"hydro.grid": 16, "hydro.points": 6, "hydro.closures": ["enskog", "measured"]},
    )
    cfg = HydroConfig.from_scene(scene)
    assert cfg.closures == ("enskog", "measured")
    assert cfg.left_out == ()
    out = hydro_stage(cfg, {}, tmp_path, ctx=StageContext(progress=False))
    assert out.skipped == {}
    assert out.theta0["measured"] == pytest.approx(out.theta0["enskog"], rel=1e-6)
    ens, mea = out.profiles("enskog"), out.profiles("measured")
    for a, b in zip(ens.collections(), mea.collections(), strict=True):
        np.testing.assert_allclose(b.data, a.data, rtol=1e-4, atol=1e-9)
