"""Trajectory readers: one base class, a registry by file suffix, one :func:`open_trajectory`.

A reader is a subclass of :class:`TrajectoryReader` that names the file suffixes it reads in
its class attribute ``suffixes`` (the py-pde way: defining the class registers it).  Readers
of formats whose code lives outside this package are named in :data:`READER_MODULES` and
imported on first use, so that ``shearband.io`` never imports the packages above it:

=================================  =========================================================
suffix                             reader
=================================  =========================================================
``.h5``, ``.hdf5``, ``.h5md``      :class:`shearband.io.h5md.H5MDReader` (shearband's layout)
``.dump``, ``.lammpstrj``          :class:`shearband.lammps.dump.LammpsDumpTrajectory`
=================================  =========================================================

Errors: a file that cannot be read as a trajectory raises :class:`TrajectoryError`; a frame
that the file does not hold (out of range, or cut off by a killed writer) raises
:class:`FrameNotFoundError`.  Both are ``ValueError`` subclasses (the command line reports them
in one line); ``FrameNotFoundError`` is an ``IndexError`` too, for code written against the
readers of shearband 0.2.
"""

from __future__ import annotations

import importlib
import os
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from .frame import Frame

__all__ = [
    "READER_MODULES",
    "FrameNotFoundError",
    "TimeSeries",
    "TrajectoryError",
    "TrajectoryReader",
    "open_trajectory",
    "register_reader",
]


class TrajectoryError(ValueError):
    """A file that is not a readable trajectory (missing layout, damaged, unknown format)."""


class FrameNotFoundError(TrajectoryError, IndexError):
    """A frame index outside the complete frames of a trajectory."""


@dataclass(frozen=True)
class TimeSeries:
    """A time series of a trajectory file (H5MD ``/observables/NAME``).

    Attributes
    ----------
    value : ndarray, shape (n, ...)
        One row per sample, any shape and dtype (complex allowed).
    step : ndarray of int64, shape (n,)
        Integration step of each row.
    time : ndarray of float64, shape (n,)
        Time ``t`` of each row (:math:`2d/U`).
    """

    value: np.ndarray
    step: np.ndarray
    time: np.ndarray

    def __len__(self) -> int:
        return int(self.step.shape[0])


_Factory = Callable[[Path], "TrajectoryReader"]

#: Reader classes by suffix (filled by subclassing :class:`TrajectoryReader` and by
#: :func:`register_reader`).
_REGISTRY: dict[str, _Factory] = {}

#: Modules that define the readers of these suffixes, imported on first use.
READER_MODULES: dict[str, str] = {
    ".h5": "shearband.io.h5md",
    ".hdf5": "shearband.io.h5md",
    ".h5md": "shearband.io.h5md",
    ".dump": "shearband.lammps.dump",
    ".lammpstrj": "shearband.lammps.dump",
}


