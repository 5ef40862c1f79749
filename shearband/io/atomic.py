"""Atomic outputs: a file appears under its name complete, or not at all.

Every result file of the package is written through :func:`atomic_output` (or the text and
JSON helpers built on it): the writer works on a temporary name in the same directory
(``.NAME.partial-PID.SUFFIX``, same suffix so that format-sniffing writers such as
matplotlib's ``savefig`` still work), which is flushed, ``fsync``-ed and renamed onto the
final name only when the writer finished without an exception.  A writer that fails leaves
an existing file of that name exactly as it was; its partial output is removed, or kept and
named in the error when ``keep_partial=True`` (for long runs whose partial output is worth
looking at).

A full file system is one error, :class:`NoSpaceError` ("no space left writing FILE"):
writers that know their size ask :func:`check_free_space` before they start (HDF5 cannot
recover from a failed write: the library is left in a state that crashes the process at
exit), and a writer that still runs out of space inside :func:`atomic_output` has its error
turned into a :class:`NoSpaceError` naming the final file.

Written by hand because the standard library has no atomic-file context manager; the
rename is :func:`os.replace`, atomic on POSIX within one file system.
"""

from __future__ import annotations

import contextlib
import errno
import logging
import os
import shutil
from collections.abc import Iterator
from pathlib import Path
from typing import Any

logger = logging.getLogger(__name__)

__all__ = [
    "NoSpaceError",
    "atomic_output",
    "check_free_space",
    "commit_partial",
    "is_no_space",
    "partial_name",
    "save_figure",
    "write_text_atomic",
]

#: Space kept free beyond a writer's own estimate (bytes): HDF5 metadata, file-system slack.
SPACE_MARGIN = 1 << 20

_NO_SPACE_ERRNOS = frozenset({errno.ENOSPC, errno.EDQUOT})


class NoSpaceError(OSError):
    """The file system holding ``path`` is full (or the user's quota is used up).

    ``str(exc)`` is ``"no space left writing PATH"`` and what is known of the need.
    """

    def __init__(self, path: str | os.PathLike, detail: str = "") -> None:
        self.path = os.fspath(path)
        self.detail = detail
        text = f"no space left writing {self.path}" + (f" ({detail})" if detail else "")
        super().__init__(errno.ENOSPC, text)

    def __str__(self) -> str:
        return str(self.strerror)

    def __reduce__(self) -> tuple:  # picklable across worker processes
        return (type(self), (self.path, self.detail))


def is_no_space(exc: BaseException | None) -> bool:
    """True if ``exc`` (or what caused it) is a full file system: ``ENOSPC``/``EDQUOT``, also
    as HDF5 reports it inside a message (``errno = 28``).
    """
    seen = 0
    while exc is not None and seen < 8:
        if isinstance(exc, OSError) and exc.errno in _NO_SPACE_ERRNOS:
            return True
        text = str(exc)
        if isinstance(exc, (OSError, RuntimeError)) and (
            f"errno = {errno.ENOSPC}," in text or "No space left on device" in text
        ):
            return True
        exc = exc.__cause__ or exc.__context__
        seen += 1
    return False


def _mb(n: float) -> str:
    return f"{n / 1e6:.3g} MB"


def check_free_space(path: str | os.PathLike, nbytes: float, what: str = "") -> None:
    """Refuse to start writing about ``nbytes`` bytes to ``path`` without room for them.

    Parameters
    ----------
    path : str or Path
        The file to be written (its nearest existing directory is asked).
    nbytes : float
        The writer's estimate of what it will add (bytes); :data:`SPACE_MARGIN` is added.
    what : str
        What is written, for the message.

    Raises
    ------
    NoSpaceError
        If the file system has less free space than ``nbytes + SPACE_MARGIN``.
    """
    d = Path(path).absolute().parent
    while not d.exists() and d != d.parent:
        d = d.parent
    try:
        free = shutil.disk_usage(d).free
    except OSError:  # pragma: no cover - a file system that does not say
        return
    if free < nbytes + SPACE_MARGIN:
        need = f"about {_mb(nbytes)} needed" + (f" for {what}" if what else "")
        raise NoSpaceError(path, f"{need}, {_mb(free)} free on {d}")


def partial_name(path: str | os.PathLike, tag: str | None = None) -> Path:
    """The temporary name ``path`` is written under (same directory, same suffix).

    ``.NAME.partial-TAG.SUFFIX`` with ``TAG`` the process id by default (what
    :func:`atomic_output` uses); an output written over several processes (a resumable DEM
    trajectory) passes a tag of its own, e.g. its run id.

    Parameters
    ----------
    path : str or Path
        The final file name.
    tag : str, optional
        The ``TAG`` of the name (default: the process id).

    Returns
    -------
    Path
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
    """Move a complete partial output onto its final name (``fsync``, then ``os.replace``).

    Parameters
    ----------
    partial : str or Path
        The complete temporary file (:func:`partial_name`).
    final : str or Path
        Its final name, replaced atomically if it exists.

    Returns
    -------
    Path
        ``final``.
    """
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
        if is_no_space(exc) and not isinstance(exc, NoSpaceError):
            raise NoSpaceError(final) from exc
        raise


def write_text_atomic(path: str | os.PathLike, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically; return the path.

    Parameters
    ----------
    path : str or Path
        The file name (its directory is created if missing).
    text : str
        The whole content.

    Returns
    -------
    Path
    """
    with atomic_output(path) as tmp, open(tmp, "w", encoding="utf-8") as fh:
        fh.write(text)
    return Path(path)


def save_figure(fig: Any, path: str | os.PathLike, *, dpi: int, format: str | None = None) -> Path:
    """Save the matplotlib figure ``fig`` to ``path`` atomically, then close it; return the path.

    The figure is closed (released by pyplot) whether or not the save succeeds.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure (made through pyplot).
    path : str or Path
        The file name (its directory is created if missing).
    dpi : int
        Resolution (dots per inch).
    format : str, optional
        The file format (``"png"``); by default matplotlib's choice for the name's suffix.

    Returns
    -------
    Path
    """
    import matplotlib.pyplot as plt  # deferred: loads matplotlib

    try:
        with atomic_output(path) as tmp:
            fig.savefig(tmp, dpi=dpi, format=format)
    finally:
        plt.close(fig)
    return Path(path)
