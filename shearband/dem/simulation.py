r"""The :class:`Simulation` API: set up, run (frames, observables, checkpoints), resume.

The state, its stepping and diagnostics are :class:`~shearband.dem.engine.Engine`'s (the
base class); the parameters are one frozen :class:`~shearband.dem.config.SimulationConfig`;
:meth:`Simulation.run` turns its arguments into a :class:`~shearband.dem.plan.RunPlan` which
:mod:`shearband.dem.runner` carries out (frames, observables, checkpoints, locks, the
trajectory under its partial name); checkpoints are :mod:`shearband.dem.checkpoint` files.
Times are in the paper's unit :math:`2d/U` (``t``) or the slow time :math:`\tau = \epsilon^2 t` with
:math:`\epsilon = 2d/L`.  No random numbers are drawn after the initial state, and the arithmetic is
canonical, so a resumed run continues bit-identically.
"""

from __future__ import annotations

import dataclasses
import logging
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .. import units
from ..docstrings import fill_in_docstring
from ..io import new_run_id
from ..params import ContactLaw, ShearBox
from . import kernels, runner
from .checkpoint import Checkpoint, read_checkpoint
from .config import (
    DEFAULT_CORRECTOR,
    DEFAULT_OVERLAP_BOUND,
    DEFAULT_REORDER_EVERY,
    DEFAULT_SKIN,
    INITIAL_STATES,
    SimulationConfig,
)
from .engine import DEMBlowUpError, Engine
from .initial import DEFAULT_NOISE, initial_velocities, insert_positions
from .observables import default_observables, make_observables
from .plan import RunPlan, RunProgress

logger = logging.getLogger(__name__)

__all__ = [
    "DEFAULT_CORRECTOR",
    "DEFAULT_OVERLAP_BOUND",
    "DEFAULT_REORDER_EVERY",
    "DEFAULT_SKIN",
    "DEMBlowUpError",
    "Simulation",
]


