"""The reliability audit, inputs part: hostile inputs, full disks, outputs and typos.

Each case runs a command line through :func:`shearband.cli.main` with the audit's harness
(:func:`tests.test_cli_audit.refused`: non-zero exit, one stderr line naming the option or
file, no traceback, no pre-existing file changed).  The full-disk cases run twice: with a
simulated ``ENOSPC`` (always) and on a small tmpfs (where this machine lets the test mount
one).
"""

from __future__ import annotations

import errno
import json
import os
import shutil
import subprocess
import sys
import uuid
from pathlib import Path

import numpy as np
import pytest

from shearband.cli import is_user_error, main
from tests.test_cli_audit import refused

_GOOD_COEFFS = {"sigma_c": 12.0, "D": 1.0, "beta_bar": -12.0, "eps": 0.01}
_DEM = ["dem", "--area-fraction", "0.2", "--n", "64", "--no-progress"]


@pytest.fixture
def workdir(tmp_path):
    """A working directory with a few pre-existing files the cases may name."""
    (tmp_path / "existing.txt").write_text("keep me\n")
    (tmp_path / "c.json").write_text(json.dumps(_GOOD_COEFFS))
    return tmp_path


@pytest.fixture(scope="module")
def mode_run(tmp_path_factory):
    """A short steady DEM run that recorded the layering-mode sums."""
    d = tmp_path_factory.mktemp("modes")
    rc = main(
        [*_DEM, "--until-tau", "0.2", "--observables-every", "20", "--observables"]
        + ["modes/layering", "--out", str(d / "steady.h5")]
    )  # fmt: skip
    assert rc == 0
    return d / "steady.h5"


def _copy_run(mode_run: Path, workdir: Path, name: str) -> Path:
    p = workdir / name
    shutil.copy(mode_run, p)
    return p


# --------------------------------------------------------------------------------------
# user errors are ValueError, the user's OSErrors and MemoryError; bugs keep a traceback
# --------------------------------------------------------------------------------------
def test_type_and_key_errors_are_bugs_not_user_errors():
    assert not is_user_error(TypeError("x"))
    assert not is_user_error(KeyError("x"))
    assert not is_user_error(OSError(errno.EIO, "I/O error"))
    assert is_user_error(ValueError("x"))
    assert is_user_error(FileNotFoundError("trajectory x.h5 does not exist"))
    assert is_user_error(PermissionError(errno.EACCES, "Permission denied", "x"))
    assert is_user_error(OSError(errno.ENOSPC, "No space left on device"))


def test_a_type_error_in_a_command_keeps_its_traceback(workdir, monkeypatch):
    import shearband.theory.commands as tc

    def broken(args):
        raise TypeError("a bug")

    monkeypatch.setattr(tc, "run_coeffs", broken)
    monkeypatch.chdir(workdir)
    with pytest.raises(TypeError, match="a bug"):
        main(["coeffs", "--area-fraction", "0.3"])


def test_a_wrongly_typed_coefficient_is_a_value_error_naming_the_file(workdir, capsys, monkeypatch):
    (workdir / "c.json").write_text(json.dumps({**_GOOD_COEFFS, "D": "1"}))
    refused(
        ["tdgl", "--coeffs", "c.json", "--grid", "8", "--until", "0.1", "--out", "a.h5"],
        r"--coeffs file c\.json: D must be a real number",
        workdir, capsys, monkeypatch,
    )  # fmt: skip


# --------------------------------------------------------------------------------------
# tracebacks that are now one line
# --------------------------------------------------------------------------------------
_SPEC = ["spectrum", "--area-fraction", "0.2", "--no-progress", "--out", "o.json"]
_BENCH = ["bench", "tdgl", "--no-cache-check", "--quick"]
TRACEBACK_CASES: list[tuple[list[str], str]] = [
    ([*_SPEC, "--box-length", "inf"], r"--box-length inf is outside the valid range \[10, inf\)"),
    ([*_SPEC, "--box-length", "30", "--seeded-time", "inf"], r"--seeded-time inf is outside"),
    ([*_BENCH, "--tau-end", "-1"], r"--tau-end -1\.0 is outside the valid range \(0, inf\)"),
    ([*_BENCH, "--le-tau-end", "0"], r"--le-tau-end 0\.0 is outside the valid range"),
    ([*_BENCH, "--grids", "x"], r"--grids 'x' must be comma-separated integers"),
    ([*_BENCH, "--steps-at-bound", "0"], r"--steps-at-bound 0 is outside"),
    (["bench", "dem", "--quick", "--sizes", "-5"], r"--sizes -5 is outside the valid range"),
    (["bench", "dem", "--quick", "--area-fractions", "0.95"], r"--area-fractions 0\.95 is outside"),
    (["bench", "dem", "--quick", "--area-fractions", "x"], r"--area-fractions 'x' must be comma"),
    (["bench", "coarse", "--grids", "x"], r"--grids 'x' must be comma-separated integers"),
]


