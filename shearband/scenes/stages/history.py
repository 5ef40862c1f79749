"""The DEM's band-mode history as the later stages read it.

Written by :func:`~shearband.scenes.stages.dem.history_stage`; kept
apart from :mod:`shearband.scenes.stages.outputs` for the same reason as it (a stage's
fingerprint follows the modules of the result types it names), and from it so that the DEM
stage's fingerprint does not follow the band-history analysis it does not run.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ...compare.history import BandHistory
from ..results import StageOutput

__all__ = ["HistoryOutput"]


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
        r""":math:`2 \lvert c_m\rvert` of the band mode in every snapshot group."""
        return self.history.band(self.band_mode)

    @property
    def noise_level(self) -> float:
        r""":math:`\sqrt{\pi / N}`."""
        return self.history.noise_level
