r"""The schedule of a DEM run: final step, snapshot frames, observables, output files.

Times are in the paper's unit :math:`2d/U` (``t``) or the slow time :math:`\tau = \epsilon^2 t` with
:math:`\epsilon = 2d/L`; a time is turned into a step number by :math:`\operatorname{round}(t /
dt)`.

Snapshot sampling: every requested time ``t_g`` gets ``samples`` frames at the steps
:math:`\operatorname{round}(t_g / dt) + k \cdot \mathtt{sample\_every}` for :math:`k = 0 \ldots
\text{samples} - 1`, i.e. the group *starts* at the requested time (so ``tau = 0`` works); the run
is extended past ``until`` if the last group needs it.  All frames of group ``g`` carry
:math:`\mathtt{sample\_group} = g`.

Observables (:mod:`shearband.dem.observables`) are evaluated at every step that is a multiple
of ``observables_every`` from the start of the run to its end, independently of the frames.

A :class:`RunPlan` is fixed when the run starts (and stored in its checkpoints); what has
been done so far is a :class:`RunProgress`.
"""

from __future__ import annotations

import logging
import os
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..io import partial_name
from ..params import check_range
from .config import check_int

logger = logging.getLogger(__name__)

__all__ = ["RunPlan", "RunProgress", "file_identity"]


def file_identity(path: str | os.PathLike) -> str | None:
    """``"device:inode:size:mtime_ns"`` of an existing file, ``None`` if there is none."""
    try:
        st = os.stat(path)
    except FileNotFoundError:
        return None
    return f"{st.st_dev}:{st.st_ino}:{st.st_size}:{st.st_mtime_ns}"


