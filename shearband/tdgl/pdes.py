"""The hybrid TDGL amplitude equations as py-pde PDE classes.

:class:`HybridTDGL3` is Eq. (hybrid_GL3_red)::

    dA/dtau = sigma_c A + D1(tau) d_xi^2 A + D2(tau) d_xi d_zeta A + D d_zeta^2 A
              + beta_bar A |A|^2

and :class:`HybridTDGL5` adds ``eps gamma_bar A |A|^4`` (Eq. (hybrid_GL5_red)).
On a 1D grid (the single axis is ``zeta``) the same classes are the layering
equations (red_TDGL3_layer) and (GL5_red): the ``xi`` terms are then absent.

The state is a complex :class:`pde.ScalarField` on a fully periodic
:class:`pde.CartesianGrid` (default: :func:`default_grid`, ``[-1, 1)`` along
both axes in the scaled units ``(xi, zeta) = eps (x, y)``).

Discretisation (both right-hand sides): py-pde's second-order central
differences, ``d_xi^2 -> (A[i+1] - 2A[i] + A[i-1])/dxi^2`` and the mixed
derivative composed from two central first derivatives,
``(A[i+1,j+1] - A[i+1,j-1] - A[i-1,j+1] + A[i-1,j-1]) / (4 dxi dzeta)``
(py-pde has no mixed-derivative operator).  Their Fourier symbols are returned
by :meth:`HybridTDGLBase.fourier_symbols` so the spectral solver can run on the
same discretisation.

The compiled right-hand side comes from :meth:`make_evolution_rate` (py-pde 0.59
API; the old ``_make_pde_rhs_numba`` alone would silently run on numpy) and is
one fused numba loop over the grid with periodic index wrap-around.  Terms that
vanish are not compiled: no mixed derivative when ``D2`` is identically zero,
no quintic term in the cubic class, no ``xi`` derivatives on a 1D grid.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from typing import Any

import numpy as np
from pde import CartesianGrid, ScalarField
from pde.pdes.base import PDEBase

from .coefficients import TDGLCoefficients

_logger = logging.getLogger(__name__)

__all__ = ["HybridTDGL3", "HybridTDGL5", "HybridTDGLBase", "default_grid", "check_state"]


def default_grid(shape: int | tuple[int, ...] = (64, 64), length: float = 2.0) -> CartesianGrid:
    """Periodic Cartesian grid ``[-length/2, length/2)`` per axis (scaled units).

    Parameters
    ----------
    shape : int or tuple of int
        Number of cells; an int or a 1-tuple gives the 1D ``zeta`` grid, a 2-tuple
        ``(n_xi, n_zeta)`` the 2D grid.
    length : float
        Box length in scaled units (2 for ``zeta`` in ``[-1, 1)``).
    """
    shape = (shape,) if isinstance(shape, (int, np.integer)) else tuple(shape)
    if len(shape) not in (1, 2) or any(int(n) < 2 for n in shape):
        raise ValueError(f"shape = {shape!r}: need 1 or 2 axes with at least 2 cells each")
    if not length > 0:
        raise ValueError(f"length = {length!r} is outside the valid range (0, inf)")
    bounds = [(-0.5 * length, 0.5 * length)] * len(shape)
    return CartesianGrid(bounds, [int(n) for n in shape], periodic=True)


def check_state(state: Any) -> ScalarField:
    """Check that ``state`` is a complex ScalarField on a periodic 1D/2D CartesianGrid."""
    if not isinstance(state, ScalarField):
        raise TypeError(f"state must be a pde.ScalarField, got {type(state).__name__}")
    grid = state.grid
    if not isinstance(grid, CartesianGrid):
        raise TypeError(
            f"state must live on a pde.CartesianGrid, got {type(grid).__name__} "
            "(the TDGL equations are posed on a periodic Cartesian box)"
        )
    if grid.num_axes not in (1, 2):
        raise ValueError(f"grid has {grid.num_axes} axes; the TDGL needs 1 (zeta) or 2 (xi, zeta)")
    if not all(grid.periodic):
        raise ValueError(f"grid must be periodic along every axis, got periodic={grid.periodic}")
    if not np.iscomplexobj(state.data):
        raise TypeError(
            f"state must be complex (the amplitude A is complex), got dtype {state.data.dtype}; "
            "use state.copy(dtype=complex)"
        )
    return state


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
    check_implementation = False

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

    # ---- terms -------------------------------------------------------------------
    @property
    def quintic_coefficient(self) -> complex | float:
        """``eps * gamma_bar`` (0 for the cubic class)."""
        return 0.0

    def active_terms(self, grid: CartesianGrid) -> dict[str, bool]:
        """Which terms are evaluated on ``grid`` (vanishing ones are skipped)."""
        c = self.coefficients
        two_d = grid.num_axes == 2
        return {
            "xi2": two_d and not c.D1.is_zero,
            "mixed": two_d and not c.D2.is_zero,
            "zeta2": c.D != 0,
            "cubic": c.beta_bar != 0,
            "quintic": self.quintic_coefficient != 0,
        }

    @property
    def expression(self) -> str:
        """Human-readable right-hand side."""
        s = "sigma_c A + D1(tau) A_xixi + D2(tau) A_xizeta + D A_zetazeta + beta_bar A|A|^2"
        if self.order == 5:
            s += " + eps gamma_bar A|A|^4"
        return s

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.coefficients!r})"

    def _nonlinear_numpy(self, a: np.ndarray) -> np.ndarray:
        c = self.coefficients
        a2 = a.real**2 + a.imag**2
        out = c.beta_bar * a * a2
        g = self.quintic_coefficient
        if g != 0:
            out = out + g * a * a2 * a2
        return out

    def nonlinear_term(self, data: np.ndarray) -> np.ndarray:
        """Local nonlinearity ``beta_bar A|A|^2 [+ eps gamma_bar A|A|^4]`` (numpy)."""
        return self._nonlinear_numpy(np.asarray(data))

    def linear_coefficients(self, t: float) -> tuple[complex, float, float, complex]:
        """``(sigma_c, D1(t), D2(t), D)`` at slow time ``t``."""
        c = self.coefficients
        return c.sigma_c, float(c.D1(t)), float(c.D2(t)), c.D

    # ---- numpy reference ---------------------------------------------------------
    def evolution_rate(self, state: ScalarField, t: float = 0) -> ScalarField:  # type: ignore[override]
        """Numpy reference right-hand side (``np.roll`` stencils, units ``A/tau``)."""
        check_state(state)
        a = state.data
        grid = state.grid
        sigma, d1, d2, dz = self.linear_coefficients(t)
        act = self.active_terms(grid)
        rhs = sigma * a
        ax_z = grid.num_axes - 1
        hz = grid.discretization[ax_z]
        if act["zeta2"]:
            lap_z = (np.roll(a, -1, ax_z) - 2 * a + np.roll(a, 1, ax_z)) / hz**2
            rhs = rhs + dz * lap_z
        if act["xi2"]:
            hx = grid.discretization[0]
            rhs = rhs + d1 * (np.roll(a, -1, 0) - 2 * a + np.roll(a, 1, 0)) / hx**2
        if act["mixed"]:
            hx = grid.discretization[0]
            dxa = (np.roll(a, -1, 0) - np.roll(a, 1, 0)) / (2 * hx)
            rhs = rhs + d2 * (np.roll(dxa, -1, 1) - np.roll(dxa, 1, 1)) / (2 * hz)
        if act["cubic"] or act["quintic"]:
            rhs = rhs + self._nonlinear_numpy(a)
        return ScalarField(grid, rhs, label="evolution rate", dtype=complex)

    # ---- compiled right-hand side (py-pde 0.59 API) ------------------------------
    def make_evolution_rate(self, state: ScalarField, backend: Any) -> Callable:
        """Return the fused numba right-hand side ``rhs(data, t)`` for ``backend``.

        Only the ``numba`` backend is implemented (py-pde's ``numpy`` backend uses
        :meth:`evolution_rate`).  The fused loop wraps indices periodically on the
        array it is given, so it is **not MPI-safe**: under ``explicit_mpi`` each
        node holds a sub-domain whose neighbours live on other nodes, and the
        wrap-around would couple the wrong cells; the numba_mpi backend is refused.
        """
        name = getattr(backend, "name", str(backend))
        if name != "numba":
            raise NotImplementedError(
                f"HybridTDGL right-hand side is implemented for the numba backend (and numpy "
                f"via evolution_rate), not for `{name}` (the fused stencil is not MPI-safe)"
            )
        check_state(state)
        # the coefficients are immutable, so the compiled kernel can be reused safely
        key = ("fused_rhs", state.grid.state_serialized)
        if key not in self._cache:
            self._cache[key] = make_fused_rhs(self, state.grid)
        return self._cache[key]

    # ---- helpers for solvers -----------------------------------------------------
    def fourier_symbols(
        self, grid: CartesianGrid, kind: str = "spectral"
    ) -> tuple[np.ndarray | None, np.ndarray | None, np.ndarray]:
        """Fourier symbols ``(S_xixi, S_xizeta, S_zetazeta)`` of the derivatives.

        The linear operator in Fourier space is
        ``L_k(t) = sigma_c + D1(t) S_xixi + D2(t) S_xizeta + D S_zetazeta``.

        Parameters
        ----------
        kind : {"spectral", "finite-difference"}
            ``spectral``: ``-k_xi^2``, ``-k_xi k_zeta``, ``-k_zeta^2`` (Nyquist mode of the
            odd first derivative set to zero); ``finite-difference``: the symbols of
            py-pde's second-order stencils, ``-(4/h^2) sin^2(k h/2)`` and
            ``-sin(k_xi h_xi) sin(k_zeta h_zeta)/(h_xi h_zeta)``.

        Returns
        -------
        Arrays of the grid's shape (``None`` for absent ``xi`` terms).
        """
        check_grid(grid)
        if kind not in ("spectral", "finite-difference"):
            raise ValueError(f"kind = {kind!r} must be 'spectral' or 'finite-difference'")
        ks, hs = [], []
        for n, h in zip(grid.shape, grid.discretization, strict=False):
            ks.append(2 * np.pi * np.fft.fftfreq(n, d=h))
            hs.append(h)
        mesh = np.meshgrid(*ks, indexing="ij")
        kz, hz = mesh[-1], hs[-1]
        n_z = grid.shape[-1]

        def first(k, h, n):
            if kind == "spectral":
                out = k.copy()
                if n % 2 == 0:
                    out[np.isclose(np.abs(k), np.pi / h)] = 0.0
                return out
            return np.sin(k * h) / h

        def second(k, h):
            if kind == "spectral":
                return -(k**2)
            return -(4.0 / h**2) * np.sin(0.5 * k * h) ** 2

        s_zz = second(kz, hz)
        if grid.num_axes == 1:
            return None, None, s_zz
        kx, hx = mesh[0], hs[0]
        s_xx = second(kx, hx)
        s_xz = -first(kx, hx, grid.shape[0]) * first(kz, hz, n_z)
        return s_xx, s_xz, s_zz

    def solve(self, state: ScalarField, t_range: Any, dt: float | None = None, **kwargs: Any):  # type: ignore[override]
        """Solve the equation (see :meth:`pde.PDEBase.solve`), validating the input first.

        Raises :class:`~shearband.tdgl.trackers.TDGLInstabilityError` after the run
        (trackers and storage finalised) if a :class:`~shearband.tdgl.trackers.GuardTracker`
        stopped it.
        """
        check_state(state)
        if dt is not None and not (np.isfinite(dt) and dt > 0):
            raise ValueError(f"dt = {dt!r} is outside the valid range (0, inf)")
        from . import spectral  # noqa: F401  (registers the "etdrk4" solver with py-pde)
        from .trackers import GuardTracker

        tracker = kwargs.get("tracker", "auto")
        trackers = tracker if isinstance(tracker, (list, tuple)) else [tracker]
        guards = [tr for tr in trackers if isinstance(tr, GuardTracker)]
        result = super().solve(state, t_range, dt, **kwargs)
        for g in guards:
            g.raise_if_failed()
        return result


def check_grid(grid: Any) -> CartesianGrid:
    """Check that ``grid`` is a periodic 1D or 2D CartesianGrid."""
    if not isinstance(grid, CartesianGrid):
        raise TypeError(f"grid must be a pde.CartesianGrid, got {type(grid).__name__}")
    if grid.num_axes not in (1, 2):
        raise ValueError(f"grid has {grid.num_axes} axes; the TDGL needs 1 or 2")
    if not all(grid.periodic):
        raise ValueError(f"grid must be periodic along every axis, got periodic={grid.periodic}")
    return grid


class HybridTDGL3(HybridTDGLBase):
    """Cubic hybrid TDGL, Eq. (hybrid_GL3_red) (1D grid: Eq. (red_TDGL3_layer)).

    Refuses ``beta_bar > 0`` (no bounded solution) unless ``allow_unbounded=True``.
    """

    order = 3


class HybridTDGL5(HybridTDGLBase):
    """Quintic hybrid TDGL, Eq. (hybrid_GL5_red) (1D grid: Eq. (GL5_red)).

    The extra term is ``eps * gamma_bar * A |A|^4``.  Refuses ``gamma_bar >= 0`` with
    ``beta_bar > 0`` (no bounded solution) unless ``allow_unbounded=True``.
    """

    order = 5

    @property
    def quintic_coefficient(self) -> complex | float:
        """``eps * gamma_bar``."""
        return self.coefficients.eps * self.coefficients.gamma_bar  # type: ignore[operator]


# --------------------------------------------------------------------------------------
# fused numba kernels
# --------------------------------------------------------------------------------------
def make_fused_rhs(eq: HybridTDGLBase, grid: CartesianGrid) -> Callable:
    """Build the fused numba right-hand side of ``eq`` on ``grid``.

    Only the non-vanishing terms enter the generated kernel (the choice is made in
    Python, so absent terms are never compiled).  Periodic neighbours are found by
    index wrap-around on the full array: not MPI-safe (see
    :meth:`HybridTDGLBase.make_evolution_rate`).
    """
    import numba as nb

    c = eq.coefficients
    act = eq.active_terms(grid)
    sigma = complex(c.sigma_c)
    dz = complex(c.D)
    beta = complex(c.beta_bar)
    g5 = complex(eq.quintic_coefficient)
    hz = float(grid.discretization[-1])
    inv_hz2 = 1.0 / hz**2
    cubic, quintic = act["cubic"], act["quintic"]

    if quintic:

        @nb.njit(inline="always")
        def nonlin(a):
            a2 = a.real * a.real + a.imag * a.imag
            return a * a2 * (beta + g5 * a2)

    elif cubic:

        @nb.njit(inline="always")
        def nonlin(a):
            return beta * a * (a.real * a.real + a.imag * a.imag)

    else:

        @nb.njit(inline="always")
        def nonlin(a):
            return 0j

    if grid.num_axes == 1:
        n = grid.shape[0]
        cz = dz * inv_hz2

        @nb.njit
        def rhs_1d(a, t=0.0):
            out = np.empty_like(a)
            for i in range(n):
                ip = i + 1 if i + 1 < n else 0
                im = i - 1 if i > 0 else n - 1
                out[i] = sigma * a[i] + cz * (a[ip] - 2 * a[i] + a[im]) + nonlin(a[i])
            return out

        return rhs_1d

    nx, nz = grid.shape
    hx = float(grid.discretization[0])
    cz = dz * inv_hz2
    f_d1 = c.D1.make_numba() if act["xi2"] else None
    f_d2 = c.D2.make_numba() if act["mixed"] else None
    inv_hx2 = 1.0 / hx**2
    inv_4hxhz = 1.0 / (4 * hx * hz)

    if f_d1 is None:

        @nb.njit(inline="always")
        def cx_of(t):
            return 0.0

    else:

        @nb.njit(inline="always")
        def cx_of(t):
            return f_d1(t) * inv_hx2

    if f_d2 is None:

        @nb.njit
        def rhs_2d(a, t=0.0):
            out = np.empty_like(a)
            cx = cx_of(t)
            for i in range(nx):
                ip = i + 1 if i + 1 < nx else 0
                im = i - 1 if i > 0 else nx - 1
                for j in range(nz):
                    jp = j + 1 if j + 1 < nz else 0
                    jm = j - 1 if j > 0 else nz - 1
                    aij = a[i, j]
                    out[i, j] = (
                        sigma * aij
                        + cx * (a[ip, j] - 2 * aij + a[im, j])
                        + cz * (a[i, jp] - 2 * aij + a[i, jm])
                        + nonlin(aij)
                    )
            return out

        return rhs_2d

    @nb.njit
    def rhs_2d_mixed(a, t=0.0):
        out = np.empty_like(a)
        cx = cx_of(t)
        cxz = f_d2(t) * inv_4hxhz
        for i in range(nx):
            ip = i + 1 if i + 1 < nx else 0
            im = i - 1 if i > 0 else nx - 1
            for j in range(nz):
                jp = j + 1 if j + 1 < nz else 0
                jm = j - 1 if j > 0 else nz - 1
                aij = a[i, j]
                out[i, j] = (
                    sigma * aij
                    + cx * (a[ip, j] - 2 * aij + a[im, j])
                    + cz * (a[i, jp] - 2 * aij + a[i, jm])
                    + cxz * (a[ip, jp] - a[ip, jm] - a[im, jp] + a[im, jm])
                    + nonlin(aij)
                )
        return out

    return rhs_2d_mixed
