"""Coarse-grained fields of a trajectory, averaged over the K samples of each snapshot time.

The paper (Sec. III D) takes, for every time shown, the fields of 100 consecutive time
steps and averages them.  :func:`average_snapshots` does this for a trajectory file (or an
open reader): for each requested ``tau`` it selects the frames
(:func:`shearband.coarse.io.select_frames`), coarse-grains each (one
:class:`shearband.coarse.CoarseGrainer`, configured once; :func:`average_trajectory` takes
it), and returns the sample mean of the 2D fields and, optionally, the paper's profiles with
standard errors (:func:`shearband.coarse.profiles.paper_profiles`, computed frame by frame so
that only 1D profiles are kept in memory).
"""

from __future__ import annotations

import logging
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pde

from ..docstrings import fill_in_docstring
from ..io import TrajectoryReader, open_trajectory
from ..params import ContactLaw
from .fields import FIELD_NAMES, STRESS_FIELDS, _check_grid
from .grainer import CoarseGrainer
from .kernel import GaussianKernel
from .profiles import ProfileStats, sample_average, symmetrise_collection, x_average
from .selection import select_frames

logger = logging.getLogger(__name__)


@dataclass(frozen=True)
class SnapshotAverage:
    r"""Sample-averaged coarse-grained fields around one snapshot time.

    Attributes
    ----------
    tau : float
        Requested time :math:`\tau = \epsilon^2 t`.
    mean_frame_tau : float
        Mean ``tau`` of the frames used.
    frames : list of int
        Trajectory frame indices averaged (K = ``len(frames)``).
    fields : pde.FieldCollection
        Sample mean of the 2D fields on the box grid (a ratio field's mean at a cell is over
        the samples where it is defined; NaN if none).
    profiles : ProfileStats or None
        x-averaged, (anti)symmetrised profiles on :math:`0 < \zeta < 1` with the standard error
        of the sample mean (Eqs. barnu-baruy), if requested.
    """

    tau: float
    mean_frame_tau: float
    frames: list[int]
    fields: pde.FieldCollection
    profiles: ProfileStats | None


def contact_law_of(parameters: Mapping[str, Any], path: Any = None) -> ContactLaw:
    """The contact law of a trajectory from its ``parameters`` (``k_n``, ``eta_n``, ``mass``).

    Parameters
    ----------
    parameters : Mapping
        The trajectory's run parameters; ``k_n`` and ``eta_n`` are required, ``mass``
        defaults to 1 (units of the DEM: ``m``, ``d``, ``U/2``).
    path : optional
        The trajectory's file, only to name it in the error message.

    Returns
    -------
    ContactLaw

    Raises
    ------
    ValueError
        If the parameters lack ``k_n`` or ``eta_n`` (naming the file).
    """
    try:
        return ContactLaw(
            k_n=float(parameters["k_n"]),
            eta_n=float(parameters["eta_n"]),
            mass=float(parameters.get("mass", 1.0)),
        )
    except KeyError as exc:
        raise ValueError(
            f"trajectory {path}: its parameters lack {exc.args[0]!r}, which the stress fields "
            "need (the contact law)"
        ) from None


@fill_in_docstring
def average_snapshots(
    trajectory: str | Path | TrajectoryReader,
    taus: Sequence[float] | None = None,
    samples: int | None = None,
    *,
    fields: str | Iterable[str] = FIELD_NAMES,
    grid: int = 128,
    width: float = 1.0,
    cutoff: float = 4.0,
    normalisation: str = "grid",
    profiles: bool = True,
    progress: bool = True,
    kinetic_reference: str = "streaming",
) -> list[SnapshotAverage]:
    """Coarse-grain and sample-average a trajectory around each requested time.

    Parameters
    ----------
    trajectory : path or reader
        A trajectory file (opened with :func:`shearband.coarse.io.open_trajectory`) or an
        open reader.
    taus : sequence of float, optional
        Snapshot times ``tau``; default: the file's ``parameters["snapshot_taus"]``.
    samples : int, optional
        Frames K per time; default: the file's ``parameters["samples"]``, else 100.
    fields, grid, width, cutoff, normalisation
        As for :func:`shearband.coarse.coarse_grain`.
    profiles : bool
        Also compute the paper's profiles with standard errors.
    progress : bool
        {ARG_PROGRESS}
    kinetic_reference : {"streaming", "local"}
        Reference velocity of the kinetic stress of the ``sigma_*`` fields (their contact
        law is the trajectory's ``k_n``, ``eta_n``, ``mass``: :func:`contact_law_of`).

    Returns
    -------
    list of SnapshotAverage
        One per requested time, in the given order.
    """
    grainer = CoarseGrainer(
        GaussianKernel(width, cutoff),
        grid,
        fields,
        normalisation=normalisation,
        kinetic_reference=kinetic_reference,
    )
    return average_trajectory(
        grainer, trajectory, taus, samples, profiles=profiles, progress=progress
    )


