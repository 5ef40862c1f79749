"""Atomic outputs: a file appears under its name complete, or not at all.

Every result file of the package is written through :func:`atomic_output` (or the text and
JSON helpers built on it): the writer works on a temporary name in the same directory
(``.NAME.partial-PID.SUFFIX``, same suffix so that format-sniffing writers such as
matplotlib's ``savefig`` still work), which is flushed, ``fsync``-ed and renamed onto the
final name only when the writer finished without an exception.  A writer that fails leaves
an existing file of that name exactly as it was; its partial output is removed, or kept and
named in the error when ``keep_partial=True`` (for long runs whose partial output is worth
looking at).

Written by hand because the standard library has no atomic-file context manager; the
rename is :func:`os.replace`, atomic on POSIX within one file system.
"""

from __future__ import annotations

import contextlib
import logging
import os
from collections.abc import Iterator
from pathlib import Path

logger = logging.getLogger(__name__)

__all__ = ["atomic_output", "commit_partial", "partial_name", "write_text_atomic"]


def partial_name(path: str | os.PathLike, tag: str | None = None) -> Path:
    """The temporary name ``path`` is written under (same directory, same suffix).

    ``.NAME.partial-TAG.SUFFIX`` with ``TAG`` the process id by default (what
    :func:`atomic_output` uses); an output written over several processes (a resumable DEM
    trajectory) passes a tag of its own, e.g. its run id.
    """
    p = Path(path)
    return p.with_name(f".{p.stem}.partial-{os.getpid() if tag is None else tag}{p.suffix}")


def _fsync_file(path: Path) -> None:
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:  # pragma: no cover - e.g. a directory on an odd file system
        return
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def commit_partial(partial: str | os.PathLike, final: str | os.PathLike) -> Path:
    """Move a complete partial output onto its final name (``fsync``, then ``os.replace``)."""
    _fsync_file(Path(partial))
    os.replace(partial, final)
    return Path(final)


@contextlib.contextmanager
def atomic_output(path: str | os.PathLike, *, keep_partial: bool = False) -> Iterator[Path]:
    """Yield a temporary path to write ``path`` under; rename it onto ``path`` on success.

    Parameters
    ----------
    path : str or Path
        The final file name.  Its directory is created if missing.
    keep_partial : bool
        On failure keep the temporary file (its name is logged and attached to the
        exception as a note) instead of removing it.

    Yields
    ------
    Path
        The temporary name; the caller creates and writes that file (and closes it).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> with atomic_output(d / "a.txt") as tmp:
    ...     _ = tmp.write_text("done")
    >>> (d / "a.txt").read_text()
    'done'
    """
    final = Path(path)
    final.parent.mkdir(parents=True, exist_ok=True)
    tmp = partial_name(final)
    if tmp.exists():
        tmp.unlink()
    try:
        yield tmp
        if not tmp.exists():
            raise FileNotFoundError(f"the writer of {final} produced no file")
        commit_partial(tmp, final)
    except BaseException as exc:
        if tmp.exists():
            if keep_partial:
                msg = f"{final} was not written; the partial output is kept in {tmp}"
                logger.warning(msg)
                if hasattr(exc, "add_note"):
                    exc.add_note(msg)
            else:
                tmp.unlink()
        raise


def write_text_atomic(path: str | os.PathLike, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically; return the path."""
    with atomic_output(path) as tmp:
        with open(tmp, "w", encoding="utf-8") as fh:
            fh.write(text)
    return Path(path)
