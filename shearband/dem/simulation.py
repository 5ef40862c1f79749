"""The :class:`Simulation` API: set up, advance, diagnose; run, checkpoint and resume.

The state lives here (structure-of-arrays in the kernels' particle order, see
:mod:`shearband.dem.kernels`); the parameters are one frozen
:class:`~shearband.dem.config.SimulationConfig`; :meth:`Simulation.run` turns its arguments
into a :class:`~shearband.dem.plan.RunPlan` which :mod:`shearband.dem.runner` carries out
(frames, observables, checkpoints, locks, the trajectory under its partial name);
checkpoints are :mod:`shearband.dem.checkpoint` files.  Times are in the paper's unit
``2d/U`` (``t``) or the slow time ``tau = eps^2 t`` with ``eps = 2d/L``.  No random numbers
are drawn after the initial state, and the arithmetic is canonical, so a resumed run
continues bit-identically.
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
from ..io import Frame, new_run_id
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
    check_int,
)
from .initial import DEFAULT_NOISE, initial_velocities, insert_positions
from .observables import make_observables, registered_observables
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


class DEMBlowUpError(RuntimeError):
    """The integration produced non-finite numbers or an overlap above the bound."""


class Simulation:
    """2D frictionless spring-dashpot disks under Lees-Edwards shear (paper Sec. III A).

    Parameters
    ----------
    box, contact, dt, seed, initial, seed_amplitude, seed_mode, noise, threads
        As in :class:`~shearband.dem.config.SimulationConfig` (``initial`` is "random" or
        "seeded"; ``threads`` default 1, the serial kernel: more threads pay only on an
        otherwise idle machine, measure with ``shearband bench dem``).
    skin, reorder_every, shear_velocity, overlap_bound, corrector : keyword-only
        As in :class:`~shearband.dem.config.SimulationConfig`.

    Attributes
    ----------
    config : SimulationConfig
        All parameters (``box``, ``contact``, ``dt``, ... are also attributes).
    step : int
        The current step (time ``t = step * dt``).
    x, y, vx, vy, fx, fy, ids : ndarray
        The state in the kernels' particle order: positions (``d``), half-step velocities
        (``U/2``), forces, particle ids (use :meth:`frame` for the state sorted by id).
    plan, progress : RunPlan, RunProgress or None
        The run under way or last run.

    Raises
    ------
    ValueError, TypeError
        For any invalid parameter (naming it, its value and the valid range).
    """

    plan: RunPlan | None
    progress: RunProgress | None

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
        L = self.box.L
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
    def _start(self, x: np.ndarray, y: np.ndarray, vx: np.ndarray, vy: np.ndarray) -> None:
        """Set a full-step state at step 0 (offset 0) and its forces."""
        self._set_state(x, y, vx, vy, np.zeros_like(x), np.zeros_like(x), None, 0)
        # forces at t = 0 from the velocities at t = 0 (zero "old" forces: w = v), then the
        # half-step convention v_half = v - (dt/2) f / m
        self._ensure_list()
        self._check_overlaps()
        zero = np.zeros_like(self.x)
        # (the velocities are full-step here, so the dashpot needs no corrector pass)
        kernels.pair_forces(
            self.x,
            self.y,
            self.vx,
            self.vy,
            zero,
            zero,
            self.fx,
            self.fy,
            self._pair_i,
            self._pair_j,
            self._meta,
            self.box.L,
            0.0,
            self.shear_velocity,
            self.contact.k_n,
            self.contact.eta_n,
            0.5 * self.dt / self.contact.mass,
        )
        hdt = 0.5 * self.dt
        self.vx -= hdt * (self.fx / self.contact.mass)
        self.vy -= hdt * (self.fy / self.contact.mass)
        self._meta[kernels.META_BUILD_STEP] = -1  # velocities changed: rebuild at the start

    def _check_overlaps(self) -> None:
        """Refuse a start with disks overlapping by more than ``overlap_bound`` (name them)."""
        npairs = int(self._meta[kernels.META_NPAIRS])
        if npairs == 0:
            return
        i = self._pair_i[:npairs].astype(np.int64)
        j = self._pair_j[:npairs].astype(np.int64)
        L = self.box.L
        dx = self.x[i] - self.x[j]
        dy = self.y[i] - self.y[j]
        dx -= L * np.round(dx / L)  # offset 0 at the start: a plain periodic minimum image
        dy -= L * np.round(dy / L)
        r = np.hypot(dx, dy)
        worst = int(np.argmin(r))
        if 1.0 - r[worst] <= self.overlap_bound:
            return
        a, b = sorted((int(self.ids[i[worst]]), int(self.ids[j[worst]])))
        what = "coincide" if r[worst] == 0.0 else f"overlap by {1.0 - r[worst]:.4g} d"
        raise ValueError(
            f"positions: disks {a} and {b} {what} (centre distance {r[worst]:.4g} d); the "
            f"valid range is an overlap of at most overlap_bound = {self.overlap_bound:g} d"
        )

    def _set_state(
        self,
        x: np.ndarray,
        y: np.ndarray,
        vx: np.ndarray,
        vy: np.ndarray,
        fx: np.ndarray,
        fy: np.ndarray,
        ids: np.ndarray | None,
        step: int,
    ) -> None:
        n = self.box.n
        self.x = np.ascontiguousarray(x, dtype=np.float64)
        self.y = np.ascontiguousarray(y, dtype=np.float64)
        self.vx = np.ascontiguousarray(vx, dtype=np.float64).copy()
        self.vy = np.ascontiguousarray(vy, dtype=np.float64).copy()
        self.fx = np.ascontiguousarray(fx, dtype=np.float64).copy()
        self.fy = np.ascontiguousarray(fy, dtype=np.float64).copy()
        self.ids = (
            np.arange(n, dtype=np.int64) if ids is None else np.asarray(ids, dtype=np.int64).copy()
        )
        self.step = int(step)
        self._gx = np.zeros(n)
        self._gy = np.zeros(n)
        nc = kernels.cell_grid_size(self.box.L, 1.0 + self.skin)
        self._cell_count = np.zeros(nc * nc + 1, dtype=np.int32)
        self._cell_members = np.zeros(n, dtype=np.int32)
        self._pair_i = np.zeros(max(64, n), dtype=np.int32)
        self._pair_j = np.zeros(max(64, n), dtype=np.int32)
        self._meta = np.zeros(kernels.META_SIZE, dtype=np.int64)
        self._fmeta = np.zeros(kernels.FMETA_SIZE, dtype=np.float64)
        self._meta[kernels.META_BUILD_STEP] = -1
        self._meta[kernels.META_LAST_REORDER] = -1
        self._blown_up = False
        self.plan = None
        self.progress = None

    def _ensure_list(self) -> None:
        """Build the pair list for the current positions if there is no valid one."""
        if self._meta[kernels.META_BUILD_STEP] >= 0:
            return
        status, self._pair_i, self._pair_j = kernels.build_list(
            self.x,
            self.y,
            self.vx,
            self.vy,
            self.step,
            self.box.L,
            self.offset,
            self.shear_velocity,
            1.0 + self.skin,
            self._pair_i,
            self._pair_j,
            self._cell_count,
            self._cell_members,
            self._meta,
            self._fmeta,
        )
        if status != kernels.STATUS_OK:
            raise DEMBlowUpError(
                f"DEM state at step {self.step} has non-finite or out-of-box positions"
            )

    def state_changed(self) -> None:
        """Declare that ``x, y, vx, vy`` were modified from outside (forces a list rebuild).

        The forces ``fx, fy`` are kept; they are those of the old state until the next step.
        """
        self._meta[kernels.META_BUILD_STEP] = -1
        self._blown_up = False

    # ------------------------------------------------------------ parameters
    @property
    def box(self) -> ShearBox:
        """Number of disks and box side."""
        return self.config.box

    @property
    def contact(self) -> ContactLaw:
        """The contact law."""
        return self.config.contact

    @property
    def dt(self) -> float:
        """Time step in ``2d/U``."""
        return self.config.dt

    @property
    def seed(self) -> int:
        """Seed of the initial state."""
        return self.config.seed

    @property
    def initial(self) -> str:
        """Initial state ("random", "seeded" or "given")."""
        return self.config.initial

    @property
    def seed_amplitude(self) -> float:
        """``a`` of the seeded profile."""
        return self.config.seed_amplitude

    @property
    def seed_mode(self) -> int:
        """``m`` of the seeded profile."""
        return self.config.seed_mode

    @property
    def noise(self) -> float:
        """Initial velocity noise (``U/2``)."""
        return self.config.noise

    @property
    def threads(self) -> int:
        """Number of threads of the kernel."""
        return self.config.threads

    @property
    def skin(self) -> float:
        """Verlet skin (``d``)."""
        return self.config.skin

    @property
    def reorder_every(self) -> int:
        """Steps between locality reorderings."""
        return self.config.reorder_every

    @property
    def shear_velocity(self) -> float:
        """Speed of the upper Lees-Edwards image (``U/2``)."""
        return self.config.shear_velocity

    @property
    def overlap_bound(self) -> float:
        """Blow-up bound on the overlap (``d``)."""
        return self.config.overlap_bound

    @property
    def corrector(self) -> bool:
        """Dashpot predictor-corrector on."""
        return self.config.corrector

    # ------------------------------------------------------------ properties
    @property
    def n(self) -> int:
        """Number of disks."""
        return self.box.n

    @property
    def t(self) -> float:
        """Current time ``t = step * dt`` in ``2d/U``."""
        return self.step * self.dt

    @property
    def tau(self) -> float:
        """Current slow time ``tau = eps^2 t``."""
        return units.tau_from_t(self.t, self.box.eps)

    @property
    def offset(self) -> float:
        """Current Lees-Edwards offset ``s`` in ``[0, L)`` (units ``d``)."""
        return float(
            kernels.lees_edwards_offset(self.step, self.dt, self.shear_velocity, self.box.L)
        )

    def velocities_now(self) -> tuple[np.ndarray, np.ndarray]:
        """Full-step lab-frame velocities ``v = v_half + (dt/2) f / m`` in internal order."""
        hdt = 0.5 * self.dt
        inv_m = 1.0 / self.contact.mass
        return self.vx + hdt * (self.fx * inv_m), self.vy + hdt * (self.fy * inv_m)

    def frame(self, sample_group: int = -1) -> Frame:
        """The current state as a :class:`shearband.io.Frame`, rows sorted by particle id.

        Positions in ``[0, L)`` (``d``), full-step lab-frame velocities (``U/2``), the
        Lees-Edwards offset, step, ``t``, ``tau``; ``sample_group`` as given.
        """
        vx, vy = self.velocities_now()
        pos = np.empty((self.n, 2))
        vel = np.empty((self.n, 2))
        pos[self.ids, 0] = self.x
        pos[self.ids, 1] = self.y
        vel[self.ids, 0] = vx
        vel[self.ids, 1] = vy
        return Frame(
            positions=pos,
            velocities=vel,
            box_length=self.box.L,
            offset=self.offset,
            tau=self.tau,
            time=self.t,
            step=self.step,
            sample_group=int(sample_group),
            ids=np.arange(self.n, dtype=np.int64),
        )

    def state(self) -> dict[str, Any]:
        """The current state as a dict (shearband 0.2's form of :meth:`frame`).

        Returns
        -------
        dict
            ``position`` (N, 2) in ``d``, ``velocity`` (N, 2) lab frame in ``U/2``,
            ``id`` (N,), and scalars ``step``, ``time``, ``tau``, ``offset``.
        """
        f = self.frame()
        return {
            "position": f.positions,
            "velocity": f.velocities,
            "id": f.id,
            "step": f.step,
            "time": f.time,
            "tau": f.tau,
            "offset": f.offset,
        }

    def diagnostics(self) -> dict[str, float]:
        """Cheap global diagnostics of the current state.

        Returns
        -------
        dict
            ``step``, ``time`` (``2d/U``), ``tau``; ``temperature``: ``<|V|^2>/2`` in the
            streaming frame ``V = v - (eps' (y - L/2), 0)``, ``eps' = U_le/L`` (units
            ``U^2/4``; the Eq. (cgtm) normalisation, half the hydrodynamic theta; the
            observable :class:`~shearband.dem.observables.Temperature`);
            ``momentum_x``, ``momentum_y`` (lab frame, ``m U/2``); ``peculiar_momentum_x``
            (streaming frame); ``kinetic_energy``; ``n_contacts``; ``max_overlap`` (``d``).
        """
        self._ensure_list()
        vx, vy = self.velocities_now()
        m = self.contact.mass
        L = self.box.L
        u = self.shear_velocity / L * (self.y - 0.5 * L)
        count, omax = kernels.contact_statistics(
            self.x,
            self.y,
            self._pair_i,
            self._pair_j,
            int(self._meta[kernels.META_NPAIRS]),
            L,
            self.offset,
        )
        return {
            "step": self.step,
            "time": self.t,
            "tau": self.tau,
            "temperature": float(
                kernels.streaming_temperature(self.x, self.y, vx, vy, L, self.shear_velocity)
            ),
            "momentum_x": float(m * vx.sum()),
            "momentum_y": float(m * vy.sum()),
            "peculiar_momentum_x": float(m * (vx - u).sum()),
            "kinetic_energy": float(0.5 * m * (vx @ vx + vy @ vy)),
            "n_contacts": int(count),
            "max_overlap": float(omax),
            "n_list_builds": int(self._meta[kernels.META_N_BUILDS]),
        }

    # --------------------------------------------------------------- stepping
    def _kernel(self) -> Any:
        if self.threads == 1:
            return kernels.advance_serial
        import numba

        numba.set_num_threads(self.threads)
        return kernels.advance_parallel

    def advance(self, nsteps: int) -> None:
        """Advance by ``nsteps`` steps (no output).

        Raises
        ------
        DEMBlowUpError
            On non-finite numbers or an overlap above ``overlap_bound``.
        """
        nsteps = check_int("nsteps", nsteps, 0)
        if nsteps == 0:
            return
        c = self.contact
        status, step, omax, self._pair_i, self._pair_j = self._kernel()(
            kernels.ParticleArrays(
                self.x,
                self.y,
                self.vx,
                self.vy,
                self.fx,
                self.fy,
                self._gx,
                self._gy,
                self.ids,
            ),
            kernels.ListArrays(
                self._pair_i,
                self._pair_j,
                self._cell_count,
                self._cell_members,
                self._meta,
                self._fmeta,
            ),
            kernels.StepParameters(
                self.dt,
                self.box.L,
                self.shear_velocity,
                c.k_n,
                c.eta_n,
                c.mass,
                1.0 + self.skin,
                self.overlap_bound,
                self.reorder_every,
                self.corrector,
            ),
            self.step,
            nsteps,
        )
        self.step = int(step)
        if status != kernels.STATUS_OK:
            self._blown_up = True
            t = self.step * self.dt
            where = f"at step {self.step} (t = {t:.6g} 2d/U, tau = {self.box.eps**2 * t:.6g})"
            if status == kernels.STATUS_OVERLAP:
                what = (
                    f"an overlap of {omax:.4g} d exceeds the bound overlap_bound = "
                    f"{self.overlap_bound:g} d"
                )
            else:
                what = "positions or velocities became non-finite or left the box"
            raise DEMBlowUpError(
                f"DEM blow-up {where}: {what}; dt = {self.dt:.4g} (t_c = "
                f"{c.contact_time:.4g}). The last checkpoint, if any, is left untouched."
            )

    def _check_sane(self) -> None:
        if self._blown_up:
            raise DEMBlowUpError("this Simulation has blown up; resume from a checkpoint")
        arrays = (self.x, self.y, self.vx, self.vy, self.fx, self.fy)
        if not all(np.isfinite(a).all() for a in arrays):
            raise DEMBlowUpError(f"DEM state at step {self.step} holds non-finite numbers")
        omax = self.diagnostics()["max_overlap"]
        if omax > self.overlap_bound:
            raise DEMBlowUpError(
                f"DEM state at step {self.step} has an overlap of {omax:.4g} d above "
                f"overlap_bound = {self.overlap_bound:g} d"
            )

    # -------------------------------------------------------------------- run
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
        """Run to a final time, writing snapshot frames, observables and checkpoints.

        The schedule is a :class:`~shearband.dem.plan.RunPlan` (see
        :mod:`shearband.dem.plan` for how times become steps and snapshot groups), carried
        out by :func:`shearband.dem.runner.execute`: the trajectory is written under a
        partial name beside ``path`` and renamed onto ``path`` (replacing a file there) when
        the run ends; both files are locked against a second process.

        Parameters
        ----------
        until_tau, until_t : float, optional
            Final time as ``tau = eps^2 t`` or as ``t`` (``2d/U``), absolute (from step 0);
            give at most one.  Default: the last snapshot frame.
        snapshot_taus, snapshot_ts : sequence of float
            Requested snapshot times (absolute) in ``tau`` or in ``t``; give at most one kind.
        samples : int
            Frames per requested time (>= 1).
        sample_every : int
            Steps between the frames of one group (>= 1); a group starts at its time.
        path : str or Path, optional
            Trajectory file (H5MD); required if there are snapshots or observables.
        progress : bool
            Show a tqdm progress bar.
        checkpoint_path : str or Path, optional
            Checkpoint file (``.npz``), written at the start, every ``checkpoint_every_s``
            seconds of wall time (at a step boundary) and at the end.
        checkpoint_every_s : float
            Wall-clock interval between checkpoints (>= 0).
        observables_every : int, keyword-only
            Steps between rows of the observables time series (0: none); rows are taken at
            the steps divisible by it.
        observables : sequence of str, keyword-only
            Observables to record (default: every registered one,
            :func:`~shearband.dem.observables.registered_observables`).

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
        names = registered_observables() if observables is None else tuple(observables)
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
