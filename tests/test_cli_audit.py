"""The reliability audit: everything a user can type fails with one line, never a traceback.

Each case is a command line that must be refused.  The harness runs it through
:func:`shearband.cli.main` and asserts: a non-zero exit status, exactly one line on stderr that
names the argument or file at fault (``expect``, a regular expression), no traceback, and no
pre-existing file in the working directory changed.  The cases are grouped by the package that
owns them; each group's own test module may add set-up (files to refuse, hostile inputs).
"""

from __future__ import annotations

import hashlib
import re
from pathlib import Path

import pytest

from shearband.cli import main


def _snapshot(root: Path) -> dict[str, str]:
    return {
        str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(root.rglob("*"))
        if p.is_file()
    }


def refused(argv: list[str], expect: str, cwd: Path, capsys, monkeypatch) -> str:
    """Run ``argv`` in ``cwd``; assert the audit's four points; return the stderr line."""
    monkeypatch.chdir(cwd)
    before = _snapshot(cwd)
    capsys.readouterr()
    rc = main(argv)
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert rc != 0, f"{argv}: exit status 0"
    assert "Traceback" not in err, err
    assert len(lines) == 1, f"{argv}: stderr is not one line:\n{err}"
    assert re.search(expect, lines[0]), f"{argv}: {lines[0]!r} does not match {expect!r}"
    after = _snapshot(cwd)
    changed = {k for k in before if before[k] != after.get(k)}
    assert not changed, f"{argv} changed or removed pre-existing files {sorted(changed)}"
    return lines[0]


# --------------------------------------------------------------------------------------
# group: dem, coarse, lammps (trajectory I/O)   -- cases: (argv, expect)
# --------------------------------------------------------------------------------------
DEM_CASES: list[tuple[list[str], str]] = []

# --------------------------------------------------------------------------------------
# group: tdgl, theory (coefficients, solver)
# --------------------------------------------------------------------------------------
TDGL_CASES: list[tuple[list[str], str]] = []

# --------------------------------------------------------------------------------------
# group: scenes, sweep, plots, report
# --------------------------------------------------------------------------------------
SCENE_CASES: list[tuple[list[str], str]] = [
    (["run", "no-such-scene", "--out", "r"], "no-such-scene"),
    (["run", "quick", "--out", "existing.txt"], r"--out existing\.txt exists and is not a dir"),
    (["run", "quick", "--set", "dem.n=-5", "--out", "r"], r"dem\.n"),
    (["sweep", "no-such-scene", "--out", "s", "--no-progress"], "no-such-scene"),
    (["sweep", "quick", "--out", "existing.txt"], r"--out existing\.txt exists and is not a dir"),
    (["sweep", "quick", "--vary", "dem.n=-5,1024", "--out", "s"], r"dem\.n.*-5"),
    (["sweep", "quick", "--seeds", "0", "--out", "s"], r"seeds"),
]


def test_sweep_refusals_leave_no_sweep_directory(workdir, capsys, monkeypatch):
    """An unknown scene or a bad variant is rejected before any variant runs."""
    for argv in (
        ["sweep", "no-such-scene", "--out", "s", "--no-progress"],
        ["sweep", "quick", "--vary", "dem.n=-5,1024", "--out", "s"],
    ):
        refused(argv, "sweep", workdir, capsys, monkeypatch)
        assert not (workdir / "s").exists()


def test_sweep_refuses_to_overwrite_an_earlier_sweep(workdir, capsys, monkeypatch):
    (workdir / "s").mkdir()
    (workdir / "s" / "sweep.json").write_text("[]\n")
    refused(
        ["sweep", "quick", "--out", "s", "--no-progress"],
        r"--out s.*sweep\.json exists; pass --force",
        workdir,
        capsys,
        monkeypatch,
    )


def test_sweep_on_dask_without_distributed_names_the_extra(workdir, capsys, monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed -> error
    refused(
        ["sweep", "quick", "--dask", "tcp://127.0.0.1:8786", "--out", "s", "--no-progress"],
        r"--dask needs .*distributed.*shearband\[dask\]",
        workdir,
        capsys,
        monkeypatch,
    )
    assert not (workdir / "s").exists()


def test_run_into_a_directory_in_use_is_refused_naming_the_holder(workdir, capsys, monkeypatch):
    """A second `shearband run --out D` while another process holds D (here a stand-in
    holder process; tests/scenes/test_run_lock.py races two real runs)."""
    import subprocess
    import sys
    import time

    run_dir = workdir / "r"
    run_dir.mkdir()
    holder = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "import sys, time\n"
            "from shearband.io import ExclusiveLock\n"
            "with ExclusiveLock(sys.argv[1], 'run directory'):\n"
            "    print('locked', flush=True)\n"
            "    time.sleep(60)\n",
            str(run_dir),
        ],
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert holder.stdout.readline().strip() == "locked"
        t0 = time.perf_counter()
        refused(
            ["run", "quick", "--out", "r", "--no-progress"],
            rf"run directory r is in use by another shearband process \(pid {holder.pid}\)",
            workdir,
            capsys,
            monkeypatch,
        )
        assert time.perf_counter() - t0 < 10.0
    finally:
        holder.kill()
        holder.wait()


@pytest.fixture
def workdir(tmp_path):
    """A working directory with a few pre-existing files the cases may name."""
    (tmp_path / "existing.txt").write_text("keep me\n")
    (tmp_path / "not_json.json").write_text("{broken")
    (tmp_path / "fake.h5").write_bytes(b"not an hdf5 file")
    return tmp_path


@pytest.mark.parametrize(
    ("argv", "expect"),
    DEM_CASES + TDGL_CASES + SCENE_CASES,
    ids=lambda v: " ".join(v) if isinstance(v, list) else None,
)
def test_bad_input_is_refused_with_one_line(argv, expect, workdir, capsys, monkeypatch):
    refused(argv, expect, workdir, capsys, monkeypatch)


def test_the_harness_would_catch_a_silent_success(workdir, capsys, monkeypatch):
    with pytest.raises(AssertionError, match="exit status 0"):
        refused(["coeffs", "--area-fraction", "0.3"], "x", workdir, capsys, monkeypatch)
