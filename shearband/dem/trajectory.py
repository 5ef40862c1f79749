"""DEM trajectory files in the H5MD 1.1 layout (writer and reader).

Layout (the package's shared convention; read by :mod:`shearband.coarse`)::

    /h5md                           attrs version=[1, 1]; groups author (name), creator
                                    (name="shearband", version)
    /particles/all/box              attrs dimension=2, boundary=["periodic", "periodic"];
                                    dataset edges = [L, L]
    /particles/all/position/{value,step,time}   (n_frames, N, 2), x, y in [0, L) (units d)
    /particles/all/velocity/{value,step,time}   lab-frame velocities (units U/2)
    /particles/all/id/{value,step,time}         (n_frames, N) int64, rows sorted by id
    /observables/tau/{value,step,time}                 tau = eps^2 t
    /observables/lees_edwards_offset/{value,step,time} offset s in [0, L)
    /observables/sample_group/{value,step,time}        index of the requested snapshot time
    /parameters                     attrs: every run parameter

Frames are appended and the file is flushed after each one, so a file whose writer was
killed stays readable: :class:`Trajectory` uses the minimum length over the frame datasets.
"""

from __future__ import annotations

import logging
import os
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from .. import __version__

logger = logging.getLogger(__name__)

_PARTICLE_ELEMENTS = ("position", "velocity", "id")
_OBSERVABLES = ("tau", "lees_edwards_offset", "sample_group")


def _time_series(group: h5py.Group, name: str, shape: tuple[int, ...], dtype) -> h5py.Group:
    g = group.create_group(name)
    g.create_dataset(
        "value",
        shape=(0, *shape),
        maxshape=(None, *shape),
        dtype=dtype,
        chunks=(1, *shape) if shape else (256,),
    )
    g.create_dataset("step", shape=(0,), maxshape=(None,), dtype=np.int64, chunks=(256,))
    g.create_dataset("time", shape=(0,), maxshape=(None,), dtype=np.float64, chunks=(256,))
    return g


def _attr_value(v: Any) -> Any:
    if isinstance(v, str):
        return v
    if isinstance(v, (list, tuple)):
        return np.asarray(v, dtype=np.float64)
    if v is None:
        return "none"
    return v


class TrajectoryWriter:
    """Append-only writer of a trajectory file (see module docstring).

    Parameters
    ----------
    path : str or Path
        Output file.
    n : int
        Number of particles.
    box_length : float
        Box side ``L`` (units ``d``).
    parameters : dict
        Attributes stored in ``/parameters``.
    append_frames : int, optional
        Reopen an existing file, keep its first ``append_frames`` frames and drop the rest
        (resume after a kill).  ``None`` creates a new file (an existing one is replaced).
    """

    def __init__(
        self,
        path: str | os.PathLike,
        n: int,
        box_length: float,
        parameters: dict[str, Any],
        append_frames: int | None = None,
    ) -> None:
        self.path = Path(path)
        self.n = int(n)
        if append_frames is None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._file = h5py.File(self.path, "w")
            self._create(box_length, parameters)
            self.n_frames = 0
        else:
            self._file = h5py.File(self.path, "r+")
            self.n_frames = int(append_frames)
            self._truncate(self.n_frames)
        self._file.flush()

    def _create(self, box_length: float, parameters: dict[str, Any]) -> None:
        f = self._file
        h5 = f.create_group("h5md")
        h5.attrs["version"] = np.array([1, 1], dtype=np.int64)
        h5.create_group("author").attrs["name"] = os.environ.get("USER", "shearband")
        creator = h5.create_group("creator")
        creator.attrs["name"] = "shearband"
        creator.attrs["version"] = __version__
        part = f.create_group("particles/all")
        box = part.create_group("box")
        box.attrs["dimension"] = 2
        box.attrs["boundary"] = np.array(["periodic", "periodic"], dtype=h5py.string_dtype())
        box.create_dataset("edges", data=np.array([box_length, box_length], dtype=np.float64))
        _time_series(part, "position", (self.n, 2), np.float64)
        _time_series(part, "velocity", (self.n, 2), np.float64)
        _time_series(part, "id", (self.n,), np.int64)
        obs = f.create_group("observables")
        _time_series(obs, "tau", (), np.float64)
        _time_series(obs, "lees_edwards_offset", (), np.float64)
        _time_series(obs, "sample_group", (), np.int64)
        par = f.create_group("parameters")
        for k, v in parameters.items():
            par.attrs[k] = _attr_value(v)

    def _groups(self) -> list[h5py.Group]:
        f = self._file
        return [f[f"particles/all/{e}"] for e in _PARTICLE_ELEMENTS] + [
            f[f"observables/{o}"] for o in _OBSERVABLES
        ]

    def _truncate(self, n_frames: int) -> None:
        for g in self._groups():
            for name in ("value", "step", "time"):
                ds = g[name]
                if ds.shape[0] < n_frames:
                    raise ValueError(
                        f"trajectory {self.path} holds {ds.shape[0]} frames in {ds.name}, "
                        f"fewer than the {n_frames} the checkpoint recorded"
                    )
                ds.resize(n_frames, axis=0)

    def append(
        self,
        step: int,
        time: float,
        position: np.ndarray,
        velocity: np.ndarray,
        ids: np.ndarray,
        tau: float,
        offset: float,
        sample_group: int,
    ) -> None:
        """Append one frame (arrays already sorted by id) and flush the file."""
        k = self.n_frames
        values = {
            "position": position,
            "velocity": velocity,
            "id": ids,
            "tau": tau,
            "lees_edwards_offset": offset,
            "sample_group": sample_group,
        }
        for g, name in zip(self._groups(), _PARTICLE_ELEMENTS + _OBSERVABLES, strict=True):
            for dsname, val in (("value", values[name]), ("step", step), ("time", time)):
                ds = g[dsname]
                ds.resize(k + 1, axis=0)
                ds[k] = val
        self.n_frames = k + 1
        self._file.flush()

    def close(self) -> None:
        """Flush and close the file."""
        if self._file.id.valid:
            self._file.flush()
            self._file.close()

    def __enter__(self) -> TrajectoryWriter:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


