"""The shared parameter descriptions (:mod:`shearband.docstrings`) are filled in everywhere."""

from __future__ import annotations

import importlib
import inspect
import pkgutil

import pytest

import shearband
from shearband.docstrings import DOCSTRING_REPLACEMENTS, PLACEHOLDER, fill_in_docstring

_OPTIONAL = {"mpi4py", "numba_mpi", "lammps", "dask", "distributed", "docutils"}


def _docs() -> list[tuple[str, str]]:
    """(name, docstring) of every module, class, function and method of the package."""
    found = []
    for info in pkgutil.walk_packages(shearband.__path__, prefix="shearband."):
        if info.name.endswith("__main__"):
            continue
        try:
            module = importlib.import_module(info.name)
        except ImportError as exc:  # pragma: no cover - an optional extra is missing
            if exc.name and exc.name.split(".")[0] in _OPTIONAL:
                continue
            raise
        found.append((info.name, module.__doc__ or ""))
        for name, obj in vars(module).items():
            if getattr(obj, "__module__", None) != info.name:
                continue
            found.append((f"{info.name}.{name}", getattr(obj, "__doc__", None) or ""))
            if inspect.isclass(obj):
                for attr, member in vars(obj).items():
                    func = getattr(member, "__func__", getattr(member, "fget", member))
                    doc = getattr(func, "__doc__", None)
                    if callable(func) and isinstance(doc, str):
                        found.append((f"{info.name}.{name}.{attr}", doc))
    return found


def test_no_placeholder_is_left_in_any_docstring():
    docs = _docs()
    assert len(docs) > 500  # the walk reached the package
    # shearband.docstrings shows a placeholder in its example, on purpose
    left = [n for n, doc in docs if PLACEHOLDER.search(doc) and n != "shearband.docstrings"]
    assert left == []


def test_a_placeholder_is_replaced_by_its_text_with_the_placeholder_indentation():
    @fill_in_docstring
    def f(box_length: float) -> None:
        """Do nothing.

        Parameters
        ----------
        box_length : float
            {ARG_BOX_LENGTH}
        """

    assert f.__doc__ is not None
    assert "\n            " + DOCSTRING_REPLACEMENTS["ARG_BOX_LENGTH"] + "\n" in f.__doc__
    assert "{" not in f.__doc__


def test_an_unknown_placeholder_raises_naming_it():
    with pytest.raises(ValueError, match=r"\{ARG_NO_SUCH_THING\} is unknown"):

        @fill_in_docstring
        def f() -> None:
            """Do nothing.

            {ARG_NO_SUCH_THING}
            """


def test_every_shared_description_is_a_sentence_and_a_quantity_states_its_units():
    for name, text in DOCSTRING_REPLACEMENTS.items():
        assert text[0].isupper(), name
        assert text.endswith("."), name
    for name in ("ARG_AREA_FRACTION", "ARG_RESTITUTION", "ARG_BOX_LENGTH"):
        text = DOCSTRING_REPLACEMENTS[name]
        assert "in :math:`d`" in text or "(dimensionless)" in text, name
