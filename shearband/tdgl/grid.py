r"""The periodic box of the TDGL equations: grid, state checks, wavenumbers, Fourier symbols.

A leaf module (it imports only numpy and py-pde): the equation classes
(:mod:`.pdes`), the exponential solver (:mod:`.spectral`), the trackers (:mod:`.trackers`)
and the run set-up (:mod:`shearband.tdgl.run`) all use it, and it uses none of them.

Units: the scaled coordinates :math:`(\xi, \zeta) = \varepsilon (x, y)`; on a 2D grid axis 0
is :math:`\xi` and axis 1 is :math:`\zeta`, on a 1D grid the single axis is :math:`\zeta`.
Wavenumbers are in :math:`1/\xi` and :math:`1/\zeta`.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from pde import CartesianGrid, ScalarField

__all__ = [
    "check_grid",
    "check_state",
    "default_grid",
    "fourier_symbols",
    "gridscale_mask",
    "label_slow_axes",
    "wavenumbers",
]

SYMBOL_KINDS = ("spectral", "finite-difference")


def default_grid(shape: int | tuple[int, ...] = (64, 64), length: float = 2.0) -> CartesianGrid:
    r"""Periodic Cartesian grid :math:`[-\ell/2, \ell/2)` per axis (scaled units).

    Parameters
    ----------
    shape : int or tuple of int
        Number of cells; an int or a 1-tuple gives the 1D :math:`\zeta` grid, a 2-tuple
        :math:`(n_\xi, n_\zeta)` the 2D grid.
    length : float
        Box length :math:`\ell` in scaled units (2 for :math:`\zeta \in [-1, 1)`).

    Returns
    -------
    pde.CartesianGrid
        The grid, its axes named ``xi``, ``zeta`` (:func:`label_slow_axes`).
    """
    shape = (shape,) if isinstance(shape, (int, np.integer)) else tuple(shape)
    if len(shape) not in (1, 2) or any(int(n) < 2 for n in shape):
        raise ValueError(f"shape = {shape!r}: need 1 or 2 axes with at least 2 cells each")
    if not (np.isfinite(length) and length > 0):
        raise ValueError(f"length = {length!r} is outside the valid range (0, inf)")
    bounds = [(-0.5 * length, 0.5 * length)] * len(shape)
    return label_slow_axes(CartesianGrid(bounds, [int(n) for n in shape], periodic=True))


#: Axis names of the slow grids: 2D ``(xi, zeta)``, 1D ``zeta``.
SLOW_AXES: dict[int, list[str]] = {1: ["zeta"], 2: ["xi", "zeta"]}


def label_slow_axes(grid: CartesianGrid) -> CartesianGrid:
    """Name the axes of a slow grid ``xi``, ``zeta`` (py-pde's plots and line/image data
    use the names; equality, hashing and storage of the grid do not); returns ``grid``.
    """
    names = SLOW_AXES.get(grid.num_axes)
    if names is not None:
        grid.axes = list(names)
    return grid


def check_grid(grid: Any) -> CartesianGrid:
    """Check that ``grid`` is a periodic 1D or 2D CartesianGrid; return it."""
    if not isinstance(grid, CartesianGrid):
        raise TypeError(
            f"grid must be a pde.CartesianGrid, got {type(grid).__name__} "
            "(the TDGL equations are posed on a periodic Cartesian box)"
        )
    if grid.num_axes not in (1, 2):
        raise ValueError(f"grid has {grid.num_axes} axes; the TDGL needs 1 (zeta) or 2 (xi, zeta)")
    if not all(grid.periodic):
        raise ValueError(f"grid must be periodic along every axis, got periodic={grid.periodic}")
    return grid


def check_state(state: Any, *, finite: bool = False) -> ScalarField:
    """Check that ``state`` is a complex ScalarField on a periodic 1D/2D CartesianGrid.

    Parameters
    ----------
    state :
        The amplitude ``A`` (dimensionless).
    finite : bool
        Also refuse NaN or infinite values (a start state must be finite).
    """
    if not isinstance(state, ScalarField):
        raise TypeError(f"state must be a pde.ScalarField, got {type(state).__name__}")
    grid = state.grid
    if not isinstance(grid, CartesianGrid):
        raise TypeError(
            f"state must live on a pde.CartesianGrid, got {type(grid).__name__} "
            "(the TDGL equations are posed on a periodic Cartesian box)"
        )
    check_grid(grid)
    if not np.iscomplexobj(state.data):
        raise TypeError(
            f"state must be complex (the amplitude A is complex), got dtype {state.data.dtype}; "
            "use state.copy(dtype=complex)"
        )
    if finite:
        bad = ~np.isfinite(state.data)
        if bad.any():
            raise ValueError(
                f"state holds NaN or infinite values in {int(bad.sum())} of {bad.size} cells; "
                "the TDGL needs a finite start state"
            )
    return state


def wavenumbers(grid: CartesianGrid) -> list[np.ndarray]:
    """Angular wavenumbers of the FFT modes per axis (``numpy.fft.fftfreq`` order)."""
    return [
        2 * np.pi * np.fft.fftfreq(n, d=h)
        for n, h in zip(grid.shape, grid.discretization, strict=True)
    ]


def fourier_symbols(
    grid: CartesianGrid, kind: str = "spectral"
) -> tuple[np.ndarray | None, np.ndarray | None, np.ndarray]:
    r"""Fourier symbols :math:`(S_{\xi\xi}, S_{\xi\zeta}, S_{\zeta\zeta})` of the derivatives.

    The linear operator of the TDGL in Fourier space is

    .. math::

        L_k(\tau) = \sigma_c + D_1(\tau) S_{\xi\xi} + D_2(\tau) S_{\xi\zeta}
            + D S_{\zeta\zeta}.

    Parameters
    ----------
    grid : CartesianGrid
        Periodic 1D or 2D grid.
    kind : {"spectral", "finite-difference"}
        ``spectral``: :math:`-k_\xi^2`, :math:`-k_\xi k_\zeta`, :math:`-k_\zeta^2` (the Nyquist
        mode of the odd first derivative set to zero); ``finite-difference``: the symbols of
        py-pde's second-order stencils, :math:`-(4/h^2) \sin^2(k h/2)` and
        :math:`-\sin(k_\xi h_\xi) \sin(k_\zeta h_\zeta)/(h_\xi h_\zeta)`.

    Returns
    -------
    s_xixi, s_xizeta : numpy.ndarray or None
        :math:`S_{\xi\xi}` (units :math:`1/\xi^2`) and :math:`S_{\xi\zeta}` (units
        :math:`1/(\xi \zeta)`), of the grid's shape; None on a 1D grid.
    s_zetazeta : numpy.ndarray
        :math:`S_{\zeta\zeta}`, units :math:`1/\zeta^2`.
    """
    check_grid(grid)
    if kind not in SYMBOL_KINDS:
        raise ValueError(f"kind = {kind!r} must be 'spectral' or 'finite-difference'")
    ks = wavenumbers(grid)
    hs = list(grid.discretization)
    mesh = np.meshgrid(*ks, indexing="ij")

    def first(k: np.ndarray, h: float, n: int) -> np.ndarray:
        if kind == "spectral":
            out = k.copy()
            if n % 2 == 0:
                out[np.isclose(np.abs(k), np.pi / h)] = 0.0
            return out
        return np.sin(k * h) / h

    def second(k: np.ndarray, h: float) -> np.ndarray:
        if kind == "spectral":
            return -(k**2)
        return -(4.0 / h**2) * np.sin(0.5 * k * h) ** 2

    s_zz = second(mesh[-1], hs[-1])
    if grid.num_axes == 1:
        return None, None, s_zz
    s_xx = second(mesh[0], hs[0])
    s_xz = -first(mesh[0], hs[0], grid.shape[0]) * first(mesh[1], hs[1], grid.shape[1])
    return s_xx, s_xz, s_zz


def gridscale_mask(grid: CartesianGrid, shell: float = 2.0 / 3.0) -> np.ndarray:
    r"""Boolean mask of the "grid-scale" modes.

    A mode belongs to it if :math:`|k_\text{axis}| > s \, k_\text{Nyquist}` on any axis.

    Parameters
    ----------
    grid : CartesianGrid
        Periodic grid.
    shell : float
        The fraction :math:`s` of the Nyquist wavenumber :math:`\pi/h` of each axis, in
        (0, 1).

    Returns
    -------
    numpy.ndarray
        Boolean array of the grid's shape (FFT order).
    """
    if not 0 < shell < 1:
        raise ValueError(f"shell = {shell!r} is outside the valid range (0, 1)")
    mask = np.zeros(grid.shape, dtype=bool)
    for ax, (k, h) in enumerate(zip(wavenumbers(grid), grid.discretization, strict=True)):
        shape = [1] * grid.num_axes
        shape[ax] = k.size
        mask = mask | (np.abs(k) > shell * np.pi / h).reshape(shape)
    return mask
