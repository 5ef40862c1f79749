"""shearband's trajectory files: the H5MD 1.1 layout, one writer and one reader.

Layout::

    /h5md                           attrs version=[1, 1]; groups author (name), creator
                                    (name="shearband", version)
    /particles/all/box              attrs dimension=2, boundary=["periodic", "periodic"],
                                    lees_edwards (where the shear boundary is described);
                                    dataset edges = [L, L]
    /particles/all/lees_edwards     the Lees-Edwards boundary: direction, normal,
                                    shear velocity and rate, offset (a hard link to
                                    /observables/lees_edwards_offset)
    /particles/all/position/{value,step,time}   (n_frames, N, 2), x, y in [0, L) (units d)
    /particles/all/velocity/{value,step,time}   lab-frame velocities (units U/2)
    /particles/all/id/{value,step,time}         (n_frames, N) int64, rows sorted by id
    /observables/tau/{value,step,time}                 tau = eps^2 t of each frame
    /observables/lees_edwards_offset/{value,step,time} offset s in [0, L) of each frame
    /observables/sample_group/{value,step,time}        snapshot-group index of each frame
    /observables/NAME/{value,step,time}         further time series (any value shape,
                                                complex allowed; NAME may hold "/", e.g.
                                                "modes/nu"), at their own step interval
    /parameters                     attrs: every run parameter, and run_id (k_n, eta_n
                                    also in U units: k_n_U_units, eta_n_U_units)
    /parameters/units               attrs: the unit of each dimensional parameter

The boundary, unit and U-unit metadata (what other H5MD tools read) are described in
:mod:`shearband.io.h5md_metadata`; files of earlier versions lack them and read as before.

The frame datasets are appended one frame at a time and the file is flushed after each
frame, so a file whose writer was killed stays readable: the reader uses the smallest
length over the frame datasets (and, per time series, over its three datasets).  Time
series are buffered and written at :meth:`H5MDWriter.flush` (called by the DEM before every
checkpoint), so a resumed run can cut them back to the rows its checkpoint counted.

The ``run_id`` attribute (a random hex string, or one the writer is given) names the run
that wrote the file: a DEM checkpoint records it and a resume refuses a file of another run.

The module is longer than 600 lines because the writer and the reader of one layout stay
together (each change of the layout touches both); the metadata blocks are in
:mod:`shearband.io.h5md_metadata`.
"""

from __future__ import annotations

import logging
import math
import os
import re
import uuid
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from .. import __version__, units
from ..docstrings import fill_in_docstring
from .atomic import check_free_space
from .frame import Frame
from .h5md_metadata import (
    _VALUE_UNITS,
    PARAMETER_UNITS,
    UNIT_SYMBOLS,
    UNITS,
    with_u_units,
    write_lees_edwards,
)
from .trajectory import TimeSeries, TrajectoryError, TrajectoryReader

logger = logging.getLogger(__name__)

__all__ = [
    "FRAME_OBSERVABLES",
    "PARAMETER_UNITS",
    "UNITS",
    "UNIT_SYMBOLS",
    "H5MDReader",
    "H5MDWriter",
    "new_run_id",
]

PARTICLES = "particles/all"
#: Per-frame particle elements under ``/particles/all``.
FRAME_ELEMENTS: tuple[str, ...] = ("position", "velocity", "id")
#: Per-frame time series under ``/observables`` (written with every frame).
FRAME_OBSERVABLES: tuple[str, ...] = ("tau", "lees_edwards_offset", "sample_group")

_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(/[A-Za-z_][A-Za-z0-9_]*)*$")


def new_run_id() -> str:
    """A fresh random run identity (32 hex digits)."""
    return uuid.uuid4().hex