@pytest.mark.parametrize(("argv", "expect"), TRACEBACK_CASES, ids=lambda v: " ".join(v))
def test_input_that_used_to_trace_back_is_one_line(argv, expect, workdir, capsys, monkeypatch):
    refused(argv, expect, workdir, capsys, monkeypatch)


def test_modes_refuses_zero_box_edges(mode_run, workdir, capsys, monkeypatch):
    import h5py

    p = _copy_run(mode_run, workdir, "edges0.h5")
    with h5py.File(p, "r+") as f:
        f["particles/all/box/edges"][...] = 0.0
    refused(
        ["modes", "edges0.h5", "--out", "o.json"],
        r"trajectory edges0\.h5: box edges \[0\. 0\.\] are outside the valid range \(0, inf\)",
        workdir, capsys, monkeypatch,
    )  # fmt: skip


def test_modes_refuses_a_malformed_layering_dataset(mode_run, workdir, capsys, monkeypatch):
    import h5py

    p = _copy_run(mode_run, workdir, "bad.h5")
    with h5py.File(p, "r+") as f:
        n = f["observables/modes/layering/value"].shape[0]
        del f["observables/modes/layering/value"]
        f["observables/modes/layering/value"] = np.zeros(n, complex)
    refused(
        ["modes", "bad.h5", "--out", "o.json"],
        r"bad\.h5: the recorded modes/layering series has shape \(\d+,\)",
        workdir, capsys, monkeypatch,
    )  # fmt: skip


def _nested(depth: int) -> str:
    return "[" * depth + "]" * depth


def test_deeply_nested_json_is_refused_naming_the_file(workdir, capsys, monkeypatch):
    (workdir / "deep.json").write_text(_nested(100_000))
    refused(
        ["coeffs", "--closures", "deep.json"],
        r"rheology file deep\.json .*nests too deep", workdir, capsys, monkeypatch,
    )  # fmt: skip
    refused(
        ["tdgl", "--coeffs", "deep.json", "--grid", "8", "--until", "1", "--out", "a.h5"],
        r"--coeffs file deep\.json .*nests too deep", workdir, capsys, monkeypatch,
    )  # fmt: skip


def test_deeply_nested_toml_is_refused_naming_the_file(workdir, capsys, monkeypatch):
    (workdir / "deep.toml").write_text(f'[scene]\nname = "x"\n[dem]\nn = {_nested(100_000)}\n')
    refused(
        ["run", "deep.toml", "--out", "r"], r"scene file deep\.toml: .*nest too deep",
        workdir, capsys, monkeypatch,
    )  # fmt: skip
    refused(
        ["run", "quick", "--set", f"dem.n={_nested(100_000)}", "--out", "r"],
        r"--set dem\.n: the value nests too deep", workdir, capsys, monkeypatch,
    )  # fmt: skip
    assert not (workdir / "r").exists()


def _rheology(points):
    return {"kind": "shearband rheology", "parameters": {"restitution": 0.9}, "points": points}


@pytest.mark.parametrize(
    ("points", "expect"),
    [
        ([], r"rheology file r\.json holds no points"),
        (
            [{"area_fraction": 0.2, "reduced": {"p": [1.0], "eta": [1, 0.1],
                                                "chi_coefficient": [1, 0.1]}}],
            r"rheology file r\.json: reduced\.p must be \[value, standard error\]",
        ),
    ],
)  # fmt: skip
def test_coeffs_refuses_a_rheology_file_without_usable_points(
    points, expect, workdir, capsys, monkeypatch
):
    (workdir / "r.json").write_text(json.dumps(_rheology(points)))
    refused(["coeffs", "--closures", "r.json"], expect, workdir, capsys, monkeypatch)


