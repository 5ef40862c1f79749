"""The DEM state and its stepping: :class:`Engine`, the base of :class:`~shearband.dem.Simulation`.

The state is structure-of-arrays in the kernels' particle order (:mod:`shearband.dem.kernels`:
positions, half-step velocities, forces, particle ids, the neighbour list and its
bookkeeping); the parameters are one frozen :class:`~shearband.dem.config.SimulationConfig`
(each also readable as an attribute: ``engine.dt``, ``engine.box``, ...).  :class:`Engine`
advances the state, hands it out (:meth:`Engine.frame`) and diagnoses it; running with
files (trajectory, checkpoints, resume) is :class:`shearband.dem.Simulation`'s part.
Units: length ``d``, time :math:`2d/U`, velocity :math:`U/2`.
"""

from __future__ import annotations

import logging
from typing import Any, Generic, TypeVar, overload

import numpy as np

from .. import units
from ..io import Frame
from ..params import ContactLaw, ShearBox
from . import kernels
from .config import SimulationConfig, check_int
from .kernels.stress import pressure_sums
from .plan import RunPlan, RunProgress

logger = logging.getLogger(__name__)

__all__ = ["DEMBlowUpError", "Engine"]

T = TypeVar("T")


class DEMBlowUpError(RuntimeError):
    """The integration produced non-finite numbers or an overlap above the bound."""


class _FromConfig(Generic[T]):
    """A read-only attribute that is the configuration's parameter of the same name."""

    def __set_name__(self, owner: type, name: str) -> None:
        self.name = name
        self.__doc__ = f"``config.{name}`` (:class:`~shearband.dem.config.SimulationConfig`)."

    @overload
    def __get__(self, obj: None, objtype: type | None = None) -> _FromConfig[T]: ...

    @overload
    def __get__(self, obj: object, objtype: type | None = None) -> T: ...

    def __get__(self, obj: object, objtype: type | None = None) -> Any:
        if obj is None:
            return self
        return getattr(obj.config, self.name)  # type: ignore[attr-defined]


