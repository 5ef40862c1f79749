"""What a stage body receives and returns: its context and its typed, recordable result.

A stage body is ``func(cfg, inputs, wd, ctx) -> Output``: ``cfg`` its configuration (a
frozen dataclass of the stage's module: the part of the scene it reads, hashed), ``inputs``
the finished results of the stages it depends on, ``wd`` its own directory, ``ctx`` a
:class:`StageContext` (progress bars, the scene's name; not hashed).  ``Output`` is a frozen
dataclass deriving from :class:`StageOutput`: its JSON record (``stage.json``) is its
fields, files by their name in the stage directory, and it is rebuilt from that record by
the field types (a ``Path`` is the file in the directory, a ``float`` turns the JSON
``null`` back into NaN, a class with ``from_dict`` reads its dict).
"""

from __future__ import annotations

import dataclasses
import logging
import math
import types
import typing
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeVar

from .planner import StageResult

__all__ = [
    "CTX",
    "Inputs",
    "StageContext",
    "StageOutput",
    "input_value",
    "optional_input",
]

#: The finished results of a stage's dependencies, by stage name.
Inputs = Mapping[str, StageResult]

T = TypeVar("T", bound="StageOutput")

logger = logging.getLogger(__name__)


def _quiet(message: str) -> None:
    """The default :attr:`StageContext.say`: to the log only."""
    logger.info(message)


@dataclass(frozen=True)
class StageContext:
    """What a stage body may know besides its configuration; part of no hash.

    ``say`` takes the one-line decisions a stage announces while it runs (a kernel
    compilation, an equation it refused and what it runs instead); ``workers`` caps the local
    worker processes of a stage that farms out tasks (None: the machine's cores).
    """

    progress: bool = True  #: show progress bars
    scene: str = ""  #: the scene's name, written into the info of the field files
    say: Callable[[str], object] = _quiet  #: one-line announcements of the running stage
    workers: int | None = None  #: local worker processes (None: os.cpu_count())


#: The default context (progress bars on, no scene name).
CTX = StageContext()


@dataclass(frozen=True)
class StageOutput:
    """Base of the typed stage results (see the module docstring)."""

    def to_record(self) -> dict[str, Any]:
        """The JSON-safe record: every field, files by name."""
        return {f.name: _encode(getattr(self, f.name)) for f in dataclasses.fields(self)}

    @classmethod
    def from_record(cls: type[T], record: Mapping[str, Any], workdir: Path) -> T:
        """The result rebuilt from its record; files are in ``workdir``.

        Parameters
        ----------
        record : mapping
            The JSON record (:meth:`to_record`).
        workdir : Path
            The stage directory that holds the record's files.
        """
        hints = typing.get_type_hints(cls)
        wd = Path(workdir)
        return cls(
            **{
                f.name: _decode(hints[f.name], record[f.name], wd)
                for f in dataclasses.fields(cls)
                if f.init
            }
        )


def _encode(value: Any) -> Any:
    if isinstance(value, Path):
        return value.name
    to_dict = getattr(value, "to_dict", None)
    if callable(to_dict):
        return to_dict()
    if isinstance(value, Mapping):
        return {k: _encode(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_encode(v) for v in value]
    return value


def _decode(hint: Any, value: Any, wd: Path) -> Any:
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin in (typing.Union, types.UnionType):
        if value is None:
            return None
        kinds = [a for a in args if a is not type(None)]
        return _decode(kinds[0], value, wd) if len(kinds) == 1 else value
    if hint is Path:
        return wd / value
    if hint is float:
        return math.nan if value is None else float(value)
    if hint is int:
        return int(value)
    if origin is list:
        return [_decode(args[0], v, wd) for v in value]
    if origin is dict:
        return {k: _decode(args[1], v, wd) for k, v in value.items()}
    from_dict = getattr(hint, "from_dict", None)
    if isinstance(hint, type) and callable(from_dict):
        return from_dict(value)
    return value


def input_value(inputs: Inputs, name: str, kind: type[T]) -> T:
    """The typed value of dependency ``name`` (a ``TypeError`` if it is not a ``kind``).

    Parameters
    ----------
    inputs : Inputs
        The finished results of a stage's dependencies.
    name : str
        The dependency's stage name.
    kind : type
        The output class its value must be.
    """
    value = inputs[name].value
    if not isinstance(value, kind):
        raise TypeError(f"input {name!r} is a {type(value).__name__}, expected {kind.__name__}")
    return value


def optional_input(inputs: Inputs, name: str, kind: type[T]) -> T | None:
    """:func:`input_value`, or None if ``name`` is not among the inputs.

    Parameters
    ----------
    inputs : Inputs
        The finished results of a stage's dependencies.
    name : str
        The dependency's stage name.
    kind : type
        The output class its value must be.
    """
    return input_value(inputs, name, kind) if name in inputs else None
