"""Sweeps: variants are the Cartesian product asked for, run independently, and collected."""

import json

import pytest

from shearband.sweep import expand_variants, parse_vary, resolve_key, run_sweep

SECTIONS = {"dem": ("n", "area_fraction", "seed"), "tdgl": ("order", "grid")}


def fake_runner(scene, overrides, out_dir):
    """Stand-in scene runner (test scaffolding): a report derived from the overrides."""
    if overrides.get("dem.area_fraction") == 0.99:
        raise ValueError("area_fraction out of range")
    nu = overrides.get("dem.area_fraction", 0.1)
    return {"scene": scene, "dem": {"band_amplitude": 2 * nu}, "seed": overrides.get("dem.seed")}


def test_range_includes_stop_and_lists_parse():
    assert parse_vary("area_fraction=0.14:0.30:0.02")[1][-1] == pytest.approx(0.30)
    assert len(parse_vary("area_fraction=0.14:0.30:0.02")[1]) == 9
    assert parse_vary("n=100:400:100") == ("n", [100, 200, 300, 400])
    assert parse_vary("tdgl.order=3,5") == ("tdgl.order", [3, 5])


@pytest.mark.parametrize("spec", ["area_fraction", "x=1:0:1", "x=0:1:0", "x=0:1:a", "=1"])
def test_bad_vary_spec_is_refused(spec):
    with pytest.raises(ValueError, match="vary"):
        parse_vary(spec)


def test_bare_keys_resolve_against_the_schema():
    assert resolve_key("area_fraction", SECTIONS) == "dem.area_fraction"
    assert resolve_key("tdgl.order", SECTIONS) == "tdgl.order"
    with pytest.raises(ValueError, match="not a scene key"):
        resolve_key("nonsense", SECTIONS)
    with pytest.raises(ValueError, match="ambiguous"):
        resolve_key("n", {"a": ("n",), "b": ("n",)})


def test_variants_are_the_product_of_values_and_seeds():
    vs = expand_variants([("dem.area_fraction", [0.1, 0.2]), ("tdgl.order", [3, 5])], seeds=2)
    assert len(vs) == 8
    assert len({v.label for v in vs}) == 8
    assert {v.overrides["dem.seed"] for v in vs} == {1, 2}
    with pytest.raises(ValueError, match="seeds"):
        expand_variants([], seeds=0)


def test_local_sweep_of_two_variants_collects_reports(tmp_path):
    vs = expand_variants([("dem.area_fraction", [0.1, 0.2])])
    rows = run_sweep(
        "quick", vs, tmp_path, runner=fake_runner, workers=2, progress=False, mp_context="fork"
    )
    assert [r["status"] for r in rows] == ["ok", "ok"]
    assert [r["report"]["dem"]["band_amplitude"] for r in rows] == [0.2, 0.4]
    table = json.loads((tmp_path / "sweep.json").read_text())
    assert [r["label"] for r in table] == [v.label for v in vs]
    csv_text = (tmp_path / "sweep.csv").read_text()
    assert "dem.band_amplitude" in csv_text.splitlines()[0]


def test_a_failing_variant_is_reported_not_fatal(tmp_path):
    vs = expand_variants([("dem.area_fraction", [0.1, 0.99])])
    rows = run_sweep(
        "quick", vs, tmp_path, runner=fake_runner, workers=1, progress=False, mp_context="fork"
    )
    assert [r["status"] for r in rows] == ["ok", "failed"]
    assert "area_fraction" in rows[1]["error"]


def test_dask_local_cluster_runs_the_sweep(tmp_path):
    distributed = pytest.importorskip("distributed")
    vs = expand_variants([("dem.area_fraction", [0.1, 0.2])])
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        rows = run_sweep("quick", vs, tmp_path, runner=fake_runner, dask=client, progress=False)
    assert [r["report"]["dem"]["band_amplitude"] for r in rows] == [0.2, 0.4]


def test_sweep_of_two_real_scene_variants_runs_locally(tmp_path, tiny_scene_file):
    """Two seeds of a CI-sized seeded scene through the real scene runner, two processes."""
    scene = tiny_scene_file
    vs = expand_variants([], seeds=2)
    # run parallel numba code in this process first: workers must not be forked from it
    import numpy as np

    from shearband.coarse import coarse_grain

    coarse_grain(
        np.array([[1.0, 1.0], [3.0, 2.0]]),
        box_length=10.0,
        offset=0.0,
        fields=("nu",),
        grid=8,
        n_threads=2,
    )
    rows = run_sweep(str(scene), vs, tmp_path / "sweep", workers=2, progress=False)
    assert [r["status"] for r in rows] == ["ok", "ok"], [r["error"] for r in rows]
    assert [r["overrides"]["dem.seed"] for r in rows] == [1, 2]
    # different seeds give different DEM runs, each with its own report
    assert all(r["report"]["scene"] == "tiny" for r in rows)
    assert rows[0]["report"] != rows[1]["report"]


def test_a_second_sweep_into_the_same_directory_needs_force(tmp_path):
    vs = expand_variants([("dem.area_fraction", [0.1])])
    kw = dict(runner=fake_runner, workers=1, progress=False, mp_context="fork")
    run_sweep("quick", vs, tmp_path, **kw)
    before = (tmp_path / "sweep.json").read_text()
    with pytest.raises(ValueError, match=r"sweep\.json exists; pass --force"):
        run_sweep("quick", expand_variants([("dem.area_fraction", [0.2])]), tmp_path, **kw)
    assert (tmp_path / "sweep.json").read_text() == before
    rows = run_sweep(
        "quick", expand_variants([("dem.area_fraction", [0.2])]), tmp_path, force=True, **kw
    )
    assert json.loads((tmp_path / "sweep.json").read_text())[0]["label"] == rows[0]["label"]


def test_variants_are_checked_against_the_scene_before_any_run():
    from shearband.sweep import check_variants

    check_variants("quick", expand_variants([("dem.seed", [1, 2])]))
    with pytest.raises(ValueError, match=r"dem\.n"):
        check_variants("quick", expand_variants([("dem.n", [1024, -5])]))
    with pytest.raises(ValueError, match="unknown scene"):
        check_variants("no-such-scene", expand_variants([]))
