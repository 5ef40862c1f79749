"""Numba DEM engine: frictionless spring-dashpot disks under Lees-Edwards shear.

Public API::

    from shearband.dem import Simulation
    from shearband.io import open_trajectory
    sim = Simulation(ShearBox(8192, area_fraction=0.18))
    sim.run(until_tau=20, snapshot_taus=[0, 4.8, 11.2, 20], path="run.h5",
            checkpoint_path="run.npz", observables_every=100)
    tr = open_trajectory("run.h5")        # frames: tr[k] -> shearband.io.Frame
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

from typing import TYPE_CHECKING, Any

from .._lazy import load_export

if TYPE_CHECKING:  # the lazy exports below, for mypy and IDEs ("X as X": a re-export)
    from ..io import Frame as Frame
    from .checkpoint import CheckpointError as CheckpointError
    from .config import DEFAULT_OVERLAP_BOUND as DEFAULT_OVERLAP_BOUND
    from .config import DEFAULT_SKIN as DEFAULT_SKIN
    from .config import SimulationConfig as SimulationConfig
    from .engine import DEMBlowUpError as DEMBlowUpError
    from .observables import ObservableBase as ObservableBase
    from .observables import Temperature as Temperature
    from .observables import registered_observables as registered_observables
    from .plan import RunPlan as RunPlan
    from .plan import RunProgress as RunProgress
    from .simulation import Simulation as Simulation

#: name -> module it lives in (imported on first use: ``shearband --help`` loads no numba)
_EXPORTS: dict[str, str] = {
    "DEFAULT_OVERLAP_BOUND": "shearband.dem.config",
    "DEFAULT_SKIN": "shearband.dem.config",
    "CheckpointError": "shearband.dem.checkpoint",
    "DEMBlowUpError": "shearband.dem.engine",
    "Frame": "shearband.io",
    "ObservableBase": "shearband.dem.observables",
    "RunPlan": "shearband.dem.plan",
    "RunProgress": "shearband.dem.plan",
    "Simulation": "shearband.dem.simulation",
    "SimulationConfig": "shearband.dem.config",
    "Temperature": "shearband.dem.observables",
    "registered_observables": "shearband.dem.observables",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    return load_export(globals(), _EXPORTS, name)


def __dir__() -> list[str]:
    return __all__
