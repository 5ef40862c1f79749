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
    assert out.startswith("refused:")
    assert f"pid {os.getpid()}" in out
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


def test_released_lock_leaves_no_lock_file(tmp_path):
    target = tmp_path / "run.h5"
    with ExclusiveLock(target):
        pass
    with ExclusiveLock(tmp_path, "run directory"):
        assert (tmp_path / ".lock").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == []


def test_a_lock_file_removed_between_open_and_lock_is_not_taken(tmp_path, monkeypatch):
    """The race of removing lock files: C opens the lock file, its holder A releases (and
    removes it), B locks a new file under the name, then C's flock succeeds on the removed
    file.  C must notice, try again on B's file, and be refused."""
    import shearband.io.lock as lock_module

    target = tmp_path / "run.h5"
    a = ExclusiveLock(target).acquire()
    b = ExclusiveLock(target)
    real_flock = lock_module.fcntl.flock
    raced = []

    def flock(fd, op):
        if not raced and op & lock_module.fcntl.LOCK_EX:
            raced.append(True)
            a.release()
            b.acquire()
        return real_flock(fd, op)

    monkeypatch.setattr(lock_module.fcntl, "flock", flock)
    with pytest.raises(LockedError, match=f"pid {os.getpid()}"):
        ExclusiveLock(target).acquire()
    assert raced
    b.release()
    assert not (tmp_path / ".run.h5.lock").exists()