def test_a_d1_expression_that_overflows_in_the_run_is_refused_before_it(
    workdir, capsys, monkeypatch
):
    (workdir / "c.json").write_text(json.dumps({**_GOOD_COEFFS, "D1": "exp(700 + 1000*tau)"}))
    refused(
        ["tdgl", "--coeffs", "c.json", "--grid", "16x16", "--until", "2", "--no-progress"]
        + ["--out", "a.h5"],
        r"D1 = 1\.01\d*e\+304 at tau = 0 inside the run's range \[0, 2\]",
        workdir, capsys, monkeypatch,
    )  # fmt: skip
    assert not (workdir / "a.h5").exists()


def test_an_expression_coefficient_that_overflows_later_is_refused_on_its_range():
    from shearband.tdgl.time_coefficients import ExpressionCoefficient

    c = ExpressionCoefficient("exp(1000*tau)", "D1")
    c.check_range(0.0, 0.5, "D1")  # exp(500) ~ 1.4e217: fine
    with pytest.raises(ValueError, match=r"D1 = .* at tau = 0\.69\d* inside the run's range"):
        c.check_range(0.0, 2.0, "D1")
    with pytest.raises(ValueError, match="cannot be integrated"):
        c.integral(0.0, 2.0)


# --------------------------------------------------------------------------------------
# exit 0 with garbage: now refused
# --------------------------------------------------------------------------------------
def test_modes_refuses_an_all_nan_series(mode_run, workdir, capsys, monkeypatch):
    import h5py

    p = _copy_run(mode_run, workdir, "nan.h5")
    with h5py.File(p, "r+") as f:
        f["observables/modes/layering/value"][...] = np.nan
    refused(
        ["modes", "nan.h5", "--out", "o.json"],
        r"nan\.h5: the modes/layering series holds \d+ non-finite",
        workdir, capsys, monkeypatch,
    )  # fmt: skip
    assert not (workdir / "o.json").exists()


def test_modes_refuses_one_trajectory_given_three_times(mode_run, workdir, capsys, monkeypatch):
    _copy_run(mode_run, workdir, "steady.h5")
    os.link(workdir / "steady.h5", workdir / "link.h5")
    for argv in (
        ["modes", "steady.h5", "steady.h5", "steady.h5", "--out", "o.json"],
        ["modes", "steady.h5", "./link.h5", "other.h5", "--out", "o.json"],
    ):
        if "other.h5" in argv:
            _copy_run(mode_run, workdir, "other.h5")
        refused(
            argv, r"trajectory .*\.h5 is given twice \(also as steady\.h5\)",
            workdir, capsys, monkeypatch,
        )  # fmt: skip
    assert not (workdir / "o.json").exists()


def test_tdgl_refuses_a_grid_that_resolves_no_band(workdir, capsys, monkeypatch):
    for grid in ("2x2", "3", "3x64"):
        refused(
            ["tdgl", "--coeffs", "c.json", "--grid", grid, "--until", "1", "--out", "a.h5"],
            rf"--grid {grid}: need 1 or 2 sizes >= 4", workdir, capsys, monkeypatch,
        )  # fmt: skip


def test_tdgl_refuses_a_dt_above_the_recording_interval(workdir, capsys, monkeypatch):
    refused(
        ["tdgl", "--coeffs", "c.json", "--grid", "8", "--until", "1", "--dt", "0.5"]
        + ["--projection-times", "0.2", "0.4", "0.6", "--out", "a.h5"],
        r"--dt = 0\.5 is above the spacing of the projection times \(0\.2 tau\)",
        workdir, capsys, monkeypatch,
    )  # fmt: skip


def test_the_library_refuses_a_dt_that_repeats_the_recorded_times():
    from shearband.tdgl import TDGLCoefficients
    from shearband.tdgl.grid import default_grid
    from shearband.tdgl.run import initial_state, run_tdgl

    state = initial_state(default_grid((8,)), "noise", 1e-3, 0)
    coeffs = TDGLCoefficients.from_dict(_GOOD_COEFFS)
    with pytest.raises(ValueError, match=r"dt = 10 is above the run's length \(1 tau\)"):
        run_tdgl(coeffs, state, t_range=1.0, dt=10.0)
    with pytest.raises(ValueError, match=r"dt = 0\.2 is above the spacing of the projection"):
        run_tdgl(coeffs, state, t_range=1.0, dt=0.2, projection_times=[0.1, 0.2, 0.3])


