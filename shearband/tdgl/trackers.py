"""py-pde trackers for TDGL runs: amplitude statistics and a stability guard.

:class:`AmplitudeStatisticsTracker` (a py-pde :class:`~pde.trackers.DataTracker`) records
mean ``|A|``, max ``|A|``, ``<|A|^2>``, the L2 norm, the dominant wavevector and, at
requested times, the ``zeta``-projection of Eq. (Abarbar) (the mean of ``A`` over ``xi``).
Its table is a dict of numpy arrays (:attr:`~AmplitudeStatisticsTracker.table`) and can be
written as an HDF5 group next to a py-pde FileStorage
(:meth:`~AmplitudeStatisticsTracker.to_hdf5`).

:class:`GuardTracker` stops a run on NaN/inf, on ``max |A|`` above a bound, or on grid-scale
growth that the equation does not allow (see the class).  It raises a ``StopIteration``
subclass inside the run, so py-pde finalises trackers and storage normally, and
:meth:`HybridTDGLBase.solve <shearband.tdgl.pdes.HybridTDGLBase.solve>` then raises
:class:`TDGLInstabilityError` naming time, cause and a stable ``dt`` estimate.  py-pde hands
every tracker the state even after one of them stopped the run; ``solve`` therefore puts
the guards first and wraps every other tracker (:func:`arrange_trackers`): a tracker never
sees a state that failed a guard, and at its own interrupts the state is checked for
NaN/inf and the bound before it is handed on.  Storage written this way ends with the last
clean state (also kept as ``guard.last_clean_state``).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from pde.trackers.base import TrackerBase, TrackerCollection
from pde.trackers.interrupts import InterruptsBase, parse_interrupt
from pde.trackers.trackers import DataTracker

from .grid import check_state, fourier_symbols, gridscale_mask, wavenumbers

_logger = logging.getLogger(__name__)

__all__ = [
    "STABILITY_INTERVALS",
    "AmplitudeStatisticsTracker",
    "GuardTracker",
    "TDGLInstabilityError",
    "arrange_trackers",
    "explicit_stability_limit",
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
    c / max_k(-L_k)`` with the solver's real stability interval ``c``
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
    s_xx, s_xz, s_zz = fourier_symbols(grid, "finite-difference")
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

    def __init__(self, base: InterruptsBase, times: Sequence[float] | np.ndarray):
        self.base = base
        self.times = np.sort(np.asarray(times, dtype=float))
        self.dt = getattr(base, "dt", 0.0)

    def copy(self) -> _MergedInterrupts:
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


class AmplitudeStatisticsTracker(DataTracker):
    """Record amplitude statistics of a TDGL run (a py-pde ``DataTracker``).

    Parameters
    ----------
    interrupts :
        When to record statistics (any py-pde interrupt spec, units ``tau``).
    projection_times : sequence of float, optional
        Times at which the zeta-projection ``Abarbar(zeta, tau)`` (mean of ``A`` over
        ``xi``, Eq. (Abarbar)) is stored; the tracker also interrupts there.
    filename : str, optional
        Passed to py-pde's ``DataTracker`` (written at the end of the run).

    Attributes
    ----------
    times, data :
        py-pde's ``DataTracker`` record: the times and one dict of statistics per row.
    table : dict of ndarray
        Columns ``tau, mean_abs, max_abs, mean_abs2, l2_norm, k_xi, k_zeta``.
    projections : dict
        ``tau_requested``, ``tau`` (actual), ``zeta`` and ``abarbar`` (complex,
        shape ``(n_times, n_zeta)``).
    """

    name = "amplitude_statistics"
    _COLUMNS = ("tau", "mean_abs", "max_abs", "mean_abs2", "l2_norm", "k_xi", "k_zeta")

    def __init__(
        self,
        interrupts: Any = 0.1,
        *,
        projection_times: Sequence[float] | None = None,
        filename: str | None = None,
    ):
        super().__init__(self._statistics, interrupts=interrupts, filename=filename)
        self.projection_times = (
            np.sort(np.asarray(projection_times, dtype=float)) if projection_times else np.array([])
        )
        if self.projection_times.size:
            self.interrupt = _MergedInterrupts(parse_interrupt(interrupts), self.projection_times)
        self._proj: list[tuple[float, float, np.ndarray]] = []
        self._zeta: np.ndarray | None = None

    def initialize(self, field: Any, info: Any = None) -> float:
        check_state(field)
        grid = field.grid
        self._zeta = grid.axes_coords[-1].copy()
        self._vol = float(np.prod(grid.discretization))
        self._ks = wavenumbers(grid)
        self._pending = list(self.projection_times)
        return super().initialize(field, info)

    def _statistics(self, field: Any, t: float) -> dict[str, float]:
        """One row of statistics of ``field`` (the ``DataTracker`` function)."""
        a = field.data
        absa = np.abs(a)
        a2 = absa**2
        spec = np.abs(np.fft.fftn(a))
        idx = np.unravel_index(int(np.argmax(spec)), spec.shape)
        if a.ndim == 2:
            kx, kz = float(self._ks[0][idx[0]]), float(self._ks[1][idx[1]])
        else:
            kx, kz = 0.0, float(self._ks[0][idx[0]])
        return {
            "mean_abs": float(absa.mean()),
            "max_abs": float(absa.max()),
            "mean_abs2": float(a2.mean()),
            "l2_norm": float(math.sqrt(a2.sum() * self._vol)),
            "k_xi": kx,
            "k_zeta": kz,
        }

    def handle(self, field: Any, t: float) -> None:
        super().handle(field, float(t))
        a = field.data
        tol = 1e-9 * (1.0 + abs(t))
        while self._pending and self._pending[0] <= t + tol:
            t_req = self._pending.pop(0)
            prof = a.mean(axis=0) if a.ndim == 2 else a.copy()
            self._proj.append((t_req, float(t), np.asarray(prof, dtype=complex)))

    @property
    def table(self) -> dict[str, np.ndarray]:
        """The statistics as a dict of arrays (``tau`` first)."""
        out = {"tau": np.asarray(self.times, dtype=float).reshape(-1)}
        for name in self._COLUMNS[1:]:
            out[name] = np.array([row[name] for row in self.data], dtype=float)
        return out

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

    @property
    def dataframe(self) -> Any:
        """The statistics as a pandas DataFrame (columns of :attr:`table`; needs pandas)."""
        import pandas as pd  # deferred: pandas is heavy, loaded on first use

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

    def to_hdf5(self, path: Any, group: str = "tdgl_statistics") -> None:
        """Write the table and projections as HDF5 group ``group`` of ``path``.

        Call after the run (py-pde's FileStorage has closed the file); an existing group
        of that name is replaced.
        """
        import h5py  # deferred: h5py is heavy, loaded on first use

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
    """Stop a run on NaN, on ``max|A| > bound``, or on grid-scale growth the equation forbids.

    The grid-scale check compares the energy in the shell of the highest wavenumbers
    (``|k_axis| > shell * k_Nyquist`` along any axis, index set ``s``; for a Lees-Edwards
    operator the sheared labels ``(k, p)``) with what the semi-discrete equation
    ``dA_k/dtau = L_k(tau) A_k + N_k(A)`` allows between two checks at ``t1 < t2``.  ``L`` is
    diagonal in the labels, so by Duhamel's formula, in exact arithmetic,

    .. math::

        \\|A_s(t_2)\\| \\le g \\|A_s(t_1)\\|
            + (t_2 - t_1)\\, G \\max_{t \\in \\{t_1, t_2\\}} \\|N_s(A(t))\\|,
        \\qquad g = \\max_{k \\in s} e^{\\mathrm{Re} \\Lambda_k(t_1, t_2)},
        \\quad G = \\max_{k \\in s}\\, \\max_{t_1 \\le t \\le t_2} e^{\\mathrm{Re}
            \\Lambda_k(t, t_2)},

    with ``Lambda_k(t, t2) = int_t^{t2} L_k``, the nonlinearity ``N`` of the state on the
    grid and the Fourier symbols of the discretisation in use.  The first term is exact for
    a time-dependent operator too (the exact integral of ``L_k``, so transient growth of a
    Kelvin mode whose lab wavenumber passes through zero is allowed: it is physics).  The
    second is exact up to using the forcing at the two checks for its maximum in between.
    ``G >= max(1, g)``: for a time-dependent operator a label may decay early in the interval
    and grow late (``Lambda(t, t2) > 0 > Lambda(t1, t2)``), so ``G`` is taken over 8
    sub-intervals (``G <= exp(max(0, Re sigma_c) (t2 - t1))`` for the quadratic operators).
    A numerical instability (an explicit solver above its stability limit) makes the
    strongly damped shell modes grow, far beyond this bound; a resolved run, with any ``dt``,
    stays within it (the states at the checks are the same), also when the equation itself
    moves energy into the shell (no ``xi`` diffusion, harmonics of a growing mode).  Below
    ``floor`` (shell energy fraction) the shell holds round-off (the FFTs add ~1e-16
    relative to every label each step, which no exact-arithmetic bound covers: with the
    Lees-Edwards operator, whose far-sheared shell labels decay by ``e^{-100}`` and more
    between checks, the ratio there reaches ~20 at shell fractions ~1e-32); such checks are
    not judged and their ratio is recorded as ``nan`` in :attr:`history`.  The verdict
    therefore depends on the states only, not on ``dt``.

    Parameters
    ----------
    interrupts :
        Check times (py-pde interrupt spec, units ``tau``).  A check costs two FFTs.
    bound : float
        Largest admissible ``max |A|``.
    shell : float
        Wavenumbers with ``|k_axis| > shell * k_nyquist`` along any axis form the
        "grid-scale" shell.
    floor : float
        Energy fraction of the shell below which it is not judged (round-off level).
    growth : float
        Factor by which ``||A_s(t2)||`` must exceed the bound above ...
    patience : int
        ... in this many consecutive checks to count as numerical instability.
    eq : HybridTDGL3 or HybridTDGL5, optional
        The equation (for ``L`` and ``N``, and the stable ``dt`` estimate).
        :meth:`HybridTDGLBase.solve <shearband.tdgl.pdes.HybridTDGLBase.solve>` sets it;
        without it only NaN/inf and the bound are checked.
    solver : str, optional
        Name of the explicit solver in use (for the stable ``dt`` estimate).
    dt : float, optional
        The time step in use (reported; fallback estimate ``dt / 2``).
    symbols : {"spectral", "finite-difference"}, optional
        Fourier symbols of the discretisation (set by ``solve``: the etdrk4 solver's
        ``symbols``, finite differences for py-pde's solvers).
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
        symbols: str | None = None,
    ):
        super().__init__(interrupts=interrupts)
        for name, v in (("bound", bound), ("floor", floor)):
            if not (np.isfinite(v) and v > 0):
                raise ValueError(f"{name} = {v!r} is outside the valid range (0, inf)")
        if not 0 < shell < 1:
            raise ValueError(f"shell = {shell!r} is outside the valid range (0, 1)")
        if not (np.isfinite(growth) and growth > 1):
            raise ValueError(f"growth = {growth!r} is outside the valid range (1, inf)")
        if int(patience) < 1:
            raise ValueError(f"patience = {patience!r} is outside the valid range [1, inf)")
        self.bound, self.shell, self.floor = float(bound), float(shell), float(floor)
        self.growth, self.patience = float(growth), int(patience)
        self.eq, self.solver, self.dt, self.symbols = eq, solver, dt, symbols
        self.failure: dict[str, Any] | None = None
        self.last_clean_state: Any = None
        self.last_clean_time: float | None = None
        #: ``(tau, shell energy fraction, ||A_s|| / allowed)`` of every check (the ratio is
        #: ``nan`` where the check is not judged: the first check, fraction below ``floor``)
        self.history: list[tuple[float, float, float]] = []

    def attach(self, eq: Any, solver: str | None, symbols: str | None) -> None:
        """Fill in the equation, solver name and symbols where they were not given."""
        if self.eq is None:
            self.eq = eq
        if self.solver is None and solver in STABILITY_INTERVALS:
            self.solver = solver
        if self.symbols is None:
            self.symbols = symbols

    def initialize(self, field: Any, info: Any = None) -> float:
        grid = field.grid
        self._mask = gridscale_mask(grid, self.shell)
        self.failure = None
        self.history = []
        self._strikes = 0
        self._prev: tuple[float, float, float] | None = None
        self.last_clean_state, self.last_clean_time = None, None
        self._grid = grid
        self._info = info
        return super().initialize(field, info)

    def _dt_in_use(self) -> float | None:
        if self.dt is not None:
            return self.dt
        if self._info is not None:
            return self._info.get("solver", {}).get("dt")
        return None

    def stable_dt_estimate(self, field: Any, t: float) -> float | None:
        """A ``dt`` that should be stable (units ``tau``), or ``None`` if unknown."""
        if self.eq is not None and self.solver in STABILITY_INTERVALS:
            ref = field.data if self.last_clean_state is None else self.last_clean_state.data
            amp = float(np.nanmax(np.abs(ref))) if np.isfinite(ref).any() else 0.0
            return explicit_stability_limit(self.eq, field.grid, self.solver, t, amp)
        dt = self._dt_in_use()
        return None if dt is None else 0.5 * dt

    def _fail(self, field: Any, t: float, cause: str, *, hint: bool = True) -> None:
        est = self.stable_dt_estimate(field, t) if hint else None
        dt = self._dt_in_use()
        msg = f"TDGL run stopped at tau = {t:.6g}: {cause}"
        if dt is not None:
            msg += f" (dt = {dt:.3g})"
        if hint:
            msg += "; " + (f"a stable dt estimate is {est:.3g}" if est is not None else "reduce dt")
        if self.last_clean_time is not None:
            msg += f"; last clean state at tau = {self.last_clean_time:.6g}"
        self.failure = {"tau": float(t), "cause": cause, "dt": dt, "stable_dt": est, "message": msg}
        _logger.info(msg)
        raise _GuardStop(msg)

    def screen(self, field: Any, t: float) -> None:
        """The cheap checks (NaN/inf, the bound); stop the run if one fails."""
        a = field.data
        if not np.all(np.isfinite(a)):
            self._fail(field, t, "non-finite values (NaN/inf) in A")
        amax = float(np.max(np.abs(a)))
        if amax > self.bound:
            self._fail(field, t, f"max|A| = {amax:.3g} exceeds the bound {self.bound:g}")

    def _allowed_growth(self, t1: float, t2: float) -> tuple[float, float]:
        """``(g, G)`` of the class docstring (``G`` from the starts ``t1 + j (t2 - t1)/8``)."""
        kind = self.symbols or "finite-difference"
        g_log = float(np.max(self.eq.log_growth(self._grid, t1, t2, kind)[self._mask]))
        big = max(0.0, g_log)
        for j in range(1, 8):
            s = t1 + (t2 - t1) * j / 8.0
            big = max(big, float(np.max(self.eq.log_growth(self._grid, s, t2, kind)[self._mask])))
        return math.exp(g_log), math.exp(big)

    def handle(self, field: Any, t: float) -> None:
        self.screen(field, t)
        t = float(t)
        if self.eq is not None:
            a = field.data
            a_hat = np.fft.fftn(a)
            p = np.abs(a_hat) ** 2
            tot = float(p.sum())
            e_s = float(p[self._mask].sum())
            frac = e_s / tot if tot > 0 else 0.0
            with np.errstate(over="ignore", invalid="ignore"):
                n_hat = np.fft.fftn(self.eq.nonlinear_term(a))
            n_s = float(np.sqrt(np.sum(np.abs(n_hat[self._mask]) ** 2)))
            a_s = math.sqrt(e_s)
            ratio = 0.0
            if self._prev is not None and t > self._prev[0]:
                t1, a_s1, n_s1 = self._prev
                if frac > self.floor:
                    g, big = self._allowed_growth(t1, t)
                    allowed = g * a_s1 + (t - t1) * big * max(n_s1, n_s)
                    ratio = a_s / allowed if allowed > 0 else (math.inf if a_s > 0 else 0.0)
                else:
                    ratio = math.nan  # round-off level: not judged
                if ratio > self.growth:
                    self._strikes += 1
                else:
                    self._strikes = 0
            self.history.append((t, frac, ratio))
            self._prev = (t, a_s, n_s)
            if self._strikes >= self.patience:
                self._fail(
                    field,
                    t,
                    f"spurious grid-scale growth: the energy fraction {frac:.2e} in the highest "
                    f"wavenumbers grew faster than the equation allows in {self.patience} "
                    f"consecutive checks (last: {ratio:.3g}x the largest growth of its linear "
                    "operator and nonlinear forcing; numerical instability)",
                )
        self.last_clean_state = field.copy()
        self.last_clean_time = t

    def finalize(self, info: Any = None) -> None:
        if info is not None and self.failure is not None:
            info["guard"] = dict(self.failure)

    def guarded(self, tracker: Any) -> TrackerBase:
        """``tracker`` wrapped so that it sees only states that pass this guard."""
        return _Guarded([self], TrackerBase.from_data(tracker))

    def storage_tracker(self, storage: Any, interrupts: Any = 1) -> TrackerBase:
        """A storage tracker that writes only states passing this guard.

        ``HybridTDGL*.solve`` wraps plain trackers the same way; this method is for
        py-pde's ``Controller`` used directly.
        """
        return self.guarded(storage.tracker(interrupts))

    def raise_if_failed(self) -> None:
        """Raise :class:`TDGLInstabilityError` if the guard stopped the run."""
        if self.failure is not None:
            raise TDGLInstabilityError(self.failure["message"])


class _Guarded(TrackerBase):
    """Forward to ``inner`` only states that passed the guards (checked again here)."""

    def __init__(self, guards: Sequence[GuardTracker], inner: TrackerBase):
        super().__init__(interrupts=1)
        self.guards, self.inner = list(guards), inner
        self.interrupt = inner.interrupt

    def initialize(self, field: Any, info: Any = None) -> float:
        return self.inner.initialize(field, info)

    def handle(self, field: Any, t: float) -> None:
        for g in self.guards:
            if g.failure is not None:
                return
            g.screen(field, t)  # raises (stopping the run) before ``inner`` sees the state
        self.inner.handle(field, t)

    def finalize(self, info: Any = None) -> None:
        self.inner.finalize(info)


def arrange_trackers(
    tracker: Any, *, eq: Any, solver: Any = None, symbols: str | None = None
) -> tuple[Any, list[GuardTracker]]:
    """Put the guards of a py-pde tracker spec first and guard every other tracker.

    Parameters
    ----------
    tracker :
        Any py-pde tracker spec (``"auto"``, ``None``, a tracker, a name, a list).
    eq :
        The equation being solved (attached to guards that have none).
    solver :
        The solver (name, class or instance); gives the guards the solver name and the
        Fourier symbols of the discretisation.
    symbols : str, optional
        The etdrk4 ``symbols`` option, if given.

    Returns
    -------
    (tracker spec, guards)
        The spec unchanged if it holds no :class:`GuardTracker`; otherwise the list
        ``guards + [others wrapped]``.
    """
    if tracker is None:
        return None, []
    items = list(TrackerCollection.from_data(tracker).trackers)
    guards = [tr for tr in items if isinstance(tr, GuardTracker)]
    if not guards:
        return tracker, []
    name = solver if isinstance(solver, str) else getattr(solver, "name", None)
    if symbols is None:
        symbols = getattr(solver, "symbols", None)
    if symbols is None:
        symbols = "spectral" if name == "etdrk4" else "finite-difference"
    for g in guards:
        g.attach(eq, name, symbols)
    others = [
        tr if isinstance(tr, _Guarded) else _Guarded(guards, tr)
        for tr in items
        if not isinstance(tr, GuardTracker)
    ]
    return guards + others, guards
