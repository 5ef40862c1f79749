"""The user's path through the commands: what a new user types, as the README says it.

Each test is one point a user met: the TDGL command's default equation for the theory's own
coefficient files (and its hints in command-line words), the README's Commands-table TDGL
example, the mode analysis of a trajectory without a uniform series, the progress switch.
"""

from __future__ import annotations

import dataclasses
import json
import re
import shlex
from pathlib import Path

import h5py
import numpy as np
import pde
import pytest

from shearband.cli import main

README = Path(__file__).parents[1] / "README.md"


@pytest.fixture(scope="module")
def theory_files(tmp_path_factory):
    """``shearband coeffs --area-fraction NU --json`` at the three densities a user tries."""
    d = tmp_path_factory.mktemp("coeffs")
    files = {}
    for nu in ("0.18", "0.30", "0.35"):
        path = d / f"c{nu}.json"
        argv = ["coeffs", "--area-fraction", nu, "--json"]
        import contextlib
        import io

        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):
            assert main(argv) == 0
        path.write_text(buf.getvalue())
        files[nu] = path
    return files


def _tdgl(cpath, out, *extra):
    return ["tdgl", "--coeffs", str(cpath), "--grid", "8x8", "--until", "0.05",
            "--no-progress", "--out", str(out), *extra]  # fmt: skip


@pytest.mark.parametrize("nu", ["0.18", "0.30", "0.35"])
def test_tdgl_runs_the_theory_files_with_the_equation_their_regime_calls_for(
    theory_files, nu, tmp_path, capsys
):
    cpath = theory_files[nu]
    assert json.loads(cpath.read_text())["regime"] == "subcritical"
    out = tmp_path / "a.h5"
    assert main(_tdgl(cpath, out)) == 0, capsys.readouterr().err
    st = pde.FileStorage(out, write_mode="readonly")
    assert st.info["order"] == 5
    assert st.info["equation"] == "Eq. (hybrid_GL5_red)"
    assert "hybrid_GL5_red" in capsys.readouterr().out


def test_the_cubic_on_a_subcritical_file_is_refused_with_command_line_hints(
    theory_files, tmp_path, capsys
):
    out = tmp_path / "a.h5"
    assert main(_tdgl(theory_files["0.18"], out, "--order", "3")) == 1
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert "no bounded solution" in err
    assert "--order 5" in err
    assert "--allow-unbounded" in err
    assert "allow_unbounded=True" not in err
    assert "Traceback" not in err
    assert not out.exists()


def test_a_neither_record_is_refused_in_one_line_naming_the_flags(tmp_path, capsys):
    cpath = tmp_path / "n.json"
    cpath.write_text(json.dumps({"sigma_c": -0.1, "D": 0.1, "beta_bar": 0.5, "gamma_bar": 1.0,
                                 "eps": 0.05, "regime": "neither"}))  # fmt: skip
    out = tmp_path / "a.h5"
    assert main(_tdgl(cpath, out)) == 1
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert "'neither'" in err
    assert "--order" in err
    assert "--allow-unbounded" in err
    assert "allow_unbounded=True" not in err
    # with the flags it names, it runs
    assert main(_tdgl(cpath, out, "--order", "5", "--allow-unbounded")) == 0


def _readme_tdgl_row() -> str:
    rows = [ln for ln in README.read_text().splitlines() if ln.startswith("| `shearband tdgl")]
    assert len(rows) == 1, rows
    return re.search(r"`(shearband tdgl[^`]*)`", rows[0]).group(1)


def test_the_readme_commands_table_tdgl_example_runs_on_the_coeffs_row_file(
    theory_files, tmp_path, monkeypatch, capsys
):
    """The table's ``coeffs --area-fraction 0.18`` file with the table's ``tdgl`` line (its
    optional ``[...]`` parts left out; grid and end time made small: the rest as written)."""
    row = _readme_tdgl_row()
    assert "--coeffs c.json" in row
    argv = shlex.split(re.sub(r"\[[^\]]*\]", "", row))[1:]
    argv[argv.index("--grid") + 1] = "8x8"
    argv[argv.index("--until") + 1] = "0.05"
    monkeypatch.chdir(tmp_path)
    (tmp_path / "c.json").write_text(theory_files["0.18"].read_text())
    assert main([*argv, "--no-progress"]) == 0, capsys.readouterr().err
    out = argv[argv.index("--out") + 1]
    assert len(pde.FileStorage(tmp_path / out, write_mode="readonly")) > 1