def average_trajectory(
    grainer: CoarseGrainer,
    trajectory: str | Path | TrajectoryReader,
    taus: Sequence[float] | None = None,
    samples: int | None = None,
    *,
    profiles: bool = True,
    progress: bool = True,
) -> list[SnapshotAverage]:
    """Coarse-grain with ``grainer`` and sample-average a trajectory around each time.

    Parameters
    ----------
    grainer : CoarseGrainer
        The kernel, grid (cells per axis; the grid is made for the trajectory's box), fields
        and options.  Without a contact law, the stress fields take the trajectory's
        (``k_n``, ``eta_n``, ``mass``: :func:`contact_law_of`).
    trajectory, taus, samples, profiles, progress
        As for :func:`average_snapshots`.

    Returns
    -------
    list of SnapshotAverage
        One per requested time, in the given order.
    """
    from tqdm.auto import tqdm  # deferred: tqdm is heavy, loaded on first use

    names = grainer.names
    own = not isinstance(trajectory, TrajectoryReader)
    traj = trajectory if isinstance(trajectory, TrajectoryReader) else open_trajectory(trajectory)
    try:
        L = traj.box_length
        params = traj.parameters
        if taus is None:
            taus = [float(t) for t in np.atleast_1d(params.get("snapshot_taus", []))]
            if not taus:
                raise ValueError(f"taus is required: {str(traj.path)!r} stores no snapshot_taus")
        taus = [float(t) for t in taus]
        if not taus:
            raise ValueError("taus is empty")
        if samples is None:
            samples = int(params.get("samples", 100))
        contact = grainer.contact
        if contact is None and any(n in STRESS_FIELDS for n in names):
            contact = contact_law_of(params, traj.path)
        g = _check_grid(grainer.grid_spec, L)
        grainer = grainer.replace(grid=g, contact=contact)
        selections = [select_frames(traj, tau, samples) for tau in taus]
        need_v = any(n != "nu" for n in names)
        results = []
        total = sum(len(s) for s in selections)
        with tqdm(total=total, disable=not progress, desc="coarse", unit="frame") as bar:
            for tau, sel in zip(taus, selections, strict=True):
                acc = None
                frame_taus = []
                per_frame = []
                for i in sel:
                    snap = traj.frame(i, velocities=need_v)
                    fc = grainer.compute(
                        snap.positions, snap.velocities, box_length=L, offset=snap.offset
                    ).fields
                    data = np.stack([f.data for f in fc])
                    ok = np.isfinite(data)
                    if acc is None:
                        acc = np.zeros_like(data)
                        count = np.zeros(data.shape, dtype=np.int64)
                    acc += np.where(ok, data, 0.0)
                    count += ok
                    frame_taus.append(snap.tau)
                    if profiles:
                        per_frame.append(symmetrise_collection(x_average(fc)))
                    bar.update()
                with np.errstate(invalid="ignore", divide="ignore"):
                    mean = np.where(count > 0, acc / np.maximum(count, 1), np.nan)
                fc_mean = pde.FieldCollection(
                    [pde.ScalarField(g, mean[k], label=n) for k, n in enumerate(names)]
                )
                results.append(
                    SnapshotAverage(
                        tau=tau,
                        mean_frame_tau=float(np.mean(frame_taus)),
                        frames=list(sel),
                        fields=fc_mean,
                        profiles=sample_average(per_frame) if profiles else None,
                    )
                )
        return results
    finally:
        if own:
            traj.close()
