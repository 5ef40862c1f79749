"""Gaussian coarse graining of particle data onto py-pde grids, Eqs. (cgdn), (cgvv), (cgtm).

For disks at ``z_i`` with velocities ``v_i`` (paper units: ``d``, ``U/2``) and the kernel
``psi_w`` of :mod:`shearband.coarse.kernel`,

* ``nu(z) = (pi/4) sum_i psi(z - z_i)``                                  Eq. (cgdn)
* ``(u, w)(z) = sum_i v_i psi(z - z_i) / sum_i psi(z - z_i)``            Eq. (cgvv)
* ``theta(z) = sum_i |V_i|^2 psi(z - z_i) / (2 sum_i psi(z - z_i))``     Eq. (cgtm)

with ``V_i = v_i - u_DEM(z_i)``.  ``theta`` is the paper's Eq. (cgtm) literally, i.e.
``<|V|^2>/2``; the hydrodynamic temperature of Eqs. (hy4), (chi) and Table I is
``<|V|^2>``, twice this value (docs/theory.md, docs/findings.md section 2): convert explicitly.

Choice for ``u_DEM(z_i)``: it is evaluated *exactly at the particle*, by the same kernel
sum over all particles (self term included) and Lees-Edwards images
(the gather of :mod:`shearband.coarse.scatter`), not interpolated from the grid.  Its
only error is the kernel truncation (relative weight ``<= 3.1e-8`` for ``cutoff = 4``); a
bilinear interpolation from the grid would instead err by ``~ h^2 |u''| / 8``.

Lees-Edwards images: the kernel of a particle near ``y = L`` reaching over the top is
deposited at the bottom with the lower image ``(x - s, y - L)``, ``v_x - 2``; near ``y = 0``
with the upper image ``(x + s, y + L)``, ``v_x + 2``.  The fields are therefore continuous
across the sheared boundary: ``f(x + s, y + L) = f(x, y)`` (``u`` gains ``+2``).

Bias of Eq. (cgtm): because ``u_DEM(z_i)`` contains particle ``i`` itself and only a few
neighbours, the estimator is biased low.  For velocities ``v_i = u_0(z_i) + c_i`` with
independent thermal parts of variance ``T`` per component (and ``u_0`` smooth),
``E[theta(z)] = T b(z)`` with ``b(z) = sum_i psi_i(z) b_i / sum_i psi_i(z)`` and
``b_i = sum_j (delta_ij - a_ij)^2 = 1 - 2 a_ii + sum_j a_ij^2``,
``a_ij = psi(z_i - z_j) / sum_k psi(z_i - z_k)``.  The optional field ``"theta_bias"``
is this ``b(z)``.  Its grid average for uniformly random positions (N = 8192, 256^2) is
0.18 at ``nu = 0.18``, 0.27 at 0.26 and 0.46 at 0.5 for ``w = 1`` (0.58 / 0.79 for
``w = 2 / 3`` at 0.18): the paper's kernel recovers only a fraction of the kinetic
temperature.

Cells that no particle's truncated kernel reaches have ``nu = 0`` and ``u = w = theta =
NaN`` (undefined).

The Lees-Edwards offset belongs to the frame: pass a :class:`shearband.io.Frame` and it is
taken from there; with bare arrays it must be given (``offset=``).  Grids are refused up front
when their working set would exceed :data:`GRID_MEMORY_BUDGET` (:func:`grid_memory_bytes`).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from ..io import Frame
from ..params import ContactLaw, check_range, check_real
from ..units import SHEAR_VELOCITY
from .kernel import NORMALISATIONS, GaussianKernel

if TYPE_CHECKING:
    import pde

logger = logging.getLogger(__name__)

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
    """
    return 8 * int(n_cells) * (int(n_threads) * (int(n_fields) + 1) + 8 * int(n_fields))


