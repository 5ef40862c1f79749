"""The 1D layering hydrodynamic equations as a py-pde PDE.

:class:`LayeringHydro1D` evolves the fields ``nu``, ``u - zeta`` (the deviation
``u_d`` from the base shear; periodic), ``w`` and ``theta`` on a periodic grid
``zeta in [-1, 1)`` (``zeta = eps (y - L/2)``) in the slow time ``tau = eps^2 t``.
The fields are the raw ones (``u``, ``w`` in ``U/2``, ``theta = <|V|^2>`` in
``U^2/4``), so a state compares directly with x-averaged coarse-grained DEM
profiles (after ``theta_cg = theta/2``, see docs/findings.md).

Implementation choice: the right-hand side is the NumPy function
:func:`~shearband.theory.equations1d.layering_rate` (``evolution_rate``), not a numba
kernel from ``make_evolution_rate``: it uses FFT (spectral) derivatives, which numba
cannot compile, and it is shared with the complex-valued amplitude expansion.  At
the grid sizes used here (32-128 points) one evaluation takes ~0.1-0.3 ms, far less
than the 15-30 s a numba compilation would cost per run.  The equations are stiff
(temperature relaxes at a rate ``~1/eps`` in ``tau``): use ``solver="scipy"`` with
an implicit method; :func:`run_layering` does that efficiently.
"""

from __future__ import annotations

import logging
import math

import numpy as np
from pde import CartesianGrid, FieldCollection, PDEBase, ScalarField

from .base_state import BaseState
from .equations1d import SpectralDerivative, layering_rate

logger = logging.getLogger(__name__)

LABELS: tuple[str, ...] = ("nu", "u", "w", "theta")


def zeta_grid(n: int) -> CartesianGrid:
    """Periodic grid ``zeta in [-1, 1)`` with ``n`` cells."""
    if n < 8:
        raise ValueError(f"n = {n} is outside the valid range [8, inf)")
    return CartesianGrid([(-1.0, 1.0)], [n], periodic=True)


class LayeringHydro1D(PDEBase):
    """Eqs. (hy1)-(hy4) for ``x``-independent (layering) flow on a periodic ``zeta`` grid.

    Parameters
    ----------
    base : BaseState
        Uniform shear state (gives ``e``, ``eps``, the dissipation model).

    Notes
    -----
    State: a FieldCollection of ScalarFields labelled ``nu``, ``u`` (holding
    ``u - zeta``), ``w``, ``theta``.  Rates are ``d/dtau = eps^{-2} d/dt``; the
    derivative ``d/dy = eps d/dzeta`` is spectral on the uniform periodic grid.
    """

    explicit_time_dependence = False
    complex_valued = False

    def __init__(self, base: BaseState) -> None:
        super().__init__()
        self.base = base
        self._ddy: SpectralDerivative | None = None

    def _derivative(self, n: int) -> SpectralDerivative:
        if self._ddy is None or self._ddy.n != n:
            self._ddy = SpectralDerivative(n, self.base.box_length)
        return self._ddy

    # py-pde types the state as its generic field type; this PDE needs a FieldCollection
    def evolution_rate(self, state: FieldCollection, t: float = 0) -> FieldCollection:  # type: ignore[override]
        """``d(nu, u_d, w, theta)/dtau`` (see :func:`~.equations1d.layering_rate`)."""
        data = state.data
        ddy = self._derivative(data.shape[-1])
        rate = layering_rate(data, self.base.closures, self.base.eps, ddy) / self.base.eps**2
        out = state.copy()
        out.data[:] = rate
        return out

    def base_state(self, grid: CartesianGrid) -> FieldCollection:
        """The uniform shear state ``(nu_0, 0, 0, theta_0)`` on ``grid``."""
        vals = (self.base.nu0, 0.0, 0.0, self.base.theta0)
        return FieldCollection(
            [ScalarField(grid, v, label=lab) for v, lab in zip(vals, LABELS, strict=True)]
        )

    def mode_state(self, grid: CartesianGrid, phi: np.ndarray, n: int, amplitude: float):
        """Base state plus ``amplitude phi e^{i pi n zeta} + c.c.`` (raw-field eigenvector)."""
        zeta = grid.axes_coords[0]
        wave = np.exp(1j * math.pi * n * zeta)
        state = self.base_state(grid)
        for i in range(4):
            state.data[i] += 2.0 * np.real(amplitude * phi[i] * wave)
        return state


def mode_amplitude(state: FieldCollection, n: int, component: int = 0) -> complex:
    """Complex Fourier amplitude ``a`` of ``a e^{i pi n zeta} + c.c.`` in one field."""
    grid = state.grid
    zeta = grid.axes_coords[0]
    return complex(np.mean(state.data[component] * np.exp(-1j * math.pi * n * zeta)))


def run_layering(
    base: BaseState,
    state: FieldCollection,
    tau_end: float,
    n_out: int = 50,
    method: str = "BDF",
    rtol: float = 1e-8,
    atol: float = 1e-12,
) -> tuple[np.ndarray, list[FieldCollection]]:
    """Integrate the layering equations from ``state`` to ``tau_end``.

    Uses :func:`scipy.integrate.solve_ivp` (implicit ``BDF`` by default) on
    :meth:`LayeringHydro1D.evolution_rate`'s kernel with ``vectorized=True``, so that
    the finite-difference Jacobian costs one batched evaluation; py-pde's own
    ``ScipySolver`` cannot pass that option through (it reshapes the state), and
    without it the stiff runs are several times slower.  ``LayeringHydro1D`` can of
    course also be run with any py-pde solver (``eq.solve(state, ...)``).

    Returns
    -------
    (times, states)
        ``n_out + 1`` output times in ``tau`` and copies of the state at those times.
    """
    from scipy.integrate import solve_ivp

    n = state.data.shape[-1]
    ddy = SpectralDerivative(n, base.box_length)
    clo, eps = base.closures, base.eps

    def rhs(t, y):
        batch = y.ndim == 2
        f = y.reshape(4, n, -1) if batch else y.reshape(4, n)
        if batch:
            f = np.moveaxis(f, -1, 1)  # (4, k, n)
        r = layering_rate(f, clo, eps, ddy) / eps**2
        if batch:
            return np.moveaxis(r, 1, -1).reshape(4 * n, -1)
        return r.ravel()

    t_eval = np.linspace(0.0, tau_end, n_out + 1)
    sol = solve_ivp(
        rhs,
        (0.0, tau_end),
        state.data.ravel(),
        method=method,
        rtol=rtol,
        atol=atol,
        t_eval=t_eval,
        vectorized=True,
    )
    if not sol.success:
        raise RuntimeError(f"layering integration failed: {sol.message}")
    states = []
    for i in range(sol.t.size):
        st = state.copy()
        st.data[:] = sol.y[:, i].reshape(4, n)
        states.append(st)
    return sol.t, states
