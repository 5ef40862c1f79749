"""py-pde trackers for TDGL runs: amplitude statistics and a stability guard.

:class:`AmplitudeStatisticsTracker` records mean ``|A|``, max ``|A|``,
``<|A|^2>``, the L2 norm, the dominant wavevector and, at requested times, the
``zeta``-projection of Eq. (Abarbar) (the mean of ``A`` over ``xi``).  Its table
is a dict of numpy arrays (:attr:`~AmplitudeStatisticsTracker.table`; a pandas
DataFrame from :meth:`~AmplitudeStatisticsTracker.dataframe` if pandas is
installed) and can be written as an HDF5 group next to a py-pde FileStorage
(:meth:`~AmplitudeStatisticsTracker.to_hdf5`).

:class:`GuardTracker` stops a run on NaN/inf, on ``max |A|`` above a bound, or on
spurious grid-scale growth (the energy fraction in the highest wavenumbers rising
by a factor per check for several checks).  It raises a ``StopIteration``
subclass inside the run, so py-pde finalises trackers and storage normally, and
:meth:`HybridTDGLBase.solve <shearband.tdgl.pdes.HybridTDGLBase.solve>` then
raises :class:`TDGLInstabilityError` naming time, cause and a stable ``dt``
estimate.  Write states through ``guard.storage_tracker(storage, interval)``
listed after the guard: states that fail the check are then never written, so
the storage ends with the last clean state (also kept as
``guard.last_clean_state``).  py-pde hands every tracker the state even after one
of them stopped the run, so a plain ``storage.tracker`` would store the bad state.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from pde.trackers.base import TrackerBase
from pde.trackers.interrupts import InterruptsBase, parse_interrupt

_logger = logging.getLogger(__name__)

__all__ = [
    "AmplitudeStatisticsTracker",
    "GuardTracker",
    "TDGLInstabilityError",
    "explicit_stability_limit",
    "STABILITY_INTERVALS",
]

#: Length of the stability interval of each explicit py-pde solver on the negative real
#: axis (``dt |lambda| <= c``): forward Euler 2, classical RK4 2.7853, AB2 1.
STABILITY_INTERVALS: dict[str, float] = {
    "euler": 2.0,
    "explicit": 2.0,
    "runge-kutta": 2.785293563405282,
    "adams-bashforth": 1.0,
}


class TDGLInstabilityError(RuntimeError):
    """A TDGL run was stopped by the :class:`GuardTracker`."""


class _GuardStop(StopIteration):
    """Raised inside the run so py-pde finalises trackers and storages."""


def explicit_stability_limit(
    eq: Any, grid: Any, solver: str = "euler", t: float = 0.0, amplitude: float = 0.0
) -> float:
    """Largest linearly stable ``dt`` of an explicit solver for the TDGL on ``grid``.

    Uses the finite-difference Fourier symbols (py-pde's discretisation): ``dt_max =
    c / max_k(-Re L_k)`` with the solver's real stability interval ``c``
    (:data:`STABILITY_INTERVALS`).  ``amplitude > 0`` adds the nonlinear stiffness
    ``3 |beta_bar| a^2 + 5 eps |gamma_bar| a^4`` (largest Jacobian eigenvalues of the
    nonlinear terms about ``|A| = a``).

    Returns
    -------
    float
        ``dt`` in units of ``tau`` (``inf`` if nothing decays).
    """
    try:
        c = STABILITY_INTERVALS[solver]
    except KeyError:
        raise ValueError(
            f"solver = {solver!r}: stability interval known for {sorted(STABILITY_INTERVALS)}"
        ) from None
    s_xx, s_xz, s_zz = eq.fourier_symbols(grid, "finite-difference")
    sigma, d1, d2, dz = eq.linear_coefficients(t)
    lin = complex(sigma).real + complex(dz).real * s_zz
    if s_xx is not None:
        lin = lin + d1 * s_xx + d2 * s_xz
    rate = float(np.max(-lin))
    if amplitude > 0:
        coeffs = eq.coefficients
        # Jacobians of beta A|A|^2 and g A|A|^4 on (dA, dA*) have eigenvalues
        # beta |A|^2 (2 +- 1) and g |A|^4 (3 +- 2)
        rate += 3 * abs(coeffs.beta_bar) * amplitude**2
        rate += 5 * abs(eq.quintic_coefficient) * amplitude**4
    return math.inf if rate <= 0 else c / rate


class _MergedInterrupts(InterruptsBase):
    """Interrupt at the union of a py-pde interrupt and fixed times."""

    def __init__(self, base: InterruptsBase, times: Sequence[float]):
        self.base = base
        self.times = np.sort(np.asarray(times, dtype=float))
        self.dt = getattr(base, "dt", 0.0)

    def copy(self):
        return _MergedInterrupts(self.base.copy(), self.times.copy())

    def initialize(self, t: float) -> float:
        self._next_base = self.base.initialize(t)
        return self._pick(t, inclusive=True)

    def _pick(self, t: float, inclusive: bool) -> float:
        later = self.times[self.times >= t] if inclusive else self.times[self.times > t]
        t_fixed = later[0] if later.size else math.inf
        return float(min(self._next_base, t_fixed))

    def next(self, t: float) -> float:
        tol = 1e-9 * (1.0 + abs(t))  # the solver may stop a rounding error short
        while self._next_base <= t + tol:
            self._next_base = self.base.next(t + tol)
        return self._pick(t + tol, inclusive=False)


class AmplitudeStatisticsTracker(TrackerBase):
    """Record amplitude statistics of a TDGL run.

    Parameters
    ----------
    interrupts :
        When to record statistics (any py-pde interrupt spec, units ``tau``).
    projection_times : sequence of float, optional
        Times at which the zeta-projection ``Abarbar(zeta, tau)`` (mean of ``A`` over
        ``xi``, Eq. (Abarbar)) is stored; the tracker also interrupts there.

    Attributes
    ----------
    table : dict of ndarray
        Columns ``tau, mean_abs, max_abs, mean_abs2, l2_norm, k_xi, k_zeta``.
    projections : dict
        ``tau_requested``, ``tau`` (actual), ``zeta`` and ``abarbar`` (complex,
        shape ``(n_times, n_zeta)``).
    """

    name = "amplitude_statistics"
    _COLUMNS = ("tau", "mean_abs", "max_abs", "mean_abs2", "l2_norm", "k_xi", "k_zeta")

    def __init__(self, interrupts: Any = 0.1, *, projection_times: Sequence[float] | None = None):
        super().__init__(interrupts=interrupts)
        self.projection_times = (
            np.sort(np.asarray(projection_times, dtype=float)) if projection_times else np.array([])
        )
        if self.projection_times.size:
            self.interrupt = _MergedInterrupts(parse_interrupt(interrupts), self.projection_times)
        self._rows: list[tuple[float, ...]] = []
        self._proj: list[tuple[float, float, np.ndarray]] = []
        self._zeta: np.ndarray | None = None

    def initialize(self, field, info=None) -> float:
        from .pdes import check_state

        check_state(field)
        grid = field.grid
        self._zeta = grid.axes_coords[-1].copy()
        self._vol = float(np.prod(grid.discretization))
        self._ks = [
            2 * np.pi * np.fft.fftfreq(n, d=h)
            for n, h in zip(grid.shape, grid.discretization, strict=False)
        ]
        self._pending = list(self.projection_times)
        return super().initialize(field, info)

    def handle(self, field, t: float) -> None:
        a = field.data
        absa = np.abs(a)
        a2 = absa**2
        spec = np.abs(np.fft.fftn(a))
        idx = np.unravel_index(int(np.argmax(spec)), spec.shape)
        if a.ndim == 2:
            kx, kz = float(self._ks[0][idx[0]]), float(self._ks[1][idx[1]])
        else:
            kx, kz = 0.0, float(self._ks[0][idx[0]])
        self._rows.append(
            (
                float(t),
                float(absa.mean()),
                float(absa.max()),
                float(a2.mean()),
                float(math.sqrt(a2.sum() * self._vol)),
                kx,
                kz,
            )
        )
        tol = 1e-9 * (1.0 + abs(t))
        while self._pending and self._pending[0] <= t + tol:
            t_req = self._pending.pop(0)
            prof = a.mean(axis=0) if a.ndim == 2 else a.copy()
            self._proj.append((t_req, float(t), np.asarray(prof, dtype=complex)))

    @property
    def table(self) -> dict[str, np.ndarray]:
        """The statistics as a dict of arrays."""
        arr = np.array(self._rows, dtype=float).reshape(-1, len(self._COLUMNS))
        return {name: arr[:, i].copy() for i, name in enumerate(self._COLUMNS)}

    @property
    def projections(self) -> dict[str, np.ndarray]:
        """Zeta-projections recorded at the requested times."""
        n = 0 if self._zeta is None else self._zeta.size
        return {
            "tau_requested": np.array([p[0] for p in self._proj]),
            "tau": np.array([p[1] for p in self._proj]),
            "zeta": np.array([]) if self._zeta is None else self._zeta.copy(),
            "abarbar": np.array([p[2] for p in self._proj], dtype=complex).reshape(-1, n),
        }

    def dataframe(self):
        """The statistics as a pandas DataFrame (raises ImportError without pandas)."""
        import pandas as pd

        return pd.DataFrame(self.table)

    def to_info(self) -> dict[str, Any]:
        """JSON-safe dict (complex values as ``[re, im]`` pairs) for storage info."""
        p = self.projections
        return {
            "statistics": {k: v.tolist() for k, v in self.table.items()},
            "projections": {
                "tau_requested": p["tau_requested"].tolist(),
                "tau": p["tau"].tolist(),
                "zeta": p["zeta"].tolist(),
                "abarbar": np.stack([p["abarbar"].real, p["abarbar"].imag], -1).tolist(),
            },
        }

    def to_hdf5(self, path: str, group: str = "tdgl_statistics") -> None:
        """Write the table and projections as HDF5 group ``group`` of ``path``.

        Call after the run (py-pde's FileStorage has closed the file); an existing group
        of that name is replaced.
        """
        import h5py

        with h5py.File(path, "a") as fh:
            if group in fh:
                del fh[group]
            grp = fh.create_group(group)
            for k, v in self.table.items():
                grp.create_dataset(k, data=v)
            pg = grp.create_group("projections")
            for k, v in self.projections.items():
                pg.create_dataset(k, data=v)
            grp.attrs["description"] = (
                "amplitude statistics of the hybrid TDGL run (tau = eps^2 t); projections: "
                "mean of A over xi, Eq. (Abarbar)"
            )


class GuardTracker(TrackerBase):
    """Stop a run on NaN, on ``max|A| > bound``, or on spurious grid-scale growth.

    Parameters
    ----------
    interrupts :
        Check times (py-pde interrupt spec, units ``tau``).  Checks cost one FFT.
    bound : float
        Largest admissible ``max |A|``.
    shell : float
        Wavenumbers with ``|k_axis| > shell * k_nyquist`` along any axis form the
        "grid-scale" shell.
    floor : float
        Energy fraction of the shell below which growth is ignored (round-off level).
    growth : float
        Factor by which the shell fraction must grow per check ...
    patience : int
        ... for this many consecutive checks to count as grid-scale growth.  An
        explicit solver at 1.1x its bound grows the shell energy by >= 1.2 per step,
        so checking every step (or every few) catches it while the shell still holds
        ~1e-10 of the energy; resolved runs keep the shell at round-off (< floor).
    eq : HybridTDGL3 or HybridTDGL5, optional
        Used for the stable ``dt`` estimate (:func:`explicit_stability_limit`).
    solver : str, optional
        Name of the explicit solver in use (for the estimate).
    dt : float, optional
        The time step in use (reported; fallback estimate ``dt / 2``).
    """

    name = "tdgl_guard"

    def __init__(
        self,
        interrupts: Any = 0.01,
        *,
        bound: float = 1e3,
        shell: float = 2.0 / 3.0,
        floor: float = 1e-12,
        growth: float = 1.2,
        patience: int = 5,
        eq: Any = None,
        solver: str | None = None,
        dt: float | None = None,
    ):
        super().__init__(interrupts=interrupts)
        for name, v in (("bound", bound), ("floor", floor)):
            if not (np.isfinite(v) and v > 0):
                raise ValueError(f"{name} = {v!r} is outside the valid range (0, inf)")
        if not 0 < shell < 1:
            raise ValueError(f"shell = {shell!r} is outside the valid range (0, 1)")
        if not growth > 1:
            raise ValueError(f"growth = {growth!r} is outside the valid range (1, inf)")
        if int(patience) < 1:
            raise ValueError(f"patience = {patience!r} is outside the valid range [1, inf)")
        self.bound, self.shell, self.floor = float(bound), float(shell), float(floor)
        self.growth, self.patience = float(growth), int(patience)
        self.eq, self.solver, self.dt = eq, solver, dt
        self.failure: dict[str, Any] | None = None
        self.last_clean_state = None
        self.last_clean_time: float | None = None
        self.history: list[tuple[float, float]] = []

    def initialize(self, field, info=None) -> float:
        grid = field.grid
        masks = []
        for ax, (n, h) in enumerate(zip(grid.shape, grid.discretization, strict=False)):
            k = np.abs(np.fft.fftfreq(n, d=h)) * 2 * np.pi
            m = k > self.shell * np.pi / h
            shape = [1] * grid.num_axes
            shape[ax] = n
            masks.append(m.reshape(shape))
        mask = masks[0]
        for m in masks[1:]:
            mask = mask | m
        self._mask = np.broadcast_to(mask, grid.shape)
        self.failure = None
        self.history = []
        self._amp0 = float(np.max(np.abs(field.data)))
        if info is not None and self.dt is None:
            self.dt = info.get("solver", {}).get("dt")
        self._info = info
        return super().initialize(field, info)

    def stable_dt_estimate(self, field, t: float) -> float | None:
        """A ``dt`` that should be stable (units ``tau``), or ``None`` if unknown."""
        dt = self.dt
        if dt is None and self._info is not None:
            dt = self._info.get("solver", {}).get("dt")
        if self.eq is not None and self.solver in STABILITY_INTERVALS:
            amp = (
                float(np.nanmax(np.abs(field.data)))
                if self.last_clean_state is None
                else float(np.max(np.abs(self.last_clean_state.data)))
            )
            return explicit_stability_limit(self.eq, field.grid, self.solver, t, amp)
        return None if dt is None else 0.5 * dt

    def _fail(self, field, t: float, cause: str) -> None:
        est = self.stable_dt_estimate(field, t)
        dt = self.dt
        if dt is None and self._info is not None:
            dt = self._info.get("solver", {}).get("dt")
        msg = f"TDGL run stopped at tau = {t:.6g}: {cause}"
        if dt is not None:
            msg += f" (dt = {dt:.3g})"
        msg += "; " + (f"a stable dt estimate is {est:.3g}" if est is not None else "reduce dt")
        if self.last_clean_time is not None:
            msg += f"; last clean state at tau = {self.last_clean_time:.6g}"
        self.failure = {"tau": float(t), "cause": cause, "dt": dt, "stable_dt": est, "message": msg}
        _logger.warning(msg)
        raise _GuardStop(msg)

    def handle(self, field, t: float) -> None:
        a = field.data
        if not np.all(np.isfinite(a)):
            self._fail(field, t, "non-finite values (NaN/inf) in A")
        amax = float(np.max(np.abs(a)))
        if amax > self.bound:
            self._fail(field, t, f"max|A| = {amax:.3g} exceeds the bound {self.bound:g}")
        p = np.abs(np.fft.fftn(a)) ** 2
        tot = float(p.sum())
        frac = float(p[self._mask].sum()) / tot if tot > 0 else 0.0
        self.history.append((float(t), frac))
        if frac > self.floor and len(self.history) > self.patience:
            recent = [h[1] for h in self.history[-self.patience - 1 :]]
            if all(b > self.growth * a_ for a_, b in zip(recent[:-1], recent[1:], strict=False)):
                self._fail(
                    field,
                    t,
                    f"spurious grid-scale growth: energy fraction in the highest wavenumbers "
                    f"rose {recent[0]:.2e} -> {recent[-1]:.2e} over {self.patience} checks "
                    "(numerical instability; an under-resolved transient if it recurs at the "
                    "same tau with a smaller dt)",
                )
        self.last_clean_state = field.copy()
        self.last_clean_time = float(t)

    def finalize(self, info=None) -> None:
        if info is not None and self.failure is not None:
            info["guard"] = dict(self.failure)

    def storage_tracker(self, storage: Any, interrupts: Any = 1) -> TrackerBase:
        """A storage tracker that writes only states passing this guard.

        Use it instead of ``storage.tracker(...)`` so that a state which makes the guard
        stop the run is never written: the storage then ends with the last clean state.
        List the guard before it (py-pde handles trackers in list order).
        """
        return _GuardedStorageTracker(self, storage.tracker(interrupts))

    def raise_if_failed(self) -> None:
        """Raise :class:`TDGLInstabilityError` if the guard stopped the run."""
        if self.failure is not None:
            raise TDGLInstabilityError(self.failure["message"])


class _GuardedStorageTracker(TrackerBase):
    """Forward to a storage tracker unless the guard failed or the state is not finite."""

    def __init__(self, guard: GuardTracker, inner: TrackerBase):
        super().__init__(interrupts=1)
        self.guard, self.inner = guard, inner
        self.interrupt = inner.interrupt

    def initialize(self, field, info=None) -> float:
        return self.inner.initialize(field, info)

    def handle(self, field, t: float) -> None:
        if self.guard.failure is None and np.all(np.isfinite(field.data)):
            self.inner.handle(field, t)

    def finalize(self, info=None) -> None:
        self.inner.finalize(info)