def test_a_scene_tdgl_dt_that_repeats_the_recorded_times_is_refused_before_work(
    workdir, capsys, monkeypatch
):
    refused(
        ["run", "quick", "--set", "tdgl.dt=10", "--out", "r", "--no-progress"],
        r"tdgl\.dt: = 10 is above the spacing of the projection times \(0\.12 tau\)",
        workdir, capsys, monkeypatch,
    )  # fmt: skip
    assert not (workdir / "r" / "stages").exists()


def test_export_lammps_refuses_a_step_count_lammps_cannot_hold(workdir, capsys, monkeypatch):
    from importlib import resources

    text = (resources.files("shearband.scenes") / "quick.toml").read_text()
    assert "until_tau = 6.0" in text
    (workdir / "huge.toml").write_text(text.replace("until_tau = 6.0", "until_tau = 1e300", 1))
    refused(
        ["export-lammps", "huge.toml", "--out", "lmp"],
        r"dem\.until_tau = 1e\+300 \(2\.\d+e\+305 steps.*more than 1e308 particle-steps",
        workdir, capsys, monkeypatch,
    )  # fmt: skip
    assert not (workdir / "lmp").exists()


# --------------------------------------------------------------------------------------
# messages that name what is wrong
# --------------------------------------------------------------------------------------
_BIG = "99999999999999999999999"
MESSAGE_CASES: list[tuple[list[str], str]] = [
    ([*_DEM, "--until-tau", "0.001", "--seed", _BIG, "--out", "s.h5"], rf"seed = {_BIG} is out"),
    (
        ["spectrum", "--area-fraction", "0.2", "--box-length", "30", "--seed", _BIG]
        + ["--out", "o.json"],
        rf"--seed {_BIG} is outside the valid range \[0, \d+\]",
    ),
    (
        ["rheology", "--restitution", "0.9", "--area-fractions", "0.1", "--seeds", _BIG]
        + ["--out", "r.json", "--no-progress"],
        rf"seed {_BIG} is outside the valid range",
    ),
    (["run", "quick", "--set", f"dem.seed={_BIG[:20]}", "--out", "r"], r"dem\.seed: .* is outside"),
    (["bench", "dem", "--quick", "--sizes", "-5"], r"--sizes -5 is outside"),
    (["run", "bin.toml", "--out", "r"], r"scene file bin\.toml is not a text \(UTF-8 TOML\) file"),
    (["run", "adir.toml", "--out", "r"], r"scene file adir\.toml is a directory"),
    (["run", "adir", "--out", "r"], r"scene file adir is a directory"),
    (["coarse", "adir", "--out", "o.h5"], r"trajectory adir is a directory"),
    (["modes", "adir.h5", "--out", "o.json"], r"trajectory adir\.h5 is a directory"),
    (
        ["run", "quick", "--set", "theory.rheology=adir", "--out", "r"],
        r"theory\.rheology: .*adir is a directory, not a rheology file",
    ),
    (["sweep", "quick", "--workers", "0", "--out", "s", "--no-progress"], r"--workers 0 is out"),
]  # fmt: skip


@pytest.mark.parametrize(("argv", "expect"), MESSAGE_CASES, ids=lambda v: " ".join(v)[:80])
def test_the_message_names_the_option_or_file(argv, expect, workdir, capsys, monkeypatch):
    (workdir / "bin.toml").write_bytes(b"\x80\x81\x00binary")
    for d in ("adir", "adir.toml", "adir.h5"):
        (workdir / d).mkdir()
    refused(argv, expect, workdir, capsys, monkeypatch)
    for d in ("r", "s", "s.h5", "r.json", "o.json", "o.h5"):
        assert not (workdir / d).exists(), d


# --------------------------------------------------------------------------------------
# outputs: no overwrite without --force, checked before work
# --------------------------------------------------------------------------------------
def test_spectrum_keep_runs_refuses_existing_run_files(workdir, capsys, monkeypatch):
    (workdir / "kr").mkdir()
    (workdir / "kr" / "steady0.h5").write_text("an earlier run\n")
    base = ["spectrum", "--area-fraction", "0.2", "--box-length", "30", "--out", "o.json"]
    refused(
        [*base, "--keep-runs", "kr"], r"--keep-runs kr/steady0\.h5 exists; pass --force",
        workdir, capsys, monkeypatch,
    )  # fmt: skip
    refused(
        [*base, "--keep-runs", "existing.txt"], r"--keep-runs existing\.txt exists and is not a",
        workdir, capsys, monkeypatch,
    )  # fmt: skip


