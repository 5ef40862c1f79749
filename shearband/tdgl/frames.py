r"""Frames and grids: sheared (Lees-Edwards) <-> lab coordinates, DEM grid <-> slow grid.

**Sheared <-> lab.**  With a Lees-Edwards operator (``kelvin="quadratic"`` or ``"exact"``)
the TDGL amplitude is stored in the sheared coordinates :math:`(\xi', \zeta)`,
:math:`\xi' = \xi - \zeta \tau/\varepsilon`, in which it is exactly doubly periodic; the lab
field is

.. math::

    A_{lab}(\xi, \zeta, \tau) = A_{sh}(\xi - \zeta\tau/\varepsilon, \zeta, \tau),

a shift of every :math:`\zeta` row along :math:`\xi` by :math:`\zeta \tau/\varepsilon`, done
here exactly as a phase :math:`\exp(-i k \zeta \tau/\varepsilon)` of the row's Fourier
coefficients along :math:`\xi` (round trip to round-off).  The lab field obeys the
Lees-Edwards condition
:math:`A_{lab}(\xi, \zeta + 2) = A_{lab}(\xi - 2 \tau/\varepsilon, \zeta)` of the DEM box
(images at :math:`y \pm L` are offset by :math:`2 t` in :math:`x`, i.e.
:math:`2 \tau/\varepsilon` in :math:`\xi`).  The :math:`\xi`-mean (label :math:`k = 0`; the
projection of Eq. (Abarbar)) is the same in both frames.

**DEM grid <-> slow grid.**  Coarse-grained DEM fields live on :math:`[0, L]^2` (units
:math:`d`); the TDGL on :math:`[-1, 1)^2` in
:math:`(\xi, \zeta) = \varepsilon (x - L/2, y - L/2)` with :math:`L = 2/\varepsilon` (axes
named ``xi``, ``zeta``).  Cell centres coincide for equal shapes, so :func:`to_slow_grid`
and :func:`to_dem_grid` relabel the grid and keep the data (field values keep their units: a
density stays a density, it does not become the amplitude :math:`A`; that is
:func:`shearband.compare.start.start_amplitude`); ``shape=`` resamples spectrally (periodic
Fourier interpolation) to another number of cells.  Subtracting a TDGL field from a DEM
field at the same :math:`\tau`::

    lab = to_dem_grid(to_lab_frame(a_tdgl, tau, eps), eps, shape=dem.grid.shape)
    diff = dem - lab   # both on the DEM grid
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = [
    "FRAME_INFO",
    "lees_edwards_offset",
    "resample",
    "to_dem_grid",
    "to_lab_frame",
    "to_sheared_frame",
    "to_slow_grid",
]

#: What a TDGL storage's info says about its frame.
FRAME_INFO = {
    "frame": "sheared",
    "frame_definition": "A_lab(xi, zeta) = A_sheared(xi - zeta tau/eps, zeta); "
    "shearband.tdgl.frames.to_lab_frame",
}


def lees_edwards_offset(tau: float, eps: float) -> float:
    r""":math:`\xi` offset of the image one box height (:math:`\zeta + 2`) above.

    Parameters
    ----------
    tau : float
        Slow time :math:`\tau`.
    eps : float
        Shear rate :math:`\varepsilon = 2d/L` (dimensionless).

    Returns
    -------
    float
        The offset :math:`2\tau/\varepsilon`, in :math:`\xi` units.
    """
    return 2.0 * float(tau) / float(eps)


def _check_2d(field: Any, what: str) -> Any:
    from pde import CartesianGrid

    grid = field.grid
    if not isinstance(grid, CartesianGrid) or grid.num_axes != 2:
        raise ValueError(f"{what} needs a field on a 2D CartesianGrid (axis 0 xi, axis 1 zeta)")
    return grid


def _shift_rows(field: Any, tau: float, eps: float, sign: float) -> Any:
    grid = _check_2d(field, "the frame change")
    if not (np.isfinite(eps) and eps > 0):
        raise ValueError(f"eps = {eps!r} is outside the valid range (0, inf)")
    if not np.isfinite(tau):
        raise ValueError(f"tau = {tau!r} must be finite")
    n0 = grid.shape[0]
    k = 2 * np.pi * np.fft.fftfreq(n0, d=grid.discretization[0])
    zeta = grid.axes_coords[1]
    phase = np.exp(-1j * sign * np.outer(k, zeta) * tau / eps)  # (n_xi, n_zeta)
    data = np.asarray(field.data)
    axis = data.ndim - 2  # the xi axis of the (possibly rank > 0) data
    spec = np.fft.fft(data, axis=axis) * phase
    out: np.ndarray = np.fft.ifft(spec, axis=axis)
    if not np.iscomplexobj(data):
        out = out.real
    return field.__class__(field.grid, data=out.astype(data.dtype, copy=False), label=field.label)


def to_lab_frame(field: Any, tau: float, eps: float) -> Any:
    r"""The lab-frame field of a sheared-frame ``field`` at slow time ``tau``.

    Parameters
    ----------
    field : pde.ScalarField or pde.DataFieldBase
        Field on a 2D periodic grid (axis 0 :math:`\xi'`, axis 1 :math:`\zeta`, scaled units).
    tau : float
        Slow time :math:`\tau = \varepsilon^2 t` of the field.
    eps : float
        Shear rate :math:`\varepsilon = 2d/L`.

    Returns
    -------
    pde.DataFieldBase
        The field in the lab frame, of the class of ``field``.

    Notes
    -----
    Real data are shifted by the same Fourier phase and returned real (the shift by a
    non-integer number of cells is the band-limited interpolation of the row).
    """
    return _shift_rows(field, tau, eps, +1.0)


def to_sheared_frame(field: Any, tau: float, eps: float) -> Any:
    r"""The sheared-frame field of a lab-frame ``field`` (inverse of :func:`to_lab_frame`).

    Parameters
    ----------
    field : pde.ScalarField or pde.DataFieldBase
        Field on a 2D periodic grid (axis 0 :math:`\xi`, axis 1 :math:`\zeta`, scaled units).
    tau, eps : float
        As in :func:`to_lab_frame`.

    Returns
    -------
    pde.DataFieldBase
        The field in the sheared frame, of the class of ``field``.
    """
    return _shift_rows(field, tau, eps, -1.0)


def resample(field: Any, shape: tuple[int, ...]) -> Any:
    r"""``field`` on the same periodic box with ``shape`` cells (Fourier interpolation).

    Modes above the smaller grid's Nyquist wavenumber are dropped; the Nyquist mode of an
    even grid is split symmetrically.  The new values are those at the new grid's cell
    centres (:math:`x_\text{lo} + (k + 1/2) h'`; a phase of :math:`e^{i k (h' - h)/2}` per mode
    moves the first sample from the old centre to the new one).  Exact for band-limited
    fields.

    Parameters
    ----------
    field : pde.ScalarField or pde.DataFieldBase
        A field on a periodic Cartesian grid.
    shape : tuple of int
        Cells per axis of the new grid (at least 2 each).

    Returns
    -------
    pde.DataFieldBase
        The resampled field, of the class and label of ``field``.
    """
    from pde import CartesianGrid

    grid = field.grid
    shape = tuple(int(n) for n in shape)
    if len(shape) != grid.num_axes or min(shape) < 2:
        raise ValueError(f"shape = {shape!r} must have {grid.num_axes} sizes >= 2")
    if shape == tuple(grid.shape):
        return field.copy()
    data = np.asarray(field.data)
    lead = data.ndim - grid.num_axes
    axes = tuple(range(lead, data.ndim))
    spec = np.fft.fftn(data, axes=axes)
    sizes = zip(grid.shape, shape, grid.discretization, strict=True)
    for ax, (n_old, n_new, h_old) in zip(axes, sizes, strict=True):
        h_new = h_old * n_old / n_new
        shift = 0.5 * (h_new - h_old)
        # the shift of the samples is applied on the finer grid's spectrum, so that the
        # Nyquist mode of the coarser one is split and folded back consistently
        if n_new >= n_old:
            spec = _shift_axis(_resize_axis(spec, ax, n_old, n_new), ax, h_new, shift)
        else:
            spec = _resize_axis(_shift_axis(spec, ax, h_old, shift), ax, n_old, n_new)
    factor = np.prod(shape) / np.prod(grid.shape)
    out = np.fft.ifftn(spec, axes=axes) * factor
    if not np.iscomplexobj(data):
        out = out.real
    new_grid = CartesianGrid(grid.axes_bounds, list(shape), periodic=grid.periodic)
    new_grid.axes = list(grid.axes)  # the names (xi, zeta on a slow grid) stay
    return field.__class__(new_grid, data=out, label=field.label)


def _shift_axis(spec: np.ndarray, ax: int, h: float, shift: float) -> np.ndarray:
    """The spectrum (fft order, spacing ``h`` along ``ax``) of the field moved by ``-shift``:
    samples at ``x + shift``.
    """
    k = 2 * np.pi * np.fft.fftfreq(spec.shape[ax], d=h)
    phase = np.exp(1j * k * shift)
    out: np.ndarray = spec * phase.reshape([-1 if a == ax else 1 for a in range(spec.ndim)])
    return out


def _resize_axis(spec: np.ndarray, ax: int, n_old: int, n_new: int) -> np.ndarray:
    """Zero-pad or truncate one axis of an (fft-ordered) spectrum."""
    m = min(n_old, n_new)
    half = m // 2
    shape = list(spec.shape)
    shape[ax] = n_new
    out = np.zeros(shape, dtype=complex)
    idx_old = [slice(None)] * spec.ndim
    idx_new = [slice(None)] * spec.ndim
    idx_old[ax] = slice(0, m - half)
    idx_new[ax] = slice(0, m - half)
    out[tuple(idx_new)] = spec[tuple(idx_old)]
    if half:
        idx_old[ax] = slice(n_old - half, n_old)
        idx_new[ax] = slice(n_new - half, n_new)
        out[tuple(idx_new)] = spec[tuple(idx_old)]
    if m % 2 == 0 and n_old != n_new:  # the Nyquist mode of the smaller grid
        nyq = [slice(None)] * spec.ndim
        if n_old < n_new:
            nyq[ax] = slice(n_new - half, n_new - half + 1)
            val = out[tuple(nyq)].copy()
            out[tuple(nyq)] = 0.5 * val
            nyq2 = list(nyq)
            nyq2[ax] = slice(half, half + 1)
            out[tuple(nyq2)] = 0.5 * val
        else:
            nyq[ax] = slice(n_old - half, n_old - half + 1)
            pos = [slice(None)] * spec.ndim
            pos[ax] = slice(half, half + 1)
            target = [slice(None)] * spec.ndim
            target[ax] = slice(n_new - half, n_new - half + 1)
            out[tuple(target)] = spec[tuple(nyq)] + spec[tuple(pos)]
    return out


def _rebox(field: Any, bounds: list[tuple[float, float]], shape: Any) -> Any:
    from pde import CartesianGrid, FieldCollection

    if isinstance(field, FieldCollection):
        return FieldCollection(
            [_rebox(f, bounds, shape) for f in field], label=getattr(field, "label", None)
        )
    from .grid import label_slow_axes

    grid = field.grid
    new_grid = CartesianGrid(bounds, list(grid.shape), periodic=grid.periodic)
    if bounds[0] == (-1.0, 1.0):
        label_slow_axes(new_grid)
    out = field.__class__(new_grid, data=np.array(field.data, copy=True), label=field.label)
    return out if shape is None else resample(out, tuple(shape))


def _box_check(grid: Any, lo: float, hi: float, what: str) -> None:
    from pde import CartesianGrid

    if not isinstance(grid, CartesianGrid):
        raise TypeError(f"{what} needs a field on a CartesianGrid, got {type(grid).__name__}")
    for ax, (a, b) in enumerate(grid.axes_bounds):
        if not (np.isclose(a, lo, atol=1e-9 * max(1, abs(hi))) and np.isclose(b, hi)):
            raise ValueError(f"{what}: axis {ax} spans [{a:g}, {b:g}], expected [{lo:g}, {hi:g}]")


def _checked_grid(field: Any, eps: float) -> Any:
    """The grid of ``field`` (of its first member for a collection), after checking ``eps``."""
    if not (np.isfinite(eps) and eps > 0):
        raise ValueError(f"eps = {eps!r} is outside the valid range (0, inf)")
    from pde import FieldCollection

    return field[0].grid if isinstance(field, FieldCollection) else field.grid


def to_slow_grid(field: Any, eps: float, *, shape: Any = None) -> Any:
    r"""A field on the DEM grid :math:`[0, L]^d` on the slow grid :math:`[-1, 1)^d`.

    :math:`L = 2/\varepsilon` in :math:`d`; the slow coordinates are
    :math:`(\xi, \zeta) = \varepsilon (x - L/2, y - L/2)` (axes named ``xi``, ``zeta``; same
    values; ``shape`` resamples).  Works for scalar, vector and collection fields.

    .. warning::

       Only the grid changes: ``to_slow_grid(nu, eps)`` (or of :math:`\nu - \nu_0`) is still the
       area fraction, **not** the TDGL amplitude :math:`A` (no carrier removed, no eigenvector
       scaling: off by :math:`1/(2 |c_\nu|)`, about 5 for the theory's records).  The TDGL's
       start amplitude of a DEM frame or density field is
       :func:`shearband.compare.start.start_amplitude`.

    Parameters
    ----------
    field : pde.DataFieldBase or pde.FieldCollection
        A scalar, vector or collection field on the DEM grid :math:`[0, L]^d`, lengths in
        :math:`d`.
    eps : float
        Shear rate :math:`\varepsilon = 2d/L` (> 0).
    shape : tuple of int, optional
        Cells per axis of the result (default: those of ``field``).

    Returns
    -------
    pde.DataFieldBase or pde.FieldCollection
        The same values on :math:`[-1, 1)^d`, axes named ``xi`` and ``zeta``.
    """
    g = _checked_grid(field, eps)
    _box_check(g, 0.0, 2.0 / eps, "to_slow_grid")
    return _rebox(field, [(-1.0, 1.0)] * g.num_axes, shape)


def to_dem_grid(field: Any, eps: float, *, shape: Any = None) -> Any:
    r"""A field on the slow grid :math:`[-1, 1)^d` on the DEM grid :math:`[0, L]^d`.

    :math:`L = 2/\varepsilon` in :math:`d`; the inverse of :func:`to_slow_grid`.

    Parameters
    ----------
    field : pde.DataFieldBase or pde.FieldCollection
        A field on the slow grid :math:`[-1, 1)^d` (axes :math:`\xi`, :math:`\zeta`).
    eps, shape
        As in :func:`to_slow_grid`.

    Returns
    -------
    pde.DataFieldBase or pde.FieldCollection
        The same values on :math:`[0, L]^d`, lengths in :math:`d`.
    """
    g = _checked_grid(field, eps)
    _box_check(g, -1.0, 1.0, "to_dem_grid")
    return _rebox(field, [(0.0, 2.0 / eps)] * g.num_axes, shape)
