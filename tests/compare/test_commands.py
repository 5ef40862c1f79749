"""``shearband spectrum`` and ``shearband modes`` end to end on tiny boxes."""

import json
import math

import pytest

from shearband.cli import main

KEYS = {
    "mode", "k", "method", "rate_re", "rate_re_err", "rate_im", "rate_im_err",
    "theory_paper_re", "theory_paper_im", "theory_enskog_re", "theory_enskog_im",
    "area_fraction", "box_length", "restitution",
}  # fmt: skip


@pytest.fixture(scope="module")
def spectrum_run(tmp_path_factory):
    d = tmp_path_factory.mktemp("spec")
    argv = [
        "spectrum", "--area-fraction", "0.2", "--box-length", "16", "--replicas", "3",
        "--modes", "2", "--seeded-time", "400", "--steady-time", "1500", "--workers", "1",
        "--out", str(d / "s.json"), "--plot", str(d / "s.png"), "--keep-runs", str(d / "runs"),
        "--no-progress",
    ]  # fmt: skip
    assert main(argv) == 0
    return d


def test_spectrum_writes_records_with_the_issue_keys(spectrum_run):
    out = json.loads((spectrum_run / "s.json").read_text())
    recs = out["records"]
    assert recs
    assert all(set(r) >= KEYS for r in recs)
    assert {r["method"] for r in recs} == {"fluctuation", "seeded"}
    assert 1 in {r["mode"] for r in recs if r["method"] == "fluctuation"}
    assert all(r["rate_im"] >= 0 for r in recs)
    assert out["run"]["n"] == round(0.2 * 16 * 16 * 4 / 3.141592653589793)
    assert out["agreement_n1_slow"]["difference_in_sigma"] >= 0
    assert (spectrum_run / "s.png").stat().st_size > 5000


def test_spectrum_run_block_times_every_run_and_estimates_the_idle_wall(spectrum_run):
    run = json.loads((spectrum_run / "s.json").read_text())["run"]
    assert [r["kind"] for r in run["runs"]] == ["steady"] * 2 + ["seeded"] * 3
    assert all(r["steps"] > 0 and r["cpu_seconds"] > 0 for r in run["runs"])
    assert run["cpu_seconds_runs"] == pytest.approx(sum(r["cpu_seconds"] for r in run["runs"]))
    # one worker: the runs ran in this process, whose CPU time already holds them
    assert run["workers"] == 1
    assert run["idle_wall_seconds"] == run["cpu_seconds_main"] >= run["cpu_seconds_runs"]


def test_bench_spectrum_predicts_every_run_of_the_spectroscopy_from_samples(capsys):
    argv = ["bench", "spectrum", "--area-fraction", "0.2", "--box-length", "16", "--replicas",
            "3", "--workers", "2", "--warmup-t", "20", "--sample-t", "100", "--json"]  # fmt: skip
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    from shearband.compare.spectroscopy import SpectrumSpec, plan_runs

    plan = plan_runs(SpectrumSpec(area_fraction=0.2, box_length=16.0))
    kinds = {k["kind"]: k for k in out["runs"]}
    assert kinds["steady"]["count"] == 2
    assert kinds["seeded"]["count"] == 3
    assert kinds["steady"]["steps"] == plan.steps(plan.steady_time)
    assert kinds["seeded"]["steps"] == plan.steps(plan.seeded_time)
    assert out["particle_steps"] == out["n"] * (
        2 * plan.steps(plan.steady_time) + 3 * plan.steps(plan.seeded_time)
    )
    assert all(k["particle_steps_per_cpu_s"] > 0 for k in out["runs"])
    # two workers: at least half the runs' CPU, at most all of it, after the pilot
    cpu, pilot = out["cpu_seconds_runs"], out["pilot_cpu_seconds"]
    assert pilot + cpu / 2 <= out["idle_wall_seconds"] <= pilot + cpu + 1e-9


