"""The audit's bounds: absurd work sizes and scene names are refused up front, in one line.

Each case would, without its bound, run until memory or time ran out (or write outside the
run directory); here it must be refused before any work by the harness of
:mod:`tests.test_cli_audit` (non-zero exit, one stderr line naming the option or key, no
traceback, no pre-existing file changed), with the estimate and the limit in the message.
"""

from __future__ import annotations

import json
import time

import pytest

from shearband.cli import main
from tests.test_cli_audit import refused

#: A refusal is up front: well within this many seconds (a started run takes minutes).
UP_FRONT_SECONDS = 30.0

_RUN = ["run", "quick", "--out", "r", "--no-progress"]
SCENE_CASES: list[tuple[list[str], str]] = [
    (
        [*_RUN, "--set", "dem.n=1000000000"],
        r"dem\.n = 1000000000 .* needs about .* TiB of memory for the DEM state, over the "
        r"machine's memory of",
    ),
    (
        [*_RUN, "--set", "compare.history_points=100000000"],
        r"compare\.history_points = 100000000 gives 1e\+09 snapshot frames per DEM run, over "
        r"the limit of 100000",
    ),
    (
        [*_RUN, "--set", "compare.samples=1000000000"],
        r"compare\.samples = 1000000000 .* gives 2\.9e\+10 snapshot frames per DEM run, over "
        r"the limit of 100000",
    ),
    (
        [*_RUN, "--set", "dem.until_tau=1e9"],
        r"dem\.n = 1024 disks to dem\.until_tau = 1e\+09 .*needs 1\.1e\+18 particle-steps "
        r"\(about .* of CPU at 2e\+08 per CPU-s\), over the limit of 1e\+14 particle-steps",
    ),
    (
        [*_RUN, "--set", "tdgl.dt=1e-12"],
        r"tdgl\.dt = 1e-12 over tdgl\.until_tau = 24 gives 2\.4e\+13 TDGL steps, over the "
        r"limit of 1e\+08",
    ),
    (
        [*_RUN, "--set", "tdgl.until_tau=1e9"],
        r"tdgl\.dt = 0\.005 over tdgl\.until_tau = 1e\+09 gives 2e\+11 TDGL steps, over the "
        r"limit of 1e\+08",
    ),
    (
        [*_RUN, "--set", "tdgl.grid=[4096, 4096]"],
        r"tdgl\.grid = 4096x4096 gives 1\.68e\+07 cells, over the limit of 4194304",
    ),
    (
        [*_RUN, "--set", "tdgl.grid=[2048, 2048]", "--set", "tdgl.until_tau=1000"],
        r"tdgl\.grid = 2048x2048 x 200000 steps .* needs 1\.68e\+12 TDGL cell-steps \(about .* "
        r"of CPU at 2e\+06 per CPU-s\), over the limit of 1e\+12",
    ),
    (
        [*_RUN, "--set", "tdgl.projections=1000000000"],
        r"tdgl\.grid = 16x64 and tdgl\.projections .* needs about .* GiB of memory for the "
        r"TDGL run",
    ),
    (
        [*_RUN, "--set", "coarse.grid=100000"],
        r"coarse\.grid = 100000x100000 needs about .* GiB, over the memory budget of 2 GiB",
    ),
    # the scene name names the run directory: a plain name, never a path
    ([*_RUN, "--set", 'scene.name="../../x"'], r"scene\.name: = '\.\./\.\./x' is not a plain"),
    ([*_RUN, "--set", 'scene.name="/tmp/x"'], r"scene\.name: = '/tmp/x' is not a plain name"),
    ([*_RUN, "--set", 'scene.name=".hidden"'], r"scene\.name: = '\.hidden' is not a plain"),
    ([*_RUN, "--set", 'scene.name=""'], r"scene\.name: = '' is not a plain name"),
]

