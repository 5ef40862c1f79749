"""DEM stages: the particle runs (``dem``) and the band-mode history of their snapshot groups.

``dem`` runs the scene's :class:`shearband.dem.Simulation` ``dem.replicas`` times (seeds derived
from ``dem.seed``; replica 0 has the seed itself), on the local cores through the package's task
farm (:func:`shearband.sweep.map_tasks`), or resumes each from the checkpoint an interrupted run
left in the stage directory; it writes one H5MD trajectory per replica (``trajectory.h5``,
``trajectory_r1.h5``, ...).  On a first run it says that the kernels are being compiled and, if
a core is free, compiles the coarse-graining kernels beside the DEM
(:mod:`shearband.scenes.compilation`).  ``history`` averages the density modes of every snapshot
group of every replica (:func:`shearband.compare.history.band_history`,
:func:`~shearband.compare.history.combine_replicas`).  Every replica also records the
layering-mode sums ``modes/layering`` every :func:`layering_every` steps (a few per cent of
the run); ``slow_rate`` measures from them, without any theory, the slow decay rate of the
mode ``n = 1`` (:func:`shearband.modes.slow_rate.measured_slow_rate`: the seeded estimator
over the replicas, or one exponential with a bootstrap error for a single run), which the
report puts beside the rate fitted to the band amplitude.
"""

from __future__ import annotations

import contextlib
import logging
import math
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ...compare.history import band_history, combine_replicas
from ...docstrings import fill_in_docstring
from ...modes.series import SERIES_NAME
from ...rates import PER_TAU
from ..results import CTX, Inputs, StageContext, input_value
from .history import HistoryOutput
from .outputs import HISTORY_MODES, DemOutput, SlowRateOutput

if TYPE_CHECKING:
    from ..loader import Scene

logger = logging.getLogger(__name__)

__all__ = [
    "DEM_THREADS",
    "HISTORY_MODES",
    "LAYERING_MIN_EVERY",
    "LAYERING_SAMPLES",
    "SLOW_RATE_MODE",
    "DemConfig",
    "DemOutput",
    "HistoryConfig",
    "HistoryOutput",
    "SlowRateConfig",
    "SlowRateOutput",
    "dem_stage",
    "history_stage",
    "layering_every",
    "replica_seed",
    "slow_rate_stage",
]

#: Threads of the DEM kernel: the serial kernel was measured faster than two threads on the
#: shared 2-core machine (docs/dem.md); results do not depend on it (fixed summation order).
DEM_THREADS = 1

#: Fewest steps between two rows of ``modes/layering``: one row costs about 30-55 DEM steps
#: at any N (0.1-0.18 ms at N = 1024 beside 3.3 us per step, measured on the shared 2-core
#: machine), so rows 2000 steps apart add 1.5-3 % to the DEM.
LAYERING_MIN_EVERY = 2000
#: Rows of ``modes/layering`` aimed at over a long run (fewer when the run is short).
LAYERING_SAMPLES = 2000
#: The layering mode whose slow rate the report measures (theory-free, beside the fitted one).
SLOW_RATE_MODE = 1


def layering_every(until_tau: float, eps: float, dt: float) -> int:
    r"""Steps between the ``modes/layering`` rows of a DEM run to ``until_tau``.

    ``max(LAYERING_MIN_EVERY, ceil(steps / LAYERING_SAMPLES))`` with ``steps =
    until_tau / (eps^2 dt)`` (``dt`` in :math:`2d/U`): at most :data:`LAYERING_SAMPLES` rows, and
    never more than a few per cent of the run's cost (:data:`LAYERING_MIN_EVERY`).

    Parameters
    ----------
    until_tau : float
        End of the run, in :math:`\tau`.
    eps : float
        Shear rate :math:`\epsilon = 2d/L`.
    dt : float
        DEM time step, in :math:`2d/U`.
    """
    steps = float(until_tau) / (float(eps) ** 2 * float(dt))
    return max(LAYERING_MIN_EVERY, math.ceil(steps / LAYERING_SAMPLES))