@pytest.mark.slow
def test_the_readme_commands_table_tdgl_example_runs_as_written(
    theory_files, tmp_path, monkeypatch
):
    argv = shlex.split(re.sub(r"\[[^\]]*\]", "", _readme_tdgl_row()))[1:]
    monkeypatch.chdir(tmp_path)
    (tmp_path / "c.json").write_text(theory_files["0.18"].read_text())
    assert main([*argv, "--no-progress"]) == 0


# --------------------------------------------------------------------------------------
# modes on a trajectory of a few snapshots
# --------------------------------------------------------------------------------------
def _snapshot_trajectory(path, times):
    from shearband.io import Frame, H5MDWriter

    rng = np.random.default_rng(0)
    L = 10.0
    with H5MDWriter(path, 30, L, {"shear_velocity": 2.0, "mass": 1.0}) as w:
        for k, t in enumerate(times):
            w.append_frame(
                Frame(
                    positions=rng.uniform(0, L, (30, 2)),
                    velocities=rng.normal(size=(30, 2)),
                    box_length=L,
                    offset=(2.0 * t) % L,
                    tau=0.04 * t,
                    time=t,
                    step=int(round(t / 0.01)),
                    sample_group=k,
                )
            )
    return path


def test_modes_on_snapshots_says_how_to_record_a_uniform_series(tmp_path, capsys):
    traj = _snapshot_trajectory(tmp_path / "run.h5", [0.0, 120.0, 280.0, 500.0])
    assert main(["modes", str(traj), "--out", str(tmp_path / "m.json")]) == 1
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert "Traceback" not in err
    assert "not uniformly spaced" in err
    assert "--observables modes/layering" in err
    assert "--samples" in err  # the other way: frames at uniform times
    assert not (tmp_path / "m.json").exists()


# --------------------------------------------------------------------------------------
# progress bars: off from the command line, and never a change of a number
# --------------------------------------------------------------------------------------
def test_tdgl_no_progress_shows_no_bar_and_progress_changes_no_number(
    theory_files, tmp_path, capsys
):
    cpath = theory_files["0.30"]
    quiet, loud = tmp_path / "q.h5", tmp_path / "l.h5"
    args = ["--grid", "16x16", "--until", "1", "--dt", "0.001", "--order", "5"]
    assert main([*_tdgl(cpath, quiet), *args]) == 0
    assert "it/s" not in capsys.readouterr().err
    argv = [a for a in _tdgl(cpath, loud) if a != "--no-progress"]
    assert main([*argv, *args]) == 0
    assert "%|" in capsys.readouterr().err  # py-pde's bar, on by default
    with h5py.File(quiet) as fq, h5py.File(loud) as fl:
        np.testing.assert_array_equal(fq["data"][:], fl["data"][:])


def test_the_scene_tdgl_stage_passes_the_progress_switch_to_the_solver(monkeypatch, tmp_path):
    """``shearband run --no-progress`` (``StageContext.progress``) reaches py-pde's tracker."""
    import shearband.tdgl.run as run_module
    from shearband.scenes import StageResult, load_scene
    from shearband.scenes.graph import build_stages
    from shearband.scenes.results import StageContext
    from shearband.scenes.stages.tdgl import tdgl_stage
    from shearband.scenes.stages.theory import CoefficientSource

    class Seen(Exception):
        pass

    seen = []

    def spy(*args, **kwargs):
        seen.append(kwargs.get("progress"))
        raise Seen

    monkeypatch.setattr(run_module, "run_tdgl", spy)
    tiny = Path(__file__).parent / "scenes" / "tiny.toml"
    cfg = build_stages(load_scene(tiny), progress=False)["tdgl_theory"].config
    cfg = dataclasses.replace(cfg, initial="noise")
    ev = {"nu": [0.2, 0], "u": [0.1, 0], "w": [0, 0], "theta": [0, 0]}
    record = {"sigma_c": -0.4, "D": 0.1, "beta_bar": -1.0, "eps": 0.04, "nu0": 0.3,
              "regime": "supercritical", "q_c": 3.14159, "eigenvector": ev}  # fmt: skip
    src = StageResult("theory", CoefficientSource(record), tmp_path, "0" * 64, 0.0, False)
    for progress in (False, True):
        with pytest.raises(Seen):
            tdgl_stage(cfg, {"theory": src}, tmp_path, ctx=StageContext(progress=progress))
    assert seen == [False, True]


def test_the_readme_time_claim_of_the_default_run_says_idle_cores():
    """The quick run takes about a minute on two idle cores, several times that under load:
    a time claim without the machine's state does not hold for a user on a busy machine."""
    text = " ".join(README.read_text().split())
    claim = re.search(r"about a minute[^;)]*", text).group(0)
    assert "idle" in claim and "loaded" in claim, claim  # noqa: PT018
