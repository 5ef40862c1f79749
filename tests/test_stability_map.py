"""The stability-map workflow: planning, resumable measurement, records, fits, figure."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from shearband.params import ContactLaw
from shearband.stability.commands import parse_range
from shearband.stability.measure import MapPoint, combine_sets, measure_points
from shearband.stability.plan import plan_point
from shearband.stability.results import (
    map_fits,
    map_onsets,
    map_records,
    needs_extension,
)

RECORD_KEYS = {
    "restitution", "area_fraction", "box_length", "mode", "branch", "method", "rate_re",
    "rate_re_err", "theory_paper_re", "theory_enskog_re", "temperature", "pressure",
    "temperature_enskog", "pressure_enskog", "set_rates", "set_errs", "set_difference_sigma",
}  # fmt: skip


def _tiny_point() -> MapPoint:
    """A small box (N = 220, L = 24): n = 1 seeded (3 replicas), n = 2 from steady runs."""
    law = ContactLaw.from_restitution(0.905)
    n, L = 220, 24.0
    return MapPoint(
        restitution=law.restitution, area_fraction=n * math.pi / 4 / L**2, box_length=L, n=n,
        k_n=law.k_n, eta_n=law.eta_n, modes=(1, 2), methods={1: "seeded", 2: "fluctuation"},
        steady_time=1100.0, discard=50.0, seeded_time=300.0, replicas=3, amplitude=0.3,
        observables_every=int(round(5.0 / law.default_time_step())), seed=11,
        target_err={1: 5e-4, 2: 3e-3},
    )  # fmt: skip


@pytest.fixture(scope="module")
def measured(tmp_path_factory):
    work = tmp_path_factory.mktemp("map")
    reports: list[dict] = []
    docs = measure_points([_tiny_point()], work, workers=1, progress=False, report=reports.append)
    return work, docs[0], reports


def test_point_gives_every_mode_from_two_seed_sets(measured) -> None:
    _, doc, reports = measured
    assert [r["mode"] for r in doc["records"]] == [1, 2]
    assert [r["method"] for r in doc["records"]] == ["seeded", "fluctuation"]
    for rec in doc["records"]:
        assert len(rec["set_rates"]) == 2
        assert len(rec["set_errs"]) == 2
        assert rec["set_rates"][0] != rec["set_rates"][1]  # independent seeds
        assert rec["rate_re"] < 0
        assert rec["rate_re_err"] > 0
        assert math.isfinite(rec["set_difference_sigma"])
    assert doc["temperature"] > 0
    assert doc["pressure"] > 0
    assert doc["psi6_end_max"] < 0.3
    assert reports
    assert reports[0]["cpu_seconds"] > 0
    assert reports[0]["reused"] is False


def test_finished_point_is_reused_without_running(measured) -> None:
    work, doc, _ = measured
    stamps = {p: p.stat().st_mtime_ns for p in Path(work).rglob("*.h5")}
    again = measure_points([_tiny_point()], work, workers=1, progress=False)[0]
    assert again["reused"] is True
    assert again["records"] == doc["records"]
    assert {p: p.stat().st_mtime_ns for p in Path(work).rglob("*.h5")} == stamps


def test_killed_point_continues_from_its_finished_runs(measured) -> None:
    work, doc, _ = measured
    pdir = Path(work) / _tiny_point().key
    (pdir / "point.json").unlink()
    victim = pdir / "set1_steady0.h5"
    Path(str(victim) + ".done.json").unlink()  # as if killed during that run
    others = {p: p.stat().st_mtime_ns for p in pdir.glob("*.h5") if p != victim}
    again = measure_points([_tiny_point()], work, workers=1, progress=False)[0]
    assert again["reused"] is False
    assert {p: p.stat().st_mtime_ns for p in others} == others  # finished runs re-used
    assert again["records"] == doc["records"]  # the re-run run has the same bits
    assert json.loads((pdir / "point.json").read_text())["records"] == doc["records"]


def test_changed_spec_is_measured_again(measured, tmp_path) -> None:
    work, _, _ = measured
    p = _tiny_point()
    changed = MapPoint(**{**p.__dict__, "target_err": {1: 1e-4, 2: 3e-3}})
    assert changed.spec() != p.spec()
    docs = measure_points([changed], work, workers=1, progress=False)
    assert docs[0]["reused"] is False  # its runs are re-used, the analysis is redone


def test_map_records_put_theory_and_base_state_beside(measured) -> None:
    _, doc, _ = measured
    recs = map_records([doc])
    for r in recs:
        assert set(r) >= RECORD_KEYS
        assert r["theory_enskog_re"] < 0
    assert recs[0]["temperature_enskog"] == pytest.approx(recs[0]["temperature"], rel=0.3)


def test_combine_sets_is_the_inverse_variance_mean() -> None:
    c = combine_sets([1.0, 3.0], [1.0, 1.0])
    assert c["rate"] == pytest.approx(2.0)
    assert c["err"] == pytest.approx(1 / math.sqrt(2))
    assert c["difference_sigma"] == pytest.approx(2 / math.sqrt(2))


def _synthetic_sets(rng, sets: int, replicas: int, truth: float, sd: float):
    """``sets`` seed sets of ``replicas`` Gaussian per-replica rates: means and jackknife errors."""
    x = rng.normal(truth, sd, (sets, replicas))
    return x.mean(axis=1), x.std(axis=1, ddof=1) / math.sqrt(replicas)


def test_combine_sets_with_pooled_errors_covers_the_truth_as_a_t_interval_does() -> None:
    # two sets of 8 replicas: the pooled error has 14 degrees of freedom, so the combined
    # rate is within one error of the truth with the t_14 probability 0.6657; the sets' own
    # errors weight the set whose replicas happened to agree and cover less often
    rng = np.random.default_rng(21)
    truth, trials, hits, hits_own = -7e-4, 4000, 0, 0
    for _ in range(trials):
        r, e = _synthetic_sets(rng, 2, 8, truth, 1.75e-4)
        c = combine_sets(r, e, [8, 8])
        hits += abs(c["rate"] - truth) < c["err"]
        w = 1.0 / e**2
        hits_own += abs((w * r).sum() / w.sum() - truth) < 1.0 / math.sqrt(w.sum())
    sd = math.sqrt(0.6657 * 0.3343 / trials)
    assert abs(hits / trials - 0.6657) < 3 * sd
    assert hits_own / trials < 0.6657 - 3 * sd


def test_combine_sets_pooled_chi2_per_dof_of_six_sets_averages_one() -> None:
    # six sets of 8: chi2/dof with pooled errors is F(5, 42)-like, mean 42/40 = 1.05;
    # with the own errors its mean is larger
    rng = np.random.default_rng(22)
    pooled, own = [], []
    for _ in range(1500):
        r, e = _synthetic_sets(rng, 6, 8, -7e-4, 1.75e-4)
        c = combine_sets(r, e, [8] * 6)
        pooled.append(c["chi2"] / 5)
        own.append(c["chi2_own"] / 5)
    # sd of chi2/dof is about 0.68, of the mean of 1500 about 0.018
    assert abs(np.mean(pooled) - 1.05) < 0.06
    assert np.mean(own) > 1.15


def test_combine_sets_pools_replica_variance_weighted_by_degrees_of_freedom() -> None:
    c = combine_sets([1.0, 2.0], [0.5, 1.0], [4, 9])
    v = (3 * 4 * 0.25 + 8 * 9 * 1.0) / 11
    assert c["set_errs_pooled"] == pytest.approx([math.sqrt(v / 4), math.sqrt(v / 9)])
    same = combine_sets([1.0, 2.0, 4.0], [1.0, 2.0, 2.0])  # same design: rms of the errors
    assert same["set_errs_pooled"] == pytest.approx([math.sqrt(3.0)] * 3)


def test_combine_sets_refuses_a_set_of_one_replica() -> None:
    with pytest.raises(ValueError, match="replicas"):
        combine_sets([1.0, 2.0], [0.5, 1.0], [1, 8])
    with pytest.raises(ValueError, match="replicas"):
        combine_sets([1.0, 2.0], [0.5, 1.0], [8])


def _synthetic_records(e: float, nu: float, d: float, b: float, err_rel: float = 0.05):
    recs = []
    for L, n in [(60, 1), (60, 2), (120, 1), (120, 2)]:
        k = 2 * math.pi * n / L
        rate = (2 / L) * (-d * k**2 - b * k**4)
        recs.append({
            "restitution": e, "area_fraction": nu, "box_length": float(L), "mode": n, "k": k,
            "rate_re": rate, "rate_re_err": err_rel * abs(rate),
        })  # fmt: skip
    return recs


def test_map_fits_recover_d_eff_and_the_onset_from_records() -> None:
    recs = []
    for nu, d in [(0.40, 0.02), (0.45, 0.01), (0.50, -0.01)]:
        recs += _synthetic_records(0.905, nu, d, 30.0)
    fits = map_fits(recs, k_max=0.11, theory_points=False)
    assert [round(f["d_eff"], 9) for f in fits] == [0.02, 0.01, -0.01]
    assert fits[2]["l_min"] == pytest.approx(2 * math.pi / math.sqrt(0.01 / 30.0), rel=1e-6)
    assert fits[0]["l_min"] is None
    assert fits[0]["theory_enskog_d_eff"] < 0  # theory at 0.40, e = 0.905: unstable
    onsets = map_onsets(fits)
    assert onsets[0]["onset"] == pytest.approx(0.475)
    assert onsets[0]["theory_enskog_onset"] == pytest.approx(0.3225, abs=1e-4)


def test_extension_goes_where_the_largest_box_is_marginal() -> None:
    recs = [
        {"restitution": 0.9, "area_fraction": 0.5, "box_length": 60.0, "mode": 1,
         "rate_re": -1e-4, "rate_re_err": 1e-5},
        {"restitution": 0.9, "area_fraction": 0.5, "box_length": 120.0, "mode": 1,
         "rate_re": -1e-5, "rate_re_err": 1e-5},
        {"restitution": 0.9, "area_fraction": 0.4, "box_length": 120.0, "mode": 1,
         "rate_re": -1e-4, "rate_re_err": 1e-5},
    ]  # fmt: skip
    assert needs_extension(recs) == [(0.9, 0.5)]


def test_plan_uses_the_dense_start_and_fluctuations_where_no_layer_fits() -> None:
    dense = plan_point(0.905, 0.55, 60.0)
    assert dense.start == "dense"
    assert set(dense.methods.values()) == {"fluctuation"}
    assert dense.seeded_time == 0
    assert dense.modes == (1, 2, 3, 4)
    assert plan_point(0.905, 0.30, 120.0).modes == (1, 2)
    p = plan_point(0.905, 0.30, 60.0)
    assert p.start == "random"
    for m in p.modes:
        rate = p.plan["planned_rate"][str(m)]
        assert p.target_err[m] == pytest.approx(max(0.1 * rate, 3e-6))
    assert p.plan["cpu_seconds_estimate"] > 0


def test_parse_range_includes_both_ends() -> None:
    assert parse_range("0.40:0.60:5") == pytest.approx([0.40, 0.45, 0.50, 0.55, 0.60])
    assert parse_range("0.4,0.5") == [0.4, 0.5]


def test_cli_plan_prints_the_work_and_refuses_bad_input(tmp_path, capsys) -> None:
    from shearband.cli import main

    out = str(tmp_path / "map.json")
    base = ["stability-map", "--restitutions", "0.905", "--box-lengths", "60", "--out", out]
    assert main([*base, "--area-fractions", "0.45,0.55", "--plan"]) == 0
    text = capsys.readouterr().out
    assert "2 points, estimated" in text
    assert "| dense |" in text
    assert not Path(out).exists()
    assert main([*base, "--area-fractions", "0.70"]) == 1
    err = capsys.readouterr().err
    assert "--area-fractions 0.7 is outside the valid range" in err
    assert err.count("\n") == 1


def test_figure_has_no_problems_and_150_dpi(tmp_path) -> None:
    from PIL import Image

    from shearband.plots import figure_problems
    from shearband.plots.stability_map import d_eff_figure, draw_d_eff

    fits = [
        {"restitution": 0.905, "area_fraction": nu, "d_eff": d, "d_eff_err": 0.005,
         "l_min": 340.0 if d < 0 else None}
        for nu, d in [(0.4, 0.02), (0.45, 0.01), (0.5, -0.01)]
    ]  # fmt: skip
    onsets = [{"restitution": 0.905, "onset": 0.475, "onset_err": 0.01}]
    nus = np.linspace(0.3, 0.6, 5)
    theory = {0.905: {"paper": (nus, 0.01 - 0.1 * (nus - 0.3)), "enskog": (nus, -0.05 * nus)}}
    assert figure_problems(draw_d_eff(fits, onsets, theory)) == []
    path = d_eff_figure(tmp_path / "map.png", fits, onsets, theory)
    with Image.open(path) as im:
        assert im.size[0] >= 8 * 150 * 0.9


def test_docs_tables_and_figure_come_from_the_committed_results(tmp_path) -> None:
    import importlib.util

    from shearband.plots import figure_problems
    from shearband.plots.stability_map import draw_d_eff

    root = Path(__file__).resolve().parents[1] / "docs"
    spec = importlib.util.spec_from_file_location(
        "stability_map_example", root / "examples" / "stability_map.py"
    )
    mod = importlib.util.module_from_spec(spec)
    assert spec.loader is not None
    spec.loader.exec_module(mod)
    files = sorted((root / "data").glob("stability_map_*.json"))
    assert files
    doc = json.loads(files[0].read_text())
    table = mod.records_table(doc["records"])
    assert table.count("\n") == 2 + len(doc["records"])
    assert all(set(r) >= RECORD_KEYS for r in doc["records"])
    assert {"d_eff", "d_eff_err", "b4", "b4_err", "chi2_dof"} <= set(doc["fits"][0])
    assert doc["run"]["cpu_seconds_total"] > 0
    theory = {0.905: {"enskog": (np.array([0.3, 0.5]), np.array([0.01, -0.1]))}}
    assert figure_problems(draw_d_eff(doc["fits"], doc["onsets"], theory)) == []
