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
import copy
import errno
import importlib
import logging
import os
import re
import sys
import textwrap
from collections.abc import Iterator, Sequence

COMMAND_MODULES: tuple[str, ...] = (
    "shearband.dem.commands",
    "shearband.coarse.commands",
    "shearband.theory.commands",
    "shearband.tdgl.commands",
    "shearband.scenes.commands",
    "shearband.lammps.commands",
    "shearband.sweep.commands",
    "shearband.rheology.commands",
    "shearband.compare.commands",
    "shearband.stability.commands",
)

BENCH_MODULES: tuple[str, ...] = (
    "shearband.bench.dem",
    "shearband.bench.coarse",
    "shearband.bench.tdgl",
    "shearband.bench.spectrum",
)


#: Marks an option registered without help text (see :meth:`HelpFormatter._format_action`).
_NO_HELP = "\x00"

#: reST markup of the docstrings that serve as descriptions: ``literal``, :role:`target`.
_LITERAL = re.compile(r"``([^`]+)``")
_ROLE = re.compile(r":[a-z]+(?::[a-z]+)?:`~?([^`<]*?)(?:\s*<[^>]*>)?`")


def plain_text(text: str) -> str:
    """``text`` with its reST markup removed: ``x`` -> x, :mod:`a.b` -> a.b, :func:`~a.b` -> b.

    >>> plain_text("see :func:`~shearband.scenes.plan` and ``--out DIR``")
    'see plan and --out DIR'
    """

    def role(m: re.Match[str]) -> str:
        target = m.group(1).strip()
        return target.rsplit(".", 1)[-1] if m.group(0).count("`~") else target

    return _LITERAL.sub(r"\1", _ROLE.sub(role, text))


class HelpFormatter(argparse.HelpFormatter):
    """The one help formatter of every ``shearband`` command.

    Descriptions are plain text (reST markup removed, :func:`plain_text`), their paragraphs
    re-wrapped to the terminal (indented lines kept as they are); every option that takes a
    value shows its default (``(default: X)``, or says it is required) unless its help
    already names one.
    """

    def _fill_text(self, text: str, width: int, indent: str) -> str:
        paragraphs = re.split(r"\n\s*\n", textwrap.dedent(plain_text(text)).strip())
        out = []
        for par in paragraphs:
            lines = par.splitlines()
            if any(ln.startswith((" ", "\t", "|", "-", "*")) for ln in lines):
                out.append("\n".join(indent + ln for ln in lines))  # a list, table or block
            else:
                out.append(textwrap.fill(" ".join(lines), width, initial_indent=indent,
                                         subsequent_indent=indent))  # fmt: skip
        return "\n\n".join(out)

    def _format_action(self, action: argparse.Action) -> str:
        if not action.help and action.option_strings and action.nargs != 0:
            action = copy.copy(action)  # an option without help still shows its default
            action.help = _NO_HELP
        return super()._format_action(action)

    def _get_help_string(self, action: argparse.Action) -> str:
        text = "" if action.help == _NO_HELP else plain_text(action.help or "")
        if not action.option_strings or action.nargs == 0 or "default" in text.lower():
            return text
        if action.default is argparse.SUPPRESS:
            return text
        if action.required:
            note = "required"
        elif action.default is None or action.default == []:
            note = "default: not set"
        else:
            note = "default: %(default)s"
        return f"{text} ({note})" if text else f"({note})"


def _parsers(parser: argparse.ArgumentParser) -> Iterator[argparse.ArgumentParser]:
    """``parser`` and every sub-parser below it."""
    yield parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub in action.choices.values():
                yield from _parsers(sub)


