"""The ``shearband`` command line.

Sub-commands live next to the code they drive: every module listed in
:data:`COMMAND_MODULES` defines ``register(subparsers)`` adding its commands,
and every module in :data:`BENCH_MODULES` adds a ``shearband bench NAME``
program.  Command modules import their heavy dependencies (numba, py-pde)
inside the command function, so ``shearband --help`` stays fast.  Every listed module is
imported as it is: one that fails to import is an error, never a command silently missing
(optional third-party packages are imported where a command needs them, with a message that
names the extra to install).
"""

from __future__ import annotations

import argparse
import importlib
import logging
import sys
from collections.abc import Sequence

COMMAND_MODULES: tuple[str, ...] = (
    "shearband.dem.commands",
    "shearband.coarse.commands",
    "shearband.theory.commands",
    "shearband.tdgl.commands",
    "shearband.scenes.commands",
    "shearband.lammps.commands",
    "shearband.sweep.commands",
    "shearband.rheology.commands",
    "shearband.modes.commands",
)

BENCH_MODULES: tuple[str, ...] = (
    "shearband.bench.dem",
    "shearband.bench.coarse",
    "shearband.bench.tdgl",
)


def build_parser() -> argparse.ArgumentParser:
    """Build the full argument parser of the ``shearband`` command."""
    from . import __version__

    parser = argparse.ArgumentParser(
        prog="shearband",
        description="DEM, coarse graining and hybrid TDGL for sheared granular flow "
        "(paper units: mass m, length d, time 2d/U).",
    )
    parser.add_argument("--version", action="version", version=f"shearband {__version__}")
    parser.add_argument("-v", "--verbose", action="count", default=0, help="more log output")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMAND_MODULES:
        importlib.import_module(name).register(sub)
    bench = sub.add_parser("bench", help="benchmark programs (run time against error)")
    bench_sub = bench.add_subparsers(dest="bench", metavar="NAME")
    for name in BENCH_MODULES:
        importlib.import_module(name).register(bench_sub)

    def bench_help(args: argparse.Namespace) -> int:
        bench.print_help()
        return 2

    bench.set_defaults(func=bench_help)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``shearband`` command; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    logging.basicConfig(
        level=logging.WARNING - 10 * min(args.verbose, 2),
        format="%(levelname)s %(name)s: %(message)s",
    )
    func = getattr(args, "func", None)
    if func is None:
        parser.print_help()
        return 2
    try:
        status = func(args)
    except KeyboardInterrupt:
        print(f"shearband {args.command}: interrupted", file=sys.stderr)
        return 130
    except USER_ERRORS as exc:
        if args.verbose >= 2:
            raise
        print(f"shearband {args.command}: error: {one_line(exc)}", file=sys.stderr)
        return 1
    return int(status or 0)


#: Exceptions that mean "bad input or a refused run", reported as one line on stderr (a
#: traceback with ``-vv``).  Anything else is a bug in shearband and keeps its traceback.
USER_ERRORS: tuple[type[BaseException], ...] = (ValueError, TypeError, OSError, MemoryError)


def one_line(exc: BaseException) -> str:
    """The message of ``exc`` on one line (file errors name their file)."""
    if isinstance(exc, OSError) and exc.filename is not None and exc.strerror:
        text = f"{exc.filename}: {exc.strerror}"
    else:
        text = str(exc) or type(exc).__name__
    return " ".join(part.strip() for part in text.splitlines() if part.strip())


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
