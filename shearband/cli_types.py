"""Argument types of the command line: what ``type=`` of an ``add_argument`` call receives.

Each function turns one option's text into its value or raises
:class:`argparse.ArgumentTypeError`, which argparse prints as one usage line naming the option
(``argument --snapshots: expected comma-separated numbers, got 'a,b'``).  The module imports
nothing heavy: every ``commands`` module's ``register`` uses it.
"""

from __future__ import annotations

import argparse

__all__ = ["comma_floats"]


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