def _register(module: str, sub: argparse._SubParsersAction) -> None:
    """Let ``module`` add its commands; one without a description gets a plain one.

    The description is the command module's docstring when the module adds only that
    command, else the command's one-line help.
    """
    before = set(sub.choices)
    mod = importlib.import_module(module)
    mod.register(sub)
    added = [n for n in sub.choices if n not in before]
    helps = {a.dest: a.help for a in sub._choices_actions}
    for name in added:
        parser = sub.choices[name]
        if parser.description:
            continue
        doc = mod.__doc__ if len(added) == 1 and mod.__doc__ else None
        line = helps.get(name) or ""
        parser.description = doc or (line[:1].upper() + line[1:] + "." if line else None)


def build_parser() -> argparse.ArgumentParser:
    """Build the full argument parser of the ``shearband`` command.

    Every parser of the tree uses :class:`HelpFormatter` (plain-text descriptions, defaults
    shown).
    """
    from . import __version__

    parser = argparse.ArgumentParser(
        prog="shearband",
        description="DEM, coarse graining and hybrid TDGL for sheared granular flow "
        "(paper units: mass m, length d, time 2d/U). Start with `shearband run` (the quick "
        "scene), `shearband scenes` (the packaged scenes) and `shearband COMMAND --help`.",
    )
    parser.add_argument("--version", action="version", version=f"shearband {__version__}")
    parser.add_argument("-v", "--verbose", action="count", default=0, help="more log output")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMAND_MODULES:
        _register(name, sub)
    bench = sub.add_parser(
        "bench",
        help="benchmark programs (run time against error)",
        description="Benchmark programs: `shearband bench NAME --help` for each.",
    )
    bench_sub = bench.add_subparsers(dest="bench", metavar="NAME")
    for name in BENCH_MODULES:
        _register(name, bench_sub)

    def bench_help(args: argparse.Namespace) -> int:
        bench.print_help()
        return 2

    bench.set_defaults(func=bench_help)
    for p in _parsers(parser):
        p.formatter_class = HelpFormatter
    return parser


def _subparser(parser: argparse.ArgumentParser, name: str) -> argparse.ArgumentParser | None:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return action.choices.get(name)
    return None


