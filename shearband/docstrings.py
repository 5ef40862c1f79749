"""Shared parameter descriptions of the package's docstrings.

A parameter that many public functions take (the box side, the area fraction, the
restitution, ...) is described once, in :data:`DOCSTRING_REPLACEMENTS`; a docstring names the
parameter and its type as usual and puts the description's placeholder on the line below,
indented as a description is: in the Parameters section of ``f(area_fraction: float)`` the
line ``area_fraction : float`` is followed by the line ``{ARG_AREA_FRACTION}``.

:func:`fill_in_docstring` replaces each placeholder (a line holding only ``{NAME}``) by its
text, indented as the placeholder was, when the module is imported; the rendered ``__doc__``
is ordinary numpydoc.  This is py-pde's scheme (:func:`pde.tools.docstrings.fill_in_docstring`
and its ``{ARG_BOUNDARIES}``); py-pde's decorator reads only py-pde's own table and leaves an
unknown placeholder standing, so the package has this small equivalent with its own table,
which refuses an unknown placeholder.
"""

from __future__ import annotations

import re
import textwrap
from collections.abc import Callable
from typing import TypeVar

__all__ = ["DOCSTRING_REPLACEMENTS", "fill_in_docstring", "fill_in_text"]

F = TypeVar("F", bound=Callable[..., object])

#: Description of each shared parameter (units included), by placeholder name.
DOCSTRING_REPLACEMENTS: dict[str, str] = {
    "ARG_AREA_FRACTION": r"Base area fraction :math:`\nu_0` (dimensionless).",
    "ARG_RESTITUTION": "Normal restitution :math:`e` (dimensionless).",
    "ARG_BOX_LENGTH": "Side :math:`L` of the square box, in :math:`d`.",
    "ARG_PROGRESS": "Show a progress bar (tqdm).",
    "ARG_PNG_PATH": "The PNG file (written atomically).",
    "ARG_STAGE_DIR": "The stage's own directory (its files are written there).",
    "ARG_STAGE_CONTEXT": "Progress bars, announcements and worker cap (part of no hash).",
}

#: A placeholder: a line holding only ``{NAME}`` (upper-case letters, digits, underscores).
PLACEHOLDER = re.compile(r"^([ \t]*)\{([A-Z][A-Z0-9_]*)\}[ \t]*$", flags=re.MULTILINE)


def fill_in_text(doc: str, table: dict[str, str] | None = None) -> str:
    """Replace every placeholder line of ``doc`` by its text from ``table``.

    Parameters
    ----------
    doc : str
        A docstring with placeholder lines (``{NAME}`` alone on a line).
    table : dict of str to str, optional
        Text of each placeholder name (default :data:`DOCSTRING_REPLACEMENTS`).

    Returns
    -------
    str
        ``doc`` with each placeholder replaced by its text, indented as the placeholder was.

    Raises
    ------
    ValueError
        Naming the placeholder, where ``table`` has no text for it.
    """
    texts = DOCSTRING_REPLACEMENTS if table is None else table

    def text(m: re.Match[str]) -> str:
        name = m.group(2)
        if name not in texts:
            raise ValueError(
                f"docstring placeholder {{{name}}} is unknown (known: {', '.join(sorted(texts))})"
            )
        return textwrap.indent(textwrap.dedent(texts[name]).strip(), m.group(1))

    return PLACEHOLDER.sub(text, doc)


def fill_in_docstring(f: F) -> F:
    """Decorator filling in the placeholders of ``f``'s docstring (:func:`fill_in_text`).

    Parameters
    ----------
    f : callable
        The function or class whose ``__doc__`` holds placeholders; a missing docstring
        (``python -OO``) is left alone.

    Returns
    -------
    callable
        ``f`` itself, its ``__doc__`` filled in.

    Raises
    ------
    ValueError
        Naming the placeholder, where the table has no text for it (at import).
    """
    if f.__doc__:
        f.__doc__ = fill_in_text(f.__doc__)
    return f