def replica_seed(seed: int, replica: int) -> int:
    """The random seed of replica ``replica`` of a scene with ``dem.seed = seed``.

    Replica 0 keeps the scene's seed; the others get seeds drawn from
    ``numpy.random.SeedSequence([seed, replica])``, so that the replicas of two scenes with
    neighbouring seeds never coincide.

    Parameters
    ----------
    seed : int
        The scene's ``dem.seed``.
    replica : int
        The replica's index (0 for the first run).
    """
    if replica == 0:
        return int(seed)
    return int(np.random.SeedSequence([int(seed), int(replica)]).generate_state(1)[0])


@dataclass(frozen=True)
class DemConfig:
    """What the ``dem`` stage runs: the system and its start, its end and its snapshots.

    Parameters
    ----------
    simulation : dict
        The DEM run of replica 0 as :meth:`shearband.dem.SimulationConfig.to_dict` gives it
        (box side in ``d``, contact law, ``dt`` in :math:`2d/U`, seed, start); the other
        replicas differ only by their seed (:func:`replica_seed`).  A mapping rather than the
        object, so that the stage module imports no DEM code and the other stages' code
        hashes do not follow the DEM's.
    checkpoint_seconds : float
        Wall-clock seconds between two checkpoints.
    replicas : int
        Number of independent runs.
    until_tau : float
        End of the run, in ``tau``.
    group_taus : tuple of float
        Starts of the snapshot groups, in ``tau``.
    samples : int
        Frames per snapshot group.
    sample_every : int
        Steps between two frames of a group.
    observables : tuple of str
        Observables recorded during the run.
    observables_every : int
        Steps between two records of the observables.
    """

    simulation: dict[str, float | int | str | bool]
    checkpoint_seconds: float
    replicas: int
    until_tau: float
    group_taus: tuple[float, ...]
    samples: int
    sample_every: int
    observables: tuple[str, ...] = ()
    observables_every: int = 0

    @classmethod
    def from_scene(cls, scene: Scene) -> DemConfig:
        """The DEM of ``scene`` (``[dem]``, the snapshot groups of ``[compare]``)."""
        from ...dem.config import SimulationConfig  # defers numba's import to a DEM stage
        from ...params import ShearBox

        box, d, c = scene.box(), scene.dem, scene.compare
        dt, until = scene.time_step(), scene.until_tau()
        run = SimulationConfig(
            ShearBox(box.n, box_length=box.box_length),  # the box of its side, as stored
            scene.contact_law(),
            dt,
            seed=d.seed,
            initial=d.initial,
            seed_amplitude=d.seed_amplitude if d.initial == "seeded" else 0.0,
            seed_mode=d.seed_mode,
            threads=DEM_THREADS,
        )
        return cls(
            simulation=run.to_dict(),
            checkpoint_seconds=d.checkpoint_seconds,
            replicas=d.replicas,
            until_tau=until,
            group_taus=tuple(scene.group_taus()),
            samples=c.samples,
            sample_every=c.sample_every,
            observables=(SERIES_NAME,),
            observables_every=layering_every(until, box.eps, dt),
        )


def _replica_files(wd: Path, replica: int) -> tuple[Path, Path]:
    tail = "" if replica == 0 else f"_r{replica}"
    return wd / f"trajectory{tail}.h5", wd / f"checkpoint{tail}.npz"


def run_replica(cfg: DemConfig, wd: str, replica: int, progress: bool) -> dict[str, float]:
    """Run (or resume) replica ``replica`` of the scene's DEM; return its diagnostics.

    A module-level function, so that the task farm's spawned workers can call it.

    Parameters
    ----------
    cfg : DemConfig
        The DEM stage's configuration.
    wd : str
        The stage directory (trajectory and checkpoint files).
    replica : int
        The replica's index (its seed: :func:`replica_seed`).
    progress : bool
        Show the run's progress bar.
    """
    from ...dem import Simulation, SimulationConfig

    traj, ck = _replica_files(Path(wd), replica)
    if ck.exists():
        logger.info("resuming the DEM from %s", ck)
        sim = Simulation.resume(ck, progress=progress, threads=DEM_THREADS)
    else:
        run = SimulationConfig.from_dict(cfg.simulation)
        sim = Simulation.from_config(
            run.replace(seed=replica_seed(run.seed, replica), threads=DEM_THREADS)
        )
        sim.run(
            until_tau=cfg.until_tau,
            snapshot_taus=list(cfg.group_taus),
            samples=cfg.samples,
            sample_every=cfg.sample_every,
            path=traj,
            progress=progress,
            checkpoint_path=ck,
            checkpoint_every_s=cfg.checkpoint_seconds,
            observables_every=cfg.observables_every,
            observables=list(cfg.observables) or None,
        )
    return {k: float(v) for k, v in sim.diagnostics().items()}


