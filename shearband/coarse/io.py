"""Reading particle snapshots for the coarse graining.

The reader layer is small and pluggable: a :class:`Snapshot` is the plain data of one frame
(positions, velocities, box length, Lees-Edwards offset, time stamps) and a trajectory
reader is any object with the few members of :class:`TrajectoryReader`.  The H5MD reader
of the shearband trajectory layout (docs: COMMON conventions; written by
:mod:`shearband.dem`) is built in; other formats (e.g. LAMMPS dumps) register a factory
with :func:`register_reader` for their file suffixes.

The H5MD reader copes with a file whose writer was killed: frames are appended and flushed
one by one, so the number of complete frames is the minimum length over the frame
datasets, and only those are read.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

import numpy as np

logger = logging.getLogger(__name__)


@dataclass(frozen=True)
class Snapshot:
    """One frame of particle data (paper units).

    Attributes
    ----------
    positions : ndarray (N, 2)
        Disk centres in ``[0, L)`` (``d``).
    velocities : ndarray (N, 2) or None
        Lab-frame velocities in ``U/2`` (``None`` if not read).
    box_length : float
        ``L`` in ``d``.
    offset : float
        Lees-Edwards offset ``s`` in ``[0, L)`` (``d``).
    tau, time : float
        ``tau = eps^2 t`` and ``t`` in ``2d/U`` (NaN if unknown).
    step : int
        Integration step (-1 if unknown).
    sample_group : int
        Index of the requested snapshot time this frame belongs to (-1 if none).
    """

    positions: np.ndarray
    velocities: np.ndarray | None
    box_length: float
    offset: float = 0.0
    tau: float = math.nan
    time: float = math.nan
    step: int = -1
    sample_group: int = -1


class TrajectoryReader(Protocol):
    """What the coarse-graining code needs from a trajectory reader.

    A reader for another format (e.g. LAMMPS dump files) provides these members and is
    registered with :func:`register_reader`; ``frame`` must return particles in a fixed
    order, positions wrapped into ``[0, L)`` and the Lees-Edwards offset in ``[0, L)``.
    """

    path: Path
    box_length: float
    parameters: dict[str, Any]

    @property
    def n_frames(self) -> int: ...  # number of complete frames

    @property
    def taus(self) -> np.ndarray: ...  # (n_frames,) tau of each frame

    @property
    def sample_groups(self) -> np.ndarray | None: ...  # (n_frames,) or None

    def frame(self, index: int, velocities: bool = True) -> Snapshot: ...

    def close(self) -> None: ...


def _json_safe(value: Any) -> Any:
    """HDF5 attribute value -> JSON-serialisable Python value."""
    if isinstance(value, bytes):
        return value.decode()
    if isinstance(value, np.ndarray):
        return [_json_safe(v) for v in value.tolist()]
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value


class H5MDTrajectory:
    """Reader of the shearband H5MD trajectory layout (``/particles/all/...``).

    Parameters
    ----------
    path : str or Path
        The ``.h5`` file.

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    ValueError
        If it is not a readable trajectory of that layout.
    """

    def __init__(self, path: str | Path) -> None:
        import h5py

        self.path = Path(path)
        if not self.path.exists():
            raise FileNotFoundError(f"trajectory {str(self.path)!r} does not exist")
        try:
            self._file = h5py.File(self.path, "r", locking=False)
        except OSError as exc:
            raise ValueError(
                f"trajectory {str(self.path)!r} is not a readable HDF5 file: {exc}"
            ) from exc
        f = self._file
        try:
            part = f["particles/all"]
            self._pos = part["position/value"]
            edges = np.asarray(part["box/edges"], dtype=float)
        except KeyError as exc:
            self.close()
            raise ValueError(
                f"trajectory {str(self.path)!r} lacks the H5MD group/dataset {exc}"
            ) from None
        if edges.shape != (2,) or not np.isclose(edges[0], edges[1]):
            self.close()
            raise ValueError(f"trajectory {str(self.path)!r}: box edges {edges} are not square")
        self.box_length = float(edges[0])
        self._vel = part.get("velocity/value")
        obs = f.get("observables")
        self._tau = obs.get("tau/value") if obs is not None else None
        self._offset = obs.get("lees_edwards_offset/value") if obs is not None else None
        self._group = obs.get("sample_group/value") if obs is not None else None
        self._time = part.get("position/time")
        self._step = part.get("position/step")
        self.parameters: dict[str, Any] = (
            {k: _json_safe(v) for k, v in f["parameters"].attrs.items()}
            if "parameters" in f
            else {}
        )
        # every per-frame dataset present (the writer resizes them one after another, so a
        # killed writer leaves the later ones shorter)
        lengths = []
        for group in (
            "particles/all/position",
            "particles/all/velocity",
            "particles/all/id",
            "observables/tau",
            "observables/lees_edwards_offset",
            "observables/sample_group",
        ):
            for name in ("value", "step", "time"):
                ds = f.get(f"{group}/{name}")
                if ds is not None:
                    lengths.append(ds.shape[0])
        self._n = int(min(lengths))
        if len(set(lengths)) > 1:
            logger.warning(
                "trajectory %s is truncated (frame dataset lengths %s): using the %d complete "
                "frames",
                self.path,
                lengths,
                self._n,
            )
        if self._offset is None:
            logger.warning(
                "trajectory %s has no lees_edwards_offset: using s = (2 t) mod L", self.path
            )

    # -- reader protocol ---------------------------------------------------------------
    @property
    def n_frames(self) -> int:
        """Number of complete frames."""
        return self._n

    @property
    def taus(self) -> np.ndarray:
        """``tau`` of every complete frame (from ``/observables/tau``, else ``eps^2 t``)."""
        if self._tau is not None:
            return np.asarray(self._tau[: self._n], dtype=float)
        if self._time is not None:
            eps = 2.0 / self.box_length
            return eps**2 * np.asarray(self._time[: self._n], dtype=float)
        return np.full(self._n, math.nan)

    @property
    def sample_groups(self) -> np.ndarray | None:
        """Snapshot-group index of every complete frame (None if not stored)."""
        if self._group is None:
            return None
        return np.asarray(self._group[: self._n], dtype=np.int64)

    def frame(self, index: int, velocities: bool = True) -> Snapshot:
        """Read complete frame ``index`` (negative counts from the end).

        Parameters
        ----------
        index : int
            Frame number in ``[-n_frames, n_frames)``.
        velocities : bool
            Read the velocities too (needed for ``u``, ``w``, ``theta``).
        """
        n = self._n
        if not -n <= index < n:
            raise ValueError(f"index = {index} is outside the valid range [{-n}, {n})")
        i = index % n
        vel = None
        if velocities:
            if self._vel is None:
                raise ValueError(f"trajectory {str(self.path)!r} stores no velocities")
            vel = np.asarray(self._vel[i], dtype=float)
        t = float(self._time[i]) if self._time is not None else math.nan
        if self._offset is not None:
            s = float(self._offset[i])
        else:
            s = (2.0 * t) % self.box_length
        return Snapshot(
            positions=np.asarray(self._pos[i], dtype=float),
            velocities=vel,
            box_length=self.box_length,
            offset=s,
            tau=float(self.taus[i]) if self._tau is None else float(self._tau[i]),
            time=t,
            step=int(self._step[i]) if self._step is not None else -1,
            sample_group=int(self._group[i]) if self._group is not None else -1,
        )

    def close(self) -> None:
        """Close the file."""
        f = getattr(self, "_file", None)
        if f is not None:
            f.close()
            self._file = None

    def __enter__(self) -> H5MDTrajectory:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


_READERS: dict[str, Callable[[Path], TrajectoryReader]] = {
    ".h5": H5MDTrajectory,
    ".hdf5": H5MDTrajectory,
    ".h5md": H5MDTrajectory,
}


def register_reader(suffixes: Sequence[str], factory: Callable[[Path], TrajectoryReader]) -> None:
    """Register a reader factory for file suffixes (e.g. ``[".dump", ".lammpstrj"]``)."""
    for suf in suffixes:
        _READERS[suf.lower()] = factory


def open_trajectory(path: str | Path) -> TrajectoryReader:
    """Open a trajectory with the reader registered for its suffix.

    Raises
    ------
    ValueError
        For an unknown suffix, an unreadable file or one without complete frames.
    """
    p = Path(path)
    factory = _READERS.get(p.suffix.lower())
    if factory is None:
        raise ValueError(
            f"trajectory {str(p)!r}: unknown format {p.suffix!r}; known suffixes "
            f"{', '.join(sorted(_READERS))}"
        )
    reader = factory(p)
    if reader.n_frames == 0:
        reader.close()
        raise ValueError(f"trajectory {str(p)!r} is empty (no complete frames)")
    return reader


def select_frames(reader: TrajectoryReader, tau: float, samples: int) -> list[int]:
    """Frames to average for the requested time ``tau`` (the paper's K = 100 samples).

    With sample groups (the DEM writes K consecutive frames per requested snapshot time),
    the group whose ``parameters["snapshot_taus"]`` entry is nearest ``tau`` is used and
    must lie within ``1e-3 max(1, |tau|)``; of its frames the ``samples`` nearest in tau
    are taken.  Without groups the ``samples`` frames nearest in tau are taken.  Fewer
    available frames than ``samples`` give a warning, none an error.

    Returns
    -------
    list of int
        Frame indices, sorted.
    """
    from ..params import check_real

    tau = check_real("taus", tau)
    if isinstance(samples, bool) or int(samples) != samples or samples < 1:
        raise ValueError(f"samples = {samples!r} is outside the valid range [1, inf) (integer)")
    taus = reader.taus
    groups = reader.sample_groups
    snap = reader.parameters.get("snapshot_taus")
    candidates = np.arange(reader.n_frames)
    if groups is not None and snap is not None and len(np.atleast_1d(snap)) > 0:
        snap = np.atleast_1d(np.asarray(snap, dtype=float))
        g = int(np.argmin(np.abs(snap - tau)))
        if abs(snap[g] - tau) > 1e-3 * max(1.0, abs(tau)):
            raise ValueError(
                f"taus: no snapshot group at tau = {tau} in {str(reader.path)!r}; the file's "
                f"snapshot times are {snap.tolist()}"
            )
        candidates = candidates[groups == g]
        if candidates.size == 0:
            raise ValueError(
                f"taus: the snapshot group at tau = {snap[g]} has no complete frames in "
                f"{str(reader.path)!r} (the run stopped earlier)"
            )
    order = candidates[np.argsort(np.abs(taus[candidates] - tau), kind="stable")]
    chosen = sorted(int(i) for i in order[: int(samples)])
    nearest = float(taus[order[0]])
    if not abs(nearest - tau) <= 1e-3 * max(1.0, abs(tau)):
        logger.warning("tau = %g: the nearest frame is at tau = %g", tau, nearest)
    if len(chosen) < samples:
        logger.warning(
            "tau = %g: only %d of the %d requested samples are available", tau, len(chosen), samples
        )
    return chosen
