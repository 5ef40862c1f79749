r"""The hybrid TDGL amplitude equations as py-pde PDE classes.

:class:`HybridTDGL3` is Eq. (hybrid_GL3_red)::

    dA/dtau = sigma_c A + D1(tau) d_xi^2 A + D2(tau) d_xi d_zeta A + D d_zeta^2 A
              + beta_bar A |A|^2

and :class:`HybridTDGL5` adds :math:`\epsilon \bar{\gamma} A \lvert A\rvert ^4` (Eq.
(hybrid_GL5_red)). On a 1D grid (the single axis is ``zeta``) the same classes are the layering
equations (red_TDGL3_layer) and (GL5_red): the ``xi`` terms are then absent.

The state is a complex :class:`pde.ScalarField` on a fully periodic
:class:`pde.CartesianGrid` (default: :func:`~shearband.tdgl.grid.default_grid`,
:math:`[-1, 1)` along both axes in the scaled units :math:`(\xi, \zeta) = \epsilon (x, y)`).

Right-hand sides, one per py-pde backend (discretisation: py-pde's second-order central
differences, see :mod:`.kernels`; their Fourier symbols come from
:func:`~shearband.tdgl.grid.fourier_symbols`, so the spectral solver can run on the same
discretisation):

* ``numpy``: :meth:`HybridTDGLBase.evolution_rate`, periodic ``np.roll`` stencils.  py-pde
  0.59's numpy backend defines no grid operators, and its field methods compile a numba
  operator per call (``apply_operator("d2_dx2")`` takes 0.19 s per call, its first call
  4-8 s); ``np.roll`` takes 85 us on 16^2 and 3.1 ms on 256^2 (measured), so it stays.
* ``numba``: :func:`~shearband.tdgl.kernels.make_fused_rhs`, one fused loop (0.28 ms on
  256^2, against 1.5 ms for the same right-hand side composed of py-pde's periodic grid
  operators: measured, so the fused loop stays for the serial backend).
* ``numba_mpi``: :func:`~shearband.tdgl.kernels.make_operator_rhs`, py-pde's grid operators
  (the only MPI-safe choice, see there).

Nothing is kept on the instance from one solve to the next (py-pde 0.59 deprecated the
``cache_rhs`` and ``check_implementation`` flags; each solve builds its right-hand side, and the
run's horizon, the end of the exact Kelvin operator's tables, is the solver's: :meth:`solve`
hands it to the etdrk4 solver, the guard reads it from py-pde's controller).
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from typing import Any

import numpy as np
from pde import CartesianGrid, ScalarField
from pde.pdes.base import PDEBase

from .coefficients import TDGLCoefficients
from .grid import check_grid, check_state, default_grid, fourier_symbols
from .kernels import make_fused_rhs, make_operator_rhs
from .time_coefficients import TimeCoefficient

_logger = logging.getLogger(__name__)

__all__ = [
    "HybridTDGL3",
    "HybridTDGL5",
    "HybridTDGLBase",
    "bounded_order",
    "check_grid",
    "check_state",
    "default_grid",
    "equation_class",
    "make_fused_rhs",
    "make_operator_rhs",
]


def _roll_laplacian(a: np.ndarray, axis: int, h: float) -> np.ndarray:
    """Periodic second-order central second difference along ``axis`` (units ``A/h^2``)."""
    return (np.roll(a, -1, axis) - 2 * a + np.roll(a, 1, axis)) / h**2


def _roll_gradient(a: np.ndarray, axis: int, h: float) -> np.ndarray:
    """Periodic second-order central first difference along ``axis`` (units ``A/h``)."""
    return (np.roll(a, -1, axis) - np.roll(a, 1, axis)) / (2 * h)


class HybridTDGLBase(PDEBase):
    """Common implementation of Eqs. (hybrid_GL3_red) and (hybrid_GL5_red).

    Parameters
    ----------
    coefficients : TDGLCoefficients
        The coefficients (scaled units, see :mod:`shearband.tdgl.coefficients`).
    allow_unbounded : bool
        Run even if the equation has no bounded solution (see
        :meth:`TDGLCoefficients.check_bounded`).
    """

    order: int = 3
    complex_valued = True

    def __init__(self, coefficients: TDGLCoefficients, *, allow_unbounded: bool = False):
        if not isinstance(coefficients, TDGLCoefficients):
            raise TypeError(
                f"coefficients must be TDGLCoefficients, got {type(coefficients).__name__}"
            )
        coefficients.check_bounded(self.order, allow_unbounded=allow_unbounded)
        super().__init__()
        self.coefficients = coefficients
        self.allow_unbounded = allow_unbounded
        self.explicit_time_dependence = coefficients.is_time_dependent
        self.kelvin = coefficients.kelvin
        self.d1, self.d2 = self._lab_form_coefficients()

    def _lab_form_coefficients(self) -> tuple[Any, Any]:
        """``D1(tau)``, ``D2(tau)`` of the real-space right-hand side.

        ``kelvin="none"``: the record's.  ``"quadratic"``: ``D1 = D tau^2/eps^2``,
        ``D2 = -2 D tau/eps`` (the sheared-coordinate form of ``D (d_zeta - (tau/eps)
        d_xi)^2``; real ``D`` only).  ``"exact"``: none (no real-space form).
        """
        c = self.coefficients
        if self.kelvin != "quadratic":
            return c.D1, c.D2
        d = complex(c.D)
        if d.imag != 0:
            return None, None  # only the spectral solver can run a complex D here
        a1, a2 = d.real / c.eps**2, -2.0 * d.real / c.eps
        return (
            TimeCoefficient.expression(f"{a1!r}*tau**2", "D1"),
            TimeCoefficient.expression(f"{a2!r}*tau", "D2"),
        )

    def kelvin_operator(
        self, grid: CartesianGrid, symbols: str = "spectral", *, horizon: float = 1.0
    ) -> Any:
        r"""A new Lees-Edwards operator on ``grid`` (``None`` for ``kelvin="none"``).

        Nothing is kept on the equation: whoever runs a solve builds the operator once, with
        that run's horizon (the etdrk4 stepper, the guard).

        Parameters
        ----------
        grid : pde.CartesianGrid
            The periodic grid in :math:`(\xi, \zeta)`.
        symbols : {"spectral", "finite-difference"}
            Fourier symbols of the derivatives.
        horizon : float
            End of the exact operator's tables, in :math:`\tau` (the run's end time, see
            :func:`~shearband.tdgl.operators.run_horizon`; the quadratic operator has no
            tables and ignores it).

        Returns
        -------
        KelvinOperator or None
            The operator (:func:`~shearband.tdgl.operators.kelvin_operator`).
        """
        from .operators import kelvin_operator  # deferred: loads numba, py-pde, scipy

        if self.kelvin == "none":
            return None
        return kelvin_operator(self.coefficients, grid, horizon=float(horizon), symbols=symbols)

    def log_growth(
        self,
        grid: CartesianGrid,
        t1: float,
        t2: float,
        symbols: str,
        operator: Any = None,
    ) -> np.ndarray:
        r""":math:`\operatorname{Re} \int_{t_1}^{t_2} L_k \, d\tau` of every Fourier mode.

        The guard's allowed growth.

        Parameters
        ----------
        grid : pde.CartesianGrid
            The periodic grid in :math:`(\xi, \zeta)`.
        t1, t2 : float
            Limits of the integral, in :math:`\tau`.
        symbols : {"spectral", "finite-difference"}
            Fourier symbols of the derivatives.
        operator : KelvinOperator, optional
            The run's Lees-Edwards operator (:meth:`kelvin_operator`); required unless
            ``kelvin="none"``.

        Returns
        -------
        numpy.ndarray
            The dimensionless log-growth of every mode, of the grid's shape.

        Raises
        ------
        ValueError
            If ``kelvin`` is not ``"none"`` and no ``operator`` is given.
        """
        if self.kelvin != "none":
            if operator is None:
                raise ValueError(
                    f"operator = None: kelvin = {self.kelvin!r} needs the run's Lees-Edwards "
                    "operator (kelvin_operator(grid, symbols, horizon=...))"
                )
            return np.real(operator.log_factor(t1, t2))
        c = self.coefficients
        s_xx, s_xz, s_zz = fourier_symbols(grid, symbols)
        h = t2 - t1
        lam = complex(c.sigma_c).real * h + complex(c.D).real * h * s_zz
        if s_xx is not None and s_xz is not None:
            lam = lam + c.D1.integral(t1, t2) * s_xx + c.D2.integral(t1, t2) * s_xz
        return np.asarray(lam, dtype=float)

    def _need_real_space(self) -> None:
        if self.d1 is None:
            raise NotImplementedError(
                f"kelvin = {self.kelvin!r} with D = {self.coefficients.D!r} has no real-space "
                "right-hand side here (the exact Kelvin operator is defined per Fourier label; "
                "a complex D only spectrally): use solver='etdrk4'"
            )

    # ---- terms -------------------------------------------------------------------
    @property
    def quintic_coefficient(self) -> complex | float:
        r"""The quintic coefficient :math:`\varepsilon \bar\gamma` (0 for the cubic class)."""
        return 0.0

    def active_terms(self, grid: CartesianGrid) -> dict[str, bool]:
        """Which terms are evaluated on ``grid`` (vanishing ones are skipped)."""
        c = self.coefficients
        two_d = grid.num_axes == 2
        d1, d2 = (c.D1, c.D2) if self.d1 is None else (self.d1, self.d2)
        return {
            "xi2": two_d and not d1.is_zero,
            "mixed": two_d and not d2.is_zero,
            "zeta2": c.D != 0,
            "cubic": c.beta_bar != 0,
            "quintic": self.quintic_coefficient != 0,
        }

    @property
    def expression(self) -> str:
        """str: the right-hand side of the equation (symbols, as in the class docstring)."""
        if self.kelvin == "quadratic":
            s = "sigma_c A + D (d_zeta - (tau/eps) d_xi)^2 A + beta_bar A|A|^2 (sheared coords)"
        elif self.kelvin == "exact":
            s = "L_k(tau) A_k [exact Kelvin, per label] + beta_bar A|A|^2 (sheared coords)"
        else:
            s = "sigma_c A + D1(tau) A_xixi + D2(tau) A_xizeta + D A_zetazeta + beta_bar A|A|^2"
        if self.order == 5:
            s += " + eps gamma_bar A|A|^4"
        return s

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.coefficients!r})"

    def nonlinear_term(self, data: np.ndarray) -> np.ndarray:
        r"""Local nonlinearity :math:`\bar\beta A |A|^2 \; [+ \varepsilon \bar\gamma A |A|^4]`.

        Parameters
        ----------
        data : numpy.ndarray
            The complex amplitude :math:`A` on the grid.

        Returns
        -------
        numpy.ndarray
            The nonlinear part of :math:`\partial_\tau A` (units :math:`A/\tau`).
        """
        a = np.asarray(data)
        a2 = a.real**2 + a.imag**2
        out = self.coefficients.beta_bar * a * a2
        g = self.quintic_coefficient
        if g != 0:
            out = out + g * a * a2 * a2
        return out

    def linear_coefficients(self, t: float) -> tuple[Any, float, float, Any]:
        r""":math:`(\sigma_c, D_1(t), D_2(t), D)` of the real-space form at slow time :math:`t`.

        Rates per :math:`\tau`; :math:`D_1` in :math:`\xi^2/\tau`, :math:`D_2` in
        :math:`\xi \zeta/\tau`, :math:`D` in :math:`\zeta^2/\tau`.
        """
        self._need_real_space()
        c = self.coefficients
        return c.sigma_c, float(self.d1(t)), float(self.d2(t)), c.D

    def fourier_symbols(
        self, grid: CartesianGrid, kind: str = "spectral"
    ) -> tuple[np.ndarray | None, np.ndarray | None, np.ndarray]:
        r"""Fourier symbols of the derivatives (see :func:`.grid.fourier_symbols`).

        Parameters
        ----------
        grid : pde.CartesianGrid
            The periodic 1D or 2D grid.
        kind : {"spectral", "finite-difference"}
            Which symbols.

        Returns
        -------
        tuple
            :math:`(S_{\xi\xi}, S_{\xi\zeta}, S_{\zeta\zeta})` of the grid's shape (None for the
            :math:`\xi` terms of a 1D grid).
        """
        return fourier_symbols(grid, kind)

    # ---- numpy reference ---------------------------------------------------------
    def evolution_rate(self, state: ScalarField, t: float = 0) -> ScalarField:  # type: ignore[override]
        r"""Numpy reference right-hand side (periodic ``np.roll`` stencils, units :math:`A/\tau`).

        Parameters
        ----------
        state : pde.ScalarField
            The complex amplitude :math:`A` on a periodic grid.
        t : float
            Slow time :math:`\tau`.

        Returns
        -------
        pde.ScalarField
            :math:`\partial_\tau A`, in :math:`A/\tau`.
        """
        check_state(state)
        a = state.data
        grid = check_grid(state.grid)
        if self.kelvin == "exact":
            raise NotImplementedError(
                "kelvin = 'exact' has no right-hand side at a single time: its tables end at "
                "the run's horizon, which only the solver knows; use solver='etdrk4'"
            )
        if self.d1 is None:  # the quadratic operator with a complex D (it has no tables)
            op = self.kelvin_operator(grid)
            rhs = np.fft.ifftn(op.rate(float(t)) * np.fft.fftn(a)) + self.nonlinear_term(a)
            return ScalarField(grid, rhs, label="evolution rate", dtype=complex)
        sigma, d1, d2, dz = self.linear_coefficients(t)
        act = self.active_terms(grid)
        rhs = sigma * a
        ax_z = grid.num_axes - 1
        hz = grid.discretization[ax_z]
        if act["zeta2"]:
            rhs = rhs + dz * _roll_laplacian(a, ax_z, hz)
        if act["xi2"]:
            rhs = rhs + d1 * _roll_laplacian(a, 0, grid.discretization[0])
        if act["mixed"]:
            dxa = _roll_gradient(a, 0, grid.discretization[0])
            rhs = rhs + d2 * _roll_gradient(dxa, 1, hz)
        if act["cubic"] or act["quintic"]:
            rhs = rhs + self.nonlinear_term(a)
        return ScalarField(grid, rhs, label="evolution rate", dtype=complex)

    # ---- compiled right-hand side (py-pde 0.59 API) ------------------------------
    def make_evolution_rate(self, state: ScalarField, backend: Any) -> Callable:
        r"""Return the right-hand side ``rhs(data, t)`` for py-pde's ``backend``.

        ``numba``: the fused loop of :func:`~shearband.tdgl.kernels.make_fused_rhs`, which
        wraps indices periodically on the array it is given and is therefore **not
        MPI-safe**; ``numba_mpi`` (py-pde's ``explicit_mpi`` solver): the right-hand side
        composed of py-pde's grid operators (:func:`~shearband.tdgl.kernels.make_operator_rhs`),
        which exchange ghost cells between the nodes.  py-pde's ``numpy`` backend uses
        :meth:`evolution_rate` instead; other backends raise ``NotImplementedError``.

        Parameters
        ----------
        state : pde.ScalarField
            An example state (its grid fixes the kernel).
        backend : str or object
            py-pde's backend (``"numba"``, ``"numba_mpi"``).

        Returns
        -------
        callable
            ``rhs(data, t)``: :math:`\partial_\tau A` (units :math:`A/\tau`) at slow time
            :math:`\tau`.
        """
        name = getattr(backend, "name", str(backend))
        self._need_real_space()
        if name == "numba_mpi":
            # a node's sub-grid is not periodic along split axes: its sides are MPI
            # boundaries (the full grid was checked by solve())
            return make_operator_rhs(self, state.grid, backend)  # type: ignore[arg-type]
        if name != "numba":
            raise NotImplementedError(
                f"HybridTDGL right-hand side is implemented for the numba and numba_mpi "
                f"backends (and numpy via evolution_rate), not for `{name}`"
            )
        return make_fused_rhs(self, check_state(state).grid)  # type: ignore[arg-type]

    # ---- solving -----------------------------------------------------------------
    def solve(  # type: ignore[override]
        self,
        state: ScalarField,
        t_range: Any,
        dt: float | None = None,
        tracker: Any = "auto",
        **kwargs: Any,
    ) -> Any:
        r"""Solve the equation (see :meth:`pde.PDEBase.solve`), validating the input first.

        The start ``state`` must be a finite complex field on a periodic grid.  When the
        trackers include a :class:`~shearband.tdgl.trackers.GuardTracker`, the guards are
        handled first at every interrupt and every other tracker only ever sees states
        that passed them (see :func:`~shearband.tdgl.trackers.arrange_trackers`); after
        the run (trackers and storage finalised) :class:`~shearband.tdgl.trackers.
        TDGLInstabilityError` is raised if a guard stopped it.  A run interrupted by Ctrl-C
        (or SIGTERM, :mod:`shearband.interrupts`) raises ``KeyboardInterrupt`` (py-pde itself
        would return the state reached as if the run had finished).

        Parameters
        ----------
        state : pde.ScalarField
            Start amplitude :math:`A` (finite, complex, on a periodic grid).
        t_range : float or tuple of float
            End time, or (start, end), in :math:`\tau`.
        dt : float, optional
            Time step in :math:`\tau` (> 0; default: the solver's).
        tracker : str or tracker or sequence, optional
            py-pde trackers.
        **kwargs
            Passed to :meth:`pde.PDEBase.solve` (``solver``, default ``"euler"``; ``backend``;
            ``symbols`` is also read by the guards).

        Returns
        -------
        pde.ScalarField
            What :meth:`pde.PDEBase.solve` returns: the state at the end of the run.

        Raises
        ------
        ValueError
            For a bad start state or ``dt``.
        TDGLInstabilityError
            If a guard stopped the run.
        """
        check_state(state, finite=True)
        if dt is not None and not (np.isfinite(dt) and dt > 0):
            raise ValueError(f"dt = {dt!r} is outside the valid range (0, inf)")
        from .operators import run_horizon  # deferred: loads numba, py-pde, scipy
        from .spectral import ETDRK4Solver  # deferred: loads scipy; registers "etdrk4" with py-pde
        from .trackers import arrange_trackers  # deferred: loads py-pde, scipy

        solver = kwargs.get("solver", "euler")
        if solver == "etdrk4" or (isinstance(solver, type) and issubclass(solver, ETDRK4Solver)):
            kwargs.setdefault("horizon", run_horizon(t_range))
        trackers, guards = arrange_trackers(
            tracker, eq=self, solver=solver, symbols=kwargs.get("symbols")
        )
        result = super().solve(state, t_range, dt, trackers, **kwargs)
        controller = self.diagnostics.get("controller", {})
        if controller.get("stop_reason") == "User interrupted simulation":
            # py-pde's Controller turns Ctrl-C into a normal return: raise it again
            t, t_end = controller.get("t_final"), controller.get("t_end")
            raise KeyboardInterrupt(f"the TDGL at tau = {t:g} of {t_end:g}")
        for g in guards:
            g.raise_if_failed()
        return result


class HybridTDGL3(HybridTDGLBase):
    r"""Cubic hybrid TDGL, Eq. (hybrid_GL3_red) (1D grid: Eq. (red_TDGL3_layer)).

    The mathematical definition is

    .. math::
        \partial_\tau A = \sigma_c A + D_1(\tau)\, \partial_\xi^2 A
            + D_2(\tau)\, \partial_\xi \partial_\zeta A + D\, \partial_\zeta^2 A
            + \bar\beta A |A|^2

    for the complex amplitude :math:`A(\xi, \zeta, \tau)` on the periodic box
    :math:`(\xi, \zeta) \in [-1, 1)^2` (scaled units :math:`(\xi, \zeta) = \epsilon (x, y)`,
    :math:`\tau = \epsilon^2 t`); on a 1D grid the :math:`\xi` terms are absent.  With the
    quadratic Lees-Edwards operator (``kelvin = "quadratic"``) the linear part is that of the
    sheared coordinates,

    .. math::
        \partial_\tau A = \sigma_c A
            + D \left(\partial_\zeta - \frac{\tau}{\epsilon} \partial_\xi\right)^2 A
            + \bar\beta A |A|^2 ,

    and ``kelvin = "exact"`` replaces it by the exact Kelvin-mode rate :math:`L_k(\tau)` of
    every sheared label :math:`k` (:attr:`expression` states the form in use).  Refuses
    :math:`\bar\beta > 0` (no bounded solution) unless ``allow_unbounded=True``.

    Examples
    --------
    >>> from shearband.tdgl import HybridTDGL3, TDGLCoefficients
    >>> eq = HybridTDGL3(TDGLCoefficients(sigma_c=0.5, D=0.05, beta_bar=-1.0, eps=0.04))
    >>> eq.expression
    'sigma_c A + D (d_zeta - (tau/eps) d_xi)^2 A + beta_bar A|A|^2 (sheared coords)'
    >>> lab = TDGLCoefficients(sigma_c=0.5, D=0.05, beta_bar=-1.0, eps=0.04, kelvin="none")
    >>> HybridTDGL3(lab).expression
    'sigma_c A + D1(tau) A_xixi + D2(tau) A_xizeta + D A_zetazeta + beta_bar A|A|^2'
    """

    order = 3


class HybridTDGL5(HybridTDGLBase):
    r"""Quintic hybrid TDGL, Eq. (hybrid_GL5_red) (1D grid: Eq. (GL5_red)).

    The mathematical definition is

    .. math::
        \partial_\tau A = \sigma_c A + D_1(\tau)\, \partial_\xi^2 A
            + D_2(\tau)\, \partial_\xi \partial_\zeta A + D\, \partial_\zeta^2 A
            + \bar\beta A |A|^2 + \epsilon \bar\gamma A |A|^4

    (units, grid and Lees-Edwards operators as for :class:`HybridTDGL3`).  Refuses
    :math:`\bar\gamma \ge 0` with :math:`\bar\beta > 0` (no bounded solution) unless
    ``allow_unbounded=True``.

    Examples
    --------
    >>> from shearband.tdgl import HybridTDGL5, TDGLCoefficients
    >>> c = TDGLCoefficients(sigma_c=0.5, D=0.05, beta_bar=1.0, gamma_bar=-20.0, eps=0.04)
    >>> eq = HybridTDGL5(c)
    >>> round(eq.quintic_coefficient, 6)
    -0.8
    """

    order = 5

    @property
    def quintic_coefficient(self) -> complex | float:
        r"""The quintic coefficient :math:`\varepsilon \bar\gamma`."""
        return self.coefficients.eps * self.coefficients.gamma_bar  # type: ignore[operator]


def equation_class(order: int) -> type[HybridTDGLBase]:
    """:class:`HybridTDGL3` for ``order=3``, :class:`HybridTDGL5` for ``order=5``."""
    if order == 3:
        return HybridTDGL3
    if order == 5:
        return HybridTDGL5
    raise ValueError(f"order = {order!r} must be 3 (cubic) or 5 (quintic)")


def bounded_order(coefficients: TDGLCoefficients, order: int) -> tuple[int | None, str | None]:
    r"""The equation to run: the requested ``order`` if bounded, else the regime's, else none.

    The cubic (Eq. hybrid_GL3_red) is bounded for :math:`\bar\beta < 0`; the quintic (Eq.
    hybrid_GL5_red) for :math:`\bar\gamma < 0`.  With :math:`\bar\beta > 0` and
    :math:`\bar\gamma < 0` (subcritical) the quintic runs in place of a requested cubic; with
    :math:`\bar\beta < 0` and :math:`\bar\gamma \ge 0` (or none) the cubic runs in place of a
    requested quintic; with both positive no equation is bounded.

    Parameters
    ----------
    coefficients : TDGLCoefficients
        The run's coefficients (the real parts of ``beta_bar`` and ``gamma_bar`` decide).
    order : int
        The requested order, 3 (cubic) or 5 (quintic).

    Returns
    -------
    (int or None, str or None)
        The order and a one-line note when it is not ``order`` (or the reason for None).
    """
    beta = complex(coefficients.beta_bar).real
    g = coefficients.gamma_bar
    gamma = None if g is None else complex(g).real
    cubic_ok = beta < 0
    quintic_ok = gamma is not None and gamma < 0
    if (order == 3 and cubic_ok) or (order == 5 and quintic_ok):
        return order, None
    if order == 3 and quintic_ok:
        return 5, (
            f"the cubic (paper's Eq. hybrid_GL3_red) is unbounded with beta_bar = {beta:.4g} > "
            f"0; the theory's regime (subcritical, gamma_bar = {gamma:.4g} < 0) calls for the "
            "quintic, Eq. (hybrid_GL5_red), which runs instead"
        )
    if order == 5 and cubic_ok:
        what = "has no gamma_bar" if gamma is None else f"has gamma_bar = {gamma:.4g} >= 0"
        return 3, (
            f"the quintic {what}; with beta_bar = {beta:.4g} < 0 (supercritical) the cubic, "
            "Eq. (hybrid_GL3_red), runs instead"
        )
    gtxt = "none" if gamma is None else f"{gamma:.4g}"
    return None, (
        f"no bounded equation: beta_bar = {beta:.4g} >= 0 and gamma_bar = {gtxt} (the cubic "
        "needs beta_bar < 0, the quintic gamma_bar < 0)"
    )
