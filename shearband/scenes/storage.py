"""py-pde storage files of a run: every field result of a scene is one ``FileStorage``.

A stage writes a series of py-pde fields (a ``ScalarField`` or a ``FieldCollection`` on
its ``CartesianGrid``) at a series of times with :func:`write_fields`; anyone opens it with
``pde.FileStorage(path)`` (the times are the slow time ``tau``, the ``info`` names the
quantity, its units, the scene and the times).  The file appears complete under its name or
not at all (:func:`shearband.io.atomic_output`).  :func:`read_fields` reads one back into
memory.

Written here, small, because py-pde's storage writes through a simulation's trackers; a
stage has its fields already and only needs them on disk.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pde
from pde.fields.base import FieldBase

from ..io import atomic_output, check_free_space, to_jsonable

__all__ = ["UNITS", "FieldSeries", "read_fields", "read_info", "write_fields"]

#: The paper's units, stated in every field file of a run.
UNITS = (
    "paper units: mass m, length d, time 2d/U (velocities in U/2, temperature in U^2/4); "
    "tau = eps^2 t; zeta = eps (y - L/2) in [-1, 1)"
)


@dataclass(frozen=True)
class FieldSeries:
    """The fields of one storage file, in memory.

    Attributes
    ----------
    times : ndarray
        The times (``tau``) of the entries.
    fields : list of FieldBase
        One field (or collection) per time, all on one grid.
    info : dict
        The file's info (quantity, units, scene, ...).
    """

    times: np.ndarray
    fields: list[FieldBase]
    info: dict[str, Any]

    def __len__(self) -> int:
        return len(self.fields)

    def collections(self) -> list[pde.FieldCollection]:
        """The entries of a file of several fields, as collections (``TypeError`` otherwise)."""
        out = [f for f in self.fields if isinstance(f, pde.FieldCollection)]
        if len(out) != len(self.fields):
            raise TypeError("this storage file holds single fields, not collections")
        return out


def write_fields(
    path: str | Path,
    fields: Sequence[FieldBase],
    times: Sequence[float] | np.ndarray,
    info: Mapping[str, Any],
) -> Path:
    """Write ``fields`` at ``times`` as a py-pde ``FileStorage`` (atomically).

    Parameters
    ----------
    path : str or Path
        The ``.h5`` file.
    fields : sequence of FieldBase
        At least one field; all of one kind, on one grid.
    times : sequence of float
        The time of each field (``tau``), increasing.
    info : mapping
        Stored as the file's info (made JSON-safe; py-pde drops what is not JSON).

    Returns
    -------
    Path
    """
    fields = list(fields)
    times = [float(t) for t in times]
    if not fields or len(fields) != len(times):
        raise ValueError(f"{len(fields)} fields for {len(times)} times: need as many, >= 1")
    check_free_space(path, sum(f.data.nbytes for f in fields) + 64 * len(fields), "the fields")
    with atomic_output(path) as tmp:
        storage = pde.FileStorage(tmp, info=to_jsonable(dict(info)), write_mode="truncate")
        try:
            storage.start_writing(fields[0])
            for f, t in zip(fields, times, strict=True):
                storage.append(f, t)
            storage.end_writing()
        finally:
            storage.close()
    return Path(path)


def read_info(path: str | Path) -> dict[str, Any]:
    """The info of a storage file (without py-pde's own bookkeeping entries)."""
    with pde.FileStorage(path, write_mode="readonly") as storage:
        info = dict(storage.info)
    info.pop("field_attributes", None)
    info.pop("data_length", None)
    return info


def read_fields(path: str | Path) -> FieldSeries:
    """Read a file written by :func:`write_fields` (or any py-pde ``FileStorage``)."""
    with pde.FileStorage(path, write_mode="readonly") as storage:
        fields: list[FieldBase] = [storage[k].copy() for k in range(len(storage))]  # type: ignore[misc]
        times = np.array(storage.times, dtype=float)
        info = dict(storage.info)
    info.pop("field_attributes", None)
    info.pop("data_length", None)
    return FieldSeries(times, fields, info)
