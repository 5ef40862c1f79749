"""Path guards: nothing is overwritten silently, no output ever lands on an input, and an input
is a file that exists.

Every command calls :func:`check_output` for each file it is about to write, before it does
any work: an existing output is refused unless the user passed ``--force``; an output that is
one of the command's inputs (same resolved path, or same file by device and inode, e.g. a
hard link) is refused always, ``--force`` or not.  The error names the option and the path.
A reader calls :func:`check_input` before it opens a file: a missing file or a directory is
one error naming what the file is and its path.
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from pathlib import Path

__all__ = ["OutputError", "check_input", "check_output", "same_file"]


class OutputError(ValueError):
    """An output path that must not be written (exists, is an input, or is a directory)."""


def check_input(path: str | os.PathLike, what: str, *, error: type[Exception] = ValueError) -> Path:
    """``path`` as a Path, if it names an existing file.

    Parameters
    ----------
    path : str or Path
        The file a reader is about to open.
    what : str
        What the file is, for the messages (e.g. ``"checkpoint"``, ``"--coeffs file"``).
    error : exception type
        Raised (with a one-line message) where ``path`` exists but is not a file.

    Returns
    -------
    Path
        ``Path(path)``, unresolved.

    Raises
    ------
    FileNotFoundError
        ``"{what} {path} does not exist"``.
    error
        ``"{what} {path} is not a file"`` (e.g. a directory).
    """
    p = Path(path)
    if not p.exists():
        raise FileNotFoundError(f"{what} {p} does not exist")
    if not p.is_file():
        raise error(f"{what} {p} is not a file")
    return p


def same_file(a: str | os.PathLike, b: str | os.PathLike) -> bool:
    """True if ``a`` and ``b`` name the same file (resolved path, or device and inode).

    Parameters
    ----------
    a, b : str or Path
        The two names (a missing file is the same only by its resolved path).

    Returns
    -------
    bool
    """
    pa, pb = Path(a), Path(b)
    if pa.resolve() == pb.resolve():
        return True
    try:
        sa, sb = pa.stat(), pb.stat()
    except OSError:
        return False
    return (sa.st_dev, sa.st_ino) == (sb.st_dev, sb.st_ino)


def check_output(
    path: str | os.PathLike,
    *,
    inputs: Iterable[str | os.PathLike | None] = (),
    force: bool = False,
    option: str = "--out",
    directory: bool = False,
) -> Path:
    """Refuse an output path that would overwrite something; return it as a Path.

    Parameters
    ----------
    path : str or Path
        The output the command will write.
    inputs : iterable of paths
        Every file the command reads (``None`` entries are skipped); the output may be
        none of them, whatever ``force`` says.
    force : bool
        Allow replacing an existing output (the user's ``--force``).
    option : str
        The option that named the output, for the message.
    directory : bool
        The output is a directory (then an existing *file* of that name is refused, and an
        existing directory is the caller's business, e.g. a run directory it resumes).

    Raises
    ------
    OutputError
        With one line naming the option and the path.
    """
    p = Path(path)
    for src in inputs:
        if src is not None and same_file(p, src):
            raise OutputError(
                f"{option} {p} is also an input of this command ({src}); "
                "an output never replaces an input, choose another name"
            )
    if directory:
        if p.exists() and not p.is_dir():
            raise OutputError(f"{option} {p} exists and is not a directory")
        return p
    if p.is_dir():
        raise OutputError(f"{option} {p} is a directory; give a file name")
    if p.exists() and not force:
        raise OutputError(f"{option} {p} exists; pass --force to replace it")
    return p