@dataclass(frozen=True)
class Frame:
    """One trajectory frame, particles sorted by id.

    Attributes
    ----------
    position, velocity : ndarray, shape (N, 2)
        Positions in ``[0, L)`` (units ``d``) and lab-frame velocities (units ``U/2``).
    id : ndarray of int64, shape (N,)
    step, time, tau, offset, sample_group
        Step number, time ``t`` (``2d/U``), ``tau = eps^2 t``, Lees-Edwards offset ``s``
        (units ``d``) and snapshot group index.
    """

    position: np.ndarray
    velocity: np.ndarray
    id: np.ndarray
    step: int
    time: float
    tau: float
    offset: float
    sample_group: int


class Trajectory:
    """Reader of a trajectory file; frames come sorted by particle id.

    Small per-frame arrays (steps, times, taus, offsets, sample groups) are loaded at once;
    particle data is read per frame.  Copes with a file whose writer was killed (uses the
    smallest length over the frame datasets).

    Parameters
    ----------
    path : str or Path
        The HDF5 file.
    """

    def __init__(self, path: str | os.PathLike) -> None:
        self.path = Path(path)
        if not self.path.exists():
            raise FileNotFoundError(f"trajectory file {self.path} does not exist")
        with h5py.File(self.path, "r") as f:
            lengths = []
            for name in _PARTICLE_ELEMENTS:
                for ds in ("value", "step", "time"):
                    lengths.append(f[f"particles/all/{name}/{ds}"].shape[0])
            for name in _OBSERVABLES:
                for ds in ("value", "step", "time"):
                    lengths.append(f[f"observables/{name}/{ds}"].shape[0])
            self.n_frames = int(min(lengths))
            m = self.n_frames
            self.box_length = float(f["particles/all/box/edges"][0])
            self.n = int(f["particles/all/position/value"].shape[1])
            self.steps = np.asarray(f["particles/all/position/step"][:m])
            self.times = np.asarray(f["particles/all/position/time"][:m])
            self.taus = np.asarray(f["observables/tau/value"][:m])
            self.offsets = np.asarray(f["observables/lees_edwards_offset/value"][:m])
            self.sample_groups = np.asarray(f["observables/sample_group/value"][:m])
            self.parameters = {
                k: (v.item() if isinstance(v, np.generic) else v)
                for k, v in f["parameters"].attrs.items()
            }

    def __len__(self) -> int:
        return self.n_frames

    def frame(self, k: int) -> Frame:
        """Frame ``k`` (negative indices count from the end)."""
        if k < 0:
            k += self.n_frames
        if not 0 <= k < self.n_frames:
            raise IndexError(f"frame index {k} is outside [0, {self.n_frames})")
        with h5py.File(self.path, "r") as f:
            pos = np.asarray(f["particles/all/position/value"][k])
            vel = np.asarray(f["particles/all/velocity/value"][k])
            ids = np.asarray(f["particles/all/id/value"][k])
        if np.any(ids[1:] < ids[:-1]):  # written sorted; sort defensively
            order = np.argsort(ids, kind="stable")
            pos, vel, ids = pos[order], vel[order], ids[order]
        return Frame(
            position=pos,
            velocity=vel,
            id=ids,
            step=int(self.steps[k]),
            time=float(self.times[k]),
            tau=float(self.taus[k]),
            offset=float(self.offsets[k]),
            sample_group=int(self.sample_groups[k]),
        )

    def __getitem__(self, k: int) -> Frame:
        return self.frame(k)

    def __iter__(self) -> Iterator[Frame]:
        for k in range(self.n_frames):
            yield self.frame(k)

    def group(self, g: int) -> list[Frame]:
        """All frames of snapshot group ``g`` (the samples around one requested time)."""
        return [self.frame(int(k)) for k in np.flatnonzero(self.sample_groups == g)]


def read_trajectory(path: str | os.PathLike) -> Trajectory:
    """Open a trajectory file for reading (see :class:`Trajectory`)."""
    return Trajectory(path)
