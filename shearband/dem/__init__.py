"""Numba DEM engine: frictionless spring-dashpot disks under Lees-Edwards shear.

Public API::

    from shearband.dem import Simulation, read_trajectory
    sim = Simulation(ShearBox(8192, area_fraction=0.18))
    sim.run(until_tau=20, snapshot_taus=[0, 4.8, 11.2, 20], path="run.h5")

Modules: :mod:`.kernels` (compiled geometry, neighbour list, forces, integrator),
:mod:`.initial` (initial states), :mod:`.simulation` (run, checkpoint, resume,
diagnostics), :mod:`.trajectory` (H5MD files), :mod:`.collision` (two-disk collisions).
"""

from .simulation import DEFAULT_OVERLAP_BOUND, DEFAULT_SKIN, DEMBlowUpError, Simulation
from .trajectory import Frame, Trajectory, TrajectoryWriter, read_trajectory

__all__ = [
    "DEFAULT_OVERLAP_BOUND",
    "DEFAULT_SKIN",
    "DEMBlowUpError",
    "Frame",
    "Simulation",
    "Trajectory",
    "TrajectoryWriter",
    "read_trajectory",
]