_SPEC = ["spectrum", "--area-fraction", "0.2", "--box-length", "30", "--no-progress"]
_RH = ["rheology", "--restitution", "0.905", "--no-progress", "--out", "rh.json"]
COMMAND_CASES: list[tuple[list[str], str]] = [
    (
        [*_SPEC, "--out", "o.json", "--replicas", "100000000"],
        r"--replicas 100000000 x 1 --amplitudes gives 1e\+08 runs, over the limit of 10000",
    ),
    (
        [*_SPEC, "--out", "o.json", "--seeded-time", "1e12"],
        r"--seeded-time\) of N = 229 disks needs 7\.37e\+17 particle-steps \(about .* of CPU "
        r"at 2e\+08 per CPU-s\), over the limit of 1e\+14",
    ),
    (
        ["spectrum", "--area-fraction", "0.2", "--box-length", "1e7", "--out", "o.json"],
        r"--box-length 1e\+07 at --area-fraction 0\.2 \(N = \d+ disks\) needs about .* of "
        r"memory for the DEM state, over the machine's memory",
    ),
    (
        [*_RH, "--area-fractions", "0.1:0.5:100000000"],
        r"--area-fractions 0\.1:0\.5:100000000 gives 100000000 area fractions, over the limit "
        r"of 10000 runs",
    ),
    (
        [*_RH, "--area-fractions", "0.1:0.5:5000"],
        r"--area-fractions 0\.1:0\.5:5000 x --seeds 0,1,2 gives 15000 runs, over the limit",
    ),
    (
        [*_RH, "--area-fractions", "0.1,0.2", "--n", "1000000000"],
        r"--n 1000000000 needs about .* GiB of memory for the DEM state",
    ),
    (
        [*_RH, "--area-fractions", "0.1,0.2", "--measure-strain", "1e9"],
        r"--measure-strain 1e\+09\) .* needs 2\.68e\+17 particle-steps .* over the limit of "
        r"1e\+14",
    ),
    (
        ["sweep", "quick", "--seeds", "1000000000", "--out", "s", "--no-progress"],
        r"seeds = 1000000000 gives 1e\+09 variants, over the limit of 10000",
    ),
    (
        ["sweep", "quick", "--vary", "dem.seed=1:1000:1", "--vary", "dem.n=1000:1100:1"]
        + ["--out", "s", "--no-progress"],
        r"1000 dem\.seed values x 101 dem\.n values x seeds = 1 gives 101000 variants",
    ),
    (
        ["sweep", "quick", "--vary", "dem.until_tau=10000:10100:100", "--seeds", "8"]
        + ["--out", "s", "--no-progress"],
        r"the sweep of 16 variants of scene 'quick' needs 1\.78e\+14 particle-steps .* over the "
        r"limit of 1e\+14",
    ),
    (
        ["sweep", "quick", "--vary", "scene.name=a/../../../x", "--out", "s", "--no-progress"],
        r"scene\.name: = 'a/\.\./\.\./\.\./x' is not a plain name",
    ),
]


@pytest.fixture
def workdir(tmp_path):
    """The audit's working directory (tests/test_cli_audit.py): files no case may change."""
    (tmp_path / "existing.txt").write_text("keep me\n")
    (tmp_path / "not_json.json").write_text("{broken")
    (tmp_path / "fake.h5").write_bytes(b"not an hdf5 file")
    return tmp_path


@pytest.mark.parametrize(
    ("argv", "expect"),
    SCENE_CASES + COMMAND_CASES,
    ids=lambda v: " ".join(v) if isinstance(v, list) else None,
)
def test_an_absurd_work_size_is_refused_up_front_with_its_estimate(
    argv, expect, workdir, capsys, monkeypatch
):
    t0 = time.perf_counter()
    refused(argv, expect, workdir, capsys, monkeypatch)
    assert time.perf_counter() - t0 < UP_FRONT_SECONDS
    for made in ("r", "s", "o.json", "rh.json", "rh.runs"):
        assert not (workdir / made).exists(), f"{argv} created {made}"


