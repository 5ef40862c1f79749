r"""Gaussian coarse graining of particle data onto py-pde grids, Eqs. (cgdn), (cgvv), (cgtm).

For disks at ``z_i`` with velocities ``v_i`` (paper units: ``d``, :math:`U/2`) and the kernel
``psi_w`` of :mod:`shearband.coarse.kernel`,

* :math:`\nu(z) = (\pi/4) \sum_i \psi(z - z_i)`                                  Eq. (cgdn)
* :math:`(u, w)(z) = \sum_i v_i \psi(z - z_i) / \sum_i \psi(z - z_i)`            Eq. (cgvv)
* :math:`\theta(z) = \sum_i \lvert V_i\rvert ^2 \psi(z - z_i) / (2 \sum_i \psi(z - z_i))`     Eq.
  (cgtm)

with :math:`V_i = v_i - u_{\mathrm{DEM}}(z_i)`.  ``theta`` is the paper's Eq. (cgtm) literally, i.e.
:math:`\langle \lvert V\rvert ^2 \rangle /2`; the hydrodynamic temperature of Eqs. (hy4), (chi) and
Table I is
:math:`\langle \lvert V\rvert ^2 \rangle`, twice this value (docs/theory.md, docs/findings.md
section 2): convert explicitly.

Choice for ``u_DEM(z_i)``: it is evaluated *exactly at the particle*, by the same kernel
sum over all particles (self term included) and Lees-Edwards images
(the gather of :mod:`shearband.coarse.scatter`), not interpolated from the grid.  Its
only error is the kernel truncation (relative weight ``<= 3.1e-8`` for ``cutoff = 4``); a
bilinear interpolation from the grid would instead err by ``~ h^2 |u''| / 8``.

Lees-Edwards images: the kernel of a particle near :math:`y = L` reaching over the top is
deposited at the bottom with the lower image :math:`(x - s, y - L)`, :math:`v_x - 2`; near ``y = 0``
with the upper image :math:`(x + s, y + L)`, :math:`v_x + 2`.  The fields are therefore continuous
across the sheared boundary: :math:`f(x + s, y + L) = f(x, y)` (``u`` gains ``+2``).

Bias of Eq. (cgtm): because ``u_DEM(z_i)`` contains particle ``i`` itself and only a few
neighbours, the estimator is biased low.  For velocities :math:`v_i = u_0(z_i) + c_i` with
independent thermal parts of variance ``T`` per component (and ``u_0`` smooth),
``E[theta(z)] = T b(z)`` with :math:`b(z) = \sum_i \psi_i(z) b_i / \sum_i \psi_i(z)` and
:math:`b_i = \sum_j (\delta_{ij} - a_{ij})^2 = 1 - 2 a_{ii} + \sum_j a_{ij}^2`,
:math:`a_{ij} = \psi(z_i - z_j) / \sum_k \psi(z_i - z_k)`.  The optional field ``"theta_bias"``
is this ``b(z)``.  Its grid average for uniformly random positions (N = 8192, 256^2) is
0.18 at ``nu = 0.18``, 0.27 at 0.26 and 0.46 at 0.5 for ``w = 1`` (0.58 / 0.79 for
:math:`w = 2 / 3` at 0.18): the paper's kernel recovers only a fraction of the kinetic
temperature.

Cells that no particle's truncated kernel reaches have ``nu = 0`` and :math:`u = w = \theta =
\text{NaN}` (undefined).

The Lees-Edwards offset belongs to the frame: pass a :class:`shearband.io.Frame` and it is
taken from there; with bare arrays it must be given (``offset=``).  Grids are refused up front
when their working set would exceed :data:`GRID_MEMORY_BUDGET` (:func:`grid_memory_bytes`).

This module holds the field names, the grid and the checks; the computation is
:class:`shearband.coarse.grainer.CoarseGrainer` (with the one-call forms
:func:`~shearband.coarse.grainer.coarse_grain` and
:func:`~shearband.coarse.grainer.coarse_grain_arrays`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from ..docstrings import fill_in_docstring
from ..io import Frame
from ..params import check_range
from ..units import SHEAR_VELOCITY

if TYPE_CHECKING:
    import pde

#: Field labels of the shared convention, in their canonical order.
FIELD_NAMES: tuple[str, ...] = ("nu", "u", "w", "theta")

#: Optional fields (not computed unless asked for): the diagnostic ``theta_bias`` and the
#: pressure-tensor components of :mod:`shearband.coarse.stress`.
EXTRA_FIELD_NAMES: tuple[str, ...] = ("theta_bias", "sigma_xx", "sigma_xy", "sigma_yy")

#: The stress fields among them (they need the contact law).
STRESS_FIELDS: tuple[str, ...] = ("sigma_xx", "sigma_xy", "sigma_yy")

#: Relative speed of the Lees-Edwards images, ``U`` in paper units ``U/2``.
IMAGE_VELOCITY: float = SHEAR_VELOCITY

#: Largest working set (bytes) a coarse graining may need; larger grids are refused up front.
GRID_MEMORY_BUDGET: int = 2 * 1024**3


def grid_memory_bytes(n_cells: int, n_fields: int = 4, n_threads: int = 1) -> int:
    """Upper estimate of the memory a coarse graining onto ``n_cells`` cells needs (bytes).

    Per cell: the private accumulation grids of the scatter (``n_threads`` copies of up to
    ``n_fields + 1`` float64 channels) and the result, the sample sums, counts and mean of
    the averaging (about 8 float64 arrays per field).

    Parameters
    ----------
    n_cells : int
        Number of grid cells (all axes together).
    n_fields : int
        Fields coarse-grained at once.
    n_threads : int
        Private accumulation grids (threads) of the scatter.

    Returns
    -------
    int
        The estimate in bytes.
    """
    return 8 * int(n_cells) * (int(n_threads) * (int(n_fields) + 1) + 8 * int(n_fields))


def max_grid_cells(n_fields: int = 4, n_threads: int = 1) -> int:
    """Largest number of cells per axis of a square grid within :data:`GRID_MEMORY_BUDGET`.

    Parameters
    ----------
    n_fields : int
        Fields coarse-grained at once.
    n_threads : int
        Private accumulation grids (threads) of the scatter.

    Returns
    -------
    int
    """
    per_cell = grid_memory_bytes(1, n_fields, n_threads)
    return int(math.isqrt(GRID_MEMORY_BUDGET // per_cell))


def check_grid_budget(
    shape: Sequence[int], n_fields: int = 4, n_threads: int = 1, name: str = "grid"
) -> None:
    """Refuse a grid whose :func:`grid_memory_bytes` exceeds :data:`GRID_MEMORY_BUDGET`.

    Parameters
    ----------
    shape : sequence of int
        Cells per axis of the grid.
    n_fields : int
        Fields coarse-grained at once.
    n_threads : int
        Private accumulation grids (threads) of the scatter.
    name : str
        The name of the grid in the error message (the parameter it came from).

    Raises
    ------
    ValueError
        Naming ``name``, the estimate and the largest square grid within the budget.
    """
    cells = 1
    for n in shape:
        cells *= int(n)
    need = grid_memory_bytes(cells, n_fields, n_threads)
    if need > GRID_MEMORY_BUDGET:
        raise ValueError(
            f"{name} = {'x'.join(str(int(n)) for n in shape)} needs about {need / 1024**3:.3g} "
            f"GiB, over the memory budget of {GRID_MEMORY_BUDGET / 1024**3:.3g} GiB; the valid "
            f"range is up to {max_grid_cells(n_fields, n_threads)} cells per axis"
        )


def parse_fields(fields: str | Iterable[str]) -> tuple[str, ...]:
    """Validate field names (a comma-separated string or an iterable).

    Returns
    -------
    tuple of str
        The requested names without duplicates, in the given order.
    """
    if isinstance(fields, str):
        names = [f.strip() for f in fields.split(",") if f.strip()]
    else:
        try:
            names = [str(f).strip() for f in fields]
        except TypeError:
            raise TypeError(
                f"fields must be a comma-separated string or a sequence of names, got {fields!r}"
            ) from None
    if not names:
        raise ValueError(f"fields = {fields!r} is empty; valid names are {', '.join(FIELD_NAMES)}")
    out: list[str] = []
    for name in names:
        if name not in FIELD_NAMES + EXTRA_FIELD_NAMES:
            raise ValueError(
                f"fields: unknown field {name!r}; valid names are "
                f"{', '.join(FIELD_NAMES + EXTRA_FIELD_NAMES)}"
            )
        if name not in out:
            out.append(name)
    return tuple(out)


@fill_in_docstring
def make_grid(box_length: float, shape: int | Sequence[int] = 128) -> pde.CartesianGrid:
    """The periodic py-pde grid ``[[0, L], [0, L]]`` of the shear box.

    Parameters
    ----------
    box_length : float
        {ARG_BOX_LENGTH}
    shape : int or (int, int)
        Cells per axis.
    """
    import pde  # deferred: py-pde is heavy, loaded on first use

    L = check_range("box_length", box_length, 0.0, None, low_open=True)
    if isinstance(shape, (int, np.integer)) and not isinstance(shape, bool):
        shape = (int(shape), int(shape))
    try:
        nx, ny = (int(s) for s in shape)  # type: ignore[union-attr]
    except (TypeError, ValueError):
        raise TypeError(f"grid must be an int or a pair of ints, got {shape!r}") from None
    for name, n in (("grid[0]", nx), ("grid[1]", ny)):
        if n < 2:
            raise ValueError(f"{name} = {n} cells is outside the valid range [2, inf)")
    check_grid_budget((nx, ny), n_fields=len(FIELD_NAMES))
    return pde.CartesianGrid([(0.0, L), (0.0, L)], [nx, ny], periodic=[True, True])


def _check_grid(grid: Any, box_length: float) -> pde.CartesianGrid:
    """Return a grid matching the box or raise naming ``grid``."""
    import pde  # deferred: py-pde is heavy, loaded on first use

    if not isinstance(grid, pde.CartesianGrid):
        if isinstance(grid, (int, np.integer, tuple, list)) and not isinstance(grid, bool):
            return make_grid(box_length, grid)  # type: ignore[arg-type]  # checked there
        raise TypeError(f"grid must be a pde.CartesianGrid or a number of cells, got {grid!r}")
    bounds = np.asarray(grid.axes_bounds, dtype=float)
    want = np.array([[0.0, box_length], [0.0, box_length]])
    if (
        grid.dim != 2
        or bounds.shape != (2, 2)
        or not np.allclose(bounds, want, rtol=0.0, atol=1e-12 * box_length)
    ):
        raise ValueError(
            f"grid covers {grid.axes_bounds} but the box is [[0, {box_length}], "
            f"[0, {box_length}]] (box_length = {box_length})"
        )
    if not all(grid.periodic):
        raise ValueError(f"grid must be periodic in x and y, got periodic = {grid.periodic}")
    return grid


def _check_particles(positions, velocities, box_length: float, need_velocities: bool):
    """Validate and convert particle arrays to contiguous float64 SoA columns."""
    pos = np.asarray(positions, dtype=float)
    if pos.ndim != 2 or pos.shape[1] != 2:
        raise ValueError(f"positions must have shape (N, 2), got {pos.shape}")
    if pos.shape[0] == 0:
        raise ValueError("positions is empty (N = 0): nothing to coarse-grain")
    if not np.all(np.isfinite(pos)):
        raise ValueError("positions contains non-finite values")
    lo, hi = float(pos.min()), float(pos.max())
    if lo < 0.0 or hi >= box_length:
        bad = int(np.argmax((pos < 0.0).any(axis=1) | (pos >= box_length).any(axis=1)))
        raise ValueError(
            f"positions outside the box [0, {box_length}) (box_length = {box_length}): "
            f"particle {bad} at {pos[bad].tolist()}"
        )
    x = np.ascontiguousarray(pos[:, 0])
    y = np.ascontiguousarray(pos[:, 1])
    if not need_velocities:
        return x, y, None, None
    if velocities is None:
        raise ValueError("velocities is required for the fields u, w and theta")
    vel = np.asarray(velocities, dtype=float)
    if vel.shape != pos.shape:
        raise ValueError(f"velocities must have shape {pos.shape} like positions, got {vel.shape}")
    if not np.all(np.isfinite(vel)):
        raise ValueError("velocities contains non-finite values")
    return x, y, np.ascontiguousarray(vel[:, 0]), np.ascontiguousarray(vel[:, 1])


def _frame_or_arrays(
    positions: Any, velocities: Any, box_length: Any, offset: Any, stacklevel: int = 3
) -> tuple[Any, Any, Any, Any]:
    """``(positions, velocities, box_length, offset)`` from a Frame or from the arrays."""
    if isinstance(positions, Frame):
        given = [
            k
            for k, v in (("velocities", velocities), ("box_length", box_length), ("offset", offset))
            if v is not None
        ]
        if given:
            raise TypeError(
                f"{', '.join(given)} must not be given with a Frame: the frame carries them"
            )
        f = positions
        return f.positions, f.velocities, f.box_length, f.offset
    if box_length is None:
        raise TypeError("box_length is required with position arrays (or pass a Frame)")
    if offset is None:
        raise TypeError(
            "offset (the Lees-Edwards offset s of the frame, units d) is required with position "
            "arrays: a default of 0 gives wrong fields near the sheared boundary of any frame "
            "after t = 0; pass offset= or a shearband.io.Frame, which carries it"
        )
    return positions, velocities, box_length, offset