def test_modes_reanalyses_the_kept_trajectories(spectrum_run, capsys):
    runs = spectrum_run / "runs"
    steady = sorted(runs.glob("steady*.h5"))
    assert main(["modes", str(steady[0]), "--out", str(spectrum_run / "m.json"), "--modes", "2",
                 "--discard", "200"]) == 0  # fmt: skip
    recs = json.loads((spectrum_run / "m.json").read_text())["records"]
    assert {r["method"] for r in recs} == {"fluctuation"}
    assert "| n |" in capsys.readouterr().out
    seeded = sorted(runs.glob("seeded*.h5"))
    assert main(["modes", *map(str, seeded), "--out", str(spectrum_run / "k.json")]) == 0
    recs = json.loads((spectrum_run / "k.json").read_text())["records"]
    assert {r["method"] for r in recs} == {"seeded"}
    assert recs[0]["branch"] == "slow"


def test_measured_slow_rate_of_replicas_and_of_one_run(spectrum_run):
    from shearband.modes.slow_rate import measured_slow_rate
    from shearband.rates import PER_T, PER_TAU

    seeded = sorted((spectrum_run / "runs").glob("seeded*.h5"))
    many = measured_slow_rate(seeded, t_min=20.0)
    one = measured_slow_rate(seeded[0], t_min=20.0)
    assert many.estimator == "seeded"
    assert one.estimator == "single run"
    assert many.unit == PER_T
    assert many.n_replicas == len(seeded)
    assert one.n_replicas == 1
    assert math.isfinite(many.value)
    assert many.err > 0
    assert one.err > 0
    per_tau = many.in_unit(PER_TAU, 2 / 16)
    assert per_tau.value == pytest.approx(many.value / (2 / 16) ** 2)
    assert per_tau.window == pytest.approx((many.window[0] * (2 / 16) ** 2, many.window[1] / 64))


def _spec(**kw):
    from shearband.compare.spectroscopy import SpectrumSpec

    base = dict(area_fraction=0.5, box_length=60.0, modes=2, method="fluctuation")
    base.update(kw)
    return SpectrumSpec(**base)


def test_layer_amplitude_is_checked_only_for_seeded_runs():
    _spec(method="fluctuation").check()  # a = 0.3 unused: accepted
    for method in ("seeded", "both"):
        with pytest.raises(ValueError, match=r"amplitudes 0.3 is outside the valid range"):
            _spec(method=method).check()


def test_layer_amplitude_is_checked_against_the_realised_area_fraction():
    """nu_0 = 0.50, a = 0.04 at L = 60: N rounds to 2292 disks, nu = 0.50007, peak 0.5200 > 0.52.

    The nominal 0.50 * 1.04 = 0.52 passed the old check, and the DEM's insertion then refused
    the start after the pilot run; the check now uses the box's own area fraction.
    """
    assert _spec().box().n == 2292
    with pytest.raises(ValueError, match=r"amplitudes 0.04 is outside the valid range"):
        _spec(method="seeded", amplitudes=(0.04,)).check()
    _spec(method="seeded", amplitudes=(0.03,)).check()


def test_the_spec_names_its_parameters_and_the_command_its_options():
    with pytest.raises(
        ValueError, match=r"^box_length 3\.0 is outside the valid range \[10, inf\)"
    ):
        _spec(box_length=3.0).check()
    with pytest.raises(ValueError, match=r"^--box-length 3\.0 is outside the valid range"):
        _spec(box_length=3.0).check(lambda f: "--" + f.replace("_", "-"))
    with pytest.raises(ValueError, match=r"^method 'all' is not one of \('fluctuation'"):
        _spec(method="all").check()


def test_run_spectrum_refuses_a_bad_spec_before_any_run(monkeypatch):
    """The library checks the spec itself (the scene stage calls it without the CLI)."""
    import shearband.compare.spectroscopy as sp

    def no_run(*a, **k):
        raise AssertionError("a DEM run was started")

    monkeypatch.setattr(sp, "steady_temperature", no_run)
    monkeypatch.setattr(sp, "run_ensemble", no_run)
    with pytest.raises(ValueError, match=r"^replicas 2 is outside the valid range \[3, inf\)"):
        sp.run_spectrum(_spec(replicas=2))
