"""The ``coarse`` stage: sample-averaged coarse-grained fields and the paper's profiles.

Calls :func:`shearband.coarse.average_snapshots` on the DEM trajectory and stores three
py-pde storage files (one entry per compare time ``tau``):

* ``fields.h5``: the sample mean of the 2D fields (``FieldCollection`` nu, u, w, theta on
  the box grid :math:`[0, L]^2` in d);
* ``profiles.h5``: the x-averaged, (anti)symmetrised profiles of Eqs. (barnu)-(baruy) on the
  half zeta grid ``[0, 1]``;
* ``profiles_stderr.h5``: their standard errors over the K samples.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from ...docstrings import fill_in_docstring
from ..results import CTX, Inputs, StageContext, input_value
from ..storage import UNITS, write_fields
from .outputs import CoarseOutput, DemOutput

if TYPE_CHECKING:
    from ..loader import Scene

__all__ = ["CoarseConfig", "CoarseOutput", "coarse_stage"]


@dataclass(frozen=True)
class CoarseConfig:
    """The compare times ``taus``, ``samples`` frames each, the fields, the grid (cells per
    side) and the kernel width (``d``) of :func:`shearband.coarse.average_snapshots`.
    """

    taus: tuple[float, ...]
    samples: int
    fields: tuple[str, ...]
    grid: int
    width: float

    @classmethod
    def from_scene(cls, scene: Scene) -> CoarseConfig:
        """``[coarse]`` at the compare times of ``[compare]``."""
        c, co = scene.compare, scene.coarse
        return cls(c.taus, c.samples, co.fields, co.grid, co.width)


@fill_in_docstring
def coarse_stage(
    cfg: CoarseConfig, inputs: Inputs, wd: Path, ctx: StageContext = CTX
) -> CoarseOutput:
    r"""Coarse-grain and sample-average the DEM trajectory around each compare time.

    Parameters
    ----------
    cfg : CoarseConfig
        Grid, kernel width (:math:`d`) and compare times (:math:`\tau`).
    inputs : Inputs
        ``dem`` (:class:`~shearband.scenes.stages.outputs.DemOutput`).
    wd : Path
        {ARG_STAGE_DIR}
    ctx : StageContext
        {ARG_STAGE_CONTEXT}
    """
    from ...coarse.averaging import average_snapshots

    trajectory = input_value(inputs, "dem", DemOutput).trajectory
    res = average_snapshots(
        trajectory,
        taus=list(cfg.taus),
        samples=cfg.samples,
        fields=list(cfg.fields),
        grid=cfg.grid,
        width=cfg.width,
        profiles=True,
        progress=ctx.progress,
    )
    taus = [r.tau for r in res]
    info = {
        "scene": ctx.scene,
        "units": UNITS,
        "tau": taus,
        "mean_frame_tau": [r.mean_frame_tau for r in res],
        "samples": cfg.samples,
        "kernel_width": cfg.width,
    }
    fields = write_fields(
        wd / "fields.h5",
        [r.fields for r in res],
        taus,
        dict(info, quantity="sample mean of the coarse-grained fields on the box grid [0, L]^2"),
    )
    profiles, stderr = [], []
    for r in res:
        if r.profiles is None:  # pragma: no cover - profiles=True above
            raise RuntimeError("average_snapshots returned no profiles")
        profiles.append(r.profiles.mean)
        stderr.append(r.profiles.stderr)
    prof = write_fields(
        wd / "profiles.h5",
        profiles,
        taus,
        dict(info, quantity="x-averaged, (anti)symmetrised profiles, Eqs. (barnu)-(baruy)"),
    )
    err = write_fields(
        wd / "profiles_stderr.h5",
        stderr,
        taus,
        dict(info, quantity="standard error of the profiles over the samples"),
    )
    return CoarseOutput(
        taus=taus,
        mean_frame_taus=[r.mean_frame_tau for r in res],
        fields=list(cfg.fields),
        frames=[int(r.frames[0]) for r in res],
        fields_file=fields,
        profiles_file=prof,
        stderr_file=err,
    )
