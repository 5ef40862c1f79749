"""DEM checkpoint files: the full state at a step boundary, the run plan and its progress.

A checkpoint is an ``.npz`` archive (no pickles) of the particle arrays in the kernels'
order (positions, half-step velocities, forces, particle ids) and one JSON document
(:func:`shearband.io.dumps`) with the configuration, the step, the step of the last locality
reordering, the :class:`~shearband.dem.plan.RunPlan` and the
:class:`~shearband.dem.plan.RunProgress`.  That is everything the kernels' canonical
arithmetic depends on, so a resumed run continues bit-identically
(:mod:`shearband.dem.kernels.forces`).

Checkpoints are written atomically (:func:`shearband.io.atomic_output`); a damaged or
foreign file given to :func:`read_checkpoint` raises one :class:`CheckpointError` naming it.
The plan carries the run's identity (``run_id``), which its trajectory carries too, and the
progress the number of frames and observable rows the trajectory must hold.

Format 2 (shearband 0.3); format 1 (shearband 0.2: no run identity, trajectory written in
place) is still read.
"""

from __future__ import annotations

import json
import os
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .. import __version__
from ..io import atomic_output, check_input, dumps
from .config import SimulationConfig
from .plan import RunPlan, RunProgress

__all__ = ["ARRAYS", "CHECKPOINT_FORMAT", "Checkpoint", "CheckpointError", "read_checkpoint"]

CHECKPOINT_FORMAT = 2
#: The particle arrays of a checkpoint.
ARRAYS: tuple[str, ...] = ("x", "y", "vx", "vy", "fx", "fy", "ids")


class CheckpointError(ValueError):
    """A file that is not a readable shearband checkpoint."""


@dataclass(frozen=True)
class Checkpoint:
    """The content of a checkpoint file.

    Attributes
    ----------
    config : SimulationConfig
    step : int
        The step of the state.
    last_reorder : int
        Step of the last locality reordering (-1: none).
    arrays : dict of str to ndarray
        :data:`ARRAYS`, in the kernels' particle order.
    plan : RunPlan or None
        The run under way (None: a state saved outside a run).
    progress : RunProgress or None
    version : str
        The shearband version that wrote it.
    """

    config: SimulationConfig
    step: int
    last_reorder: int
    arrays: dict[str, np.ndarray]
    plan: RunPlan | None = None
    progress: RunProgress | None = None
    version: str = __version__

    def write(self, path: str | os.PathLike) -> Path:
        """Write the checkpoint atomically to ``path``; return the path."""
        doc = {
            "format": CHECKPOINT_FORMAT,
            "version": self.version,
            "config": self.config.to_dict(),
            "step": int(self.step),
            "last_reorder": int(self.last_reorder),
            "plan": None if self.plan is None else self.plan.to_dict(),
            "progress": None if self.progress is None else self.progress.to_dict(),
        }
        payload: dict[str, Any] = {**self.arrays, "config": np.array(dumps(doc, indent=None))}
        with atomic_output(path) as tmp, open(tmp, "wb") as fh:
            # a file object, so that numpy adds no ".npz" to a name without it
            np.savez(fh, **payload)
        return Path(path)


def read_checkpoint(path: str | os.PathLike) -> Checkpoint:
    """Read a checkpoint (format 1 or 2).

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    CheckpointError
        If it is damaged (e.g. truncated), not a checkpoint, or of an unknown format: one
        line naming the file.
    """
    p = check_input(path, "checkpoint", error=CheckpointError)
    try:
        with np.load(p, allow_pickle=False) as data:
            doc = json.loads(str(data["config"]))
            arrays = {k: np.array(data[k]) for k in ARRAYS}
    except (zipfile.BadZipFile, EOFError, OSError, ValueError, KeyError) as exc:
        reason = exc.args[0] if isinstance(exc, KeyError) and exc.args else exc
        raise CheckpointError(
            f"checkpoint {p} is damaged or not a shearband checkpoint ({reason})"
        ) from None
    if not isinstance(doc, dict):
        raise CheckpointError(f"checkpoint {p} is not a shearband checkpoint")
    fmt = doc.get("format")
    try:
        if fmt == CHECKPOINT_FORMAT:
            return _format_2(doc, arrays)
        if fmt == 1:
            return _format_1(doc, arrays)
    except CheckpointError as exc:
        raise CheckpointError(f"checkpoint {p}: {exc}") from None
    except KeyError as exc:
        raise CheckpointError(f"checkpoint {p} is incomplete (missing {exc})") from None
    except (TypeError, ValueError) as exc:
        raise CheckpointError(f"checkpoint {p} holds invalid settings: {exc}") from None
    raise CheckpointError(f"checkpoint {p} has unknown format {fmt!r}")


def _check_arrays(config: SimulationConfig, arrays: dict[str, np.ndarray]) -> None:
    n = config.box.n
    for k, a in arrays.items():
        if a.shape != (n,):
            raise CheckpointError(f"checkpoint array {k} has shape {a.shape}, expected ({n},)")


def _format_2(doc: dict[str, Any], arrays: dict[str, np.ndarray]) -> Checkpoint:
    config = SimulationConfig.from_dict(doc["config"])
    _check_arrays(config, arrays)
    return Checkpoint(
        config=config,
        step=int(doc["step"]),
        last_reorder=int(doc["last_reorder"]),
        arrays=arrays,
        plan=None if doc["plan"] is None else RunPlan.from_dict(doc["plan"]),
        progress=None if doc["progress"] is None else RunProgress.from_dict(doc["progress"]),
        version=str(doc.get("version", "")),
    )


def _format_1(doc: dict[str, Any], arrays: dict[str, np.ndarray]) -> Checkpoint:
    """Shearband 0.2: the configuration at the top level; plan and progress in one dict."""
    config = SimulationConfig.from_dict(doc)
    _check_arrays(config, arrays)
    old = doc.get("plan")
    plan = progress = None
    if old is not None:
        plan = RunPlan.from_dict({**old, "partial_path": old.get("path"), "run_id": None})
        progress = RunProgress.from_dict(old)
    return Checkpoint(
        config=config,
        step=int(doc["step"]),
        last_reorder=int(doc["last_reorder"]),
        arrays=arrays,
        plan=plan,
        progress=progress,
        version=str(doc.get("version", "")),
    )