def _task(kind: str, *args: Any) -> Any:
    """One task of the DEM stage's farm: a replica, or the warm-up of a kernel family."""
    if kind == "warm":
        from ..compilation import warm

        return warm(*args)
    return run_replica(*args)


@fill_in_docstring
def dem_stage(cfg: DemConfig, inputs: Inputs, wd: Path, ctx: StageContext = CTX) -> DemOutput:
    r"""Run (or resume) the scene's DEM replicas; snapshots in groups of ``samples`` frames.

    Parameters
    ----------
    cfg : DemConfig
        The run (box side in :math:`d`, :math:`dt` in :math:`2d/U`), its end and its snapshot
        groups (:math:`\tau`).
    inputs : Inputs
        None used (the DEM starts the graph).
    wd : Path
        {ARG_STAGE_DIR}
    ctx : StageContext
        {ARG_STAGE_CONTEXT}
    """
    from ...farm import default_workers, map_tasks
    from ..compilation import cold_families

    n_rep = cfg.replicas
    cold = cold_families()
    tasks: list[tuple[Any, ...]] = []
    if cold:
        ctx.say(f"compiling numba kernels ({', '.join(cold)}; first run only, cached after) ...")
        if "coarse" in cold:  # on its own worker, beside the DEM
            tasks.append(("warm", "coarse"))
    workers = default_workers(n_rep + len(tasks), ctx.workers)
    tasks += [("replica", cfg, str(wd), r, ctx.progress and workers == 1) for r in range(n_rep)]
    if n_rep > 1:
        ctx.say(f"{n_rep} DEM replicas on {workers} worker(s)")
    t0 = time.perf_counter()
    out = map_tasks(
        "shearband.scenes.stages.dem:_task",
        tasks,
        workers=workers,
        progress=ctx.progress and workers > 1,
        desc="DEM runs",
        unit="run",
    )
    if cold:
        ctx.say(f"kernels compiled and DEM run in {time.perf_counter() - t0:.1f} s")
    diags = out[len(out) - n_rep :]
    paths = [_replica_files(wd, r)[0] for r in range(n_rep)]
    return DemOutput(paths[0], list(cfg.group_taus), diags[0], paths if n_rep > 1 else None)


@dataclass(frozen=True)
class SlowRateConfig:
    """The layering mode whose slow rate is measured, and how the DEM started."""

    mode: int
    seeded: bool
    seed_mode: int
    eps: float

    @classmethod
    def from_scene(cls, scene: Scene) -> SlowRateConfig:
        """Mode :data:`SLOW_RATE_MODE` of the scene's DEM."""
        d = scene.dem
        eps = scene.box().eps
        return cls(SLOW_RATE_MODE, d.initial == "seeded", d.seed_mode, eps)


