"""The :class:`Simulation` API: set up, run (snapshots, checkpoints), resume, diagnose.

Times are in the paper's unit ``2d/U`` (``t``) or the slow time ``tau = eps^2 t`` with
``eps = 2d/L``; a time is turned into a step number by ``round(t / dt)``.  A run writes only
the requested snapshot frames to an H5MD trajectory (:mod:`shearband.dem.trajectory`).

Snapshot sampling: every requested time ``t_g`` gets ``samples`` frames at the steps
``round(t_g / dt) + k * sample_every`` for ``k = 0 .. samples - 1``, i.e. the group *starts*
at the requested time (so ``tau = 0`` works); the run is extended past ``until`` if the last
group needs it.  All frames of group ``g`` carry ``sample_group = g``.

Checkpoints are written at step boundaries, at a wall-clock interval, atomically (temporary
file + ``os.replace``), and hold the full state (positions, half-step velocities, forces,
particle order), the parameters and the remaining run plan, so :meth:`Simulation.resume`
continues bit-identically (see :mod:`shearband.dem.kernels` for why the arithmetic is
canonical).  No random numbers are drawn after the initial state.
"""

from __future__ import annotations

import json
import logging
import os
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .. import __version__, units
from ..params import ContactLaw, ShearBox, check_range
from . import kernels
from .initial import DEFAULT_NOISE, initial_velocities, insert_positions
from .trajectory import TrajectoryWriter

logger = logging.getLogger(__name__)

#: Default Verlet skin (units ``d``): list cutoff ``1 + skin``.
DEFAULT_SKIN: float = 0.1
#: Default interval (steps) of the memory-locality reordering.
DEFAULT_REORDER_EVERY: int = 2000
#: Blow-up bound on the overlap (units ``d``).  A head-on collision at the largest
#: relative speed of the sheared box (``2 U`` = 4 in ``U/2``) with the paper's contact law
#: overlaps by ``~ 4 t_c / pi ~ 0.06 d``; an overlap of a quarter diameter means the time
#: step or the state is broken.
DEFAULT_OVERLAP_BOUND: float = 0.25
#: Dashpot predictor-corrector on by default (see the ``corrector`` parameter).
DEFAULT_CORRECTOR: bool = True

_CHECKPOINT_FORMAT = 1


class DEMBlowUpError(RuntimeError):
    """The integration produced non-finite numbers or an overlap above the bound."""


def _check_int(name: str, value: object, low: int, high: int | None = None) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        else:
            raise TypeError(f"{name} must be an integer, got {value!r}")
    v = int(value)
    if v < low or (high is not None and v > high):
        hi = "inf)" if high is None else f"{high}]"
        raise ValueError(f"{name} = {v} is outside the valid range [{low}, {hi}")
    return v


