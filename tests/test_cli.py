"""The command line: help works and lists the benchmark group."""

import subprocess
import sys

from shearband.cli import main


def test_help_exits_cleanly(capsys):
    try:
        main(["--help"])
    except SystemExit as exc:
        assert exc.code == 0
    out = capsys.readouterr().out
    assert "bench" in out


def test_module_entry_point_runs():
    r = subprocess.run(
        [sys.executable, "-m", "shearband", "--version"], capture_output=True, text=True
    )
    assert r.returncode == 0 and "shearband" in r.stdout
