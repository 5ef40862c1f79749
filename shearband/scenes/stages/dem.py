"""DEM stages: the particle run (``dem``) and the band-mode history of its snapshot groups.

``dem`` runs :class:`shearband.dem.Simulation` (or resumes it from the checkpoint an
interrupted run left in the stage directory) and writes the H5MD trajectory;
``history`` averages the density modes of every snapshot group
(:func:`shearband.compare.history.band_history`).
"""

from __future__ import annotations

import contextlib
import functools
import logging
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ...compare.history import BandHistory, band_history
from ..results import CTX, Config, Inputs, StageContext, StageOutput

logger = logging.getLogger(__name__)

__all__ = ["DEM_THREADS", "DemOutput", "HistoryOutput", "dem_stage", "history_stage"]

#: Threads of the DEM kernel: the serial kernel was measured faster than two threads on the
#: shared 2-core machine (docs/dem.md); results do not depend on it (fixed summation order).
DEM_THREADS = 1


@dataclass(frozen=True)
class DemOutput(StageOutput):
    """The DEM run: its trajectory (H5MD), snapshot-group times and end-of-run diagnostics."""

    trajectory: Path
    group_taus: list[float]
    diagnostics: dict[str, float]


def dem_stage(cfg: Config, inputs: Inputs, wd: Path, ctx: StageContext = CTX) -> DemOutput:
    """Run (or resume) the scene's DEM; snapshots in groups of ``samples`` frames."""
    from ...dem import Simulation
    from ...params import ContactLaw, ShearBox

    traj, ck = wd / "trajectory.h5", wd / "checkpoint.npz"
    if ck.exists():
        logger.info("resuming the DEM from %s", ck)
        sim = Simulation.resume(ck, progress=ctx.progress, threads=DEM_THREADS)
    else:
        box = ShearBox(cfg["n"], box_length=cfg["box_length"])
        law = ContactLaw(k_n=cfg["k_n"], eta_n=cfg["eta_n"])
        seeded = cfg["initial"] == "seeded"
        sim = Simulation(
            box,
            law,
            cfg["dt"],
            seed=cfg["seed"],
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
            progress=ctx.progress,
            checkpoint_path=ck,
            checkpoint_every_s=cfg["checkpoint_seconds"],
        )
    diag = {k: float(v) for k, v in sim.diagnostics().items()}
    return DemOutput(traj, list(cfg["group_taus"]), diag)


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
    """Density modes ``c_0..c_M`` of every snapshot group of the DEM trajectory."""
    with _band_frames(inputs["dem"].value.trajectory) as (heights, groups, taus, L, n):
        hist = band_history(heights, groups, taus, box_length=L, modes=cfg["modes"], n_particles=n)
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
