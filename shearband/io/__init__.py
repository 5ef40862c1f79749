"""Files in and out: the one layer every other package reads and writes through.

* :mod:`.frame` — :class:`Frame`, the one frame type (positions, velocities, ids, box,
  Lees-Edwards offset, step, time, tau, sample group);
* :mod:`.trajectory` — :class:`TrajectoryReader` (base class, registry by file suffix),
  :func:`open_trajectory`, :class:`TimeSeries`, the errors :class:`TrajectoryError` and
  :class:`FrameNotFoundError`;
* :mod:`.fields` — field files: py-pde ``FileStorage`` with one metadata block
  (:class:`FieldMetadata`, :func:`write_fields`, :func:`open_field_storage`,
  :func:`read_fields`, :func:`read_field_metadata`; py-pde is loaded on first use);
* :mod:`.h5md` — shearband's H5MD trajectory layout: :class:`H5MDWriter` (frames and
  observables time series) and :class:`H5MDReader` (loaded on first use: it imports h5py);
* :mod:`.atomic` — atomic outputs (complete under their name, or not at all);
* :mod:`.jsonfile` — the package's one JSON convention (complex as ``[re, im]``, non-finite
  as ``null``);
* :mod:`.outputs` — path guards (no silent overwrite, never an output on an input; an input
  is an existing file);
* :mod:`.lock` — exclusive locks (one process per run directory).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from .._lazy import load_export
from .atomic import (
    NoSpaceError,
    atomic_output,
    check_free_space,
    commit_partial,
    is_no_space,
    partial_name,
    save_figure,
    write_text_atomic,
)
from .fields import (
    UNIT_SYSTEM,
    FieldMetadata,
    FieldSeries,
    open_field_storage,
    read_field_metadata,
    read_fields,
    write_fields,
)
from .frame import Frame
from .jsonfile import dumps, read_json, to_jsonable, write_json
from .lock import ExclusiveLock, LockedError
from .outputs import OutputError, check_input, check_output, same_file
from .trajectory import (
    FrameNotFoundError,
    TimeSeries,
    TrajectoryError,
    TrajectoryReader,
    open_trajectory,
    register_reader,
)

if TYPE_CHECKING:  # the lazy exports below, for mypy and IDEs ("X as X": a re-export)
    from .h5md import H5MDReader as H5MDReader
    from .h5md import H5MDWriter as H5MDWriter
    from .h5md import new_run_id as new_run_id

_LAZY = {"H5MDReader": "h5md", "H5MDWriter": "h5md", "new_run_id": "h5md"}

__all__ = [
    "UNIT_SYSTEM",
    "ExclusiveLock",
    "FieldMetadata",
    "FieldSeries",
    "Frame",
    "FrameNotFoundError",
    "H5MDReader",
    "H5MDWriter",
    "LockedError",
    "NoSpaceError",
    "OutputError",
    "TimeSeries",
    "TrajectoryError",
    "TrajectoryReader",
    "atomic_output",
    "check_free_space",
    "check_input",
    "check_output",
    "commit_partial",
    "dumps",
    "is_no_space",
    "new_run_id",
    "open_field_storage",
    "open_trajectory",
    "partial_name",
    "read_field_metadata",
    "read_fields",
    "read_json",
    "register_reader",
    "same_file",
    "save_figure",
    "to_jsonable",
    "write_fields",
    "write_json",
    "write_text_atomic",
]


def __getattr__(name: str) -> Any:
    return load_export(globals(), _LAZY, name)


def __dir__() -> list[str]:
    return __all__
