"""DEM runs for the mode spectroscopy: steady runs and seeded replicas, on the task farm.

Each run is a plain dict (:class:`RunSpec` ``.to_dict()``) handed to :func:`run_one` through
:func:`shearband.farm.map_tasks` (local spawned processes, in-process with ``workers=1``, or
Dask), one thread per run: two runs use two cores better than one run on two threads at
these sizes (``shearband bench dem``).  A run writes an H5MD trajectory that holds only the
recorded mode sums (``/observables/modes/layering``, :class:`shearband.dem.observables.
LayeringModes`; no particle frames), so :func:`shearband.modes.read_mode_series` and
``shearband modes TRAJ`` read it like any other trajectory.

* A *steady* run starts from the package's random state (``profile=None``) and the analysis
  drops its first ``discard`` time units.
* A *seeded* replica starts from a :class:`shearband.dem.initial.LayerProfile` (density,
  velocity and temperature profiles of one mode) built by
  :func:`shearband.dem.initial.profile_state` with its own seed.

Nothing here knows a theory: the profiles and run lengths come from the caller.
"""

from __future__ import annotations

import logging
import os
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..docstrings import fill_in_docstring
from ..farm import map_tasks
from ..params import ContactLaw, ShearBox
from .series import SERIES_NAME, ModeSeries, read_mode_series

if TYPE_CHECKING:
    from ..dem.config import SimulationConfig

logger = logging.getLogger(__name__)

__all__ = [
    "RunSpec",
    "ensemble_costs",
    "load_runs",
    "run_ensemble",
    "run_one",
    "start_run",
    "steady_temperature",
]


@dataclass(frozen=True)
class RunSpec:
    """One DEM run of a spectroscopy (paper units).

    Attributes
    ----------
    config : SimulationConfig
        The DEM run (box, contact law, time step, seed of the start, ...); a seeded start's
        positions and velocities come from ``profile`` and ``config.seed`` instead of
        ``config.initial``.
    until_t : float
        Length of the run (:math:`2d/U`).
    observables_every : int
        Steps between mode-sum samples.
    path : str
        Trajectory file to write.
    profile : dict or None
        ``LayerProfile.to_dict()`` of a seeded start; None: the config's random start.
    kind : str
        ``"steady"`` or ``"seeded"`` (a label for the analysis).
    group : str
        Label of the ensemble the run belongs to (e.g. ``"a=0.30"``).
    """

    config: SimulationConfig
    until_t: float
    observables_every: int
    path: str
    profile: dict | None = None
    kind: str = "steady"
    group: str = ""

    def to_dict(self) -> dict[str, Any]:
        """Plain values (picklable, JSON-able; the config as :meth:`SimulationConfig.to_dict`)."""
        return {
            "config": self.config.to_dict(),
            "until_t": self.until_t,
            "observables_every": self.observables_every,
            "path": self.path,
            "profile": self.profile,
            "kind": self.kind,
            "group": self.group,
        }


def start_run(spec: dict[str, Any]) -> Any:
    """The :class:`shearband.dem.Simulation` of one run at ``t = 0`` (``RunSpec.to_dict()``).

    A steady run starts from its config's random state, a seeded one from its ``profile``
    (:func:`shearband.dem.initial.profile_state` with the config's seed).
    """
    from ..dem import Simulation  # deferred: loads numba
    from ..dem.config import SimulationConfig  # deferred: loads numba
    from ..dem.initial import LayerProfile, profile_state  # deferred: loads numba, scipy

    config = SimulationConfig.from_dict(spec["config"])
    if spec.get("profile") is None:
        return Simulation.from_config(config)
    prof = LayerProfile.from_dict(spec["profile"])
    box = config.box
    pos, vel = profile_state(box.n, box.box_length, config.seed, prof)
    return Simulation.from_state(box, pos, vel, config.contact, config.dt, config.threads)