def max_grid_cells(n_fields: int = 4, n_threads: int = 1) -> int:
    """Largest number of cells per axis of a square grid within :data:`GRID_MEMORY_BUDGET`."""
    per_cell = grid_memory_bytes(1, n_fields, n_threads)
    return int(math.isqrt(GRID_MEMORY_BUDGET // per_cell))


def check_grid_budget(
    shape: Sequence[int], n_fields: int = 4, n_threads: int = 1, name: str = "grid"
) -> None:
    """Refuse a grid whose :func:`grid_memory_bytes` exceeds :data:`GRID_MEMORY_BUDGET`.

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


def make_grid(box_length: float, shape: int | Sequence[int] = 128) -> pde.CartesianGrid:
    """The periodic py-pde grid ``[[0, L], [0, L]]`` of the shear box.

    Parameters
    ----------
    box_length : float
        ``L`` in ``d``.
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


def coarse_grain_arrays(
    positions: np.ndarray | Frame,
    velocities: np.ndarray | None = None,
    *,
    box_length: float | None = None,
    offset: float | None = None,
    fields: str | Iterable[str] = FIELD_NAMES,
    grid: int | Sequence[int] | pde.CartesianGrid = 128,
    width: float = 1.0,
    cutoff: float = 4.0,
    normalisation: str = "grid",
    n_threads: int | None = None,
    contact: ContactLaw | None = None,
    kinetic_reference: str = "streaming",
) -> tuple[pde.CartesianGrid, dict[str, np.ndarray]]:
    """Coarse-grained fields as plain arrays; see :func:`coarse_grain` for the parameters.

    Returns
    -------
    grid : pde.CartesianGrid
        The grid the arrays live on.
    data : dict of str to ndarray (nx, ny)
        One array per requested field.
    """
    import numba  # deferred: numba is heavy, loaded on first use

    from . import scatter  # deferred: compiled kernels (numba)

    positions, velocities, box_length, offset = _frame_or_arrays(
        positions, velocities, box_length, offset
    )
    L = check_range("box_length", box_length, 0.0, None, low_open=True)
    s = check_real("offset", offset) % L
    names = parse_fields(fields)
    kernel = GaussianKernel(width, cutoff)
    if normalisation not in NORMALISATIONS:
        raise ValueError(
            f"normalisation = {normalisation!r} is not one of {', '.join(NORMALISATIONS)}"
        )
    if 2.0 * kernel.radius >= L:
        raise ValueError(
            f"width = {kernel.width} gives a truncation radius {kernel.radius} (cutoff "
            f"{kernel.cutoff} w) >= box_length / 2 = {L / 2}; valid range: "
            f"width < {L / (2 * kernel.cutoff):.6g}"
        )
    g = _check_grid(grid, L)
    nx, ny = g.shape
    h = max(L / nx, L / ny)
    if h > kernel.radius / 2:
        raise ValueError(
            f"grid spacing {h:.6g} d exceeds half the truncation radius {kernel.radius:.6g} d "
            f"(width = {kernel.width}): use a grid of at least "
            f"{math.ceil(2 * L / kernel.radius)} cells per axis"
        )
    alias = kernel.aliasing_error(h)
    if alias > 1e-6:
        logger.info(
            "grid spacing %.3g d under-resolves the kernel (width %.3g d): sampled weights vary "
            "by up to %.2g relative (%s normalisation)",
            h,
            kernel.width,
            alias,
            normalisation,
        )
    need_v = any(f != "nu" for f in names)
    x, y, vx, vy = _check_particles(positions, velocities, L, need_v)
    # cell order: needed by the gather, and a cache-friendly order for the deposit (the
    # sums do not depend on the order)
    nc, start, order = scatter.cell_sort(x, y, L, kernel.radius)
    x, y = x[order], y[order]
    if need_v:
        vx, vy = vx[order], vy[order]
    else:
        vx = vy = np.empty(0)
    threads = numba.get_num_threads() if n_threads is None else int(n_threads)
    if threads < 1:
        raise ValueError(f"n_threads = {n_threads} is outside the valid range [1, inf)")
    check_grid_budget((nx, ny), n_fields=len(names), n_threads=threads)

    data: dict[str, np.ndarray] = {}
    if any(f in STRESS_FIELDS for f in names):
        from .stress import KINETIC_REFERENCES, stress_arrays  # deferred: loads numba, scipy

        if contact is None:
            raise TypeError(
                "contact (the frame's ContactLaw) is required for the stress fields "
                f"{', '.join(f for f in names if f in STRESS_FIELDS)}"
            )
        if not isinstance(contact, ContactLaw):
            raise TypeError(f"contact must be a ContactLaw, got {contact!r}")
        if kinetic_reference not in KINETIC_REFERENCES:
            raise ValueError(
                f"kinetic_reference = {kinetic_reference!r} is not one of "
                f"{', '.join(KINETIC_REFERENCES)}"
            )
        st = stress_arrays(
            x, y, vx, vy, box_length=L, offset=s, shape=(nx, ny), radius=kernel.radius,
            width=kernel.width, grid_norm=normalisation == "grid", contact=contact,
            reference=kinetic_reference, shear_velocity=IMAGE_VELOCITY, n_threads=threads,
        )  # fmt: skip
        total = st["kinetic"] + st["contact"]
        for k, name in enumerate(STRESS_FIELDS):
            if name in names:
                data[name] = total[k]
    names_q = tuple(f for f in names if f not in STRESS_FIELDS)
    cols = [np.ones_like(x)]
    jump = [0.0]
    where: dict[str, int] = {}
    if "u" in names:
        where["u"] = len(cols)
        cols.append(vx)
        jump.append(IMAGE_VELOCITY)
    if "w" in names:
        where["w"] = len(cols)
        cols.append(vy)
        jump.append(0.0)
    for name in ("theta", "theta_bias"):  # filled per particle inside the kernel
        if name in names:
            where[name] = len(cols)
            cols.append(np.zeros_like(x))
            jump.append(0.0)
    q = np.ascontiguousarray(np.stack(cols, axis=1))
    if not names_q:
        return g, {name: data[name] for name in names}
    sums = scatter.scatter(
        x,
        y,
        q,
        np.asarray(jump),
        L,
        s,
        nx,
        ny,
        kernel.radius,
        kernel.width,
        normalisation == "grid",
        threads,
        vx,
        vy,
        nc,
        start,
        where.get("theta", -1),
        where.get("theta_bias", -1),
    )
    for name in names_q:
        if name == "nu":
            data[name] = (math.pi / 4.0) * sums[0]
        else:
            out = np.empty((nx, ny))
            scatter.ratios(sums, 0, where[name], out)
            data[name] = out
    return g, {name: data[name] for name in names}


def coarse_grain(
    positions: np.ndarray | Frame,
    velocities: np.ndarray | None = None,
    *,
    box_length: float | None = None,
    offset: float | None = None,
    fields: str | Iterable[str] = FIELD_NAMES,
    grid: int | Sequence[int] | pde.CartesianGrid = 128,
    width: float = 1.0,
    cutoff: float = 4.0,
    normalisation: str = "grid",
    n_threads: int | None = None,
    contact: ContactLaw | None = None,
    kinetic_reference: str = "streaming",
) -> pde.FieldCollection:
    """Coarse-grain one snapshot onto a periodic py-pde grid (Eqs. cgdn, cgvv, cgtm).

    Parameters
    ----------
    positions : array (N, 2) or Frame
        Disk centres ``(x, y)`` in ``[0, L)`` (units ``d``), or a
        :class:`shearband.io.Frame`, whose velocities, box length and Lees-Edwards offset are
        then used (and must not be given again).
    velocities : array (N, 2), optional
        Lab-frame velocities in ``U/2``; required unless ``fields == "nu"``.
    box_length : float
        Box side ``L`` in ``d`` (required with arrays).
    offset : float
        Lees-Edwards offset ``s`` of the frame (x-shift of the upper image, ``d``); taken mod
        ``L``.  Required with arrays (a ``TypeError`` without it: 0 would be right only for a
        frame at ``t = 0``).
    fields : str or iterable of str
        Any of ``"nu", "u", "w", "theta"``, the diagnostic ``"theta_bias"`` and the
        pressure-tensor components ``"sigma_xx", "sigma_xy", "sigma_yy"`` (kinetic + contact,
        compressive positive, ``m (U/2)^2/d^2``; :mod:`shearband.coarse.stress`)
        (comma-separated string allowed).  Only what is
        asked for is computed: ``nu`` alone needs no velocities, ``theta`` alone does
        the particle-velocity gather but no ``u``/``w`` grids.
    grid : int, (int, int) or pde.CartesianGrid
        Cells per axis, or a periodic grid ``[[0, L], [0, L]]``; the spacing must be at
        most half the truncation radius.
    width : float
        Kernel width ``w`` in ``d`` (> 0); the paper's kernel is ``w = 1``.
    cutoff : float
        Truncation half-width in units of ``w`` (>= 2); neglected mass
        ``1 - erf(cutoff)^2`` (``3.1e-8`` at the default 4).
    normalisation : {"grid", "continuous"}
        ``"grid"``: every particle's sampled kernel sums to 1 on the grid, so the grid
        integral of ``nu`` is ``N pi/4`` to round-off; ``"continuous"``: the literal
        ``1/(pi w^2)`` (see :mod:`shearband.coarse.kernel` for the size of the difference).
    n_threads : int, optional
        Private accumulation grids / threads (default: numba's thread count).
    contact : ContactLaw, optional
        The contact law of the frame; required for the stress fields (contacts and their
        forces are found from the positions and velocities).
    kinetic_reference : {"streaming", "local"}
        Reference velocity of the kinetic stress (:mod:`shearband.coarse.stress`):
        the linear streaming profile (default; the grid integral of the stress then equals
        the DEM's ``pressure_tensor`` times ``L^2``) or Goldhirsch's local coarse-grained
        velocity.

    Raises
    ------
    ValueError
        For invalid particles, kernel or grid, and for a grid over
        :data:`GRID_MEMORY_BUDGET` (refused before anything is allocated).

    Returns
    -------
    pde.FieldCollection
        ScalarFields labelled as requested: ``nu`` (area fraction), ``u``, ``w``
        (velocity components in ``U/2``), ``theta`` (Eq. (cgtm), ``<|V|^2>/2`` in
        ``U^2/4``; half the hydrodynamic temperature); optionally ``theta_bias``, the
        expected ratio of ``theta`` to the true thermal temperature (module docstring), and
        the stress components ``sigma_*``.
    """
    import pde  # deferred: py-pde is heavy, loaded on first use

    positions, velocities, box_length, offset = _frame_or_arrays(
        positions, velocities, box_length, offset
    )
    g, data = coarse_grain_arrays(
        positions,
        velocities,
        box_length=box_length,
        offset=offset,
        fields=fields,
        grid=grid,
        width=width,
        cutoff=cutoff,
        normalisation=normalisation,
        n_threads=n_threads,
        contact=contact,
        kinetic_reference=kinetic_reference,
    )
    return pde.FieldCollection(
        [pde.ScalarField(g, arr, label=name) for name, arr in data.items()], copy_fields=False
    )
