"""DEM stages: the particle runs (``dem``) and the band-mode history of their snapshot groups.

``dem`` runs the scene's :class:`shearband.dem.Simulation` ``dem.replicas`` times (seeds derived
from ``dem.seed``; replica 0 has the seed itself), on the local cores through the package's task
farm (:func:`shearband.sweep.map_tasks`), or resumes each from the checkpoint an interrupted run
left in the stage directory; it writes one H5MD trajectory per replica (``trajectory.h5``,
``trajectory_r1.h5``, ...).  On a first run it says that the kernels are being compiled and, if
a core is free, compiles the coarse-graining kernels beside the DEM
(:mod:`shearband.scenes.compilation`).  ``history`` averages the density modes of every snapshot
group of every replica (:func:`shearband.compare.history.band_history`,
:func:`~shearband.compare.history.combine_replicas`).
"""

from __future__ import annotations

import contextlib
import functools
import logging
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ...compare.history import BandHistory, band_history, combine_replicas
from ..results import CTX, Config, Inputs, StageContext, StageOutput

logger = logging.getLogger(__name__)

__all__ = [
    "DEM_THREADS",
    "DemOutput",
    "HistoryOutput",
    "dem_stage",
    "history_stage",
    "replica_seed",
]

#: Threads of the DEM kernel: the serial kernel was measured faster than two threads on the
#: shared 2-core machine (docs/dem.md); results do not depend on it (fixed summation order).
DEM_THREADS = 1


def replica_seed(seed: int, replica: int) -> int:
    """The random seed of replica ``replica`` of a scene with ``dem.seed = seed``.

    Replica 0 keeps the scene's seed; the others get seeds drawn from
    ``numpy.random.SeedSequence([seed, replica])``, so that the replicas of two scenes with
    neighbouring seeds never coincide.
    """
    if replica == 0:
        return int(seed)
    return int(np.random.SeedSequence([int(seed), int(replica)]).generate_state(1)[0])


@dataclass(frozen=True)
class DemOutput(StageOutput):
    """The DEM runs: their trajectories (H5MD), snapshot-group times and diagnostics.

    Attributes
    ----------
    trajectory : Path
        Replica 0's trajectory (the fields and the figures are made from it).
    group_taus : list of float
    diagnostics : dict
        Replica 0's end-of-run diagnostics (temperature, ...).
    replicas : list of Path
        Every replica's trajectory, replica 0 first.
    """

    trajectory: Path
    group_taus: list[float]
    diagnostics: dict[str, float]
    replicas: list[Path] | None = None

    def trajectories(self) -> list[Path]:
        """Every replica's trajectory (just ``trajectory`` for one run)."""
        return list(self.replicas) if self.replicas else [self.trajectory]


def _replica_files(wd: Path, replica: int) -> tuple[Path, Path]:
    tail = "" if replica == 0 else f"_r{replica}"
    return wd / f"trajectory{tail}.h5", wd / f"checkpoint{tail}.npz"


def run_replica(cfg: Config, wd: str, replica: int, progress: bool) -> dict[str, float]:
    """Run (or resume) replica ``replica`` of the scene's DEM; return its diagnostics.

    A module-level function, so that the task farm's spawned workers can call it.
    """
    from ...dem import Simulation
    from ...params import ContactLaw, ShearBox

    traj, ck = _replica_files(Path(wd), replica)
    if ck.exists():
        logger.info("resuming the DEM from %s", ck)
        sim = Simulation.resume(ck, progress=progress, threads=DEM_THREADS)
    else:
        box = ShearBox(cfg["n"], box_length=cfg["box_length"])
        law = ContactLaw(k_n=cfg["k_n"], eta_n=cfg["eta_n"])
        seeded = cfg["initial"] == "seeded"
        sim = Simulation(
            box,
            law,
            cfg["dt"],
            seed=replica_seed(cfg["seed"], replica),
            initial=cfg["initial"],
            seed_amplitude=cfg["seed_amplitude"] if seeded else 0.0,
            seed_mode=cfg["seed_mode"],
            threads=DEM_THREADS,
        )
        sim.run(
            until_tau=cfg["until_tau"],
            snapshot_taus=cfg["group_taus"],
            samples=cfg["samples"],
            sample_every=cfg["sample_every"],
            path=traj,
            progress=progress,
            checkpoint_path=ck,
            checkpoint_every_s=cfg["checkpoint_seconds"],
        )
    return {k: float(v) for k, v in sim.diagnostics().items()}


def _task(kind: str, *args: Any) -> Any:
    """One task of the DEM stage's farm: a replica, or the warm-up of a kernel family."""
    if kind == "warm":
        from ..compilation import warm

        return warm(*args)
    return run_replica(*args)


def dem_stage(cfg: Config, inputs: Inputs, wd: Path, ctx: StageContext = CTX) -> DemOutput:
    """Run (or resume) the scene's DEM replicas; snapshots in groups of ``samples`` frames."""
    from ...sweep import map_tasks
    from ...sweep.pool import default_workers
    from ..compilation import cold_families

    n_rep = int(cfg.get("replicas", 1))
    cold = cold_families()
    tasks: list[tuple[Any, ...]] = []
    if cold:
        ctx.say(f"compiling numba kernels ({', '.join(cold)}; first run only, cached after) ...")
        if "coarse" in cold:  # on its own worker, beside the DEM
            tasks.append(("warm", "coarse"))
    workers = default_workers(n_rep + len(tasks), ctx.workers)
    tasks += [
        ("replica", dict(cfg), str(wd), r, ctx.progress and workers == 1) for r in range(n_rep)
    ]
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
    return DemOutput(paths[0], list(cfg["group_taus"]), diags[0], paths if n_rep > 1 else None)


@dataclass(frozen=True)
class HistoryOutput(StageOutput):
    """The DEM's band-mode history (``history.npz``) and the band mode."""

    file: Path
    band_mode: int

    @functools.cached_property
    def history(self) -> BandHistory:
        """The density modes of every snapshot group (read from the file once)."""
        return BandHistory.load(self.file)

    @property
    def band(self) -> np.ndarray:
        """``2 |c_m|`` of the band mode in every snapshot group."""
        return self.history.band(self.band_mode)

    @property
    def noise_level(self) -> float:
        """``sqrt(pi / N)``."""
        return self.history.noise_level


def history_stage(cfg: Config, inputs: Inputs, wd: Path, ctx: StageContext = CTX) -> HistoryOutput:
    """Density modes ``c_0..c_M`` of every snapshot group of every DEM replica."""
    hists = []
    for path in inputs["dem"].value.trajectories():
        with _band_frames(path) as (heights, groups, taus, L, n):
            hists.append(
                band_history(heights, groups, taus, box_length=L, modes=cfg["modes"], n_particles=n)
            )
    hist = combine_replicas(hists)
    return HistoryOutput(hist.save(wd / "history.npz"), int(cfg["band_mode"]))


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
