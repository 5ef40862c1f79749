"""The second-harmonic measurement (``shearband.compare.nonlinear``, ``shearband nonlinear``)."""

import json
import math
import re

import numpy as np
import pytest

from shearband.cli import main
from shearband.compare import nonlinear
from shearband.modes.series import ModeSeries

NU, L = 0.18, 60.0
N = int(round(NU * L**2 * 4 / math.pi))
KEYS = {"quantity", "value", "err", "theory_paper", "theory_enskog", "hydro_paper",
        "hydro_enskog", "sigma_from_zero"}  # fmt: skip


def synthetic_sums(h, replicas=12, seed=0, t_end=60.0, dt=0.5, noise=0.002):
    """Mode sums a_1 (decaying layer) and a_2 = h w(t) a_1^2 + complex white noise, and w."""
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, t_end, dt)
    w = 1.0 - np.exp(-t / 5.0)
    a1 = 0.1 * np.exp(-t / 80.0) * (1.0 + 0.01 * rng.standard_normal((replicas, 1)))
    a1 = a1 + noise * rng.standard_normal(a1.shape)
    a2 = h * w * a1**2 + noise * (
        rng.standard_normal(a1.shape) + 1j * rng.standard_normal(a1.shape)
    )
    return t, a1.astype(complex), a2, w


def test_harmonic_sets_recover_a_known_ratio_within_its_error():
    for seed in range(3):
        t, a1, a2, w = synthetic_sums(0.8, seed=seed)
        data = {"t": t, "m1": a1, "m2": a2, "sets": np.repeat([0, 1, 2], 4)}
        h = nonlinear.harmonic_sets(data, w, after=20.0)
        assert h["err"] > 0
        assert abs(h["value"] - 0.8) < 3.5 * h["err"]
        assert abs(h["quadrature"]) < 3.5 * h["quadrature_err"]  # a real ratio
        assert len(h["sets"]["values"]) == 3
        assert h["sets"]["chi2_dof"] >= 0
        late = h["after_acoustic"]
        assert abs(late["value"] - 0.8) < 3.5 * late["err"]


def test_harmonic_sets_find_no_ratio_in_pure_noise():
    t, a1, _, w = synthetic_sums(0.0, seed=5)
    _, _, a2, _ = synthetic_sums(0.0, seed=6)
    h = nonlinear.harmonic_sets({"t": t, "m1": a1, "m2": a2, "sets": np.zeros(12, int)}, w, 20.0)
    assert "sets" not in h  # one seed set
    assert abs(h["value"]) < 3.5 * h["err"]


@pytest.fixture
def synthetic_runs(tmp_path, monkeypatch):
    """A folder of 8 ``seeded*.h5`` names whose series (H = 0.8) the loader is given."""
    t, a1, a2, _ = synthetic_sums(0.8, replicas=8, seed=1, t_end=40.0)
    series = {}
    folder = tmp_path / "runs"
    folder.mkdir()
    for r in range(8):
        values = np.zeros((t.size, 2, 4), complex)
        values[:, 0, 0], values[:, 1, 0] = a1[r], a2[r]
        path = folder / f"seeded_a0_r{r}.h5"
        path.write_bytes(b"")
        series[str(path)] = ModeSeries(t, values, L, N, {"restitution": 0.9054})

    def load_runs(paths, modes=None):
        return [series[str(p)] for p in paths]

    monkeypatch.setattr(nonlinear, "load_runs", load_runs)
    return folder


def test_measure_nonlinear_writes_the_record_keys_beside_the_theory(synthetic_runs):
    rec = nonlinear.measure_nonlinear([synthetic_runs], NU, L, amplitude=0.3)
    assert set(rec) >= KEYS
    assert rec["quantity"] == "harmonic_ratio"
    assert rec["replicas"] == 8
    assert rec["restitution"] == 0.9054  # the runs' stored one
    assert rec["sigma_from_zero"] == pytest.approx(abs(rec["value"]) / rec["err"])
    th = nonlinear.theory_values(NU, L, 0.9054, "enskog")
    assert rec["theory_enskog"] == th["harmonic_ratio"]
    assert all(math.isfinite(rec[k]) for k in KEYS - {"quantity"})


def test_nonlinear_command_from_runs_writes_records_and_units(synthetic_runs, tmp_path, capsys):
    out = tmp_path / "nl.json"
    argv = ["nonlinear", "--area-fraction", str(NU), "--box-length", str(L), "--amplitude",
            "0.3", "--from-runs", str(synthetic_runs), "--out", str(out)]  # fmt: skip
    assert main(argv) == 0
    doc = json.loads(out.read_text())
    assert set(doc["records"][0]) >= KEYS
    assert doc["units"]["harmonic_ratio"].startswith("1 ")
    assert doc["units"]["time"] == "2d/U"
    assert doc["run"]["from_runs"] == [str(synthetic_runs)]
    assert doc["run"]["cpu_seconds_main"] > 0
    assert "H = " in capsys.readouterr().out
    assert main(argv) != 0  # an existing output is not replaced without --force


@pytest.mark.parametrize(
    ("option", "value", "message"),
    [
        ("--amplitude", "1.2", r"--amplitude 1.2 is outside the valid range \(0, 1\)"),
        ("--amplitude", "0", r"--amplitude 0.0 is outside the valid range \(0, 1\)"),
        ("--area-fraction", "0.8", r"--area-fraction 0.8 is outside the valid range \(0, 0.7\)"),
        ("--box-length", "5", r"--box-length 5.0 is outside the valid range \[10, inf\)"),
        ("--replicas", "1", r"--replicas 1 is outside the valid range \[2, inf\)"),
        ("--restitution", "1.5", r"--restitution 1.5 is outside the valid range \(0, 1\)"),
    ],
)
def test_nonlinear_command_names_a_bad_option_and_its_range(
    option, value, message, tmp_path, capsys
):
    argv = ["nonlinear", "--area-fraction", "0.18", "--box-length", "20", "--out",
            str(tmp_path / "x.json"), option, value]  # fmt: skip
    assert main(argv) != 0
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1
    assert re.search(message, err), err
    assert not (tmp_path / "x.json").exists()