def test_bench_tdgl_refuses_a_plot_on_its_out_before_work(workdir, capsys, monkeypatch):
    refused(
        ["bench", "tdgl", "--out", "o.png", "--plot", "o.png"], r"--plot o\.png is also an input",
        workdir, capsys, monkeypatch,
    )  # fmt: skip
    refused(
        ["bench", "tdgl", "--out", "o.json", "--plot", "o.json"], r"--plot o\.json must end in",
        workdir, capsys, monkeypatch,
    )  # fmt: skip
    refused(
        ["bench", "tdgl", "--plot", "existing.txt"], r"--plot existing\.txt must end in \.png",
        workdir, capsys, monkeypatch,
    )  # fmt: skip


# --------------------------------------------------------------------------------------
# option typos: the sub-command's usage and a "did you mean"
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("argv", "usage", "hint"),
    [
        (["dem", "--are-fraction", "0.2"], "usage: shearband dem", "did you mean --area-fraction?"),
        (["bench", "tdgl", "--tau-ends", "1"], "usage: shearband bench tdgl", "--tau-end?"),
        (["modes", "x.h5", "--out", "o.json", "--discrad", "1"],
         "usage: shearband modes", "--discrad: did you mean --discard?"),
    ],
)  # fmt: skip
def test_an_option_typo_shows_the_sub_command_usage_and_the_nearest_option(
    argv, usage, hint, capsys
):
    with pytest.raises(SystemExit) as info:
        main(argv)
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith(usage), err
    assert "unrecognized arguments" in err and hint in err, err  # noqa: PT018
    assert "usage: shearband [-h]" not in err


# --------------------------------------------------------------------------------------
# a full disk: one line, exit 1, nothing half-written that a later run accepts
# --------------------------------------------------------------------------------------
def _no_space(*args, **kwargs):
    raise OSError(errno.ENOSPC, "No space left on device")


def test_no_space_inside_an_atomic_output_names_the_final_file(tmp_path):
    from shearband.io import NoSpaceError, atomic_output

    target = tmp_path / "out.json"
    with pytest.raises(NoSpaceError, match=r"^no space left writing .*out\.json$"):  # noqa: PT012, SIM117
        with atomic_output(target) as tmp:
            tmp.write_text("part")
            _no_space()
    assert list(tmp_path.iterdir()) == []


def test_no_space_error_survives_a_trip_to_a_worker_process():
    import pickle

    from shearband.io import NoSpaceError

    exc = pickle.loads(pickle.dumps(NoSpaceError("/x/t.h5", "1 MB needed")))
    assert str(exc) == "no space left writing /x/t.h5 (1 MB needed)"
    assert exc.errno == errno.ENOSPC


def _full_disk(monkeypatch, free: int = 1000) -> None:
    """Make every free-space check see ``free`` bytes."""
    import shutil as sh

    real = sh.disk_usage

    def usage(path):
        u = real(path)
        return type(u)(u.total, u.total - free, free)

    monkeypatch.setattr("shearband.io.atomic.shutil.disk_usage", usage)


@pytest.mark.parametrize(
    "argv",
    [
        [*_DEM, "--until-tau", "0.01", "--out", "t.h5"],
        ["tdgl", "--coeffs", "c.json", "--grid", "8", "--until", "0.1", "--out", "t.h5"],
    ],
    ids=["dem", "tdgl"],
)  # fmt: skip
def test_a_full_disk_is_one_line_and_leaves_no_finished_file(argv, workdir, capsys, monkeypatch):
    _full_disk(monkeypatch)
    expect = r"no space left writing .*t\.h5 \(about .* MB needed for .* MB free"
    refused(argv, expect, workdir, capsys, monkeypatch)
    assert not (workdir / "t.h5").exists()


