"""The exponential pseudo-spectral solver ``"etdrk4"``, registered with py-pde.

:class:`ETDRK4Solver` is a py-pde :class:`~pde.solvers.base.AdaptiveSolverBase` (``name =
"etdrk4"``); one step is :class:`~shearband.tdgl.etdrk4.ETDRK4Stepper` (scheme and accuracy
there).  It is built on py-pde's own stepping machinery:

* :meth:`~ETDRK4Solver._make_single_step_fixed_dt` and
  :meth:`~ETDRK4Solver._make_single_step_error_estimate` give py-pde one step and a
  step-doubling error estimate; py-pde's :meth:`SolverBase._make_inner_stepper
  <pde.solvers.base.SolverBase._make_inner_stepper>` and :meth:`AdaptiveSolverBase.
  _make_inner_stepper <pde.solvers.base.AdaptiveSolverBase._make_inner_stepper>` loop over
  them, call the PDE's post-step hook after every step (a hook may stop the run with
  ``StopIteration``; ``info["post_step_data"]`` holds its data) and adapt ``dt`` with
  py-pde's adjuster (``info["dt_statistics"]``);
* the backend is selected by py-pde (``"auto"`` picks ``numba``; ``info["backend"]`` is
  the backend's info dict, ``solver.backend`` the backend); it chooses where the kernels
  run (see :mod:`.etdrk4`);
* stochastic equations (``pde.is_sde``) are refused with ``RuntimeError``, as py-pde's
  deterministic solvers do;
* defaults are py-pde's: ``tolerance = 1e-4``, ``dt_min = 1e-10``, ``dt_max = 1e10``,
  ``dt_default = 1e-3``.

One departure: py-pde's numba backend compiles the whole stepping loop with numba, which
cannot call scipy.fft, so :meth:`~ETDRK4Solver.make_stepper` takes the loop from py-pde's
backend-independent :meth:`BackendBase.make_stepper
<pde.backends.base.BackendBase.make_stepper>` on both backends (as py-pde's numpy backend
does).  Between tracker interrupts a fixed step continues from the Fourier coefficients of
the state it wrote while nothing changes that state (see
:meth:`~ETDRK4Solver._make_single_step_fixed_dt`): transforming the state in and out of
Fourier space every step would add 25 % to a step.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from pde.backends.base import BackendBase
from pde.solvers.base import AdaptiveSolverBase

from .etdrk4 import (
    ETDRK4Stepper,
    SpectralSplitPDE,
    etdrk4_weights,
    etdrk4_weights_contour,
)
from .grid import SYMBOL_KINDS, check_state

__all__ = ["ETDRK4Solver", "etdrk4_weights", "etdrk4_weights_contour"]

#: py-pde backends the solver runs on.
BACKENDS = ("numba", "numpy")


class ETDRK4Solver(AdaptiveSolverBase):
    r"""Exponential time differencing RK4 pseudo-spectral solver for the hybrid TDGL.

    Use through py-pde: ``eq.solve(state, t_range=..., dt=..., solver="etdrk4")``;
    trackers, storages, post-step hooks and the controller work as with py-pde's solvers.

    Parameters
    ----------
    pde : HybridTDGL3 or HybridTDGL5
        The equation (the solver needs its linear/nonlinear split).
    backend : str
        py-pde backend: ``"auto"`` (numba), ``"numba"`` or ``"numpy"``.
    adaptive : bool
        Step-doubling step-size control (py-pde's error estimate and ``dt`` adjuster).
    tolerance : float
        Absolute error tolerance of the adaptive control (units of ``A``).
    symbols : {"spectral", "finite-difference"}
        Fourier symbols of the derivatives (see :func:`~shearband.tdgl.grid.fourier_symbols`).
    dt_min, dt_max : float, optional
        Bounds of the adaptive step (units ``tau``; default py-pde's ``1e-10``, ``1e10``).
    workers : int
        Threads used by scipy.fft.
    horizon : float, optional
        End of the exact Kelvin operator's tables (``kelvin="exact"``), in :math:`\tau`:
        :meth:`HybridTDGLBase.solve <shearband.tdgl.pdes.HybridTDGLBase.solve>` passes the run's
        end time (:func:`~shearband.tdgl.operators.run_horizon`); default 1.

    Notes
    -----
    The scheme enters through the two step hooks py-pde's own explicit solvers override
    (``RungeKuttaSolver`` does the same): :meth:`_make_single_step_fixed_dt` and
    :meth:`_make_single_step_error_estimate`; the fixed-step and adaptive loops, the
    post-step hook and the ``dt`` adjuster are py-pde's (:meth:`SolverBase.
    _make_inner_stepper <pde.solvers.base.SolverBase._make_inner_stepper>`,
    :meth:`AdaptiveSolverBase._make_inner_stepper
    <pde.solvers.base.AdaptiveSolverBase._make_inner_stepper>`).  Two more methods are
    overridden, for reasons the documented hooks cannot cover:

    * :meth:`make_stepper`, because py-pde's :meth:`SolverBase.make_stepper
      <pde.solvers.base.SolverBase.make_stepper>` ends in ``self.backend.make_stepper``, and
      in py-pde 0.59 the numba backend's version (``pde.backends.numba.backend.NumbaBackend.
      make_stepper``) calls ``pde.backends.numba._solvers.make_inner_stepper``, which never
      calls :meth:`_make_inner_stepper`: it compiles the function of
      :meth:`_make_single_step_fixed_dt` (or :meth:`_make_single_step_error_estimate`) and
      its own loop around it with numba, and numba cannot call scipy.fft (nor hold the
      stepper object).  No documented hook is left to the solver on that backend
      (``tests/tdgl/test_spectral.py::test_py_pdes_numba_backend_bypasses_the_inner_stepper_hook``
      fails once py-pde calls the hook there, and the override can go).  The override
      does py-pde's bookkeeping (the same ``info`` entries, plus ``symbols`` and
      ``max_log_correction``), validates the state and ``dt``, and takes the loop from the
      backend-independent :meth:`BackendBase.make_stepper
      <pde.backends.base.BackendBase.make_stepper>` on both backends, which calls py-pde's
      :meth:`_make_inner_stepper`;
    * :meth:`_select_backend`, to refuse backends other than numba and numpy with
      ``NotImplementedError``.
    """

    name = "etdrk4"

    def __init__(
        self,
        pde: Any,
        *,
        backend: Any = "auto",
        adaptive: bool = False,
        tolerance: float = 1e-4,
        symbols: str = "spectral",
        dt_min: float | None = None,
        dt_max: float | None = None,
        workers: int = 1,
        horizon: float | None = None,
    ):
        if not isinstance(pde, SpectralSplitPDE):
            raise TypeError(
                f"the etdrk4 solver needs a HybridTDGL3/HybridTDGL5 equation (a linear part "
                f"diagonal in Fourier space and a local nonlinearity), got {type(pde).__name__}"
            )
        if symbols not in SYMBOL_KINDS:
            raise ValueError(f"symbols = {symbols!r} must be 'spectral' or 'finite-difference'")
        dt_min = self.dt_min if dt_min is None else dt_min
        dt_max = self.dt_max if dt_max is None else dt_max
        for name, v in (("tolerance", tolerance), ("dt_min", dt_min), ("dt_max", dt_max)):
            if not (np.isfinite(v) and v > 0):
                raise ValueError(f"{name} = {v!r} is outside the valid range (0, inf)")
        if dt_min >= dt_max:
            raise ValueError(f"dt_min = {dt_min!r} must be < dt_max = {dt_max!r}")
        if int(workers) < 1:
            raise ValueError(f"workers = {workers!r} is outside the valid range [1, inf)")
        super().__init__(pde, backend=backend, adaptive=adaptive, tolerance=float(tolerance))  # type: ignore[arg-type]
        self.symbols = symbols
        self.dt_min = float(dt_min)
        self.dt_max = float(dt_max)
        self.workers = int(workers)
        self.horizon = 1.0 if horizon is None else float(horizon)  # the operator checks it
        self._core: ETDRK4Stepper | None = None

    # ---- set-up ------------------------------------------------------------------
    def _select_backend(self, state: Any, *, use_mpi: bool = False) -> None:
        super()._select_backend(state, use_mpi=use_mpi)
        if self.backend.name not in BACKENDS:
            raise NotImplementedError(
                f"the etdrk4 solver runs on py-pde's numba and numpy backends, not on "
                f"`{self.backend.name}`"
            )

    def make_stepper(self, state: Any, dt: float | None = None) -> Any:
        r"""Return ``stepper(state, t_start, t_end) -> t`` advancing ``state`` in place.

        The bookkeeping of py-pde's :meth:`SolverBase.make_stepper
        <pde.solvers.base.SolverBase.make_stepper>` (``info`` entries, backend selection);
        the stepping function comes from :meth:`BackendBase.make_stepper
        <pde.backends.base.BackendBase.make_stepper>`, i.e. from :meth:`_make_inner_stepper`
        (see the module docstring for why not from the numba backend's compiled loop).

        Parameters
        ----------
        state : pde.ScalarField
            The start state (finite, complex).
        dt : float, optional
            Time step, in :math:`\tau` (default :attr:`dt_default`).

        Returns
        -------
        callable
            ``stepper(state, t_start, t_end) -> t``, times in :math:`\tau`.
        """
        check_state(state, finite=True)
        if dt is None:
            dt = self.dt_default
            if not self.adaptive:
                self._logger.warning("etdrk4: no dt given, using dt=%g", dt)
        if not (np.isfinite(dt) and dt > 0):
            raise ValueError(f"dt = {dt!r} is outside the valid range (0, inf)")
        self.info["dt"] = float(dt)
        self.info["steps"] = 0
        self.info["dt_adaptive"] = False
        self.info["stochastic"] = getattr(self.pde, "is_sde", False)
        self.info["symbols"] = self.symbols
        self.info["max_log_correction"] = 0.0
        self._select_backend(state)
        self._core = None
        return BackendBase.make_stepper(self.backend, self, state)

    def _stepper_core(self, state: Any) -> ETDRK4Stepper:
        """The ETDRK4 step of this run (built once per :meth:`make_stepper`)."""
        if self.pde.is_sde:
            raise RuntimeError("The etdrk4 solver does not support stochastic equations")
        if self._core is None:
            self._core = ETDRK4Stepper(
                self.pde,  # type: ignore[arg-type]
                state.grid,
                self.symbols,
                self.workers,
                self.info,
                self.backend.name,
                horizon=self.horizon,
            )
        return self._core

    # ---- py-pde's single-step interface ------------------------------------------
    def _make_single_step_fixed_dt(self, state: Any, dt: float) -> Any:
        """One step of ``dt``: ``single_step(state_data, t) -> state_data`` (in place).

        Between two interrupts of py-pde's loop (trackers; ``info["steps"]`` is counted up
        at each) a step continues from the Fourier coefficients of the state the previous
        step wrote, as long as nothing (e.g. a post-step hook) has changed that state, and
        its first nonlinear evaluation starts from the state itself (``ifft`` of those
        coefficients): two FFTs per step fewer than transforming the state in and out.
        """
        core = self._stepper_core(state)
        memo: dict[str, Any] = {}

        def single_step(state_data: np.ndarray, t: float) -> np.ndarray:
            last = memo.get("state")
            if (
                last is not None
                and memo["steps"] == self.info["steps"]
                and np.array_equal(last, state_data)
            ):
                u_next = core.advance(memo["u_hat"], t, dt, state=state_data)
            else:
                u_next = core.advance(core.fft(state_data), t, dt)
            state_data[...] = core.ifft(u_next)
            memo["u_hat"], memo["steps"] = u_next, self.info["steps"]
            if last is None or last.shape != state_data.shape:
                memo["state"] = state_data.copy()
            else:
                np.copyto(last, state_data)
            return state_data

        return single_step

    def _make_single_step_error_estimate(self, state: Any) -> Any:
        """Step doubling: one step of ``dt`` and two of ``dt/2``; the maximal absolute
        difference is the error (as py-pde's base estimate); the two half steps are kept.
        """
        core = self._stepper_core(state)

        def single_step_error_estimate(
            state_data: np.ndarray, t: float, dt: float
        ) -> tuple[np.ndarray, float]:
            u = core.fft(state_data)
            big = core.advance(u, t, dt)
            half = core.advance(u, t, 0.5 * dt)
            small = core.advance(half, t + 0.5 * dt, 0.5 * dt)
            error = float(np.max(np.abs(core.ifft(big - small))))
            return core.ifft(small), error

        return single_step_error_estimate
