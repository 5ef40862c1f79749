r"""Right-hand-side kernel builders of the hybrid TDGL equations (for py-pde's backends).

:func:`make_fused_rhs` builds one fused numba loop over the grid (serial backends);
:func:`make_operator_rhs` composes py-pde's grid operators (any backend with operators, and
the only MPI-safe choice).  Both generate code only for the terms that do not vanish: no
mixed derivative when :math:`D_2` is identically zero, no quintic term in the cubic
equation, no :math:`\xi` derivatives on a 1D grid.  The equation object ``eq`` is a
:class:`~shearband.tdgl.pdes.HybridTDGL3` or :class:`~shearband.tdgl.pdes.HybridTDGL5`
(only its ``coefficients``, ``active_terms(grid)`` and ``quintic_coefficient`` are read).

Discretisation: py-pde's second-order central differences,
:math:`\partial_\xi^2 A \to (A_{i+1} - 2A_i + A_{i-1})/\Delta\xi^2`; the mixed derivative is
composed of two central first derivatives,

.. math::

    \partial_\xi \partial_\zeta A \to
    \frac{A_{i+1,j+1} - A_{i+1,j-1} - A_{i-1,j+1} + A_{i-1,j-1}}{4 \Delta\xi \Delta\zeta}

(py-pde has no mixed-derivative operator).  Units of the returned rate: :math:`A/\tau`.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from pde import CartesianGrid

__all__ = ["make_fused_rhs", "make_operator_rhs"]


def _constants(
    eq: Any, grid: CartesianGrid
) -> tuple[dict[str, bool], complex, complex, complex, complex]:
    """``(active terms, sigma_c, D, beta_bar, eps gamma_bar)`` of ``eq`` on ``grid``."""
    c = eq.coefficients
    return (
        eq.active_terms(grid),
        complex(c.sigma_c),
        complex(c.D),
        complex(c.beta_bar),
        complex(eq.quintic_coefficient),
    )


def _label(func: Any, active: dict[str, bool]) -> Any:
    """Attach the names of the compiled terms to a kernel (``func.terms``)."""
    func.terms = tuple(k for k, on in active.items() if on)
    return func


def make_fused_rhs(eq: Any, grid: CartesianGrid) -> Callable:
    r"""Build the fused numba right-hand side of ``eq`` on ``grid``.

    Only the non-vanishing terms enter the generated kernel (the choice is made in
    Python, so absent terms are never compiled).  Periodic neighbours are found by
    index wrap-around on the full array: not MPI-safe (see
    :meth:`~shearband.tdgl.pdes.HybridTDGLBase.make_evolution_rate`).

    Parameters
    ----------
    eq : HybridTDGL3 or HybridTDGL5
        The equation (its coefficients and active terms are read once).
    grid : pde.CartesianGrid
        The periodic 1D or 2D grid in :math:`(\xi, \zeta)`.

    Returns
    -------
    callable
        The compiled ``rhs(data, t)``: :math:`\partial_\tau A` (units :math:`A/\tau`) of the
        complex state data at slow time :math:`\tau`.
    """
    import numba as nb  # deferred: numba is heavy, loaded on first use

    act, sigma, dz, beta, g5 = _constants(eq, grid)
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

        return _label(rhs_1d, act)

    nx, nz = grid.shape
    hx = float(grid.discretization[0])
    cz = dz * inv_hz2
    f_d1 = eq.d1.make_numba() if act["xi2"] else None
    f_d2 = eq.d2.make_numba() if act["mixed"] else None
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

        @nb.njit(inline="always")
        def cxz_of(t):
            return 0.0

        @nb.njit(inline="always")
        def mixed(a, ip, im, jp, jm, cxz):
            return 0j

    else:

        @nb.njit(inline="always")
        def cxz_of(t):
            return f_d2(t) * inv_4hxhz

        @nb.njit(inline="always")
        def mixed(a, ip, im, jp, jm, cxz):
            return cxz * (a[ip, jp] - a[ip, jm] - a[im, jp] + a[im, jm])

    @nb.njit
    def rhs_2d(a, t=0.0):
        out = np.empty_like(a)
        cx = cx_of(t)
        cxz = cxz_of(t)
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
                    + mixed(a, ip, im, jp, jm, cxz)
                    + nonlin(aij)
                )
        return out

    return _label(rhs_2d, act)


def make_operator_rhs(eq: Any, grid: CartesianGrid, backend: Any) -> Callable:
    r"""Right-hand side of ``eq`` composed of py-pde's grid operators (MPI-safe).

    Used for py-pde's ``numba_mpi`` backend (the ``explicit_mpi`` solver), where every node holds
    a sub-domain: each operator call sets its ghost cells, across node boundaries by MPI
    messages.  Those messages carry the faces of a sub-domain only, not its corners, so the fused
    mixed-derivative stencil of :func:`make_fused_rhs` (which reads the corner neighbours) is
    **not** safe under domain decomposition; here the mixed derivative is ``d_dy(d_dx(A))``, two
    operator calls with a ghost-cell exchange of the intermediate field in between.  On a
    periodic grid this composition equals the fused central stencil

    .. math::

        \frac{a_{i+1,j+1} - a_{i+1,j-1} - a_{i-1,j+1} + a_{i-1,j-1}}{4 h_\xi h_\zeta}

    exactly, so serial and MPI runs agree to round-off.

    Parameters
    ----------
    eq : HybridTDGL3 or HybridTDGL5
        The equation (its coefficients and active terms are read once).
    grid : pde.CartesianGrid
        The periodic grid in :math:`(\xi, \zeta)` (a node's sub-grid under MPI).
    backend : object
        py-pde's backend whose grid operators are used (e.g. ``numba_mpi``).

    Returns
    -------
    callable
        ``rhs(data, t)``: :math:`\partial_\tau A` (units :math:`A/\tau`).
    """
    act, sigma, dz, beta, g5 = _constants(eq, grid)
    cubic, quintic = act["cubic"], act["quintic"]
    # periodic on the full grid; on a node's sub-grid py-pde replaces the sides it
    # shares with other nodes by MPI boundaries
    bc = "auto_periodic_neumann"
    kw = {"bc": bc, "backend": backend, "dtype": complex}
    if grid.num_axes == 1:
        d2z = grid.make_operator("laplace", **kw)

        def rhs_1d(a, t=0.0):
            a2 = a.real * a.real + a.imag * a.imag
            nonlin = a * a2 * (beta + g5 * a2) if quintic else beta * a * a2 if cubic else 0j
            return sigma * a + dz * d2z(a) + nonlin

        return rhs_1d

    import numba as nb  # deferred: numba is heavy, loaded on first use

    ax, az = grid.axes  # py-pde names axis operators by the grid's axis names (xi, zeta)
    d2x = grid.make_operator(f"d2_d{ax}2", **kw)
    d2y = grid.make_operator(f"d2_d{az}2", **kw)
    dx = grid.make_operator(f"d_d{ax}", **kw)
    dy = grid.make_operator(f"d_d{az}", **kw)
    zero = nb.njit(lambda t: 0.0)
    f_d1 = eq.d1.make_numba() if act["xi2"] else zero
    f_d2 = eq.d2.make_numba() if act["mixed"] else zero
    with_xi, with_mixed = bool(act["xi2"]), bool(act["mixed"])
    b_cubic = beta if cubic else 0j
    b_quintic = g5 if quintic else 0j

    def rhs_2d(a, t=0.0):
        a2 = a.real * a.real + a.imag * a.imag
        out = sigma * a + dz * d2y(a) + a * a2 * (b_cubic + b_quintic * a2)
        if with_xi:
            out = out + f_d1(t) * d2x(a)
        if with_mixed:
            out = out + f_d2(t) * dy(dx(a))
        return out

    return rhs_2d
