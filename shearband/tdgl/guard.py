r"""The stability guard of TDGL runs: a py-pde tracker that stops a run that went unstable.

:class:`GuardTracker` stops a run on NaN/inf, on :math:`\max |A|` above a bound, or on
grid-scale growth that the equation does not allow (see the class); :func:`arrange_trackers`
puts the guards first and wraps every other tracker so that it sees only clean states;
:func:`explicit_stability_limit` is the linear stability limit of py-pde's explicit solvers
that the guard reports as a stable time step.  The package docstring of
:mod:`shearband.tdgl.trackers` describes how a stopped run ends.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from pde.trackers.base import TrackerBase, TrackerCollection

from .grid import fourier_symbols, gridscale_mask
from .operators import run_horizon

_logger = logging.getLogger(__name__)

__all__ = [
    "STABILITY_INTERVALS",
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
    r"""Largest linearly stable time step of an explicit solver for the TDGL on ``grid``.

    Uses the finite-difference Fourier symbols (py-pde's discretisation):
    :math:`\Delta\tau_\text{max} = c / \max_k(-L_k)` with the solver's real stability interval
    :math:`c` (:data:`STABILITY_INTERVALS`).  ``amplitude`` :math:`a > 0` adds the nonlinear
    stiffness :math:`3 |\bar\beta| a^2 + 5 \varepsilon |\bar\gamma| a^4` (largest Jacobian
    eigenvalues of the nonlinear terms about :math:`|A| = a`).

    Parameters
    ----------
    eq : HybridTDGL3 or HybridTDGL5
        The equation (its linear coefficients and Landau coefficients).
    grid : pde.CartesianGrid
        The periodic grid in :math:`(\xi, \zeta)`.
    solver : str
        An explicit py-pde solver with a known stability interval.
    t : float
        Slow time :math:`\tau` of the linear coefficients.
    amplitude : float
        Amplitude :math:`a = |A|` of the nonlinear stiffness (0: linear only).

    Returns
    -------
    float
        The time step in units of :math:`\tau` (``inf`` if nothing decays).

    Raises
    ------
    ValueError
        For a solver without a known stability interval.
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


class GuardTracker(TrackerBase):
    r"""Stop a run on NaN, on :math:`\max |A| > \text{bound}`, or on forbidden grid-scale growth.

    Forbidden is growth that the equation does not allow.

    The grid-scale check compares the energy in the shell of the highest wavenumbers
    (:math:`|k_\text{axis}| > s \, k_\text{Nyquist}` along any axis, index set :math:`S`; for
    a Lees-Edwards operator the sheared labels :math:`(k, p)`) with what the semi-discrete
    equation :math:`dA_k/d\tau = L_k(\tau) A_k + N_k(A)` allows between two checks at
    :math:`t_1 < t_2`.  :math:`L` is diagonal in the labels, so by Duhamel's formula, in exact
    arithmetic,

    .. math::

        \|A_S(t_2)\| \le g \|A_S(t_1)\|
            + (t_2 - t_1)\, G \max_{t \in \{t_1, t_2\}} \|N_S(A(t))\|,
        \qquad g = \max_{k \in S} e^{\mathrm{Re} \Lambda_k(t_1, t_2)},
        \quad G = \max_{k \in S}\, \max_{t_1 \le t \le t_2} e^{\mathrm{Re}
            \Lambda_k(t, t_2)},

    with :math:`\Lambda_k(t, t_2) = \int_t^{t_2} L_k \, d\tau`, the nonlinearity :math:`N` of
    the state on the grid and the Fourier symbols of the discretisation in use.  The first
    term is exact for a time-dependent operator too (the exact integral of :math:`L_k`, so
    transient growth of a Kelvin mode whose lab wavenumber passes through zero is allowed:
    it is physics).  The second is exact up to using the forcing at the two checks for its
    maximum in between.  :math:`G \ge \max(1, g)`: for a time-dependent operator a label may
    decay early in the interval and grow late
    (:math:`\Lambda(t, t_2) > 0 > \Lambda(t_1, t_2)`), so :math:`G` is taken over 8
    sub-intervals (:math:`G \le \exp(\max(0, \operatorname{Re} \sigma_c) (t_2 - t_1))` for the
    quadratic operators).  A numerical instability (an explicit solver above its stability
    limit) makes the strongly damped shell modes grow, far beyond this bound; a resolved run,
    with any ``dt``, stays within it (the states at the checks are the same), also when the
    equation itself moves energy into the shell (no :math:`\xi` diffusion, harmonics of a
    growing mode).  Below ``floor`` (shell energy fraction) the shell holds round-off (the
    FFTs add about :math:`10^{-16}` relative to every label each step, which no
    exact-arithmetic bound covers: with the Lees-Edwards operator, whose far-sheared shell
    labels decay by :math:`e^{-100}` and more between checks, the ratio there reaches about 20
    at shell fractions near :math:`10^{-32}`); such checks are not judged and their ratio is
    recorded as ``nan`` in :attr:`history`.  The verdict therefore depends on the states
    only, not on ``dt``.

    Parameters
    ----------
    interrupts :
        Check times (py-pde interrupt spec, units :math:`\tau`).  A check costs two FFTs.
    bound : float
        Largest admissible :math:`\max |A|`.
    shell : float
        Wavenumbers with :math:`|k_\text{axis}| > s \, k_\text{Nyquist}` (:math:`s` = ``shell``)
        along any axis form the "grid-scale" shell.
    floor : float
        Energy fraction of the shell below which it is not judged (round-off level).
    growth : float
        Factor by which :math:`\|A_S(t_2)\|` must exceed the bound above ...
    patience : int
        ... in this many consecutive checks to count as numerical instability.
    eq : HybridTDGL3 or HybridTDGL5, optional
        The equation (for :math:`L` and :math:`N`, and the stable ``dt`` estimate).
        :meth:`HybridTDGLBase.solve <shearband.tdgl.pdes.HybridTDGLBase.solve>` sets it;
        without it only NaN/inf and the bound are checked.
    solver : str, optional
        Name of the explicit solver in use (for the stable ``dt`` estimate).
    dt : float, optional
        The time step in use, in :math:`\tau` (reported; fallback estimate :math:`dt / 2`).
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
        """Fill in the equation, solver name and symbols where they were not given.

        Parameters
        ----------
        eq : HybridTDGL3 or HybridTDGL5
            The equation being solved.
        solver : str or None
            The solver's name (kept only if its stability interval is known).
        symbols : {"spectral", "finite-difference"} or None
            Fourier symbols of the discretisation.
        """
        if self.eq is None:
            self.eq = eq
        if self.solver is None and solver in STABILITY_INTERVALS:
            self.solver = solver
        if self.symbols is None:
            self.symbols = symbols

    def initialize(self, field: Any, info: Any = None) -> float:
        r"""Reset the guard for a run on the grid of ``field`` (py-pde's hook).

        Parameters
        ----------
        field : pde.ScalarField
            The start state, the complex amplitude :math:`A`.
        info : dict, optional
            py-pde's run information.

        Returns
        -------
        float
            The first time to handle, in :math:`\tau` (py-pde's ``TrackerBase.initialize``).
        """
        grid = field.grid
        self._mask = gridscale_mask(grid, self.shell)
        self.failure = None
        self.history = []
        self._strikes = 0
        self._prev: tuple[float, float, float] | None = None
        self.last_clean_state, self.last_clean_time = None, None
        self._grid = grid
        self._info = info
        # the run's Lees-Edwards operator, built at the first check with the run's horizon
        self._horizon = run_horizon((info or {}).get("controller", {}).get("t_end"))
        self._operator: Any = None
        return super().initialize(field, info)

    def _dt_in_use(self) -> float | None:
        if self.dt is not None:
            return self.dt
        if self._info is not None:
            return self._info.get("solver", {}).get("dt")
        return None

    def stable_dt_estimate(self, field: Any, t: float) -> float | None:
        r"""A time step that should be stable (units :math:`\tau`), or None if unknown.

        Parameters
        ----------
        field : pde.ScalarField
            The current amplitude :math:`A`.
        t : float
            The current time, in :math:`\tau`.

        Returns
        -------
        float or None
            :func:`explicit_stability_limit` when the equation and an explicit solver are known,
            else half the time step in use, else None.
        """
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
        r"""The cheap checks (NaN/inf, the bound on :math:`|A|`); stop the run if one fails.

        Parameters
        ----------
        field : pde.ScalarField
            The current amplitude :math:`A`.
        t : float
            The current time, in :math:`\tau`.
        """
        a = field.data
        if not np.all(np.isfinite(a)):
            self._fail(field, t, "non-finite values (NaN/inf) in A")
        amax = float(np.max(np.abs(a)))
        if amax > self.bound:
            self._fail(field, t, f"max|A| = {amax:.3g} exceeds the bound {self.bound:g}")

    def _allowed_growth(self, t1: float, t2: float) -> tuple[float, float]:
        """``(g, G)`` of the class docstring (``G`` from the starts ``t1 + j (t2 - t1)/8``)."""
        kind = self.symbols or "finite-difference"
        if self._operator is None and self.eq.kelvin != "none":
            self._operator = self.eq.kelvin_operator(self._grid, kind, horizon=self._horizon)

        def most(s: float) -> float:
            growth = self.eq.log_growth(self._grid, s, t2, kind, self._operator)
            return float(np.max(growth[self._mask]))

        g_log = most(t1)
        big = max(0.0, g_log)
        for j in range(1, 8):
            big = max(big, most(t1 + (t2 - t1) * j / 8.0))
        return math.exp(g_log), math.exp(big)

    def handle(self, field: Any, t: float) -> None:
        r"""Screen ``field`` and check the grid-scale growth (class docstring); py-pde's hook.

        A state that passes becomes :attr:`last_clean_state`; a failing check stops the run.

        Parameters
        ----------
        field : pde.ScalarField
            The current amplitude :math:`A`.
        t : float
            The current time, in :math:`\tau`.
        """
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
        r"""A storage tracker that writes only states passing this guard.

        ``HybridTDGL*.solve`` wraps plain trackers the same way; this method is for
        py-pde's ``Controller`` used directly.

        Parameters
        ----------
        storage : pde.StorageBase
            A py-pde storage (e.g. ``FileStorage``).
        interrupts : float or str or object
            When to store (any py-pde interrupt spec, in :math:`\tau`).

        Returns
        -------
        pde.trackers.base.TrackerBase
            The guarded storage tracker.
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