def refuse_unrecognized(
    parser: argparse.ArgumentParser, args: argparse.Namespace, extras: Sequence[str]
) -> None:
    """Exit (status 2) naming the unrecognized arguments with the usage of the command they
    were given to, and the nearest option of that command ("did you mean ...").

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The top-level ``shearband`` parser; the sub-command (and bench program) named in
        ``args`` is looked up in it, and its usage is printed.
    args : argparse.Namespace
        The arguments parsed so far (``command`` and ``bench`` choose the sub-parser).
    extras : sequence of str
        The arguments no parser recognized, as ``parse_known_args`` returned them.

    Raises
    ------
    SystemExit
        Always (status 2, through :meth:`argparse.ArgumentParser.error`).
    """
    import difflib

    target = parser
    for dest in ("command", "bench"):
        name = getattr(args, dest, None)
        sub = _subparser(target, name) if name else None
        if sub is None:
            break
        target = sub
    options = [s for a in target._actions for s in a.option_strings if s.startswith("--")]
    hints = []
    for word in extras:
        if word.startswith("-"):
            opt = word.split("=", 1)[0]
            near = difflib.get_close_matches(opt, options, n=1, cutoff=0.6)
            hints += [f"{opt}: did you mean {near[0]}?"] if near else []
    text = f"unrecognized arguments: {' '.join(extras)}"
    target.error(text + (f" ({'; '.join(hints)})" if hints else ""))


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``shearband`` command; returns the exit status."""
    parser = build_parser()
    args, extras = parser.parse_known_args(argv)
    if extras:
        refuse_unrecognized(parser, args, extras)
    logging.basicConfig(
        level=logging.WARNING - 10 * min(args.verbose, 2),
        format="%(levelname)s %(name)s: %(message)s",
    )
    func = getattr(args, "func", None)
    if func is None:
        parser.print_help()
        return 2
    from .interrupts import SignalLog, exit_status, sigterm_raises

    signals: SignalLog | None = None
    try:
        with sigterm_raises() as signals:  # SIGTERM stops the run like Ctrl-C
            status = func(args)
    except KeyboardInterrupt as exc:
        code = exit_status(exc, signals)
        what = "terminated" if code == 143 else "interrupted"
        if type(exc) is KeyboardInterrupt and str(exc):  # says where (e.g. the TDGL's tau)
            what += f" ({exc})"
        print(f"shearband {args.command}: {what}", file=sys.stderr)
        return code
    except USER_ERRORS as exc:
        if args.verbose >= 2 or not is_user_error(exc):
            raise
        print(f"shearband {args.command}: error: {one_line(exc)}", file=sys.stderr)
        _exit_if_hdf5_is_wedged(exc)
        return 1
    return int(status or 0)


#: Exceptions that may mean "bad input or a refused run", reported as one line on stderr (a
#: traceback with ``-vv``) when :func:`is_user_error` says so.  Anything else (``TypeError``,
#: ``KeyError``, ...) is a bug in shearband and keeps its traceback.
USER_ERRORS: tuple[type[BaseException], ...] = (ValueError, OSError, MemoryError)

#: The ``OSError`` numbers that are the user's: a missing or wrong path, no permission, a
#: full or read-only file system (any other ``OSError`` is reported with its traceback).
USER_ERRNOS: frozenset[int] = frozenset(
    getattr(errno, name)
    for name in ("ENOENT", "EACCES", "EPERM", "EEXIST", "EISDIR", "ENOTDIR", "ENOSPC",
                 "EDQUOT", "EROFS", "ENAMETOOLONG", "ELOOP", "EBUSY")
    if hasattr(errno, name)
)  # fmt: skip


_USER_OSERRORS = (
    FileNotFoundError, PermissionError, FileExistsError, IsADirectoryError, NotADirectoryError,
)  # fmt: skip


def is_user_error(exc: BaseException) -> bool:
    """True if ``exc`` is bad input or a refused run (printed as one line), not a bug.

    ``ValueError`` (validation, and the package's own error types derived from it), a
    ``MemoryError`` of a refused work size, a missing file, a wrong path or no permission
    (``FileNotFoundError``, ``PermissionError``, ...), and the other ``OSError`` cases of
    :data:`USER_ERRNOS` (a full or read-only file system), or one without a number that
    names its file.
    """
    from .io.atomic import is_no_space

    if isinstance(exc, (ValueError, MemoryError)) or is_no_space(exc):
        return True
    if isinstance(exc, _USER_OSERRORS):
        return True
    if isinstance(exc, OSError):
        return exc.errno in USER_ERRNOS or (exc.errno is None and bool(exc.filename))
    return False


def _exit_if_hdf5_is_wedged(exc: BaseException) -> None:
    """After HDF5 itself ran out of space, leave at once with status 1.

    The HDF5 library cannot close a file whose writes failed: at interpreter exit it
    crashes the process (a segmentation fault, exit 139) after the one-line message.  Only
    when HDF5 reported the full disk (its message carries ``errno = 28``) and h5py still
    holds a file open.
    """
    from .io.atomic import is_no_space

    h5py = sys.modules.get("h5py")
    if h5py is None or not is_no_space(exc) or "errno = 28" not in _chain_text(exc):
        return
    if h5py.h5f.get_obj_ids(types=h5py.h5f.OBJ_FILE):
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(1)


def _chain_text(exc: BaseException | None) -> str:
    parts: list[str] = []
    while exc is not None and len(parts) < 8:
        parts.append(str(exc))
        exc = exc.__cause__ or exc.__context__
    return " ".join(parts)


def one_line(exc: BaseException) -> str:
    """The message of ``exc`` on one line (file errors name their file)."""
    if isinstance(exc, OSError) and exc.filename is not None and exc.strerror:
        text = f"{exc.filename}: {exc.strerror}"
    else:
        text = str(exc) or type(exc).__name__
    return " ".join(part.strip() for part in text.splitlines() if part.strip())


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