class TrajectoryReader:
    """Base class of the trajectory readers (frames sorted by particle id, paper units).

    A subclass sets ``suffixes`` (registered on definition), fills :attr:`path`,
    :attr:`box_length` and :attr:`parameters` in its ``__init__``, and implements
    :attr:`n_frames` and :meth:`_read_frame`; it passes the per-frame arrays it knows to
    :meth:`_set_frame_arrays` and, if the format has them, implements
    :attr:`observable_names` and :meth:`observable`.

    Readers open their file once (in ``__init__``) and keep it open until :meth:`close`
    (also a context manager).
    """

    #: File suffixes (lower case, with the dot) this reader is registered for.
    suffixes: ClassVar[tuple[str, ...]] = ()
    #: Name of the format, for messages.
    format: ClassVar[str] = "trajectory"

    path: Path
    box_length: float
    parameters: dict[str, Any]
    _steps: np.ndarray | None = None
    _times: np.ndarray | None = None
    _taus: np.ndarray | None = None
    _offsets: np.ndarray | None = None
    _groups: np.ndarray | None = None

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        for suffix in cls.suffixes:
            _REGISTRY[suffix.lower()] = cls

    # -- what a subclass provides ---------------------------------------------------------
    @property
    def n_frames(self) -> int:
        """Number of complete frames."""
        raise NotImplementedError

    def _read_frame(self, index: int, velocities: bool) -> Frame:
        """Frame ``index`` (already checked to lie in ``[0, n_frames)``)."""
        raise NotImplementedError

    @property
    def n(self) -> int:
        """Number of particles."""
        return self.frame(0, velocities=False).n

    def _set_frame_arrays(
        self,
        *,
        steps: np.ndarray | None = None,
        times: np.ndarray | None = None,
        taus: np.ndarray | None = None,
        offsets: np.ndarray | None = None,
        groups: np.ndarray | None = None,
    ) -> None:
        """Store the per-frame arrays (one entry per complete frame; None: unknown)."""
        self._steps, self._times, self._taus = steps, times, taus
        self._offsets, self._groups = offsets, groups

    @property
    def steps(self) -> np.ndarray:
        """Integration step of every complete frame (-1 if unknown)."""
        if self._steps is None:
            return np.full(self.n_frames, -1, dtype=np.int64)
        return self._steps

    @property
    def times(self) -> np.ndarray:
        """Time ``t`` (:math:`2d/U`) of every complete frame (NaN if unknown)."""
        return np.full(self.n_frames, np.nan) if self._times is None else self._times

    @property
    def taus(self) -> np.ndarray:
        r"""Slow time :math:`\tau = \epsilon^2 t` of every complete frame (NaN if unknown)."""
        return np.full(self.n_frames, np.nan) if self._taus is None else self._taus

    @property
    def offsets(self) -> np.ndarray:
        """Lees-Edwards offset (``d``) of every complete frame."""
        if self._offsets is None:
            return np.array([self.frame(k, velocities=False).offset for k in range(len(self))])
        return self._offsets

    @property
    def sample_groups(self) -> np.ndarray | None:
        """Snapshot-group index of every complete frame (``None`` if the format has none)."""
        return self._groups

    @property
    def run_id(self) -> str | None:
        """Identity of the run that wrote the file (``None`` if not recorded)."""
        value = self.parameters.get("run_id")
        return None if value in (None, "none") else str(value)

    @property
    def observable_names(self) -> tuple[str, ...]:
        """Names of the stored time series (H5MD ``/observables``); none by default."""
        return ()

    def observable(self, name: str) -> TimeSeries:
        """The time series ``name`` (:class:`TimeSeries`).

        Raises
        ------
        TrajectoryError
            If the file holds no such series.
        """
        raise TrajectoryError(
            f"{self.format} file {self.path} holds no observable {name!r} "
            f"(it holds {', '.join(self.observable_names) or 'none'})"
        )

    def close(self) -> None:
        """Release the file (nothing to do by default)."""

    # -- the common part ------------------------------------------------------------------
    def frame(self, index: int, velocities: bool = True) -> Frame:
        """Complete frame ``index`` (negative indices count from the end).

        Parameters
        ----------
        index : int
            Frame number in ``[-n_frames, n_frames)``.
        velocities : bool
            Read the velocities too (otherwise ``Frame.velocities`` is ``None``).

        Raises
        ------
        FrameNotFoundError
            If the index lies outside the complete frames.
        """
        n = self.n_frames
        if isinstance(index, bool) or not isinstance(index, (int, np.integer)):
            raise TypeError(f"frame index must be an integer, got {index!r}")
        if not -n <= index < n:
            raise FrameNotFoundError(
                f"frame index {index} is outside the valid range [{-n}, {n}) of the "
                f"{n} complete frames of {self.path}"
            )
        return self._read_frame(int(index) % n, velocities)

    def __len__(self) -> int:
        return self.n_frames

    def __getitem__(self, index: int) -> Frame:
        return self.frame(index)

    def __iter__(self) -> Iterator[Frame]:
        for k in range(self.n_frames):
            yield self.frame(k)

    def group(self, group: int, velocities: bool = True) -> list[Frame]:
        """All frames of snapshot group ``group`` (the samples around one requested time).

        Parameters
        ----------
        group : int
            Index of the sample group (:attr:`sample_groups`).
        velocities : bool
            Also read the velocities.

        Returns
        -------
        list of Frame

        Raises
        ------
        TrajectoryError
            If the file has no sample groups.
        """
        groups = self.sample_groups
        if groups is None:
            raise TrajectoryError(f"{self.format} file {self.path} has no sample groups")
        return [self.frame(int(k), velocities) for k in np.flatnonzero(groups == group)]

    def __enter__(self) -> TrajectoryReader:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def register_reader(suffixes: Sequence[str], factory: _Factory) -> None:
    """Register a reader factory (a class or a function of the path) for file suffixes.

    Subclasses of :class:`TrajectoryReader` register themselves through ``suffixes``; this
    is for readers that are not subclasses.

    Parameters
    ----------
    suffixes : sequence of str
        File suffixes with the dot (``".h5"``), case-insensitive.
    factory : callable
        Called with the :class:`~pathlib.Path`; returns a :class:`TrajectoryReader`.
    """
    for suffix in suffixes:
        _REGISTRY[suffix.lower()] = factory


def reader_for(path: str | os.PathLike) -> _Factory:
    """The registered reader of ``path``'s suffix (importing its module on first use)."""
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix not in _REGISTRY and suffix in READER_MODULES:
        importlib.import_module(READER_MODULES[suffix])
    factory = _REGISTRY.get(suffix)
    if factory is None:
        known = sorted(set(_REGISTRY) | set(READER_MODULES))
        raise TrajectoryError(
            f"trajectory {p}: unknown format {p.suffix!r}; known suffixes {', '.join(known)}"
        )
    return factory


def open_trajectory(path: str | os.PathLike) -> TrajectoryReader:
    """Open a trajectory file with the reader registered for its suffix.

    Parameters
    ----------
    path : str or Path
        The file (H5MD ``.h5``, LAMMPS ``.dump``/``.lammpstrj``, or a registered suffix).

    Returns
    -------
    TrajectoryReader
        The open reader (close it, or use it as a context manager).

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    TrajectoryError
        For an unknown suffix or a file that is not a readable trajectory.
    """
    p = Path(path)
    if p.is_dir():
        raise TrajectoryError(f"trajectory {p} is a directory; give a trajectory file")
    factory = reader_for(p)
    if not p.exists():
        raise FileNotFoundError(f"trajectory {p} does not exist")
    return factory(p)