class Simulation:
    """2D frictionless spring-dashpot disks under Lees-Edwards shear (paper Sec. III A).

    Parameters
    ----------
    box : ShearBox
        Number of disks and box side (``L`` in ``d``).
    contact : ContactLaw
        Normal contact law (paper units; default: the paper's ``k_n = 500 m U^2/d^2``,
        ``eta_n = 1 m U/d``, ``e = 0.905``).
    dt : float, optional
        Time step in ``2d/U``; default ``t_c / 20``; must satisfy ``0 < dt <= t_c/10``.
    seed : int
        Seed of the initial state (bit-reproducible for a given seed), >= 0.
    initial : {"random", "seeded"}
        ``"random"``: uniformly random non-overlapping positions (the paper's start);
        ``"seeded"``: positions drawn from ``nu(y) = nu_0 [1 + a cos(2 pi m (y - L/2)/L)]``
        (dense at the box centre for ``a > 0``; :mod:`shearband.dem.initial`).  Velocities
        are always the linear shear profile plus Gaussian noise.
    seed_amplitude : float
        ``a`` of the seeded profile, in ``(-1, 1)``; must be 0 for ``"random"``.
    seed_mode : int
        ``m`` of the seeded profile, in ``[1, L/4]``.
    noise : float
        Standard deviation of the initial velocity noise per component (units ``U/2``).
    threads : int, optional
        Number of threads (default 1, the serial kernel).  More threads split the drift
        (one parallel region per step); that pays only on an otherwise idle machine:
        measure with ``shearband bench dem``.  Results are bit-identical for any thread
        count.
    skin : float, keyword-only
        Verlet skin (units ``d``), in ``(0, 1]``.
    reorder_every : int, keyword-only
        Steps between memory-locality reorderings (0: never).
    shear_velocity : float, keyword-only
        Speed of the upper Lees-Edwards image in ``U/2`` (2, i.e. ``U``; 0 gives a plain
        periodic box, used for tests).
    overlap_bound : float, keyword-only
        Blow-up bound on the overlap (units ``d``), in ``(0, 1)``.
    corrector : bool, keyword-only
        Evaluate the dashpot twice per step, the second time with the velocities predicted
        from the first pass's forces (default True).  Without it the mean kinetic-energy loss
        per collision is 1.0 % too large at ``t_c/20`` (0.2 % at ``t_c/50``) and the steady
        sheared temperature about 1.5 % too low; with it the loss error is -0.1 % at
        ``t_c/20`` for about 10 % more run time (docs/dem.md).

    Raises
    ------
    ValueError, TypeError
        For any invalid parameter (naming it, its value and the valid range).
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
        self._configure(
            box,
            contact,
            dt,
            seed,
            initial,
            seed_amplitude,
            seed_mode,
            noise,
            threads,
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

    def _start(self, x, y, vx, vy) -> None:
        """Set a full-step state at step 0 (offset 0) and its forces."""
        self._set_state(x, y, vx, vy, np.zeros_like(x), np.zeros_like(x), None, 0)
        # forces at t = 0 from the velocities at t = 0 (zero "old" forces: w = v), then the
        # half-step convention v_half = v - (dt/2) f / m
        self._ensure_list()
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
        self._plan: dict[str, Any] | None = None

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
            For wrong shapes, non-finite values or positions outside ``[0, L)``.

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
        >>> v = sim.state()["velocity"]
        >>> round(float(v[1, 0] - v[0, 0]), 3)  # restitution of the head-on collision
        0.905
        """
        if not isinstance(box, ShearBox):
            raise TypeError(f"box must be a ShearBox, got {box!r}")
        pos, vel = box.check_state(positions, velocities)
        sim = cls.__new__(cls)
        sim._configure(
            box,
            contact,
            dt,
            0,
            "random",
            0.0,
            1,
            0.0,
            threads,
            skin,
            reorder_every,
            shear_velocity,
            overlap_bound,
            corrector,
        )
        sim.initial = "given"
        sim._start(pos[:, 0].copy(), pos[:, 1].copy(), vel[:, 0].copy(), vel[:, 1].copy())
        return sim

    # ------------------------------------------------------------------ setup
    def _configure(
        self,
        box,
        contact,
        dt,
        seed,
        initial,
        seed_amplitude,
        seed_mode,
        noise,
        threads,
        skin,
        reorder_every,
        shear_velocity,
        overlap_bound,
        corrector=DEFAULT_CORRECTOR,
        given_ok: bool = False,
    ) -> None:
        if not isinstance(box, ShearBox):
            raise TypeError(f"box must be a ShearBox, got {box!r}")
        contact = ContactLaw() if contact is None else contact
        if not isinstance(contact, ContactLaw):
            raise TypeError(f"contact must be a ContactLaw, got {contact!r}")
        self.box = box
        self.contact = contact
        self.dt = contact.default_time_step() if dt is None else contact.check_time_step(dt)
        self.seed = _check_int("seed", seed, 0)
        if initial not in ("random", "seeded", "given"):
            raise ValueError(f"initial = {initial!r} is not one of 'random', 'seeded'")
        if initial == "given" and not given_ok:  # only from_state / checkpoints set it
            raise ValueError(f"initial = {initial!r} is not one of 'random', 'seeded'")
        self.initial = initial
        self.seed_amplitude = check_range(
            "seed_amplitude", seed_amplitude, -1.0, 1.0, low_open=True, high_open=True
        )
        if initial == "random" and self.seed_amplitude != 0.0:
            raise ValueError(
                f"seed_amplitude = {self.seed_amplitude!r} needs initial='seeded' "
                "(the valid range for initial='random' is [0, 0])"
            )
        self.seed_mode = _check_int("seed_mode", seed_mode, 1, max(1, int(box.L // 4)))
        self.noise = check_range("noise", noise, 0.0, None)
        import numba

        if threads is None:
            threads = 1

        self.threads = _check_int("threads", threads, 1, numba.config.NUMBA_NUM_THREADS)
        self.skin = check_range("skin", skin, 0.0, 1.0, low_open=True)
        if kernels.cell_grid_size(box.L, 1.0 + self.skin) < 3:
            raise ValueError(
                f"skin = {self.skin!r} is too large for box_length = {box.L!r}: the valid range "
                f"is (0, {box.L / 3 - 1:.4g}] (the cell list needs 3 cells of side 1 + skin)"
            )
        self.reorder_every = _check_int("reorder_every", reorder_every, 0)
        self.shear_velocity = check_range("shear_velocity", shear_velocity, 0.0, None)
        self.overlap_bound = check_range(
            "overlap_bound", overlap_bound, 0.0, 1.0, low_open=True, high_open=True
        )
        if not isinstance(corrector, (bool, np.bool_)):
            raise TypeError(f"corrector = {corrector!r} must be True or False")
        self.corrector = bool(corrector)

    def _set_state(self, x, y, vx, vy, fx, fy, ids, step) -> None:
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

    def state(self) -> dict[str, np.ndarray]:
        """Current state sorted by particle id.

        Returns
        -------
        dict
            ``position`` (N, 2) in ``d``, ``velocity`` (N, 2) lab frame in ``U/2``,
            ``id`` (N,), and scalars ``step``, ``time``, ``tau``, ``offset``.
        """
        vx, vy = self.velocities_now()
        pos = np.empty((self.n, 2))
        vel = np.empty((self.n, 2))
        pos[self.ids, 0] = self.x
        pos[self.ids, 1] = self.y
        vel[self.ids, 0] = vx
        vel[self.ids, 1] = vy
        return {
            "position": pos,
            "velocity": vel,
            "id": np.arange(self.n, dtype=np.int64),
            "step": self.step,
            "time": self.t,
            "tau": self.tau,
            "offset": self.offset,
        }

    def diagnostics(self) -> dict[str, float]:
        """Cheap global diagnostics of the current state.

        Returns
        -------
        dict
            ``step``, ``time`` (``2d/U``), ``tau``; ``temperature``: ``<|V|^2>/2`` in the
            streaming frame ``V = v - (eps' (y - L/2), 0)``, ``eps' = U_le/L`` (units
            ``U^2/4``; the Eq. (cgtm) normalisation, half the hydrodynamic theta);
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
    def _kernel(self):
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
        nsteps = _check_int("nsteps", nsteps, 0)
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
        if getattr(self, "_blown_up", False):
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
    def _time_to_step(self, name: str, t: float) -> int:
        t = check_range(name, t, 0.0, None)
        return int(round(t / self.dt))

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
    ) -> Path | None:
        """Run to a final time, writing snapshot frames and checkpoints.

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
            Trajectory file (H5MD); required if there are snapshots.
        progress : bool
            Show a tqdm progress bar.
        checkpoint_path : str or Path, optional
            Checkpoint file (``.npz``), written at the start, every ``checkpoint_every_s``
            seconds of wall time (at a step boundary) and at the end.
        checkpoint_every_s : float
            Wall-clock interval between checkpoints (>= 0).

        Returns
        -------
        Path or None
            The trajectory path.

        Raises
        ------
        DEMBlowUpError
            On a blow-up; the last checkpoint is left untouched.
        """
        if until_tau is not None and until_t is not None:
            raise ValueError("give at most one of until_tau and until_t")
        if len(snapshot_taus) and len(snapshot_ts):
            raise ValueError("give at most one of snapshot_taus and snapshot_ts")
        eps2 = self.box.eps**2
        if len(snapshot_taus):
            times = [check_range("snapshot_taus", v, 0.0, None) / eps2 for v in snapshot_taus]
        else:
            times = [check_range("snapshot_ts", v, 0.0, None) for v in snapshot_ts]
        samples = _check_int("samples", samples, 1)
        sample_every = _check_int("sample_every", sample_every, 1)
        checkpoint_every_s = check_range("checkpoint_every_s", checkpoint_every_s, 0.0, None)
        order = np.argsort(times, kind="stable")
        times = [times[k] for k in order]
        bases = [int(round(t / self.dt)) for t in times]
        frame_steps: list[int] = []
        frame_groups: list[int] = []
        for g, b in enumerate(bases):
            if b < self.step:
                raise ValueError(
                    f"snapshot time t = {times[g]:.6g} (step {b}) lies before the current "
                    f"step {self.step}"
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
            end = self._time_to_step(
                "until_tau", check_range("until_tau", until_tau, 0.0, None) / eps2
            )
        elif until_t is not None:
            end = self._time_to_step("until_t", until_t)
        elif frame_steps:
            end = frame_steps[-1]
        else:
            raise ValueError("give until_tau, until_t or snapshot times")
        if frame_steps and frame_steps[-1] > end:
            logger.info("run extended to step %d for the last snapshot group", frame_steps[-1])
            end = frame_steps[-1]
        if end < self.step:
            raise ValueError(f"the final step {end} lies before the current step {self.step}")
        if frame_steps and path is None:
            raise ValueError("path is required when snapshots are requested")
        self._plan = {
            "end_step": int(end),
            "frame_steps": [int(s) for s in frame_steps],
            "frame_groups": [int(g) for g in frame_groups],
            "snapshot_taus": [float(t * eps2) for t in times],
            "samples": samples,
            "sample_every": sample_every,
            "path": None if path is None else str(Path(path).resolve()),
            "frames_written": 0,
            "checkpoint_path": (
                None if checkpoint_path is None else str(Path(checkpoint_path).resolve())
            ),
            "checkpoint_every_s": checkpoint_every_s,
            "finished": False,
        }
        self._check_sane()
        writer = None
        if path is not None:
            writer = TrajectoryWriter(path, self.n, self.box.L, self.parameters())
        return self._execute(writer, progress)

    def parameters(self) -> dict[str, Any]:
        """All parameters (stored as ``/parameters`` attributes of the trajectory)."""
        c = self.contact
        plan = self._plan or {}
        return {
            "n": self.n,
            "box_length": self.box.L,
            "area_fraction": self.box.nu0,
            "eps": self.box.eps,
            "k_n": c.k_n,
            "eta_n": c.eta_n,
            "mass": c.mass,
            "restitution": c.restitution,
            "contact_time": c.contact_time,
            "dt": self.dt,
            "seed": self.seed,
            "shear_velocity": self.shear_velocity,
            "snapshot_taus": list(plan.get("snapshot_taus", [])),
            "samples": int(plan.get("samples", 1)),
            "sample_every": int(plan.get("sample_every", 1)),
            "initial": self.initial,
            "seed_amplitude": self.seed_amplitude,
            "seed_mode": self.seed_mode,
            "noise": self.noise,
            "skin": self.skin,
            "reorder_every": self.reorder_every,
            "overlap_bound": self.overlap_bound,
            "corrector": self.corrector,
            "shearband_version": __version__,
        }

    def _write_frame(self, writer: TrajectoryWriter, group: int) -> None:
        st = self.state()
        writer.append(
            step=self.step,
            time=self.t,
            position=st["position"],
            velocity=st["velocity"],
            ids=st["id"],
            tau=self.tau,
            offset=self.offset,
            sample_group=group,
        )

    def _execute(self, writer: TrajectoryWriter | None, progress: bool) -> Path | None:
        from tqdm.auto import tqdm

        plan = self._plan
        assert plan is not None
        frames = plan["frame_steps"]
        groups = plan["frame_groups"]
        ckpt = plan["checkpoint_path"]
        end = plan["end_step"]
        try:
            if ckpt is not None:
                self.save_checkpoint(ckpt)
            last_ckpt = time.monotonic()
            bar = tqdm(
                total=end - self.step,
                disable=not progress,
                unit="step",
                unit_scale=True,
                desc="DEM",
                dynamic_ncols=True,
            )
            chunk = 200
            with bar:
                while True:
                    k = plan["frames_written"]
                    while k < len(frames) and frames[k] == self.step:
                        assert writer is not None
                        self._write_frame(writer, groups[k])
                        k += 1
                        plan["frames_written"] = k
                    if self.step >= end:
                        break
                    target = min(end, frames[k]) if k < len(frames) else end
                    n = min(target - self.step, chunk)
                    t0 = time.perf_counter()
                    self.advance(n)
                    elapsed = time.perf_counter() - t0
                    # aim at ~0.5 s per compiled call (progress / checkpoint granularity)
                    rate = n / max(elapsed, 1e-6)
                    chunk = int(min(max(0.5 * rate, 10), 1_000_000))
                    bar.update(n)
                    bar.set_postfix(tau=f"{self.tau:.4g}", refresh=False)
                    if (
                        ckpt is not None
                        and time.monotonic() - last_ckpt >= plan["checkpoint_every_s"]
                    ):
                        self.save_checkpoint(ckpt)
                        last_ckpt = time.monotonic()
            plan["finished"] = True
            if ckpt is not None:
                self.save_checkpoint(ckpt)
        finally:
            if writer is not None:
                writer.close()
        return None if plan["path"] is None else Path(plan["path"])

    # ------------------------------------------------------------- checkpoint
    def save_checkpoint(self, path: str | os.PathLike) -> Path:
        """Write the full state and run plan atomically (temp file + ``os.replace``).

        Returns
        -------
        Path
            The checkpoint path.
        """
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        config = {
            "format": _CHECKPOINT_FORMAT,
            "version": __version__,
            "n": self.n,
            "box_length": self.box.L,
            "k_n": self.contact.k_n,
            "eta_n": self.contact.eta_n,
            "mass": self.contact.mass,
            "dt": self.dt,
            "seed": self.seed,
            "initial": self.initial,
            "seed_amplitude": self.seed_amplitude,
            "seed_mode": self.seed_mode,
            "noise": self.noise,
            "threads": self.threads,
            "skin": self.skin,
            "reorder_every": self.reorder_every,
            "shear_velocity": self.shear_velocity,
            "overlap_bound": self.overlap_bound,
            "corrector": self.corrector,
            "step": self.step,
            "last_reorder": int(self._meta[kernels.META_LAST_REORDER]),
            "plan": self._plan,
        }
        tmp = path.with_name(path.name + f".tmp{os.getpid()}")
        with open(tmp, "wb") as fh:
            np.savez(
                fh,
                x=self.x,
                y=self.y,
                vx=self.vx,
                vy=self.vy,
                fx=self.fx,
                fy=self.fy,
                ids=self.ids,
                config=np.array(json.dumps(config)),
            )
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
        return path

    @classmethod
    def load_checkpoint(cls, checkpoint_path: str | os.PathLike) -> Simulation:
        """Restore a Simulation from a checkpoint without continuing its run."""
        p = Path(checkpoint_path)
        if not p.exists():
            raise FileNotFoundError(f"checkpoint {p} does not exist")
        with np.load(p, allow_pickle=False) as data:
            config = json.loads(str(data["config"]))
            arrays = {k: np.array(data[k]) for k in ("x", "y", "vx", "vy", "fx", "fy", "ids")}
        if config.get("format") != _CHECKPOINT_FORMAT:
            raise ValueError(f"checkpoint {p} has unknown format {config.get('format')!r}")
        sim = cls.__new__(cls)
        sim._configure(
            ShearBox(int(config["n"]), box_length=config["box_length"]),
            ContactLaw(k_n=config["k_n"], eta_n=config["eta_n"], mass=config["mass"]),
            config["dt"],
            config["seed"],
            config["initial"],
            config["seed_amplitude"],
            config["seed_mode"],
            config["noise"],
            min(config["threads"], _max_threads()),
            config["skin"],
            config["reorder_every"],
            config["shear_velocity"],
            config["overlap_bound"],
            config.get("corrector", False),  # checkpoints from before the corrector
            given_ok=True,
        )
        sim._set_state(
            arrays["x"],
            arrays["y"],
            arrays["vx"],
            arrays["vy"],
            arrays["fx"],
            arrays["fy"],
            arrays["ids"],
            config["step"],
        )
        sim._meta[kernels.META_LAST_REORDER] = config["last_reorder"]
        sim._plan = config["plan"]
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

        The trajectory file named in the checkpoint is reopened in append mode and frames
        written after the checkpoint are dropped (they are rewritten identically).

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
        """
        sim = cls.load_checkpoint(checkpoint_path)
        if threads is not None:
            import numba

            sim.threads = _check_int("threads", threads, 1, numba.config.NUMBA_NUM_THREADS)
        plan = sim._plan
        if finish and plan is not None and not plan["finished"]:
            plan["checkpoint_path"] = str(Path(checkpoint_path).resolve())
            sim._check_sane()
            writer = None
            if plan["path"] is not None:
                if Path(plan["path"]).exists():
                    writer = TrajectoryWriter(
                        plan["path"], sim.n, sim.box.L, {}, append_frames=plan["frames_written"]
                    )
                elif plan["frames_written"] == 0:
                    writer = TrajectoryWriter(plan["path"], sim.n, sim.box.L, sim.parameters())
                else:
                    raise FileNotFoundError(
                        f"trajectory {plan['path']} named by checkpoint {checkpoint_path} "
                        "is missing"
                    )
            sim._execute(writer, progress)
        return sim


def _max_threads() -> int:
    import numba

    return int(numba.config.NUMBA_NUM_THREADS)


__all__ = ["DEFAULT_OVERLAP_BOUND", "DEFAULT_SKIN", "DEMBlowUpError", "Simulation"]