@dataclass(frozen=True)
class RunPlan:
    """What a run does, fixed when it starts (see the module docstring).

    Attributes
    ----------
    end_step : int
        The step the run ends at.
    frame_steps, frame_groups : tuple of int
        The steps of the snapshot frames and their sample groups, ascending.
    snapshot_taus : tuple of float
        The requested snapshot times (``tau``), one per group.
    samples, sample_every : int
        Frames per group and steps between them.
    observables : tuple of str
        Names of the observables recorded (:mod:`shearband.dem.observables`).
    observables_every : int
        Steps between observable rows (0: none).
    path : str or None
        The trajectory file (resolved), written under :attr:`partial_path` until the run
        ends, then renamed.
    partial_path : str or None
        Where the trajectory grows while the run is under way.
    checkpoint_path : str or None
        The checkpoint file (resolved).
    checkpoint_every_s : float
        Wall-clock seconds between checkpoints.
    run_id : str or None
        The run's identity, written to its trajectory and checkpoints (None: a run of
        shearband 0.2, which had none).
    replaces : str or None
        :func:`file_identity` of the file at :attr:`path` when the run started (the one it
        may replace at its end); None if there was none.
    """

    end_step: int
    frame_steps: tuple[int, ...] = ()
    frame_groups: tuple[int, ...] = ()
    snapshot_taus: tuple[float, ...] = ()
    samples: int = 1
    sample_every: int = 1
    observables: tuple[str, ...] = ()
    observables_every: int = 0
    path: str | None = None
    partial_path: str | None = None
    checkpoint_path: str | None = None
    checkpoint_every_s: float = 600.0
    run_id: str | None = None
    replaces: str | None = None

    @classmethod
    def build(
        cls,
        *,
        step: int,
        dt: float,
        eps: float,
        run_id: str,
        until_tau: float | None = None,
        until_t: float | None = None,
        snapshot_taus: Sequence[float] = (),
        snapshot_ts: Sequence[float] = (),
        samples: int = 1,
        sample_every: int = 1,
        path: str | os.PathLike | None = None,
        checkpoint_path: str | os.PathLike | None = None,
        checkpoint_every_s: float = 600.0,
        observables: Sequence[str] = (),
        observables_every: int = 0,
    ) -> RunPlan:
        """Validate the arguments of :meth:`shearband.dem.Simulation.run` into a plan.

        Parameters
        ----------
        step : int
            The current step.
        dt : float
            The time step (:math:`2d/U`).
        eps : float
            The shear rate :math:`\\epsilon = 2d/L` (:math:`\\tau = \\epsilon^2 t`).
        run_id : str
            The run's id (tags its partial outputs).
        until_tau, until_t, snapshot_taus, snapshot_ts, samples, sample_every
            As for :meth:`shearband.dem.Simulation.run` (``tau``; ``t`` in :math:`2d/U`).
        path, checkpoint_path, checkpoint_every_s, observables, observables_every
            As for :meth:`shearband.dem.Simulation.run`.

        Returns
        -------
        RunPlan

        Raises
        ------
        ValueError, TypeError
            Naming the argument, its value and the valid range.
        """
        if until_tau is not None and until_t is not None:
            raise ValueError("give at most one of until_tau and until_t")
        if len(snapshot_taus) and len(snapshot_ts):
            raise ValueError("give at most one of snapshot_taus and snapshot_ts")
        eps2 = eps**2
        if len(snapshot_taus):
            times = [check_range("snapshot_taus", v, 0.0, None) / eps2 for v in snapshot_taus]
        else:
            times = [check_range("snapshot_ts", v, 0.0, None) for v in snapshot_ts]
        samples = check_int("samples", samples, 1)
        sample_every = check_int("sample_every", sample_every, 1)
        checkpoint_every_s = check_range("checkpoint_every_s", checkpoint_every_s, 0.0, None)
        order = np.argsort(times, kind="stable")
        times = [times[k] for k in order]
        bases = [int(round(t / dt)) for t in times]
        frame_steps: list[int] = []
        frame_groups: list[int] = []
        for g, b in enumerate(bases):
            if b < step:
                raise ValueError(
                    f"snapshot time t = {times[g]:.6g} (step {b}) lies before the current "
                    f"step {step}"
                )
            if frame_steps and b <= frame_steps[-1]:
                raise ValueError(
                    f"snapshot groups overlap: the group at t = {times[g]:.6g} starts at step "
                    f"{b}, before the previous group ends at step {frame_steps[-1]} "
                    f"(samples = {samples}, sample_every = {sample_every})"
                )
            for k in range(samples):
                frame_steps.append(b + k * sample_every)
                frame_groups.append(g)
        if until_tau is not None:
            end = int(round(check_range("until_tau", until_tau, 0.0, None) / eps2 / dt))
        elif until_t is not None:
            end = int(round(check_range("until_t", until_t, 0.0, None) / dt))
        elif frame_steps:
            end = frame_steps[-1]
        else:
            raise ValueError("give until_tau, until_t or snapshot times")
        if frame_steps and frame_steps[-1] > end:
            logger.info("run extended to step %d for the last snapshot group", frame_steps[-1])
            end = frame_steps[-1]
        if end < step:
            raise ValueError(f"the final step {end} lies before the current step {step}")
        observables_every = check_int("observables_every", observables_every, 0)
        names = tuple(str(n) for n in observables) if observables_every > 0 else ()
        if frame_steps and path is None:
            raise ValueError("path is required when snapshots are requested")
        if names and path is None:
            raise ValueError("path is required when observables are recorded")
        final = None if path is None else Path(path).resolve()
        if final is not None and final.is_dir():
            raise ValueError(f"path {final} is a directory; give a trajectory file name")
        ckpt = None if checkpoint_path is None else Path(checkpoint_path).resolve()
        if final is not None and ckpt is not None and final == ckpt:
            raise ValueError(
                f"path and checkpoint_path are the same file {final}; give two different names"
            )
        return cls(
            end_step=int(end),
            frame_steps=tuple(int(s) for s in frame_steps),
            frame_groups=tuple(int(g) for g in frame_groups),
            snapshot_taus=tuple(float(t * eps2) for t in times),
            samples=samples,
            sample_every=sample_every,
            observables=names,
            observables_every=observables_every if names else 0,
            path=None if final is None else str(final),
            partial_path=None if final is None else str(partial_name(final, run_id[:12])),
            checkpoint_path=None if ckpt is None else str(ckpt),
            checkpoint_every_s=checkpoint_every_s,
            run_id=run_id,
            replaces=None if final is None else file_identity(final),
        )

    def observable_due(self, step: int) -> bool:
        """True if the observables are recorded at ``step``."""
        return self.observables_every > 0 and step % self.observables_every == 0

    def next_observable_step(self, step: int) -> int | None:
        """The first recording step after ``step`` (None: no observables)."""
        if self.observables_every <= 0:
            return None
        return (step // self.observables_every + 1) * self.observables_every

    def to_dict(self) -> dict[str, Any]:
        """The plan as plain values (stored in checkpoints)."""
        d = asdict(self)
        for k in ("frame_steps", "frame_groups", "snapshot_taus", "observables"):
            d[k] = list(d[k])
        return d

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> RunPlan:
        """Inverse of :meth:`to_dict`."""
        return cls(
            end_step=int(d["end_step"]),
            frame_steps=tuple(int(s) for s in d["frame_steps"]),
            frame_groups=tuple(int(g) for g in d["frame_groups"]),
            snapshot_taus=tuple(float(t) for t in d["snapshot_taus"]),
            samples=int(d["samples"]),
            sample_every=int(d["sample_every"]),
            observables=tuple(d.get("observables", ())),
            observables_every=int(d.get("observables_every", 0)),
            path=d["path"],
            partial_path=d.get("partial_path", d["path"]),
            checkpoint_path=d["checkpoint_path"],
            checkpoint_every_s=float(d["checkpoint_every_s"]),
            run_id=d.get("run_id"),
            replaces=d.get("replaces"),
        )


@dataclass
class RunProgress:
    """What a run has done so far (stored in its checkpoints with the plan).

    Attributes
    ----------
    frames_written : int
        Snapshot frames in the trajectory.
    observable_rows : dict of str to int
        Rows of each observables time series in the trajectory.
    last_observable_step : int
        Step of the last observable rows (-1: none yet).
    finished : bool
        The run reached its end step and its trajectory is complete.
    """

    frames_written: int = 0
    observable_rows: dict[str, int] = field(default_factory=dict)
    last_observable_step: int = -1
    finished: bool = False

    def to_dict(self) -> dict[str, Any]:
        """The progress as plain values."""
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> RunProgress:
        """Inverse of :meth:`to_dict` (also reads the plan dicts of shearband 0.2)."""
        return cls(
            frames_written=int(d.get("frames_written", 0)),
            observable_rows={str(k): int(v) for k, v in d.get("observable_rows", {}).items()},
            last_observable_step=int(d.get("last_observable_step", -1)),
            finished=bool(d.get("finished", False)),
        )