def test_a_full_disk_in_coarse_is_one_line(mode_run, workdir, capsys, monkeypatch):
    _copy_run(mode_run, workdir, "steady.h5")
    _full_disk(monkeypatch)
    refused(
        ["coarse", "steady.h5", "--out", "f.h5", "--grid", "16", "--no-progress"],
        r"no space left writing f\.h5 \(about .* MB needed for the fields, .* MB free",
        workdir, capsys, monkeypatch,
    )  # fmt: skip
    assert not (workdir / "f.h5").exists()


def test_a_writer_that_hits_enospc_is_one_line(mode_run, workdir, capsys, monkeypatch):
    """What the free-space estimate missed: the write itself fails with ENOSPC."""
    import shearband.io.jsonfile as jf

    real = jf.write_text_atomic

    def fails(path, text):
        from shearband.io import atomic_output

        with atomic_output(path) as tmp:
            tmp.write_text(text[:10])
            _no_space()
        return real(path, text)

    monkeypatch.setattr(jf, "write_text_atomic", fails)
    _copy_run(mode_run, workdir, "steady.h5")
    refused(
        ["modes", "steady.h5", "--out", "o.json"],
        r"no space left writing o\.json$", workdir, capsys, monkeypatch,
    )  # fmt: skip
    assert not (workdir / "o.json").exists()
    assert [p.name for p in workdir.iterdir() if p.name.startswith(".o.")] == []


def _mount_tmpfs(path: Path, size: str) -> bool:
    if os.geteuid() != 0 or shutil.which("mount") is None:
        return False
    path.mkdir(parents=True, exist_ok=True)
    r = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(path)],
        capture_output=True,
    )
    return r.returncode == 0


@pytest.fixture
def small_disk(tmp_path):
    """A 2 MB tmpfs (skipped where mounting is not permitted)."""
    d = tmp_path / f"tmpfs-{uuid.uuid4().hex[:8]}"
    if not _mount_tmpfs(d, "2m"):
        pytest.skip("cannot mount a tmpfs here (needs root and mount permission)")
    try:
        yield d
    finally:
        subprocess.run(["umount", "-l", str(d)], capture_output=True)


def test_dem_on_a_real_full_disk_exits_1_with_one_line(small_disk):
    """A real ENOSPC in a separate process: no segmentation fault, one line, exit 1."""
    (small_disk / "filler").write_bytes(b"\0" * 900_000)
    r = subprocess.run(
        [sys.executable, "-m", "shearband", "dem", "--area-fraction", "0.2", "--n", "1024",
         "--until-tau", "0.05", "--snapshots", "0,0.025,0.05", "--samples", "5",
         "--out", "t.h5", "--no-progress"],
        cwd=small_disk, capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert r.returncode == 1, r.stderr
    assert len(lines) == 1 and "Traceback" not in r.stderr, r.stderr  # noqa: PT018
    assert "no space left writing" in lines[0] and "t.h5" in lines[0], lines[0]  # noqa: PT018
    assert not (small_disk / "t.h5").exists()


def test_hdf5_out_of_space_exits_1_not_with_a_crash(small_disk):
    """HDF5 itself hits ENOSPC (no estimate in the way): the CLI leaves with status 1."""
    script = (
        "import sys, numpy as np\n"
        "import shearband.cli as cli\n"
        "def cmd(args):\n"
        "    import h5py\n"
        "    from shearband.io import atomic_output\n"
        "    with atomic_output('big.h5') as tmp:\n"
        "        f = h5py.File(tmp, 'w')\n"
        "        ds = f.create_dataset('x', (0, 1000), maxshape=(None, 1000), chunks=(1, 1000))\n"
        "        for i in range(100000):\n"
        "            ds.resize(i + 1, axis=0); ds[i] = np.random.rand(1000)\n"
        "import argparse\n"
        "ns = argparse.Namespace(verbose=0, command='test', func=cmd)\n"
        "argparse.ArgumentParser.parse_known_args = lambda self, a=None, n=None: (ns, [])\n"
        "sys.exit(cli.main([]))\n"
    )
    r = subprocess.run(
        [sys.executable, "-c", script], cwd=small_disk, capture_output=True, text=True,
        timeout=120,
    )  # fmt: skip
    assert r.returncode == 1, (r.returncode, r.stderr[-2000:])
    assert "shearband test: error: no space left writing big.h5" in r.stderr, r.stderr[-2000:]
    assert not (small_disk / "big.h5").exists()