@fill_in_docstring
def slow_rate_stage(
    cfg: SlowRateConfig, inputs: Inputs, wd: Path, ctx: StageContext = CTX
) -> SlowRateOutput:
    r"""The theory-free slow rate of mode ``cfg.mode`` of the DEM replicas.

    A resolved rate has a standard error below
    :data:`~shearband.modes.seeded.RESOLVED_FRACTION` of its size (the seeded estimator's own
    test).

    The record: ``rate`` and ``stderr`` per unit ``tau`` (the units of the rate fitted to the
    band amplitude; ``rate_t``, ``stderr_t`` in ``1/(2d/U)``, ``rate = rate_t / eps^2``),
    ``method``, ``mode``, ``units``, ``window_tau``, ``n_replicas``, ``resolved`` and, when the
    rate is not resolved or not measured, ``note`` saying why in words.

    Parameters
    ----------
    cfg : SlowRateConfig
        The mode, how the DEM started and :math:`\epsilon`.
    inputs : Inputs
        ``dem`` (:class:`DemOutput`).
    wd : Path
        {ARG_STAGE_DIR}
    ctx : StageContext
        {ARG_STAGE_CONTEXT}
    """
    from ...modes.seeded import RESOLVED_FRACTION, rate_resolved
    from ...modes.slow_rate import measured_slow_rate

    mode = int(cfg.mode)
    paths = input_value(inputs, "dem", DemOutput).trajectories()
    rec: dict[str, Any] = dict(rate=None, stderr=None, rate_t=None, stderr_t=None, mode=mode)
    rec.update(units="1/tau (tau = eps^2 t); rate_t, stderr_t in 1/(2d/U)", resolved=False)
    rec.update(method=None, n_replicas=len(paths), window_tau=None, note=None)
    if not cfg.seeded:
        rec["note"] = (
            "not measured: the DEM starts from a random state and the seeded estimator needs "
            "a seeded layer (`shearband modes TRAJ` gives the fluctuation estimate)"
        )
        return SlowRateOutput(rec)
    if int(cfg.seed_mode) != mode:
        rec["note"] = f"not measured: the DEM seeds mode {cfg.seed_mode}, not mode {mode}"
        return SlowRateOutput(rec)
    try:
        sr = measured_slow_rate(paths, mode)
    except ValueError as exc:
        rec["note"] = f"not resolved: {exc}"
        return SlowRateOutput(rec)
    per_tau = sr.in_unit(PER_TAU, float(cfg.eps))
    rec.update(rate=per_tau.value, stderr=per_tau.err, rate_t=sr.value, stderr_t=sr.err)
    rec["method"] = (
        f"seeded estimator over {sr.n_replicas} replicas (jackknife error)"
        if sr.estimator == "seeded"
        else "one exponential fit to one run (Ornstein-Uhlenbeck bootstrap error)"
    )
    rec["window_tau"] = list(per_tau.window or ())
    rec["n_points"] = sr.n_points
    if rate_resolved(sr.value, sr.err):
        rec["resolved"] = True
    else:
        rec["note"] = (
            f"not resolved: the standard error is not below {RESOLVED_FRACTION:g} of the rate "
            f"({sr.n_points} samples, {sr.n_replicas} run(s))"
        )
    return SlowRateOutput(rec)


@dataclass(frozen=True)
class HistoryConfig:
    """The band mode ``m`` and the highest density mode kept."""

    band_mode: int
    modes: int

    @classmethod
    def from_scene(cls, scene: Scene) -> HistoryConfig:
        """The scene's seeded mode, modes up to :data:`HISTORY_MODES`."""
        return cls(band_mode=scene.dem.seed_mode, modes=HISTORY_MODES)


@fill_in_docstring
def history_stage(
    cfg: HistoryConfig, inputs: Inputs, wd: Path, ctx: StageContext = CTX
) -> HistoryOutput:
    """Density modes ``c_0..c_M`` of every snapshot group of every DEM replica.

    Parameters
    ----------
    cfg : HistoryConfig
        The band mode and the highest density mode kept.
    inputs : Inputs
        ``dem`` (:class:`DemOutput`).
    wd : Path
        {ARG_STAGE_DIR}
    ctx : StageContext
        {ARG_STAGE_CONTEXT}
    """
    hists = []
    for path in input_value(inputs, "dem", DemOutput).trajectories():
        with _band_frames(path) as (heights, groups, taus, L, n):
            hists.append(
                band_history(heights, groups, taus, box_length=L, modes=cfg.modes, n_particles=n)
            )
    hist = combine_replicas(hists)
    return HistoryOutput(hist.save(wd / "history.npz"), int(cfg.band_mode))


@contextlib.contextmanager
def _band_frames(
    path: Path,
) -> Iterator[tuple[Callable[[int], np.ndarray], np.ndarray, np.ndarray, float, int]]:
    """The trajectory read of the history: ``(heights(k), groups, taus, L, N)``.

    ``heights(k)`` reads the particle heights (d) of frame k from the open trajectory.
    """
    from ...io import open_trajectory

    with open_trajectory(path) as tr:
        yield (
            lambda k: tr.frame(k, velocities=False).positions[:, 1],
            np.asarray(tr.sample_groups),
            np.asarray(tr.taus),
            float(tr.box_length),
            int(tr.n),
        )
