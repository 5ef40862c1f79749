"""Exclusive locks: a second process is refused at once, naming the holder's pid."""

import os
import subprocess
import sys
import textwrap

import pytest

from shearband.io import ExclusiveLock, LockedError


def _try_in_child(target):
    code = textwrap.dedent(
        f"""
        from shearband.io import ExclusiveLock, LockedError
        try:
            with ExclusiveLock({str(target)!r}, "run directory"):
                print("got it")
        except LockedError as exc:
            print("refused:", exc)
        """
    )
    return subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout


def test_second_process_is_refused_with_the_holders_pid(tmp_path):
    with ExclusiveLock(tmp_path, "run directory"):
        out = _try_in_child(tmp_path)
    assert out.startswith("refused:") and f"pid {os.getpid()}" in out
    assert str(tmp_path) in out
    assert _try_in_child(tmp_path).startswith("got it")  # released on exit


def test_lock_beside_a_file_and_same_process_reentry_refused(tmp_path):
    target = tmp_path / "run.h5"
    with ExclusiveLock(target):
        assert (tmp_path / ".run.h5.lock").exists()
        with pytest.raises(LockedError, match="in use"):
            ExclusiveLock(target).acquire()


def test_killed_holder_leaves_no_stale_lock(tmp_path):
    code = (
        "import time; from shearband.io import ExclusiveLock; "
        f"ExclusiveLock({str(tmp_path)!r}).acquire(); print('held', flush=True); time.sleep(60)"
    )
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "held"
    proc.kill()
    proc.wait()
    assert _try_in_child(tmp_path).startswith("got it")