def test_a_scene_file_with_a_path_as_its_name_writes_nothing_outside_the_runs_directory(
    workdir, capsys, monkeypatch
):
    """``name = "../../x"`` in a scene file, run into the default ``$SHEARBAND_RUNS/<name>``."""
    runs = workdir / "a" / "b" / "runs"
    runs.mkdir(parents=True)
    monkeypatch.setenv("SHEARBAND_RUNS", str(runs))
    for name in ("../../x", str(workdir / "abs"), "x/../../y"):
        text = (workdir / "existing.txt").read_text()  # the harness checks it stays
        (workdir / "a" / "s.toml").write_text(
            f"[scene]\nname = {json.dumps(name)}\n[dem]\nn = 64\narea_fraction = 0.2\n"
        )
        refused(
            ["run", "a/s.toml", "--no-progress"],
            r"scene\.name: = .* is not a plain name of 1 to 64 letters, digits, '\.', '_' or "
            r"'-', starting with a letter or digit in a/s\.toml",
            workdir,
            capsys,
            monkeypatch,
        )
        assert (workdir / "existing.txt").read_text() == text
        assert sorted(p.name for p in workdir.iterdir()) == sorted(
            ["a", "existing.txt", "not_json.json", "fake.h5"]
        )
        assert not any(runs.iterdir())


def test_a_plain_scene_name_is_accepted(workdir, capsys, monkeypatch):
    monkeypatch.chdir(workdir)
    assert main(["run", "quick", "--set", 'scene.name="my_scene-2.v1"', "--plan"]) == 0


def test_the_tdgl_command_refuses_a_time_step_that_would_never_finish(workdir, capsys, monkeypatch):
    coeffs = {"sigma_c": 12.0, "D": 1.0, "beta_bar": -12.0, "eps": 0.01}
    (workdir / "c.json").write_text(json.dumps(coeffs))
    argv = ["tdgl", "--coeffs", "c.json", "--grid", "16", "--until", "200", "--no-progress"]
    refused(
        [*argv, "--dt", "1e-12", "--out", "a.h5"],
        r"dt = 1e-12 over t_range = 200 gives 2e\+14 TDGL steps, over the limit of 1e\+08",
        workdir,
        capsys,
        monkeypatch,
    )
    assert not (workdir / "a.h5").exists()


def test_spectrum_plan_prints_the_runs_and_their_cost_and_runs_nothing(
    workdir, capsys, monkeypatch
):
    monkeypatch.chdir(workdir)
    capsys.readouterr()
    assert main([*_SPEC, "--out", "o.json", "--plan", "--keep-runs", "kept"]) == 0
    out = capsys.readouterr().out
    assert "N = 229 disks, L = 30 d" in out
    assert "2 steady runs of" in out
    assert "8 seeded runs of" in out
    assert "10 runs, 6.93e+08 particle-steps, about 3.47 s of CPU at 2e+08" in out
    assert not (workdir / "o.json").exists()
    assert not (workdir / "kept").exists()


def test_spectrum_plan_particle_steps_are_the_runs_steps_times_n(workdir, capsys, monkeypatch):
    """The plan's total is N times the steps of the runs it lists (2 steady + R x A seeded)."""
    from shearband.compare.commands import check_spectrum_work
    from shearband.compare.spectroscopy import SpectrumSpec

    spec = SpectrumSpec(
        area_fraction=0.3, box_length=60.0, method="both", replicas=5, amplitudes=(0.2, 0.3),
        workers=1,
    )  # fmt: skip
    w = check_spectrum_work(spec)
    assert w["runs"] == 2 + 5 * 2
    plan = w["plan"]
    assert w["steady_steps"] == round(plan.steady_time / plan.dt)
    assert w["particle_steps"] == plan.n * (2 * w["steady_steps"] + 10 * w["seeded_steps"])


def test_rheology_plan_prints_the_cost_and_creates_no_work_directory(workdir, capsys, monkeypatch):
    monkeypatch.chdir(workdir)
    capsys.readouterr()
    assert main([*_RH, "--area-fractions", "0.05:0.60:12", "--plan"]) == 0
    out = capsys.readouterr().out
    assert "36 runs (12 area fractions x 3 seeds), N = 2048, 8.71e+10 particle-steps" in out
    assert "nothing run" in out
    assert not (workdir / "rh.json").exists()
    assert not (workdir / "rh.runs").exists()
