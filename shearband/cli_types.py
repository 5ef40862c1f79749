"""Building blocks of the command line: the sub-command helper and the argument types.

:func:`add_command` adds a sub-command with its one-line help and its description from one
text.  The other functions are what ``type=`` of an ``add_argument`` call receives: each
turns one option's text into its value or raises :class:`argparse.ArgumentTypeError`, which
argparse prints as one usage line naming the option (``argument --snapshots: expected
comma-separated numbers, got 'a,b'``).  The module imports nothing heavy: every ``commands``
module's ``register`` uses it.
"""

from __future__ import annotations

import argparse
import inspect
from typing import Any

__all__ = ["add_command", "comma_floats"]


def add_command(subparsers: Any, name: str, text: str, **kwargs: Any) -> argparse.ArgumentParser:
    """Add the sub-command ``name`` with its help and description taken from one text.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        What :meth:`argparse.ArgumentParser.add_subparsers` returned.
    name : str
        The command's name (``shearband NAME``).
    text : str
        The command's one-line help (the first paragraph: the line ``shearband --help``
        lists), then, after a blank line, its description (``shearband NAME --help``; may be
        left out, then the CLI gives a plain one).  Indentation is removed as from a
        docstring (:func:`inspect.cleandoc`); the help formatter re-wraps the paragraphs.
    **kwargs
        Passed on to ``add_parser``.

    Returns
    -------
    argparse.ArgumentParser
        The command's parser.
    """
    head, _, rest = inspect.cleandoc(text).partition("\n\n")
    description = rest.strip() or None
    return subparsers.add_parser(
        name, help=" ".join(head.split()), description=description, **kwargs
    )


def comma_floats(text: str) -> list[float]:
    """The numbers of a comma-separated list (``"0,4.8"`` -> ``[0.0, 4.8]``).

    Empty items are skipped (``"1,,2,"`` -> ``[1.0, 2.0]``; ``""`` -> ``[]``); units are those
    of the option.

    Parameters
    ----------
    text : str
        The option's text.

    Returns
    -------
    list of float
        The numbers in their order.

    Raises
    ------
    argparse.ArgumentTypeError
        Naming the text, where an item is not a number.
    """
    try:
        return [float(v) for v in text.split(",") if v.strip()]
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got {text!r}") from exc