def test_from_runs_refuses_runs_of_another_box(synthetic_runs):
    with pytest.raises(ValueError, match=r"box_length 30\.0 is not the runs' box length 60\.0"):
        nonlinear.measure_nonlinear([synthetic_runs], NU, 30.0)
    with pytest.raises(ValueError, match=r"area_fraction 0\.3 is not the runs'"):
        nonlinear.measure_nonlinear([synthetic_runs], 0.3, L)


def test_from_runs_refuses_a_folder_without_runs(tmp_path):
    with pytest.raises(ValueError, match="holds no seeded"):
        nonlinear.load_mode_sums([tmp_path])


def test_spec_refuses_an_amplitude_past_the_insertion_limit():
    with pytest.raises(ValueError, match=r"amplitudes 0\.9 is outside the valid range"):
        nonlinear.NonlinearSpec(0.3, 20.0, amplitude=0.9).check()


def test_from_runs_refuses_replicas_of_different_lengths(synthetic_runs, monkeypatch):
    loader = nonlinear.load_runs

    def one_short(paths, modes=None):
        runs = loader(paths, modes)
        r = runs[-1]
        runs[-1] = ModeSeries(r.time[:-5], r.values[:-5], r.box_length, r.n_particles)
        return runs

    monkeypatch.setattr(nonlinear, "load_runs", one_short)
    with pytest.raises(ValueError, match=r"seeded_a0_r7\.h5' has 75 samples, others up to 80"):
        nonlinear.measure_nonlinear([synthetic_runs], NU, L)


def test_settled_hydro_ratio_takes_the_end_of_a_full_run_or_a_settled_cut_one():
    t = np.linspace(0.0, 100.0, 51)
    rising = 1.3 * (1.0 - np.exp(-t / 60.0))  # still building up at the end: a full run's value
    assert nonlinear.settled_hydro_ratio((t, rising), 100.0, 60.0) == rising[-1]
    settled = 1.3 * (1.0 - np.exp(-t / 5.0))  # cut at t = 100 of 400, settled long before
    assert nonlinear.settled_hydro_ratio((t, settled), 400.0, 60.0) == pytest.approx(1.3)
    with pytest.raises(ValueError, match=r"box_length 60\.0: .* comes near zero at t = 100 of"):
        nonlinear.settled_hydro_ratio((t, rising), 400.0, 60.0)


def test_the_hydro_ratio_of_a_tiny_box_is_refused_where_its_n1_sum_passes_zero():
    """At L = 12 the layer's n = 1 sum swings through zero (the acoustic part) within the
    run: the ratio is cut there, has not settled, and no hydro value is given."""
    from shearband.compare.spectroscopy import slowest_rate

    t_end = 3.0 / slowest_rate(0.18, 0.9054, 12.0)  # the run length of shearband nonlinear
    for closures in nonlinear.CLOSURES:
        t, ratio = nonlinear.hydro_ratio(0.18, 12.0, 0.9054, closures, t_end, 0.3)
        assert t[-1] < 0.5 * t_end
        assert np.isfinite(ratio).all()
        with pytest.raises(ValueError, match=r"box_length 12\.0: .*not slaved"):
            nonlinear.settled_hydro_ratio((t, ratio), t_end, 12.0)


def test_nonlinear_command_refuses_a_tiny_box_before_running(tmp_path, capsys, monkeypatch):
    def no_runs(*args, **kwargs):
        raise AssertionError("the DEM ran")

    monkeypatch.setattr(nonlinear, "run_ensemble", no_runs)
    monkeypatch.setattr(nonlinear, "steady_temperature", no_runs)
    argv = ["nonlinear", "--area-fraction", "0.18", "--box-length", "12", "--replicas", "2",
            "--amplitude", "0.3", "--no-progress", "--out", str(tmp_path / "x.json")]  # fmt: skip
    assert main(argv) != 0
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1
    assert re.search(r"--box-length 12\.0: the layering hydrodynamics' n = 1 mode sum", err), err
    assert not (tmp_path / "x.json").exists()


@pytest.mark.slow
def test_nonlinear_command_runs_seeded_layers_and_from_runs_repeats_its_analysis(tmp_path):
    common = ["nonlinear", "--area-fraction", "0.18", "--box-length", "30", "--amplitude",
              "0.3", "--no-progress"]  # fmt: skip
    run = [*common, "--replicas", "2", "--seeded-time", "101", "--workers", "1",
           "--keep-runs", str(tmp_path / "runs"), "--out", str(tmp_path / "a.json")]  # fmt: skip
    assert main(run) == 0
    a = json.loads((tmp_path / "a.json").read_text())
    assert set(a["records"][0]) >= KEYS
    assert a["records"][0]["replicas"] == 2
    assert a["run"]["cpu_seconds_runs"] > 0
    assert a["run"]["options"]["replicas"] == 2
    again = [*common, "--from-runs", str(tmp_path / "runs"), "--out", str(tmp_path / "b.json")]
    assert main(again) == 0
    b = json.loads((tmp_path / "b.json").read_text())
    for key in KEYS:
        assert b["records"][0][key] == a["records"][0][key]
