"""The ``shearband dem`` command and ``shearband bench dem --accuracy``."""

import json

import numpy as np

from shearband.cli import main
from shearband.io import open_trajectory


def test_dem_command_writes_trajectory_and_resumes(tmp_path, capsys):
    out = tmp_path / "run.h5"
    ckpt = tmp_path / "run.npz"
    # L = 20: eps^2 = 0.01, so tau = 0.05 is t = 5 (2012 steps)
    args = ["dem", "--box-length", "20", "--n", "64", "--until-tau", "0.05"]
    args += ["--snapshots", "0,0.02", "--samples", "2", "--sample-every", "3"]
    args += ["--out", str(out), "--checkpoint", str(ckpt), "--no-progress", "--seed", "3"]
    assert main([*args, "--json"]) == 0
    diag = json.loads(capsys.readouterr().out)
    assert abs(diag["tau"] - 0.05) < 1e-5
    assert abs(diag["time"] - 5.0) < 1e-2
    with open_trajectory(out) as tr:
        assert len(tr) == 4
        assert list(tr.sample_groups) == [0, 0, 1, 1]
        assert tr.parameters["n"] == 64
        assert tr.parameters["seed"] == 3
    # resuming a finished run does nothing and reports the same state
    assert main(["dem", "--resume", str(ckpt), "--no-progress", "--json"]) == 0
    again = json.loads(capsys.readouterr().out)
    assert again["step"] == diag["step"]
    assert again["temperature"] == diag["temperature"]
    # the default output is a readable summary naming the files
    assert main(["dem", "--resume", str(ckpt), "--no-progress"]) == 0
    text = capsys.readouterr().out
    assert "reached step 2012" in text
    assert f"trajectory {out}: 4 frame(s)" in text
    assert f"checkpoint {ckpt}" in text


def test_dem_command_without_snapshots_writes_the_final_frame(tmp_path, capsys):
    out = tmp_path / "last.h5"
    args = ["dem", "--box-length", "20", "--n", "64", "--until-tau", "0.01", "--no-progress"]
    assert main([*args, "--out", str(out), "--observables-every", "100"]) == 0
    assert "trajectory" in capsys.readouterr().out
    with open_trajectory(out) as tr:
        assert len(tr) == 1
        assert tr.steps[0] == int(round(1.0 / tr.parameters["dt"]))
        t = tr.observable("temperature")
        assert list(t.step) == list(range(0, tr.steps[0] + 1, 100))
        assert np.all(t.value > 0)


def test_dem_command_contact_law_options(tmp_path, capsys):
    out = tmp_path / "e.h5"
    args = ["dem", "--area-fraction", "0.2", "--n", "32", "--until-tau", "0.001"]
    args += ["--restitution", "0.7", "--out", str(out), "--no-progress"]
    assert main(args) == 0
    capsys.readouterr()
    assert abs(open_trajectory(out).parameters["restitution"] - 0.7) < 1e-12
    args = ["dem", "--area-fraction", "0.2", "--n", "32", "--until-tau", "0.001"]
    args += ["--kn", "400", "--etan", "0.5", "--out", str(out), "--no-progress"]
    assert main(args) == 1  # the output exists
    assert "pass --force to replace it" in capsys.readouterr().err
    assert main([*args, "--force"]) == 0
    capsys.readouterr()
    assert open_trajectory(out).parameters["k_n"] == 1600.0


def test_dem_command_reports_bad_input(tmp_path, capsys):
    assert main(["dem", "--n", "64", "--until-tau", "1", "--out", str(tmp_path / "x.h5")]) == 1
    assert "give --area-fraction or --box-length" in capsys.readouterr().err
    args = ["dem", "--area-fraction", "0.2", "--n", "64", "--until-tau", "1", "--dt", "1.0"]
    assert main([*args, "--out", str(tmp_path / "x.h5")]) == 1
    assert "dt = 1.0 is outside the valid range" in capsys.readouterr().err


def test_bench_accuracy_reports_small_errors(capsys):
    assert main(["bench", "dem", "--accuracy", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [round(r["dt_over_tc"], 3) for r in rows] == [0.1, 0.05, 0.02, 0.01]
    assert abs(rows[-1]["restitution_rel_error"]) < 2e-3
    assert abs(rows[-1]["contact_time_rel_error"]) < 1e-2