class Simulation(Engine):
    """2D frictionless spring-dashpot disks under Lees-Edwards shear (paper Sec. III A).

    Parameters
    ----------
    box, contact, dt, seed, initial, seed_amplitude, seed_mode, noise, threads
        As in :class:`~shearband.dem.config.SimulationConfig` (``initial`` is "random" or
        "seeded"; ``threads`` default 1, the serial kernel: more threads pay only on an
        otherwise idle machine, measure with ``shearband bench dem``).
    skin, reorder_every, shear_velocity, overlap_bound, corrector : keyword-only
        As in :class:`~shearband.dem.config.SimulationConfig`.

    The state, :meth:`advance`, :meth:`frame`, :meth:`diagnostics` and the parameters as
    attributes (``sim.dt``, ``sim.box``, ...) come from :class:`~shearband.dem.engine.Engine`.

    Raises
    ------
    ValueError, TypeError
        For any invalid parameter (naming it, its value and the valid range).

    Examples
    --------
    A small box at the quick scene's area fraction, advanced by 200 steps of the default
    time step :math:`t_c/20`:

    >>> from shearband import ShearBox
    >>> from shearband.dem import Simulation
    >>> sim = Simulation(ShearBox(64, area_fraction=0.30), seed=1)
    >>> sim.advance(200)
    >>> frame = sim.frame()
    >>> frame.positions.shape
    (64, 2)
    >>> bool(abs(frame.time - 200 * sim.dt) < 1e-9)  # time in 2d/U
    True
    """

    def __init__(
        self,
        box: ShearBox,
        contact: ContactLaw | None = None,
        dt: float | None = None,
        seed: int = 0,
        initial: str = "random",
        seed_amplitude: float = 0.0,
        seed_mode: int = 1,
        noise: float = DEFAULT_NOISE,
        threads: int | None = None,
        *,
        skin: float = DEFAULT_SKIN,
        reorder_every: int = DEFAULT_REORDER_EVERY,
        shear_velocity: float = units.SHEAR_VELOCITY,
        overlap_bound: float = DEFAULT_OVERLAP_BOUND,
        corrector: bool = DEFAULT_CORRECTOR,
    ) -> None:
        if initial not in INITIAL_STATES:
            raise ValueError(f"initial = {initial!r} is not one of 'random', 'seeded'")
        self.config = SimulationConfig(
            box,
            contact,  # type: ignore[arg-type]  # None: the default law
            dt,  # type: ignore[arg-type]  # None: t_c / 20
            seed,
            initial,
            seed_amplitude,
            seed_mode,
            noise,
            threads,  # type: ignore[arg-type]  # None: 1
            skin,
            reorder_every,
            shear_velocity,
            overlap_bound,
            corrector,
        )
        L = self.box.box_length
        x, y = insert_positions(
            self.box.n,
            L,
            self.seed,
            amplitude=self.seed_amplitude,
            mode=self.seed_mode,
            stratified=self.initial == "seeded",
        )
        vx, vy = initial_velocities(y, L, self.shear_velocity, self.noise, self.seed)
        self._start(x, y, vx, vy)

    @classmethod
    def from_config(cls, config: SimulationConfig) -> Simulation:
        """The simulation of ``config``: its ``"random"`` or ``"seeded"`` start at ``t = 0``.

        ``Simulation.from_config(sim.config)`` starts a run equal to ``sim``'s, bit for bit;
        :meth:`SimulationConfig.replace` varies it (e.g. the seed of a replica).

        Examples
        --------
        >>> import numpy as np
        >>> from shearband import ShearBox
        >>> from shearband.dem import Simulation
        >>> sim = Simulation(ShearBox(64, area_fraction=0.30), seed=1)
        >>> twin = Simulation.from_config(sim.config)
        >>> sim.advance(100)
        >>> twin.advance(100)
        >>> bool(np.array_equal(sim.frame().positions, twin.frame().positions))
        True
        >>> Simulation.from_config(sim.config.replace(seed=2)).seed
        2
        """
        c = config
        return cls(
            c.box, c.contact, c.dt, c.seed, c.initial, c.seed_amplitude, c.seed_mode, c.noise,
            c.threads, skin=c.skin, reorder_every=c.reorder_every,
            shear_velocity=c.shear_velocity, overlap_bound=c.overlap_bound,
            corrector=c.corrector,
        )  # fmt: skip

    @classmethod
    def from_state(
        cls,
        box: ShearBox,
        positions: np.ndarray,
        velocities: np.ndarray,
        contact: ContactLaw | None = None,
        dt: float | None = None,
        threads: int | None = None,
        *,
        skin: float = DEFAULT_SKIN,
        reorder_every: int = DEFAULT_REORDER_EVERY,
        shear_velocity: float = units.SHEAR_VELOCITY,
        overlap_bound: float = DEFAULT_OVERLAP_BOUND,
        corrector: bool = DEFAULT_CORRECTOR,
    ) -> Simulation:
        """A simulation that starts from a given state at ``t = 0`` (Lees-Edwards offset 0).

        For hand-made configurations (tests, collision set-ups) and states taken from another
        code, e.g. a LAMMPS dump frame whose offset is 0.  ``initial`` is then ``"given"``
        and ``seed`` 0; everything else is as in :class:`Simulation`.

        Parameters
        ----------
        box : ShearBox
            Number of disks and box side.
        positions : ndarray, shape (N, 2)
            Positions in ``[0, L)`` (d), row ``i`` is disk id ``i``.
        velocities : ndarray, shape (N, 2)
            Full-step lab-frame velocities (U/2), streaming profile included.
        contact, dt, threads, skin, reorder_every, shear_velocity, overlap_bound, corrector
            As in :class:`Simulation`.

        Raises
        ------
        ValueError
            For wrong shapes, non-finite values, positions outside ``[0, L)``, and disks
            that overlap by more than ``overlap_bound`` (coincident disks included; the
            error names the pair).

        Examples
        --------
        >>> import numpy as np
        >>> from shearband import ShearBox
        >>> from shearband.dem import Simulation
        >>> box = ShearBox(2, box_length=20.0)
        >>> sim = Simulation.from_state(
        ...     box, np.array([[9.0, 10.0], [10.5, 10.0]]), np.array([[0.5, 0.0], [-0.5, 0.0]])
        ... )
        >>> sim.advance(1000)
        >>> v = sim.frame().velocities
        >>> round(float(v[1, 0] - v[0, 0]), 3)  # restitution of the head-on collision
        0.905
        """
        if not isinstance(box, ShearBox):
            raise TypeError(f"box must be a ShearBox, got {box!r}")
        pos, vel = box.check_state(positions, velocities)
        sim = cls.__new__(cls)
        sim.config = SimulationConfig(
            box,
            contact,  # type: ignore[arg-type]
            dt,  # type: ignore[arg-type]
            0,
            "given",
            0.0,
            1,
            0.0,
            threads,  # type: ignore[arg-type]
            skin,
            reorder_every,
            shear_velocity,
            overlap_bound,
            corrector,
        )
        sim._start(pos[:, 0].copy(), pos[:, 1].copy(), vel[:, 0].copy(), vel[:, 1].copy())
        return sim

    # ------------------------------------------------------------------ setup
    @fill_in_docstring
    def run(
        self,
        until_tau: float | None = None,
        until_t: float | None = None,
        snapshot_taus: Sequence[float] = (),
        snapshot_ts: Sequence[float] = (),
        samples: int = 1,
        sample_every: int = 1,
        path: str | os.PathLike | None = None,
        progress: bool = True,
        checkpoint_path: str | os.PathLike | None = None,
        checkpoint_every_s: float = 600.0,
        *,
        observables_every: int = 0,
        observables: Sequence[str] | None = None,
    ) -> Path | None:
        r"""Run to a final time, writing snapshot frames, observables and checkpoints.

        The schedule is a :class:`~shearband.dem.plan.RunPlan` (see
        :mod:`shearband.dem.plan` for how times become steps and snapshot groups), carried
        out by :func:`shearband.dem.runner.execute`: the trajectory is written under a
        partial name beside ``path`` and renamed onto ``path`` (replacing a file there) when
        the run ends; both files are locked against a second process.

        Parameters
        ----------
        until_tau, until_t : float, optional
            Final time as :math:`\tau = \epsilon^2 t` or as ``t`` (:math:`2d/U`), absolute (from
            step 0); give at most one.  Default: the last snapshot frame.
        snapshot_taus, snapshot_ts : sequence of float
            Requested snapshot times (absolute) in ``tau`` or in ``t``; give at most one kind.
        samples : int
            Frames per requested time (>= 1).
        sample_every : int
            Steps between the frames of one group (>= 1); a group starts at its time.
        path : str or Path, optional
            Trajectory file (H5MD); required if there are snapshots or observables.
        progress : bool
            {ARG_PROGRESS}
        checkpoint_path : str or Path, optional
            Checkpoint file (``.npz``), written at the start, every ``checkpoint_every_s``
            seconds of wall time (at a step boundary) and at the end.
        checkpoint_every_s : float
            Wall-clock interval between checkpoints (>= 0).
        observables_every : int, keyword-only
            Steps between rows of the observables time series (0: none); rows are taken at
            the steps divisible by it.
        observables : sequence of str, keyword-only
            Observables to record (default: every registered one but the costly mode sums,
            :func:`~shearband.dem.observables.default_observables`).

        Returns
        -------
        Path or None
            The trajectory path.

        Raises
        ------
        DEMBlowUpError
            On a blow-up; the last checkpoint is left untouched and the partial trajectory
            kept (the exception's notes say where).
        """
        names = default_observables() if observables is None else tuple(observables)
        make_observables(names)  # unknown names are refused before anything runs
        plan = RunPlan.build(
            step=self.step,
            dt=self.dt,
            eps=self.box.eps,
            run_id=new_run_id(),
            until_tau=until_tau,
            until_t=until_t,
            snapshot_taus=snapshot_taus,
            snapshot_ts=snapshot_ts,
            samples=samples,
            sample_every=sample_every,
            path=path,
            checkpoint_path=checkpoint_path,
            checkpoint_every_s=checkpoint_every_s,
            observables=names,
            observables_every=observables_every,
        )
        self._check_sane()
        self.plan, self.progress = plan, RunProgress()
        return runner.execute(self, resume=False, show_progress=progress)

    def parameters(self) -> dict[str, Any]:
        """All parameters (stored as ``/parameters`` attributes of the trajectory)."""
        plan = self.plan
        return {
            **self.config.parameters(),
            "snapshot_taus": [] if plan is None else list(plan.snapshot_taus),
            "samples": 1 if plan is None else plan.samples,
            "sample_every": 1 if plan is None else plan.sample_every,
            "observables": [] if plan is None else list(plan.observables),
            "observables_every": 0 if plan is None else plan.observables_every,
        }

    # ------------------------------------------------------------- checkpoint
    def save_checkpoint(self, path: str | os.PathLike) -> Path:
        """Write the full state, the run plan and its progress atomically.

        Returns
        -------
        Path
            The checkpoint path.
        """
        return Checkpoint(
            config=self.config,
            step=self.step,
            last_reorder=int(self._meta[kernels.META_LAST_REORDER]),
            arrays={
                "x": self.x,
                "y": self.y,
                "vx": self.vx,
                "vy": self.vy,
                "fx": self.fx,
                "fy": self.fy,
                "ids": self.ids,
            },
            plan=self.plan,
            progress=self.progress,
        ).write(path)

    @classmethod
    def load_checkpoint(cls, checkpoint_path: str | os.PathLike) -> Simulation:
        """Restore a Simulation from a checkpoint without continuing its run.

        Raises
        ------
        FileNotFoundError
            If the file does not exist.
        CheckpointError
            If it is damaged or not a checkpoint (one line naming the file).
        """
        ck = read_checkpoint(checkpoint_path)
        sim = cls.__new__(cls)
        sim.config = ck.config
        a = ck.arrays
        sim._set_state(a["x"], a["y"], a["vx"], a["vy"], a["fx"], a["fy"], a["ids"], ck.step)
        sim._meta[kernels.META_LAST_REORDER] = ck.last_reorder
        sim.plan, sim.progress = ck.plan, ck.progress
        return sim

    @classmethod
    def resume(
        cls,
        checkpoint_path: str | os.PathLike,
        *,
        progress: bool = True,
        finish: bool = True,
        threads: int | None = None,
    ) -> Simulation:
        """Restore a run from its checkpoint and (by default) continue it to its end.

        The partial trajectory named in the checkpoint is reopened if it carries the run's
        identity; frames and observable rows written after the checkpoint are dropped (they
        are rewritten identically); at the end it is renamed onto its final name.

        Parameters
        ----------
        checkpoint_path : str or Path
            A checkpoint written by :meth:`run` or :meth:`save_checkpoint`.
        progress : bool
            Show a progress bar while finishing the run.
        finish : bool
            Continue the interrupted run (if unfinished); otherwise only restore the state.
        threads : int, optional
            Override the thread count.

        Returns
        -------
        Simulation

        Raises
        ------
        CheckpointError, TrajectoryError, FileNotFoundError
            For a damaged checkpoint or trajectory, a trajectory of another run, a missing
            one (one line each).
        LockedError
            If another process is running this trajectory or checkpoint.
        """
        sim = cls.load_checkpoint(checkpoint_path)
        if threads is not None:
            sim.config = sim.config.replace(threads=threads)
        plan, prog = sim.plan, sim.progress
        if finish and plan is not None and prog is not None:
            sim.plan = dataclasses.replace(
                plan, checkpoint_path=str(Path(checkpoint_path).resolve())
            )
            if prog.finished:
                runner.finalize(sim)
            else:
                sim._check_sane()
                runner.execute(sim, resume=True, show_progress=progress)
        return sim