def _series(group: h5py.Group, name: str, shape: tuple[int, ...], dtype: Any) -> h5py.Group:
    """Create the empty, growable ``value``/``step``/``time`` datasets of a time series
    (``time`` with its H5MD ``unit``; ``value`` with one where :data:`_VALUE_UNITS` names
    it).
    """
    g = group.create_group(name)
    row = int(np.prod(shape)) * np.dtype(dtype).itemsize if shape else 0
    rows = 256 if not shape else max(1, min(256, (64 * 1024) // max(row, 1)))
    g.create_dataset(
        "value", shape=(0, *shape), maxshape=(None, *shape), dtype=dtype, chunks=(rows, *shape)
    )
    g.create_dataset("step", shape=(0,), maxshape=(None,), dtype=np.int64, chunks=(256,))
    g.create_dataset("time", shape=(0,), maxshape=(None,), dtype=np.float64, chunks=(256,))
    g["time"].attrs["unit"] = UNITS["time"]
    unit = _VALUE_UNITS.get(g.name.lstrip("/"))
    if unit is not None:
        g["value"].attrs["unit"] = unit
    return g


def _attr_value(v: Any) -> Any:
    """A parameter value as an HDF5 attribute (lists of numbers as float arrays, lists of
    strings as string arrays, None as "none").
    """
    if isinstance(v, str):
        return v
    if isinstance(v, (list, tuple)):
        if v and all(isinstance(x, str) for x in v):
            return np.array(v, dtype=h5py.string_dtype())
        return np.asarray(v, dtype=np.float64)
    if v is None:
        return "none"
    return v


def _python_value(value: Any) -> Any:
    """An HDF5 attribute value as a plain (JSON-able) Python value."""
    if isinstance(value, bytes):
        return value.decode()
    if isinstance(value, np.ndarray):
        return [_python_value(v) for v in value.tolist()]
    if isinstance(value, (list, tuple)):
        return [_python_value(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value


def _series_names(f: h5py.File) -> list[str]:
    """Every ``/observables`` time series of an open file (groups holding ``value``)."""
    names: list[str] = []
    obs = f.get("observables")
    if obs is None:
        return names

    def visit(name: str, item: Any) -> None:
        if isinstance(item, h5py.Group) and "value" in item:
            names.append(name)

    obs.visititems(visit)
    return sorted(names)


def _series_length(g: h5py.Group) -> int:
    return int(min(g[d].shape[0] for d in ("value", "step", "time") if d in g))


@fill_in_docstring
class H5MDWriter:
    """Append-only writer of a trajectory file (module docstring), open until :meth:`close`.

    Parameters
    ----------
    path : str or Path
        The file to create (an existing one is replaced; callers decide whether that is
        allowed, see :func:`shearband.io.check_output`).
    n_particles : int
        Number of particles ``N``.
    box_length : float
        {ARG_BOX_LENGTH}
    parameters : mapping, optional
        Stored as ``/parameters`` attributes.
    run_id : str, optional
        Identity of the run (default: :func:`new_run_id`), stored as ``parameters.run_id``.

    Use :meth:`reopen` to continue a file after a kill.
    """

    def __init__(
        self,
        path: str | os.PathLike,
        n_particles: int,
        box_length: float,
        parameters: Mapping[str, Any] | None = None,
        *,
        run_id: str | None = None,
    ) -> None:
        self.path = Path(path)
        self.n_particles = int(n_particles)
        self.run_id = new_run_id() if run_id is None else str(run_id)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file = h5py.File(self.path, "w")
        self._create(float(box_length), dict(parameters or {}))
        self.n_frames = 0
        self._rows: dict[str, int] = {}
        self._pending: dict[str, tuple[list[Any], list[int], list[float]]] = {}
        self._file.flush()

    @classmethod
    def reopen(
        cls,
        path: str | os.PathLike,
        *,
        run_id: str | None,
        frames: int,
        observables: Mapping[str, int] | None = None,
    ) -> H5MDWriter:
        """Reopen a file to continue it: check its identity, cut it back to the counts given.

        Parameters
        ----------
        path : str or Path
            An existing file of this layout.
        run_id : str or None
            The identity the file must carry (``None``: not checked, for files of
            shearband 0.2 which carry none).
        frames : int
            Frames to keep (later ones are dropped: they are rewritten identically).
        observables : mapping of str to int, optional
            Rows to keep per time series; series not named keep no rows.

        Raises
        ------
        TrajectoryError
            If the file is unreadable, belongs to another run, or holds fewer frames or rows
            than asked for.
        """
        self = cls.__new__(cls)
        self.path = Path(path)
        try:
            self._file = h5py.File(self.path, "r+")
        except OSError as exc:
            raise TrajectoryError(
                f"trajectory {self.path} cannot be reopened (damaged or truncated HDF5 file: {exc})"
            ) from None
        try:
            f = self._file
            found = _python_value(f["parameters"].attrs.get("run_id", "none"))
            if run_id is not None and found != run_id:
                raise TrajectoryError(
                    f"trajectory {self.path} belongs to another run (run id {found}, the "
                    f"checkpoint expects {run_id}); refusing to continue it"
                )
            self.run_id = str(found) if run_id is None else run_id
            self.n_particles = int(f[f"{PARTICLES}/position/value"].shape[1])
            keep = {name: 0 for name in _series_names(f) if name not in FRAME_OBSERVABLES}
            for name, rows in (observables or {}).items():
                if name not in keep:
                    raise TrajectoryError(
                        f"trajectory {self.path} lacks the time series {name} its checkpoint "
                        "counted"
                    )
                keep[name] = int(rows)
            # check everything before cutting anything
            for g in self._frame_groups():
                self._check_rows(g, int(frames))
            for name, rows in keep.items():
                self._check_rows(f[f"observables/{name}"], rows)
            for g in self._frame_groups():
                self._truncate(g, int(frames))
            self._rows = {
                name: self._truncate(f[f"observables/{name}"], rows) for name, rows in keep.items()
            }
        except KeyError as exc:
            self._file.close()
            raise TrajectoryError(f"trajectory {self.path} lacks the H5MD group {exc}") from None
        except BaseException:
            self._file.close()
            raise
        self.n_frames = int(frames)
        self._pending = {}
        self._file.flush()
        return self

    # -- layout ---------------------------------------------------------------------------
    def _create(self, box_length: float, parameters: dict[str, Any]) -> None:
        f = self._file
        h5 = f.create_group("h5md")
        h5.attrs["version"] = np.array([1, 1], dtype=np.int64)
        h5.create_group("author").attrs["name"] = os.environ.get("USER", "shearband")
        creator = h5.create_group("creator")
        creator.attrs["name"] = "shearband"
        creator.attrs["version"] = __version__
        part = f.create_group(PARTICLES)
        box = part.create_group("box")
        box.attrs["dimension"] = 2
        box.attrs["boundary"] = np.array(["periodic", "periodic"], dtype=h5py.string_dtype())
        box.attrs["lees_edwards"] = f"/{PARTICLES}/lees_edwards"
        box.create_dataset("edges", data=np.array([box_length, box_length], dtype=np.float64))
        box["edges"].attrs["unit"] = UNITS["length"]
        h5.attrs["unit_symbols"] = UNIT_SYMBOLS
        n = self.n_particles
        _series(part, "position", (n, 2), np.float64)
        _series(part, "velocity", (n, 2), np.float64)
        _series(part, "id", (n,), np.int64)
        obs = f.create_group("observables")
        _series(obs, "tau", (), np.float64)
        offset = _series(obs, "lees_edwards_offset", (), np.float64)
        _series(obs, "sample_group", (), np.int64)
        write_lees_edwards(part, offset, box_length, parameters)
        par = f.create_group("parameters")
        for k, v in with_u_units(parameters).items():
            par.attrs[k] = _attr_value(v)
        par.attrs["run_id"] = self.run_id
        punits = par.create_group("units")
        for k in par.attrs:
            if k in PARAMETER_UNITS:
                punits.attrs[k] = PARAMETER_UNITS[k]

    def _frame_groups(self) -> list[h5py.Group]:
        f = self._file
        return [f[f"{PARTICLES}/{e}"] for e in FRAME_ELEMENTS] + [
            f[f"observables/{o}"] for o in FRAME_OBSERVABLES
        ]

    def _check_rows(self, g: h5py.Group, rows: int) -> None:
        for name in ("value", "step", "time"):
            ds = g[name]
            if ds.shape[0] < rows:
                raise TrajectoryError(
                    f"trajectory {self.path} holds {ds.shape[0]} rows in {ds.name}, fewer than "
                    f"the {rows} its checkpoint counted"
                )

    def _truncate(self, g: h5py.Group, rows: int) -> int:
        for name in ("value", "step", "time"):
            g[name].resize(rows, axis=0)
        return rows

    # -- writing --------------------------------------------------------------------------
    def append_frame(self, frame: Frame) -> None:
        """Append one frame (rows sorted by id, velocities required) and flush the file."""
        if frame.velocities is None:
            raise ValueError("a trajectory frame needs velocities")
        if frame.n != self.n_particles:
            raise ValueError(
                f"frame has {frame.n} particles, the trajectory {self.path} {self.n_particles}"
            )
        k = self.n_frames
        size = frame.positions.nbytes + frame.velocities.nbytes + 8 * frame.n + 256
        check_free_space(self.path, 2 * size, "a trajectory frame")
        values = (
            frame.positions,
            frame.velocities,
            frame.id,
            frame.tau,
            frame.offset,
            frame.sample_group,
        )
        for g, val in zip(self._frame_groups(), values, strict=True):
            for dsname, v in (("value", val), ("step", frame.step), ("time", frame.time)):
                ds = g[dsname]
                ds.resize(k + 1, axis=0)
                ds[k] = v
        self.n_frames = k + 1
        self.flush()

    def append_observable(self, name: str, value: Any, step: int, time: float) -> None:
        """Append one row to the time series ``/observables/NAME`` (buffered until flush).

        Parameters
        ----------
        name : str
            Series name, e.g. ``"temperature"`` or ``"modes/nu"`` (letters, digits, ``_``,
            ``/`` between parts); not one of :data:`FRAME_OBSERVABLES`.
        value : scalar or array
            The row; every row of a series has the shape and dtype of its first row
            (complex allowed).
        step : int
            Integration step.
        time : float
            Time ``t`` (:math:`2d/U`).
        """
        if name not in self._rows:
            if not isinstance(name, str) or not _NAME.match(name) or name in FRAME_OBSERVABLES:
                raise ValueError(
                    f"observable name {name!r} is not a valid series name (letters, digits, "
                    f"'_' and '/', not one of {', '.join(FRAME_OBSERVABLES)})"
                )
            if f"observables/{name}" not in self._file:
                arr = np.asarray(value)
                _series(self._file["observables"], name, arr.shape, arr.dtype)
            self._rows[name] = 0
        buf = self._pending.setdefault(name, ([], [], []))
        buf[0].append(np.asarray(value))
        buf[1].append(int(step))
        buf[2].append(float(time))
        self._rows[name] += 1

    @property
    def observable_rows(self) -> dict[str, int]:
        """Rows of each time series written so far (buffered rows included)."""
        return dict(self._rows)

    def flush(self) -> None:
        """Write the buffered time-series rows and flush the file to disk."""
        size = sum(
            sum(np.asarray(v).nbytes + 16 for v in rows[0]) for rows in self._pending.values()
        )
        if size:
            check_free_space(self.path, 2 * size, "the observables' rows")
        for name, (values, steps, times) in self._pending.items():
            if not steps:
                continue
            g = self._file[f"observables/{name}"]
            k0 = g["step"].shape[0]
            k1 = k0 + len(steps)
            for dsname, data in (("value", values), ("step", steps), ("time", times)):
                ds = g[dsname]
                ds.resize(k1, axis=0)
                ds[k0:k1] = np.asarray(data, dtype=ds.dtype)
        self._pending = {}
        self._file.flush()

    def close(self) -> None:
        """Flush and close the file."""
        f = getattr(self, "_file", None)
        if f is not None and f.id.valid:
            self.flush()
            f.close()

    def __enter__(self) -> H5MDWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class H5MDReader(TrajectoryReader):
    """Reader of shearband's H5MD layout (module docstring); the file stays open.

    Small per-frame arrays (steps, times, taus, offsets, sample groups) are read at once,
    particle data per frame.  A file whose writer was killed is read up to its last complete
    frame (a warning names the dataset lengths).

    Parameters
    ----------
    path : str or Path
        The ``.h5`` file.

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    TrajectoryError
        If it is not a readable HDF5 file (e.g. truncated) or lacks the layout.
    """

    suffixes = (".h5", ".hdf5", ".h5md")
    format = "H5MD"

    def __init__(self, path: str | os.PathLike) -> None:
        self.path = Path(path)
        if not self.path.exists():
            raise FileNotFoundError(f"trajectory {self.path} does not exist")
        try:
            self._file: h5py.File | None = h5py.File(self.path, "r", locking=False)
        except OSError as exc:
            raise TrajectoryError(
                f"trajectory {self.path} is not a readable HDF5 file (damaged or truncated?): {exc}"
            ) from None
        try:
            self._open()
        except BaseException:
            self.close()
            raise

    def _open(self) -> None:
        f = self._file
        assert f is not None
        try:
            part = f[PARTICLES]
            self._pos = part["position/value"]
            edges = np.asarray(part["box/edges"], dtype=float)
        except KeyError as exc:
            raise TrajectoryError(
                f"trajectory {self.path} lacks the H5MD group/dataset {exc}"
            ) from None
        if edges.shape != (2,) or not np.isclose(edges[0], edges[1]):
            raise TrajectoryError(f"trajectory {self.path}: box edges {edges} are not square")
        if not (math.isfinite(edges[0]) and edges[0] > 0):
            raise TrajectoryError(
                f"trajectory {self.path}: box edges {edges} are outside the valid range (0, inf) d"
            )
        self.box_length = float(edges[0])
        self._vel = part.get("velocity/value")
        self._ids = part.get("id/value")
        self.parameters: dict[str, Any] = (
            {k: _python_value(v) for k, v in f["parameters"].attrs.items()}
            if "parameters" in f
            else {}
        )
        pu = f.get("parameters/units")
        #: The unit of each dimensional parameter (empty for files without
        #: ``/parameters/units``: those of shearband 0.2 and earlier).
        self.parameter_units: dict[str, str] = (
            {} if pu is None else {k: str(_python_value(v)) for k, v in pu.attrs.items()}
        )
        le = part.get("lees_edwards")
        #: The Lees-Edwards description (``shear_velocity``, ``shear_rate``, ``direction``,
        #: ``normal``), or None for files without the group (earlier versions).
        self.lees_edwards: dict[str, Any] | None = None
        if isinstance(le, h5py.Group):
            self.lees_edwards = {k: _python_value(v) for k, v in le.attrs.items()}
            for key in ("direction", "normal"):
                if key in le:
                    self.lees_edwards[key] = int(le[key][()])
        lengths = []
        for group in [f"{PARTICLES}/{e}" for e in FRAME_ELEMENTS] + [
            f"observables/{o}" for o in FRAME_OBSERVABLES
        ]:
            for name in ("value", "step", "time"):
                ds = f.get(f"{group}/{name}")
                if ds is not None:
                    lengths.append(ds.shape[0])
        n = self._n = int(min(lengths))
        if len(set(lengths)) > 1:
            logger.warning(
                "trajectory %s is truncated (frame dataset lengths %s): using the %d complete "
                "frames",
                self.path,
                lengths,
                n,
            )

        def column(name: str, dtype: Any) -> np.ndarray | None:
            ds = f.get(name)
            return None if ds is None else np.asarray(ds[:n], dtype=dtype)

        time = column(f"{PARTICLES}/position/time", float)
        times = np.full(n, math.nan) if time is None else time
        step = column(f"{PARTICLES}/position/step", np.int64)
        tau = column("observables/tau/value", float)
        offset = column("observables/lees_edwards_offset/value", float)
        if offset is None:
            logger.warning(
                "trajectory %s has no lees_edwards_offset: using s = (U t) mod L", self.path
            )
            offset = np.mod(units.SHEAR_VELOCITY * times, self.box_length)
        self._set_frame_arrays(
            steps=np.full(n, -1, dtype=np.int64) if step is None else step,
            times=times,
            taus=units.tau_from_t(times, units.shear_rate(self.box_length)) if tau is None else tau,
            offsets=offset,
            groups=column("observables/sample_group/value", np.int64),
        )

    # -- reader interface -----------------------------------------------------------------
    @property
    def n_frames(self) -> int:
        """Number of complete frames."""
        return self._n

    @property
    def n(self) -> int:
        """Number of particles."""
        return int(self._pos.shape[1])

    def _read_frame(self, index: int, velocities: bool) -> Frame:
        if self._file is None:
            raise TrajectoryError(f"trajectory {self.path} is closed")
        vel = None
        if velocities:
            if self._vel is None:
                raise TrajectoryError(f"trajectory {self.path} stores no velocities")
            vel = np.asarray(self._vel[index], dtype=float)
        pos = np.asarray(self._pos[index], dtype=float)
        ids = None if self._ids is None else np.asarray(self._ids[index], dtype=np.int64)
        if ids is not None and np.any(ids[1:] < ids[:-1]):  # written sorted; sort defensively
            order = np.argsort(ids, kind="stable")
            pos, ids = pos[order], ids[order]
            vel = None if vel is None else vel[order]
        groups = self.sample_groups
        return Frame(
            positions=pos,
            velocities=vel,
            box_length=self.box_length,
            offset=float(self.offsets[index]),
            tau=float(self.taus[index]),
            time=float(self.times[index]),
            step=int(self.steps[index]),
            sample_group=-1 if groups is None else int(groups[index]),
            ids=ids,
        )

    @property
    def observable_names(self) -> tuple[str, ...]:
        """Names of every ``/observables`` time series (the per-frame ones included)."""
        if self._file is None:
            return ()
        return tuple(_series_names(self._file))

    def observable(self, name: str) -> TimeSeries:
        """The time series ``/observables/NAME`` up to its last complete row."""
        if self._file is None or name not in self.observable_names:
            return super().observable(name)
        g = self._file[f"observables/{name}"]
        m = _series_length(g)
        return TimeSeries(
            value=np.asarray(g["value"][:m]),
            step=np.asarray(g["step"][:m], dtype=np.int64),
            time=np.asarray(g["time"][:m], dtype=float),
        )

    def close(self) -> None:
        """Close the file."""
        f = getattr(self, "_file", None)
        if f is not None:
            f.close()
            self._file = None
