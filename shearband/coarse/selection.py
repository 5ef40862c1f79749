"""Which frames of a trajectory are averaged for a requested time (the paper's K samples).

The trajectory itself is read through :mod:`shearband.io` (:func:`shearband.io.open_trajectory`,
one :class:`shearband.io.Frame` per frame); this module only chooses the frames.
"""

from __future__ import annotations

import logging

import numpy as np

from ..io import TrajectoryError, TrajectoryReader
from ..params import check_real

logger = logging.getLogger(__name__)

__all__ = ["select_frames"]


def select_frames(reader: TrajectoryReader, tau: float, samples: int) -> list[int]:
    """Frames to average for the requested time ``tau`` (the paper's K = 100 samples).

    With sample groups (the DEM writes K consecutive frames per requested snapshot time), the group
    whose ``parameters["snapshot_taus"]`` entry is nearest ``tau`` is used and must lie within
    :math:`1\\times 10^{-3} \\max(1, \\lvert \\tau\\rvert )`; of its frames the ``samples`` nearest
    in tau are taken.  Without groups the ``samples`` frames nearest in tau are taken.  Fewer
    available frames than ``samples`` give a warning, none an error.

    Parameters
    ----------
    reader : TrajectoryReader
        The open trajectory.
    tau : float
        Requested time, in the paper's :math:`\\tau` (the trajectory's frame times).
    samples : int
        Frames to average (K; >= 1).

    Returns
    -------
    list of int
        Frame indices, sorted.
    """
    tau = check_real("taus", tau)
    if isinstance(samples, bool) or int(samples) != samples or samples < 1:
        raise ValueError(f"samples = {samples!r} is outside the valid range [1, inf) (integer)")
    if reader.n_frames == 0:
        raise TrajectoryError(f"trajectory {reader.path} is empty (no complete frames)")
    taus = reader.taus
    groups = reader.sample_groups
    snap = reader.parameters.get("snapshot_taus")
    candidates = np.arange(reader.n_frames)
    if groups is not None and snap is not None and len(np.atleast_1d(snap)) > 0:
        snap = np.atleast_1d(np.asarray(snap, dtype=float))
        g = int(np.argmin(np.abs(snap - tau)))
        if abs(snap[g] - tau) > 1e-3 * max(1.0, abs(tau)):
            raise ValueError(
                f"taus: no snapshot group at tau = {tau} in {str(reader.path)!r}; the file's "
                f"snapshot times are {snap.tolist()}"
            )
        candidates = candidates[groups == g]
        if candidates.size == 0:
            raise ValueError(
                f"taus: the snapshot group at tau = {snap[g]} has no complete frames in "
                f"{str(reader.path)!r} (the run stopped earlier)"
            )
    order = candidates[np.argsort(np.abs(taus[candidates] - tau), kind="stable")]
    chosen = sorted(int(i) for i in order[: int(samples)])
    nearest = float(taus[order[0]])
    if not abs(nearest - tau) <= 1e-3 * max(1.0, abs(tau)):
        logger.warning("tau = %g: the nearest frame is at tau = %g", tau, nearest)
    if len(chosen) < samples:
        logger.warning(
            "tau = %g: only %d of the %d requested samples are available", tau, len(chosen), samples
        )
    return chosen