def run_one(spec: dict[str, Any]) -> dict[str, Any]:
    r"""Run one :class:`RunSpec` (as a dict) to its end; the task of :func:`run_ensemble`.

    Returns
    -------
    dict
        ``path``, ``steps``, ``cpu_seconds``, ``wall_seconds``, ``particle_steps_per_s`` (wall),
        ``temperature`` at the end (:math:`\langle \lvert V\rvert ^2 \rangle /2`, :math:`U^2/4`).
    """
    w0, c0 = time.perf_counter(), time.process_time()
    sim = start_run(spec)
    path = Path(spec["path"])
    sim.run(
        until_t=float(spec["until_t"]),
        path=path,
        progress=False,
        observables_every=int(spec["observables_every"]),
        observables=[SERIES_NAME],
    )
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    return {
        "path": str(path),
        "steps": int(sim.step),
        "cpu_seconds": cpu,
        "wall_seconds": wall,
        "particle_steps_per_s": sim.n * sim.step / max(wall, 1e-9),
        "temperature": float(sim.diagnostics()["temperature"]),
        "kind": spec.get("kind", ""),
        "group": spec.get("group", ""),
    }


@fill_in_docstring
def run_ensemble(
    specs: Sequence[RunSpec],
    *,
    workers: int | None = None,
    dask: Any = None,
    progress: bool = True,
) -> list[dict[str, Any]]:
    """Run every spec through :func:`shearband.farm.map_tasks` (longest first); results in
    the order of ``specs``.

    Parameters
    ----------
    specs : sequence of RunSpec
        The runs (steady or seeded replicas).
    workers : int, optional
        Local worker processes (None: the farm's default; 1: in-process).
    dask : optional
        A Dask scheduler address or client to run on instead of local processes.
    progress : bool
        {ARG_PROGRESS}

    Returns
    -------
    list of dict
        One :func:`run_one` result per spec, in the order of ``specs``.
    """
    return map_tasks(
        "shearband.modes.ensemble:run_one",
        [(s.to_dict(),) for s in specs],
        workers=workers,
        dask=dask,
        progress=progress,
        desc="DEM runs",
        unit="run",
        costs=ensemble_costs(specs),
    )


def ensemble_costs(specs: Sequence[RunSpec]) -> list[float]:
    """Expected cost of each run, its particle-steps up to a constant: ``until_t * N``.

    :func:`run_ensemble` starts the runs most costly first with these.
    """
    return [s.until_t * s.config.box.n for s in specs]


def load_runs(paths: Sequence[str | os.PathLike], modes: int | None = None) -> list[ModeSeries]:
    """The recorded mode series of trajectories (:func:`~.series.read_mode_series`).

    Parameters
    ----------
    paths : sequence of str or os.PathLike
        Trajectories that recorded ``modes/layering``.
    modes : int, optional
        Number of layering modes to keep (None: all recorded).

    Returns
    -------
    list of ModeSeries
        One series per path (times in :math:`2d/U`).
    """
    return [read_mode_series(p, modes=modes, source="recorded") for p in paths]


@fill_in_docstring
def steady_temperature(
    n: int,
    box_length: float,
    k_n: float,
    eta_n: float,
    *,
    seed: int = 0,
    until_t: float = 400.0,
    dt: float | None = None,
) -> float:
    r"""Mean :math:`\langle|V|^2\rangle/2` over the second half of a short random-start run.

    The base temperature of seeded starts is the DEM's own (not a theory's): the sheared
    granular gas reaches its steady temperature within a few hundred :math:`2d/U` at these
    densities.

    Parameters
    ----------
    n : int
        Number of disks.
    box_length : float
        {ARG_BOX_LENGTH}
    k_n, eta_n : float
        Normal spring constant and damping of the contact law (:class:`ContactLaw`, in the
        DEM's units).
    seed : int
        Seed of the random start.
    until_t : float
        Length of the run, in :math:`2d/U` (the second half is averaged).
    dt : float, optional
        Time step in :math:`2d/U` (None: the DEM's default for the contact law).

    Returns
    -------
    float
        The steady temperature, in :math:`U^2/4`.
    """
    from ..dem import Simulation  # deferred: loads numba

    sim = Simulation(
        ShearBox(int(n), box_length=float(box_length)),
        ContactLaw(k_n=k_n, eta_n=eta_n),
        dt,
        seed=seed,
        threads=1,
    )
    steps = int(round(until_t / sim.dt))
    sim.advance(steps // 2)
    temps = []
    chunk = max(1, steps // 40)
    for _ in range(20):
        sim.advance(chunk)
        temps.append(sim.diagnostics()["temperature"])
    return float(np.mean(temps))
