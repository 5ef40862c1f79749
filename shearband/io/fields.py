"""Field files: py-pde ``FileStorage`` with one metadata block, written by every producer.

Every field result of the package (``shearband coarse``, the scene stages, ``shearband
tdgl``) is a py-pde ``FileStorage``: a series of ``ScalarField``/``FieldCollection`` states
on one grid at a series of times, opened anywhere with ``pde.FileStorage(path)``.  Its
``info`` carries, besides what the producer adds, the same two entries in every file:

* ``units``: :data:`UNIT_SYSTEM`, the one statement of the paper's units;
* ``field_metadata``: a :class:`FieldMetadata` record (the quantities in the file with the
  unit of each, the time axis and its unit, the coordinates, the producer), read back with
  :func:`read_field_metadata`.

:func:`open_field_storage` opens a storage with that info (for a writer that streams states,
e.g. a py-pde tracker during a TDGL run); :func:`write_fields` writes fields a caller holds in
memory (atomically: the file is complete under its name or absent); :func:`read_fields` reads
one back.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .atomic import atomic_output, check_free_space
from .jsonfile import to_jsonable

if TYPE_CHECKING:
    import pde
    from pde.fields.base import FieldBase

__all__ = [
    "FIELD_METADATA_KEY",
    "QUANTITY_UNITS",
    "TIME_UNIT",
    "UNIT_SYSTEM",
    "UNLABELLED",
    "UNSTATED",
    "FieldMetadata",
    "FieldSeries",
    "open_field_storage",
    "read_field_metadata",
    "read_fields",
    "read_info",
    "write_fields",
]

#: The paper's units, stated as ``info["units"]`` in every field file.
UNIT_SYSTEM = (
    "paper units: mass m, length d, time 2d/U (velocities in U/2, temperature in U^2/4); "
    "tau = eps^2 t; (xi, zeta) = eps (x, y - L/2)"
)

#: Unit of the time axis of every field file (the times are the slow time ``tau``).
TIME_UNIT = "tau = eps^2 t, t in 2d/U"

#: The info key of the :class:`FieldMetadata` block.
FIELD_METADATA_KEY = "field_metadata"

#: Unit of each quantity (field label) the package writes.
QUANTITY_UNITS: dict[str, str] = {
    "nu": "1 (area fraction)",
    "u": "U/2",
    "w": "U/2",
    "theta": "U^2/4 (Eq. (cgtm): <|V|^2>/2)",
    "theta_bias": "1 (ratio)",
    "sigma_xx": "m U^2/(4 d^2)",
    "sigma_xy": "m U^2/(4 d^2)",
    "sigma_yy": "m U^2/(4 d^2)",
    "A": "1 (scaled TDGL amplitude)",
    "abarbar": "1 (scaled TDGL amplitude)",
}

#: Quantity name of a field without a label.
UNLABELLED = "field"

#: Unit recorded by :func:`write_fields` for a quantity :data:`QUANTITY_UNITS` does not know.
UNSTATED = "not stated: see info['quantity']"

_BOOKKEEPING = ("field_attributes", "data_length")


@dataclass(frozen=True)
class FieldMetadata:
    """What a field file holds: quantities and their units, time axis, producer.

    Parameters
    ----------
    quantities : tuple of str
        The field labels of one stored state, in order.
    units : tuple of str
        The unit of each quantity (same length as ``quantities``).
    source : str
        The producer (a command, a stage, an input file).
    coordinates : str, optional
        The grid's coordinates and their units (e.g. ``"x, y in d on [0, L)^2"``).
    time : str
        Name of the time axis (the storage's times).
    time_unit : str
        Unit of the time axis (:data:`TIME_UNIT`).
    unit_system : str
        The unit statement (:data:`UNIT_SYSTEM`).
    """

    quantities: tuple[str, ...]
    units: tuple[str, ...]
    source: str
    coordinates: str | None = None
    time: str = "tau"
    time_unit: str = TIME_UNIT
    unit_system: str = field(default=UNIT_SYSTEM)

    def __post_init__(self) -> None:
        q = tuple(str(x) for x in self.quantities)
        u = tuple(str(x) for x in self.units)
        if not q:
            raise ValueError("quantities is empty: a field file holds at least one quantity")
        if len(u) != len(q):
            raise ValueError(
                f"units has {len(u)} entries for {len(q)} quantities {q}: need one unit each"
            )
        object.__setattr__(self, "quantities", q)
        object.__setattr__(self, "units", u)

    @classmethod
    def for_field(
        cls,
        state: FieldBase,
        source: str,
        *,
        coordinates: str | None = None,
        units: Mapping[str, str] | None = None,
        strict: bool = True,
    ) -> FieldMetadata:
        """The metadata of files whose states look like ``state``.

        Parameters
        ----------
        state : FieldBase
            A ``ScalarField`` or ``FieldCollection``: its labels are the quantities (an
            unlabelled field is :data:`UNLABELLED`).
        source : str
            The producer.
        coordinates : str, optional
            The grid's coordinates.
        units : mapping, optional
            Units of labels that :data:`QUANTITY_UNITS` does not know, or overrides.
        strict : bool
            Refuse a quantity without a known unit (else it is recorded as
            :data:`UNSTATED`).

        Raises
        ------
        ValueError
            If ``strict`` and a quantity has no known unit.
        """
        import pde  # deferred: py-pde is heavy, loaded on first use

        parts = list(state) if isinstance(state, pde.FieldCollection) else [state]
        names = tuple(p.label or UNLABELLED for p in parts)
        table = {**QUANTITY_UNITS, **dict(units or {})}
        unknown = [n for n in names if n not in table]
        if unknown and strict:
            raise ValueError(
                f"no unit known for the quantities {unknown}: pass units={{name: unit}} "
                f"(known: {', '.join(sorted(table))})"
            )
        return cls(names, tuple(table.get(n, UNSTATED) for n in names), source, coordinates)

    def to_info(self) -> dict[str, Any]:
        """The two info entries of a field file: ``units`` and :data:`FIELD_METADATA_KEY`."""
        return {
            "units": self.unit_system,
            FIELD_METADATA_KEY: {
                "quantities": list(self.quantities),
                "units": dict(zip(self.quantities, self.units, strict=True)),
                "time": self.time,
                "time_unit": self.time_unit,
                "coordinates": self.coordinates,
                "source": self.source,
            },
        }

    @classmethod
    def from_info(cls, info: Mapping[str, Any]) -> FieldMetadata:
        """Read the block back from a file's info.

        Raises
        ------
        ValueError
            If the info has no metadata block (a file not written by this module).
        """
        block = info.get(FIELD_METADATA_KEY)
        if not isinstance(block, Mapping):
            raise ValueError(
                f"the info has no {FIELD_METADATA_KEY!r} block (keys: {sorted(info)}): "
                "not a field file of shearband.io.fields"
            )
        q = tuple(block["quantities"])
        return cls(
            quantities=q,
            units=tuple(block["units"][n] for n in q),
            source=str(block["source"]),
            coordinates=block.get("coordinates"),
            time=str(block["time"]),
            time_unit=str(block["time_unit"]),
            unit_system=str(info.get("units", UNIT_SYSTEM)),
        )


def _file_info(info: Mapping[str, Any], metadata: FieldMetadata) -> dict[str, Any]:
    """The producer's ``info`` with the metadata entries (which take precedence)."""
    if FIELD_METADATA_KEY in info:
        raise ValueError(f"info must not hold {FIELD_METADATA_KEY!r}: the writer sets it")
    return to_jsonable({**dict(info), **metadata.to_info()})


def open_field_storage(
    path: str | Path, metadata: FieldMetadata, info: Mapping[str, Any] | None = None
) -> pde.FileStorage:
    """A new py-pde ``FileStorage`` at ``path`` (truncated) whose info holds ``metadata``.

    For writers that stream states (``storage.tracker(...)`` in a py-pde run, or
    ``start_writing``/``append``); the caller closes it, and makes the file atomic
    (:func:`shearband.io.atomic_output`) if it needs to.

    Parameters
    ----------
    path : str or Path
        The ``.h5`` file.
    metadata : FieldMetadata
        The file's metadata block.
    info : mapping, optional
        Further info of the producer (made JSON-safe; py-pde drops what is not JSON).
    """
    import pde  # deferred: py-pde is heavy, loaded on first use

    return pde.FileStorage(path, info=_file_info(info or {}, metadata), write_mode="truncate")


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
        The file's info (quantity, units, metadata block, ...).
    """

    times: np.ndarray
    fields: list[FieldBase]
    info: dict[str, Any]

    def __len__(self) -> int:
        return len(self.fields)

    def collections(self) -> list[pde.FieldCollection]:
        """The entries of a file of several fields, as collections (``TypeError`` otherwise)."""
        import pde  # deferred: py-pde loads only when a field file is used

        out = [f for f in self.fields if isinstance(f, pde.FieldCollection)]
        if len(out) != len(self.fields):
            raise TypeError("this storage file holds single fields, not collections")
        return out

    @property
    def metadata(self) -> FieldMetadata:
        """The file's :class:`FieldMetadata` (``ValueError`` for a file without one)."""
        return FieldMetadata.from_info(self.info)


def write_fields(
    path: str | Path,
    fields: Sequence[FieldBase],
    times: Sequence[float] | np.ndarray,
    info: Mapping[str, Any],
    *,
    metadata: FieldMetadata | None = None,
    source: str | None = None,
    coordinates: str | None = None,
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
        Further info of the producer (made JSON-safe; py-pde drops what is not JSON); its
        ``units`` entry is replaced by :data:`UNIT_SYSTEM`.
    metadata : FieldMetadata, optional
        The metadata block; default :meth:`FieldMetadata.for_field` of the first field with
        ``source`` (default ``info["scene"]``, else ``"shearband"``) and ``coordinates``
        (a label without a known unit is recorded as :data:`UNSTATED`).

    Returns
    -------
    Path

    Examples
    --------
    >>> import tempfile
    >>> import numpy as np
    >>> from pathlib import Path
    >>> import pde
    >>> from shearband.io import read_fields, write_fields
    >>> grid = pde.CartesianGrid([[-1, 1]], 8, periodic=True)
    >>> nu = pde.ScalarField.from_expression(grid, "0.3 + 0.1 * cos(pi * x)", label="nu")
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = write_fields(Path(tmp) / "nu.h5", [nu, nu], [0.0, 1.5], {"quantity": "nu"})
    ...     series = read_fields(path)
    >>> len(series), series.times.tolist()
    (2, [0.0, 1.5])
    >>> series.metadata.quantities, series.metadata.time
    (('nu',), 'tau')
    >>> bool(np.array_equal(series.fields[1].data, nu.data))
    True
    """
    fields = list(fields)
    times = [float(t) for t in times]
    if not fields or len(fields) != len(times):
        raise ValueError(f"{len(fields)} fields for {len(times)} times: need as many, >= 1")
    if metadata is None:
        src = source if source is not None else str(info.get("scene", "shearband"))
        metadata = FieldMetadata.for_field(fields[0], src, coordinates=coordinates, strict=False)
    check_free_space(path, sum(f.data.nbytes for f in fields) + 64 * len(fields), "the fields")
    with atomic_output(path) as tmp:
        storage = open_field_storage(tmp, metadata, info)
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
    import pde  # deferred: py-pde is heavy, loaded on first use

    with pde.FileStorage(path, write_mode="readonly") as storage:
        info = dict(storage.info)
    for key in _BOOKKEEPING:
        info.pop(key, None)
    return info


def read_field_metadata(path: str | Path) -> FieldMetadata:
    """The :class:`FieldMetadata` of a field file (``ValueError`` naming it if it has none)."""
    try:
        return FieldMetadata.from_info(read_info(path))
    except ValueError as exc:
        raise ValueError(f"{path}: {exc}") from None


def read_fields(path: str | Path) -> FieldSeries:
    """Read a file written by :func:`write_fields` (or any py-pde ``FileStorage``).

    Examples
    --------
    >>> import tempfile
    >>> import numpy as np
    >>> from pathlib import Path
    >>> import pde
    >>> from shearband.io import read_fields, write_fields
    >>> grid = pde.CartesianGrid([[-1, 1]], 8, periodic=True)
    >>> nu = pde.ScalarField.from_expression(grid, "0.3 + 0.1 * cos(pi * x)", label="nu")
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = write_fields(Path(tmp) / "nu.h5", [nu, nu], [0.0, 1.5], {"quantity": "nu"})
    ...     series = read_fields(path)
    >>> len(series), series.times.tolist()
    (2, [0.0, 1.5])
    >>> series.metadata.quantities, series.metadata.time
    (('nu',), 'tau')
    >>> bool(np.array_equal(series.fields[1].data, nu.data))
    True
    """
    import pde  # deferred: py-pde is heavy, loaded on first use

    with pde.FileStorage(path, write_mode="readonly") as storage:
        fields: list[FieldBase] = [storage[k].copy() for k in range(len(storage))]  # type: ignore[misc]
        times = np.array(storage.times, dtype=float)
        info = dict(storage.info)
    for key in _BOOKKEEPING:
        info.pop(key, None)
    return FieldSeries(times, fields, info)
