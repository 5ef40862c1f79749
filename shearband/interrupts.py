"""Interrupts: SIGTERM is handled like Ctrl-C, and child interpreters never import from the cwd.

A batch scheduler or ``kill`` sends SIGTERM, whose default action ends the process at once:
its worker processes keep computing and its files stay half-done.  Inside
:func:`sigterm_raises` SIGTERM instead raises :class:`Terminated`, a ``KeyboardInterrupt``, so
every clean-up path written for Ctrl-C (``finally`` blocks, the task farm stopping its
workers, a stage left without its finished mark) runs for both.  The ``shearband`` command
exits with ``128 + signal number``: 130 after Ctrl-C, 143 after SIGTERM
(:func:`exit_status`).

:func:`safe_path_env` is the environment for a new Python interpreter that must not import
modules from the working directory (``PYTHONSAFEPATH``, Python >= 3.11): a ``python -c``
child puts the working directory first on ``sys.path``, so a stray ``numpy.py`` or
``multiprocessing.py`` there would run in it.
"""

from __future__ import annotations

import contextlib
import os
import signal
import threading
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field

__all__ = [
    "SignalLog",
    "Terminated",
    "exit_status",
    "safe_path_env",
    "sigterm_raises",
]


class Terminated(KeyboardInterrupt):
    """SIGTERM arrived (raised by the handler of :func:`sigterm_raises`)."""

    signum: int = int(signal.SIGTERM)


@dataclass
class SignalLog:
    """The signals :func:`sigterm_raises` saw (signal numbers, in order)."""

    received: list[int] = field(default_factory=list)

    @property
    def terminated(self) -> bool:
        """True if SIGTERM arrived."""
        return int(signal.SIGTERM) in self.received


@contextlib.contextmanager
def sigterm_raises() -> Iterator[SignalLog]:
    """Within the block, every SIGTERM raises :class:`Terminated` (as every Ctrl-C raises
    ``KeyboardInterrupt``).

    Only the main thread can install signal handlers; elsewhere the block runs unchanged.
    The previous handler is restored on exit.
    """
    log = SignalLog()
    if threading.current_thread() is not threading.main_thread():
        yield log
        return

    def handler(signum: int, frame: object) -> None:
        log.received.append(signum)
        raise Terminated(f"signal {signum} (SIGTERM)")

    old = signal.signal(signal.SIGTERM, handler)
    try:
        yield log
    finally:
        signal.signal(signal.SIGTERM, old)


def exit_status(exc: BaseException, log: SignalLog | None = None) -> int:
    """The exit status after an interrupt: 143 if SIGTERM ended the run, else 130 (SIGINT).

    Parameters
    ----------
    exc : BaseException
        The interrupt caught (a :class:`Terminated` means SIGTERM).
    log : SignalLog, optional
        The signals seen by :func:`sigterm_raises`; SIGTERM in it also counts.

    Returns
    -------
    int
        128 plus the signal number: 143 (SIGTERM) or 130 (SIGINT).
    """
    if isinstance(exc, Terminated) or (log is not None and log.terminated):
        return 128 + int(signal.SIGTERM)
    return 128 + int(signal.SIGINT)


def safe_path_env(base: Mapping[str, str] | None = None) -> dict[str, str]:
    """``base`` (default ``os.environ``) with ``PYTHONSAFEPATH=1``: a Python >= 3.11 started
    with it does not put the working directory (or a script's directory) on ``sys.path``.
    """
    env = dict(os.environ if base is None else base)
    env["PYTHONSAFEPATH"] = "1"
    return env
