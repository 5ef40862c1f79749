"""Numba DEM engine: frictionless spring-dashpot disks under Lees-Edwards shear.

Public API::

    from shearband.dem import Simulation, read_trajectory
    sim = Simulation(ShearBox(8192, area_fraction=0.18))
    sim.run(until_tau=20, snapshot_taus=[0, 4.8, 11.2, 20], path="run.h5",
            checkpoint_path="run.npz", observables_every=100)
    tr = read_trajectory("run.h5")        # frames: tr[k] -> shearband.io.Frame
    tr.observable("temperature")          # time series: value, step, time

Modules: :mod:`.config` (:class:`SimulationConfig`, the parameters), :mod:`.simulation`
(:class:`Simulation`: state, stepping, diagnostics), :mod:`.plan` (:class:`RunPlan`, the
schedule of a run), :mod:`.runner` (the run loop: frames, observables, checkpoints, locks,
partial trajectory), :mod:`.checkpoint` (checkpoint files), :mod:`.observables` (registry of
recorded observables), :mod:`.kernels` (compiled geometry, neighbour list, forces,
integrator, measurements), :mod:`.initial` (initial states), :mod:`.collision` (two-disk
collisions), :mod:`.reference` (all-pairs forces for tests).  Trajectory files are read and
written by :mod:`shearband.io`.
"""

from __future__ import annotations

import os

from ..io import Frame, TrajectoryReader, open_trajectory
from ..io.h5md import H5MDReader
from .checkpoint import CheckpointError
from .config import SimulationConfig
from .observables import ObservableBase, Temperature, registered_observables
from .plan import RunPlan, RunProgress
from .simulation import DEFAULT_OVERLAP_BOUND, DEFAULT_SKIN, DEMBlowUpError, Simulation

#: Reader of the DEM's trajectory files (shearband 0.2's name of
#: :class:`shearband.io.H5MDReader`).
Trajectory = H5MDReader


def read_trajectory(path: str | os.PathLike) -> TrajectoryReader:
    """Open a trajectory file for reading (:func:`shearband.io.open_trajectory`).

    Parameters
    ----------
    path : str or Path
        An H5MD trajectory (or any format :func:`shearband.io.open_trajectory` reads).

    Returns
    -------
    shearband.io.TrajectoryReader
        Frames ``tr[k]`` (:class:`shearband.io.Frame`), ``len(tr)``, per-frame arrays
        ``steps, times, taus, offsets, sample_groups``, ``parameters``, observables.
    """
    return open_trajectory(path)


__all__ = [
    "DEFAULT_OVERLAP_BOUND",
    "DEFAULT_SKIN",
    "CheckpointError",
    "DEMBlowUpError",
    "Frame",
    "ObservableBase",
    "RunPlan",
    "RunProgress",
    "Simulation",
    "SimulationConfig",
    "Temperature",
    "Trajectory",
    "read_trajectory",
    "registered_observables",
]
