"""The DEM-side stage bodies on a CI-sized DEM run: dem, history, coarse (and their records)."""

from dataclasses import replace
from pathlib import Path

import numpy as np
import pde
import pytest

from shearband.compare import density_modes
from shearband.scenes import StageResult, load_scene
from shearband.scenes.graph import build_stages
from shearband.scenes.results import StageContext
from shearband.scenes.stages.coarse import CoarseOutput, coarse_stage
from shearband.scenes.stages.dem import dem_stage, history_stage

TINY = Path(__file__).with_name("tiny.toml")


def result(name, value, wd):
    """A finished stage's result, as the planner hands it to the next stage."""
    return StageResult(name, value, Path(wd), "0" * 64, 0.0, False)


def round_trip(output, wd):
    """The value a later run sees: rebuilt from its JSON record."""
    import json

    from shearband.io import dumps

    return type(output).from_record(json.loads(dumps(output.to_record())), Path(wd))


@pytest.fixture(scope="module")
def tiny():
    scene = load_scene(TINY)
    return scene, build_stages(scene, progress=False)


@pytest.fixture(scope="module")
def dem_run(tiny, tmp_path_factory):
    _scene, st = tiny
    wd = tmp_path_factory.mktemp("dem")
    out = dem_stage(st["dem"].config, {}, wd, ctx=StageContext(progress=False))
    return out, wd


def test_dem_stage_writes_every_snapshot_group_of_its_schedule(tiny, dem_run):
    import h5py

    scene, st = tiny
    out, wd = dem_run
    cfg = st["dem"].config
    assert out.trajectory == wd / "trajectory.h5"
    assert out.group_taus == list(cfg.group_taus)
    with h5py.File(out.trajectory, "r") as f:
        groups = np.asarray(f["observables/sample_group/value"])
        taus = np.asarray(f["observables/tau/value"])
        n = f["particles/all/position/value"].shape[1]
    assert n == scene.dem.n
    # one group of K = samples frames per scheduled time, starting at the step nearest to it
    assert np.bincount(groups).tolist() == [cfg.samples] * len(cfg.group_taus)
    dtau = cfg.simulation["dt"] * scene.box().eps ** 2
    for g, t in enumerate(cfg.group_taus):
        assert abs(taus[groups == g].min() - t) <= dtau * (1 + 1e-9)
    # the end-of-run temperature is a positive number in U^2/4
    assert out.diagnostics["temperature"] > 0
    assert round_trip(out, wd) == out


def test_dem_stage_records_the_layering_modes_without_changing_the_frames(tiny, dem_run, tmp_path):
    """The recorded mode sums leave every frame bit-identical to a run that records none."""
    import h5py

    from shearband.scenes.stages.dem import LAYERING_MIN_EVERY

    _scene, st = tiny
    out, _ = dem_run
    cfg = st["dem"].config
    assert cfg.observables == ("modes/layering",)
    assert cfg.observables_every >= LAYERING_MIN_EVERY
    bare = replace(cfg, observables=(), observables_every=0)
    plain = dem_stage(bare, {}, tmp_path, ctx=StageContext(progress=False))
    with h5py.File(out.trajectory, "r") as a, h5py.File(plain.trajectory, "r") as b:
        assert "modes/layering" in a["observables"]
        assert "modes/layering" not in b["observables"]
        for key in ("position", "velocity", "id"):
            x, y = a[f"particles/all/{key}/value"], b[f"particles/all/{key}/value"]
            np.testing.assert_array_equal(np.asarray(x), np.asarray(y), err_msg=key)
        steps = np.asarray(a["observables/modes/layering/step"])
    assert steps.size >= 2
    assert np.all(steps % cfg.observables_every == 0)


def test_layering_rows_are_capped_in_number_and_cost():
    from shearband.scenes.stages.dem import LAYERING_MIN_EVERY, LAYERING_SAMPLES, layering_every

    eps, dt = 0.04, 0.01
    short = layering_every(1.0, eps, dt)  # 62500 steps: the cost floor decides
    long = layering_every(1000.0, eps, dt)  # 6.25e7 steps: the row count decides
    assert short == LAYERING_MIN_EVERY
    assert 1000.0 / (eps**2 * dt) / long <= LAYERING_SAMPLES < 1000.0 / (eps**2 * dt) / (long - 1)


def test_history_stage_averages_the_density_modes_of_each_group(tiny, dem_run, tmp_path):
    import h5py

    scene, st = tiny
    dem, dem_wd = dem_run
    out = history_stage(st["history"].config, {"dem": result("dem", dem, dem_wd)}, tmp_path)
    h = out.history
    assert h.tau.size == len(dem.group_taus)
    assert h.modes.shape == (h.tau.size, st["history"].config.modes + 1)
    assert np.allclose(h.modes[:, 0], 1.0)
    # group 0 by hand: the mean of 2|c_m| over its frames
    with h5py.File(dem.trajectory, "r") as f:
        groups = np.asarray(f["observables/sample_group/value"])
        pos = np.asarray(f["particles/all/position/value"])[groups == 0]
    c = np.stack([density_modes(p[:, 1], scene.box().box_length, 8) for p in pos])
    np.testing.assert_allclose(h.amplitude[0], (2 * np.abs(c)).mean(axis=0), rtol=1e-12)
    # the seeded layer (2|c_1| = 0.3 at the start) stands out of the noise sqrt(pi/N)
    assert out.band_mode == 1
    assert out.noise_level == pytest.approx(np.sqrt(np.pi / 200))
    assert abs(out.band[0] - scene.dem.seed_amplitude) < 3 * out.noise_level
    again = round_trip(out, tmp_path)
    np.testing.assert_array_equal(again.history.modes, h.modes)


def test_coarse_stage_stores_py_pde_fields_that_conserve_the_area_fraction(tiny, dem_run, tmp_path):
    scene, st = tiny
    dem, dem_wd = dem_run
    out = coarse_stage(
        st["coarse"].config,
        {"dem": result("dem", dem, dem_wd)},
        tmp_path,
        ctx=StageContext(scene="tiny"),
    )
    assert isinstance(out, CoarseOutput)
    assert out.taus == list(scene.compare.taus)
    L, n = scene.box().box_length, scene.dem.n
    fields = out.field_series()
    assert len(fields) == len(out.taus)
    np.testing.assert_allclose(fields.times, out.taus)
    for fc in fields.fields:
        assert fc.grid.axes_bounds == ((0.0, L), (0.0, L))
        # the grid integral of the coarse-grained nu is N pi / 4 (grid normalisation)
        assert fc["nu"].integral == pytest.approx(n * np.pi / 4, rel=1e-9)
    prof, err = out.profiles(), out.profile_errors()
    assert prof.fields[0].grid.axes_bounds == ((0.0, 1.0),)
    assert [f.label for f in prof.fields[0]] == list(scene.coarse.fields)
    assert np.all(err.fields[1]["nu"].data >= 0)
    assert prof.info["scene"] == "tiny"
    assert prof.info["tau"] == out.taus
    with pde.FileStorage(out.profiles_file, write_mode="readonly") as s:
        assert len(s) == len(out.taus)
    assert round_trip(out, tmp_path) == out
