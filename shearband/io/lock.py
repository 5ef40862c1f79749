"""Exclusive locks: one process per run directory (and per DEM output/checkpoint pair).

A lock is an advisory ``flock`` on a small lock file; it is released by the kernel when its
holder exits, however it exits (``kill -9`` included), so there are no stale locks to clean
up.  The lock file holds the holder's process id, which the refusal names.  The holder
removes the lock file when it releases the lock (a killed holder leaves the file, which is
harmless: the next process takes the lock on it); a process that locked a file that was
removed meanwhile tries again on the new one, so two processes never both hold the lock.

``fcntl.flock`` is used directly (POSIX; the package runs on Linux and macOS) instead of a
third-party lock library because it needs nothing more than these few lines.
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import os
from pathlib import Path

__all__ = ["ExclusiveLock", "LockedError"]


class LockedError(ValueError):
    """Another live process holds the lock."""


class ExclusiveLock:
    """Hold an exclusive lock on ``target`` for the life of a ``with`` block.

    Parameters
    ----------
    target : str or Path
        What is locked: a directory (the lock file is ``target/.lock``) or a file name (the
        lock file is ``.NAME.lock`` beside it).
    what : str
        How to name the target in the refusal (e.g. ``"run directory"``).

    Raises
    ------
    LockedError
        On entering, if another process holds the lock: one line naming the target and the
        holder's pid.
    """

    def __init__(self, target: str | os.PathLike, what: str = "file") -> None:
        self.target = Path(target)
        self.what = what
        if self.target.is_dir():
            self.lock_path = self.target / ".lock"
        else:
            self.lock_path = self.target.with_name(f".{self.target.name}.lock")
        self._fd: int | None = None

    def acquire(self) -> ExclusiveLock:
        """Take the lock (non-blocking); see the class docstring."""
        self.lock_path.parent.mkdir(parents=True, exist_ok=True)
        while True:
            fd = os.open(self.lock_path, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as exc:
                holder = os.pread(fd, 64, 0).decode(errors="replace").strip() or "unknown"
                os.close(fd)
                if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                    raise LockedError(
                        f"{self.what} {self.target} is in use by another shearband process "
                        f"(pid {holder}); wait for it to finish or choose another"
                    ) from None
                raise
            if self._still_named(fd):
                break
            os.close(fd)  # its holder removed it before we locked it: lock the new file
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        self._fd = fd
        return self

    def _still_named(self, fd: int) -> bool:
        """True if ``fd`` is still the file under :attr:`lock_path`."""
        try:
            named = os.stat(self.lock_path)
        except FileNotFoundError:
            return False
        held = os.fstat(fd)
        return (named.st_dev, named.st_ino) == (held.st_dev, held.st_ino)

    def release(self) -> None:
        """Give the lock up and remove the lock file (removed while still locked)."""
        if self._fd is not None:
            if self._still_named(self._fd):
                with contextlib.suppress(FileNotFoundError):
                    os.unlink(self.lock_path)
            fcntl.flock(self._fd, fcntl.LOCK_UN)
            os.close(self._fd)
            self._fd = None

    def __enter__(self) -> ExclusiveLock:
        return self.acquire()

    def __exit__(self, *exc: object) -> None:
        self.release()