class Engine:
    r"""The state of a sheared DEM box and its time stepping (module docstring).

    Not built directly: :class:`shearband.dem.Simulation` (its subclass) sets the
    configuration and the initial state.

    Attributes
    ----------
    config : SimulationConfig
        All parameters.
    step : int
        The current step (time :math:`t = \text{step} \cdot dt`).
    x, y, vx, vy, fx, fy, ids : ndarray
        The state in the kernels' particle order: positions (``d``), half-step velocities
        (:math:`U/2`), forces, particle ids (use :meth:`frame` for the state sorted by id).
    plan, progress : RunPlan, RunProgress or None
        The run under way or last run (set by ``Simulation.run``).
    """

    config: SimulationConfig
    plan: RunPlan | None
    progress: RunProgress | None

    box = _FromConfig[ShearBox]()
    contact = _FromConfig[ContactLaw]()
    dt = _FromConfig[float]()
    seed = _FromConfig[int]()
    initial = _FromConfig[str]()
    seed_amplitude = _FromConfig[float]()
    seed_mode = _FromConfig[int]()
    noise = _FromConfig[float]()
    threads = _FromConfig[int]()
    skin = _FromConfig[float]()
    reorder_every = _FromConfig[int]()
    shear_velocity = _FromConfig[float]()
    overlap_bound = _FromConfig[float]()
    corrector = _FromConfig[bool]()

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
            self.box.box_length,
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
        L = self.box.box_length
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
        nc = kernels.cell_grid_size(self.box.box_length, 1.0 + self.skin)
        self._cell_count = np.zeros(nc * nc + 1, dtype=np.int32)
        self._cell_members = np.zeros(n, dtype=np.int32)
        self._pair_i = np.zeros(max(64, n), dtype=np.int32)
        self._pair_j = np.zeros(max(64, n), dtype=np.int32)
        self._meta = np.zeros(kernels.META_SIZE, dtype=np.int64)
        self._fmeta = np.zeros(kernels.FMETA_SIZE, dtype=np.float64)
        self._meta[kernels.META_BUILD_STEP] = -1
        self._meta[kernels.META_LAST_REORDER] = -1
        self._blown_up = False
        self._state_version = getattr(self, "_state_version", 0) + 1
        self._stress_memo: tuple[tuple[int, int], np.ndarray] | None = None
        self.plan = None
        self.progress = None

    def particle_arrays(self) -> kernels.ParticleArrays:
        """The state arrays in the kernels' order (views, not copies: do not modify)."""
        return kernels.ParticleArrays(
            self.x, self.y, self.vx, self.vy, self.fx, self.fy, self._gx, self._gy, self.ids
        )

    def _lists(self) -> kernels.ListArrays:
        return kernels.ListArrays(
            self._pair_i,
            self._pair_j,
            self._cell_count,
            self._cell_members,
            self._meta,
            self._fmeta,
        )

    def _step_parameters(self) -> kernels.StepParameters:
        c = self.contact
        return kernels.StepParameters(
            self.dt,
            self.box.box_length,
            self.shear_velocity,
            c.k_n,
            c.eta_n,
            c.mass,
            1.0 + self.skin,
            self.overlap_bound,
            self.reorder_every,
            self.corrector,
        )

    def _ensure_list(self) -> None:
        """Build the pair list for the current positions if there is no valid one."""
        if self._meta[kernels.META_BUILD_STEP] >= 0:
            return
        status, self._pair_i, self._pair_j = kernels.build_list(
            (self.x, self.y, self.vx, self.vy),
            self.step,
            (self.box.box_length, self.offset, self.shear_velocity, 1.0 + self.skin),
            tuple(self._lists()),
        )
        if status != kernels.STATUS_OK:
            raise DEMBlowUpError(
                f"DEM state at step {self.step} has non-finite or out-of-box positions"
            )

    def pair_list(self) -> tuple[np.ndarray, np.ndarray]:
        """The listed pairs ``(i, j)`` (rows in the kernels' order): every current contact.

        Read only, for observables.  The engine's own neighbour list when it is valid, else
        (at the start, after a checkpoint was loaded, after :meth:`state_changed`) a list built
        for the current positions into temporary arrays, the engine's left untouched.  Either
        way the order is the canonical one of :mod:`shearband.dem.kernels.forces` (sorted by
        ``(i, j)`` within its pair classes), so sums over it do not depend on when the list was
        built.  The pairs are those closer than ``1 + skin``: a superset of the contacts.
        """
        if self._meta[kernels.META_BUILD_STEP] >= 0:
            npairs = int(self._meta[kernels.META_NPAIRS])
            return self._pair_i[:npairs], self._pair_j[:npairs]
        lists = (
            np.zeros(max(64, self.n), dtype=np.int32),
            np.zeros(max(64, self.n), dtype=np.int32),
            np.zeros_like(self._cell_count),
            np.zeros_like(self._cell_members),
            self._meta.copy(),
            self._fmeta.copy(),
        )
        status, pi, pj = kernels.build_list(
            (self.x, self.y, self.vx, self.vy),
            self.step,
            (self.box.box_length, self.offset, self.shear_velocity, 1.0 + self.skin),
            lists,
        )
        if status != kernels.STATUS_OK:
            raise DEMBlowUpError(
                f"DEM state at step {self.step} has non-finite or out-of-box positions"
            )
        npairs = int(lists[4][kernels.META_NPAIRS])
        return pi[:npairs], pj[:npairs]

    def memory_bytes(self) -> int:
        """Bytes of the engine's state arrays (particles, pair list, cell list, bookkeeping).

        The advance kernels allocate about as much again per call for their work arrays
        (force flags and lists, the corrector's buffer, the contact list).
        """
        arrays: list[np.ndarray] = [self.x, self.y, self.vx, self.vy, self.fx, self.fy]
        arrays += [self._gx, self._gy, self.ids, self._pair_i, self._pair_j]
        arrays += [self._cell_count, self._cell_members]
        return int(sum(a.nbytes for a in arrays) + self._meta.nbytes + self._fmeta.nbytes)

    def stress_sums(self) -> np.ndarray:
        r"""Kinetic and contact sums of the pressure tensor and the dissipated power, now.

        :func:`shearband.dem.kernels.stress.pressure_sums` of the current state (full-step
        velocities, the contacts of :meth:`pair_list`): :math:`\sum m V V` (3), :math:`\sum r f`
        over contacts (3), the dashpots' power and the contact count.  Read only; evaluated once per
        step and state (the stress observables share it; :meth:`state_changed` and every step
        invalidate it).
        """
        key = (self.step, self._state_version)
        memo = self._stress_memo
        if memo is not None and memo[0] == key:
            return memo[1]
        pi, pj = self.pair_list()
        c = self.contact
        value = pressure_sums(
            (self.x, self.y, self.vx, self.vy, self.fx, self.fy),
            (0.5 * self.dt, 1.0 / c.mass, c.mass),
            (pi, pj, pi.size),
            (self.box.box_length, self.offset, self.shear_velocity, c.k_n, c.eta_n),
        )
        value.flags.writeable = False
        self._stress_memo = (key, value)
        return value

    def state_changed(self) -> None:
        """Declare that ``x, y, vx, vy`` were modified from outside (forces a list rebuild).

        The forces ``fx, fy`` are kept; they are those of the old state until the next step.
        """
        self._meta[kernels.META_BUILD_STEP] = -1
        self._blown_up = False
        self._state_version += 1
        self._stress_memo = None

    # ------------------------------------------------------------ parameters
    # ------------------------------------------------------------ properties
    @property
    def n(self) -> int:
        """Number of disks."""
        return self.box.n

    @property
    def t(self) -> float:
        r"""Current time :math:`t = \text{step} \cdot dt` in :math:`2d/U`."""
        return self.step * self.dt

    @property
    def tau(self) -> float:
        r"""Current slow time :math:`\tau = \epsilon^2 t`."""
        return units.tau_from_t(self.t, self.box.eps)

    @property
    def offset(self) -> float:
        """Current Lees-Edwards offset ``s`` in ``[0, L)`` (units ``d``)."""
        return float(
            kernels.lees_edwards_offset(
                self.step, self.dt, self.shear_velocity, self.box.box_length
            )
        )

    def velocities_now(self) -> tuple[np.ndarray, np.ndarray]:
        r"""Full-step lab-frame velocities :math:`v = v_{\mathrm{half}} + (dt/2) f / m` in internal
        order.
        """
        hdt = 0.5 * self.dt
        inv_m = 1.0 / self.contact.mass
        return self.vx + hdt * (self.fx * inv_m), self.vy + hdt * (self.fy * inv_m)

    def frame(self, sample_group: int = -1) -> Frame:
        """The current state as a :class:`shearband.io.Frame`, rows sorted by particle id.

        Positions in ``[0, L)`` (``d``), full-step lab-frame velocities (:math:`U/2`), the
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
            box_length=self.box.box_length,
            offset=self.offset,
            tau=self.tau,
            time=self.t,
            step=self.step,
            sample_group=int(sample_group),
            ids=np.arange(self.n, dtype=np.int64),
        )

    def diagnostics(self) -> dict[str, float]:
        r"""Cheap global diagnostics of the current state.

        Returns
        -------
        dict
            ``step``, ``time`` (:math:`2d/U`), ``tau``; ``temperature``: :math:`\langle \lvert
            V\rvert ^2 \rangle /2` in the streaming frame :math:`V = v - (\epsilon' (y - L/2), 0)`,
            :math:`\epsilon' = U_{le}/L` (units
            :math:`U^2/4`; the Eq. (cgtm) normalisation, half the hydrodynamic theta; the
            observable :class:`~shearband.dem.observables.Temperature`);
            ``momentum_x``, ``momentum_y`` (lab frame, :math:`m U/2`); ``peculiar_momentum_x``
            (streaming frame); ``kinetic_energy``; ``n_contacts``; ``max_overlap`` (``d``).
        """
        self._ensure_list()
        vx, vy = self.velocities_now()
        m = self.contact.mass
        L = self.box.box_length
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
            # no BLAS dot: OpenBLAS threads a long dot product and its worker then spins
            # for ~0.1 s, taking a core from the two-thread kernel
            "kinetic_energy": float(0.5 * m * (np.square(vx).sum() + np.square(vy).sum())),
            "n_contacts": int(count),
            "max_overlap": float(omax),
            "n_list_builds": int(self._meta[kernels.META_N_BUILDS]),
        }

    # --------------------------------------------------------------- stepping
    def _kernel(self) -> Any:
        # below kernels.PARALLEL_MIN_PARTICLES the serial kernel is faster (same bits)
        if kernels.effective_threads(self.threads, self.n) == 1:
            return kernels.advance_serial
        return kernels.advance_team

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
        meta, fmeta = self._meta, self._fmeta
        if meta[kernels.META_BUILD_STEP] >= 0 and not kernels.speeds_within_cap(
            self.y, self.vx, self.vy, self.box.box_length, self.shear_velocity,
            fmeta[kernels.FMETA_VCAP], fmeta[kernels.FMETA_BOUND],
        ):  # fmt: skip
            meta[kernels.META_BUILD_STEP] = -1  # a velocity changed outside the kernels
        status, step, omax, self._pair_i, self._pair_j = self._kernel()(
            self.particle_arrays(), self._lists(), self._step_parameters(), self.step, nsteps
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
