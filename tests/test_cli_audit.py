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
_TDGL = ["tdgl", "--coeffs", "missing.json", "--out", "a.h5", "--no-progress"]
TDGL_CASES: list[tuple[list[str], str]] = [
    # the coefficient file (read after every command-line check)
    (["tdgl", "--coeffs", "fake.h5", "--out", "a.h5"], r"--coeffs file fake\.h5 is not valid JSON"),
    (["tdgl", "--coeffs", "not_json.json", "--out", "a.h5"], r"not_json\.json is not valid JSON"),
    (["tdgl", "--coeffs", "missing.json", "--out", "a.h5"], r"missing\.json does not exist"),
    (["tdgl", "--coeffs", "existing.txt", "--out", "a.h5"], r"existing\.txt is not valid JSON"),
    # numbers out of range (issue 11 section 6: --until inf was an OverflowError, --interval
    # nan named no argument)
    ([*_TDGL, "--until", "inf"], r"--until inf is outside the valid range \(0, inf\)"),
    ([*_TDGL, "--until", "nan"], r"--until nan is outside"),
    ([*_TDGL, "--until", "0"], r"--until 0\.0 is outside"),
    ([*_TDGL, "--interval", "nan"], r"--interval nan is outside the valid range"),
    ([*_TDGL, "--interval", "-1"], r"--interval -1\.0 is outside"),
    ([*_TDGL, "--dt", "inf"], r"--dt inf is outside"),
    ([*_TDGL, "--dt", "0"], r"--dt 0\.0 is outside"),
    ([*_TDGL, "--length", "nan"], r"--length nan is outside"),
    ([*_TDGL, "--amplitude", "0"], r"--amplitude 0\.0 is outside"),
    ([*_TDGL, "--tolerance", "nan"], r"--tolerance nan is outside"),
    ([*_TDGL, "--guard-interval", "nan"], r"--guard-interval nan is outside"),
    ([*_TDGL, "--guard-bound", "-1"], r"--guard-bound -1\.0 is outside"),
    ([*_TDGL, "--seed", "-1"], r"--seed -1 is outside the valid range \[0, inf\)"),
    ([*_TDGL, "--projection-times", "nan"], r"--projection-times nan is outside"),
    ([*_TDGL, "--until", "1", "--projection-times", "2"], r"--projection-times 2\.0 is outside"),
    ([*_TDGL, "--grid", "0"], r"--grid 0: need 1 or 2 sizes >= 2"),
    ([*_TDGL, "--grid", "8x8x8"], r"--grid 8x8x8: need 1 or 2 sizes"),
    ([*_TDGL, "--grid", "abc"], r"--grid 'abc' must look like 128x128"),
    ([*_TDGL, "--grid", "100000x100000"], r"--grid 100000x100000 has 10000000000 cells"),
    ([*_TDGL, "--solver", "nope"], r"--solver 'nope' is not a py-pde solver"),
    # a start state the guard would stop at once (it used to leave an empty file)
    ([*_TDGL, "--amplitude", "1e6"], r"--amplitude 1e\+06 .* above --guard-bound 1000"),
    # outputs: never replace silently, never an input
    (["tdgl", "--coeffs", "missing.json", "--out", "existing.txt"], r"--out existing\.txt exists"),
    (
        ["tdgl", "--coeffs", "not_json.json", "--out", "not_json.json", "--force"],
        r"--out not_json\.json is also an input",
    ),
    (["tdgl", "--coeffs", "missing.json", "--out", "."], r"--out \. is a directory"),
    # coeffs: help says --n-harm >= 3
    (["coeffs", "--n-harm", "2"], r"--n-harm 2 is outside the valid range \[3, inf\)"),
    (["coeffs", "--scan", "0.2:0.4:x"], r"--scan = '0\.2:0\.4:x' must be LO:HI or LO:HI:N"),
    (["coeffs", "--scan", "0.2:0.4:2"], r"N = 2 is outside the valid range \[3, inf\)"),
    (
        ["coeffs", "--scan", "0.2:0.4:3", "--output", "existing.txt"],
        r"--output existing\.txt exists",
    ),
    (["coeffs", "--area-fraction", "nan"], r"nu0 must be finite"),
    (["coeffs", "--eps", "inf"], r"eps must be finite"),
]

_GOOD_COEFFS = {"sigma_c": 12.0, "D": 1.0, "beta_bar": -12.0, "eps": 0.01}

#: tdgl cases that need a coefficient file ``c.json`` (written by the test below).
TDGL_FILE_CASES: list[tuple[dict, list[str], str]] = [
    ({**_GOOD_COEFFS, "beta_bar": 1.0}, [], r"c\.json|no bounded solution"),
    ({**_GOOD_COEFFS, "D1": "__import__('os').system('touch pwned')"}, [], r"c\.json: .*D1"),
    ({**_GOOD_COEFFS, "D2": "tau.__class__"}, [], r"c\.json: .*D2 .*attribute access"),
    ({**_GOOD_COEFFS, "D1": "x" * 2000}, [], r"c\.json: .*D1 .*2000 characters"),
    ({**_GOOD_COEFFS, "D": "1"}, [], r"c\.json: D must be a real number"),
    ({"sigma_c": 1.0}, [], r"c\.json: coefficient record lacks the required key 'D'"),
    ({**_GOOD_COEFFS, "tau_table": [0, 1], "D1_table": [1.0]}, [], r"c\.json: D1_table"),
]


@pytest.mark.parametrize(("record", "extra", "expect"), TDGL_FILE_CASES)
def test_bad_coefficient_files_are_refused_with_one_line(
    record, extra, expect, workdir, capsys, monkeypatch
):
    import json

    (workdir / "c.json").write_text(json.dumps(record))
    argv = ["tdgl", "--coeffs", "c.json", "--grid", "8", "--until", "0.1", "--no-progress"]
    refused([*argv, *extra, "--out", "a.h5"], expect, workdir, capsys, monkeypatch)
    assert not (workdir / "a.h5").exists() and not (workdir / "pwned").exists()


# --------------------------------------------------------------------------------------
# group: scenes, sweep, plots, report
# --------------------------------------------------------------------------------------
SCENE_CASES: list[tuple[list[str], str]] = [
    (["run", "no-such-scene", "--out", "r"], "no-such-scene"),
]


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
