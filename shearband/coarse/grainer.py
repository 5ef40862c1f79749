"""The coarse graining as a compute object: :class:`CoarseGrainer` (freud's pattern).

Configured once with its kernel, grid and fields, ``CoarseGrainer(kernel, grid,
fields).compute(frame)`` fills it, and the results are read as properties (``.fields``, a
py-pde ``FieldCollection``; ``.arrays``; ``.grid``)::

    grainer = CoarseGrainer(GaussianKernel(width=1.0), grid=64, fields="nu,u")
    for frame in trajectory:
        nu = grainer.compute(frame).fields["nu"]

The estimators are those of :mod:`shearband.coarse.fields` (Eqs. (cgdn), (cgvv), (cgtm),
and the pressure tensor of :mod:`shearband.coarse.stress`).  :func:`coarse_grain` and
:func:`coarse_grain_arrays` are the one-call forms with the configuration as keywords.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from ..io import Frame
from ..params import ContactLaw, check_range, check_real
from .fields import (
    FIELD_NAMES,
    IMAGE_VELOCITY,
    STRESS_FIELDS,
    _check_grid,
    _check_particles,
    _frame_or_arrays,
    check_grid_budget,
    parse_fields,
)
from .kernel import NORMALISATIONS, GaussianKernel

if TYPE_CHECKING:
    import pde

logger = logging.getLogger(__name__)

__all__ = ["CoarseGrainer", "coarse_grain", "coarse_grain_arrays"]


class CoarseGrainer:
    r"""Gaussian coarse graining of particle frames onto a periodic py-pde grid.

    Parameters
    ----------
    kernel : GaussianKernel, optional
        The kernel ``psi_w`` (default ``GaussianKernel()``: width :math:`1 d`, cutoff 4).
    grid : int, (int, int) or pde.CartesianGrid
        Cells per axis (the grid ``[[0, L], [0, L]]`` is made for each frame's box), or a
        periodic grid ``[[0, L], [0, L]]``; the spacing must be at most half the truncation
        radius.
    fields : str or iterable of str
        Any of ``"nu", "u", "w", "theta"``, the diagnostic ``"theta_bias"`` and the
        pressure-tensor components ``"sigma_xx", "sigma_xy", "sigma_yy"``
        (:func:`coarse_grain` describes them); a comma-separated string is allowed.
    normalisation : {"grid", "continuous"}
        ``"grid"``: every particle's sampled kernel sums to 1 on the grid;
        ``"continuous"``: the literal :math:`1/(\pi w^2)` (:mod:`shearband.coarse.kernel`).
    n_threads : int, optional
        Private accumulation grids / threads (default: numba's thread count).
    contact : ContactLaw, optional
        The contact law of the frames; required for the stress fields.
    kinetic_reference : {"streaming", "local"}
        Reference velocity of the kinetic stress (:mod:`shearband.coarse.stress`).

    Raises
    ------
    ValueError
        For unknown fields, kernels or normalisations (at construction) and for invalid
        particles or grids (in :meth:`compute`).

    Examples
    --------
    The density and velocity fields of a DEM frame on a :math:`16 \times 16` grid; with the
    default ``"grid"`` normalisation every disk deposits exactly its area :math:`\pi/4`, so the
    grid mean of ``nu`` is the area fraction:

    >>> from shearband import ShearBox
    >>> from shearband.coarse import CoarseGrainer
    >>> from shearband.dem import Simulation
    >>> frame = Simulation(ShearBox(64, area_fraction=0.30), seed=1).frame()
    >>> grainer = CoarseGrainer(grid=16, fields="nu,u")
    >>> nu = grainer.compute(frame).arrays["nu"]
    >>> nu.shape
    (16, 16)
    >>> round(float(nu.mean()), 6)
    0.3
    >>> grainer.fields.labels
    ['nu', 'u']
    """

    def __init__(
        self,
        kernel: GaussianKernel | None = None,
        grid: int | Sequence[int] | pde.CartesianGrid = 128,
        fields: str | Iterable[str] = FIELD_NAMES,
        *,
        normalisation: str = "grid",
        n_threads: int | None = None,
        contact: ContactLaw | None = None,
        kinetic_reference: str = "streaming",
    ) -> None:
        if kernel is None:
            kernel = GaussianKernel()
        if not isinstance(kernel, GaussianKernel):
            raise TypeError(f"kernel must be a GaussianKernel, got {kernel!r}")
        self._names = parse_fields(fields)
        if normalisation not in NORMALISATIONS:
            raise ValueError(
                f"normalisation = {normalisation!r} is not one of {', '.join(NORMALISATIONS)}"
            )
        self._kernel = kernel
        self._grid_spec = grid
        self._normalisation = normalisation
        self._n_threads = n_threads
        self._contact = contact
        self._kinetic_reference = kinetic_reference
        self._grid: pde.CartesianGrid | None = None
        self._arrays: dict[str, np.ndarray] | None = None

    # ---- configuration ---------------------------------------------------------------
    @property
    def kernel(self) -> GaussianKernel:
        """The kernel."""
        return self._kernel

    @property
    def names(self) -> tuple[str, ...]:
        """The fields computed, in order."""
        return self._names

    @property
    def grid_spec(self) -> int | Sequence[int] | pde.CartesianGrid:
        """The grid as configured (cells per axis, or the grid itself)."""
        return self._grid_spec

    @property
    def normalisation(self) -> str:
        """``"grid"`` or ``"continuous"``."""
        return self._normalisation

    @property
    def contact(self) -> ContactLaw | None:
        """The contact law of the stress fields (None if not given)."""
        return self._contact

    def replace(self, **changes: Any) -> CoarseGrainer:
        """A grainer with some constructor arguments changed (validated again; no results).

        Parameters
        ----------
        **changes
            Any of ``kernel``, ``grid``, ``fields``, ``normalisation``, ``n_threads``,
            ``contact``, ``kinetic_reference``.
        """
        config: dict[str, Any] = {
            "kernel": self._kernel,
            "grid": self._grid_spec,
            "fields": self._names,
            "normalisation": self._normalisation,
            "n_threads": self._n_threads,
            "contact": self._contact,
            "kinetic_reference": self._kinetic_reference,
        }
        unknown = sorted(set(changes) - set(config))
        if unknown:
            raise TypeError(f"replace() got unknown arguments {unknown}")
        config.update(changes)
        return CoarseGrainer(**config)

    # ---- compute -----------------------------------------------------------------------
    def compute(
        self,
        positions: np.ndarray | Frame,
        velocities: np.ndarray | None = None,
        *,
        box_length: float | None = None,
        offset: float | None = None,
    ) -> CoarseGrainer:
        """Coarse-grain one frame; the results replace those of the previous call.

        Parameters
        ----------
        positions : array (N, 2) or Frame
            Disk centres ``(x, y)`` in ``[0, L)`` (units ``d``), or a
            :class:`shearband.io.Frame`, whose velocities, box length and Lees-Edwards
            offset are then used (and must not be given again).
        velocities : array (N, 2), optional
            Lab-frame velocities in :math:`U/2`; required unless the fields are ``nu`` alone.
        box_length : float
            Box side ``L`` in ``d`` (required with arrays).
        offset : float
            Lees-Edwards offset ``s`` of the frame (``d``); taken mod ``L``.  Required with
            arrays.

        Returns
        -------
        CoarseGrainer
            ``self``, for ``grainer.compute(frame).fields``.
        """
        positions, velocities, box_length, offset = _frame_or_arrays(
            positions, velocities, box_length, offset
        )
        self._grid, self._arrays = self._compute(positions, velocities, box_length, offset)
        return self

    def _results(self) -> tuple[pde.CartesianGrid, dict[str, np.ndarray]]:
        if self._grid is None or self._arrays is None:
            raise ValueError("no results yet: call compute(frame) first")
        return self._grid, self._arrays

    @property
    def grid(self) -> pde.CartesianGrid:
        """The grid of the last :meth:`compute`."""
        return self._results()[0]

    @property
    def arrays(self) -> dict[str, np.ndarray]:
        """One array (nx, ny) per field, from the last :meth:`compute`."""
        return self._results()[1]

    @property
    def fields(self) -> pde.FieldCollection:
        """The last :meth:`compute`'s fields: ``ScalarField`` s labelled by name."""
        import pde  # deferred: py-pde is heavy, loaded on first use

        g, data = self._results()
        return pde.FieldCollection(
            [pde.ScalarField(g, arr, label=name) for name, arr in data.items()],
            copy_fields=False,
        )

    def _compute(
        self, positions: Any, velocities: Any, box_length: Any, offset: Any
    ) -> tuple[pde.CartesianGrid, dict[str, np.ndarray]]:
        import numba  # deferred: numba is heavy, loaded on first use

        from . import scatter  # deferred: compiled kernels (numba)

        kernel, names, normalisation = self._kernel, self._names, self._normalisation
        n_threads, contact = self._n_threads, self._contact
        kinetic_reference = self._kinetic_reference
        L = check_range("box_length", box_length, 0.0, None, low_open=True)
        s = check_real("offset", offset) % L
        if 2.0 * kernel.radius >= L:
            raise ValueError(
                f"width = {kernel.width} gives a truncation radius {kernel.radius} (cutoff "
                f"{kernel.cutoff} w) >= box_length / 2 = {L / 2}; valid range: "
                f"width < {L / (2 * kernel.cutoff):.6g}"
            )
        g = _check_grid(self._grid_spec, L)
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
                "grid spacing %.3g d under-resolves the kernel (width %.3g d): sampled weights "
                "vary by up to %.2g relative (%s normalisation)",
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
    """Coarse-grained fields as plain arrays (Eqs. cgdn, cgvv, cgtm).

    Parameters
    ----------
    positions, velocities, box_length, offset
        As for :func:`coarse_grain` (lengths in ``d``, velocities in :math:`U/2`).
    fields, grid, width, cutoff, normalisation
        As for :func:`coarse_grain`.
    n_threads, contact, kinetic_reference
        As for :func:`coarse_grain`.

    Returns
    -------
    grid : pde.CartesianGrid
        The grid the arrays live on.
    data : dict of str to ndarray (nx, ny)
        One array per requested field.
    """
    grainer = CoarseGrainer(
        GaussianKernel(width, cutoff), grid, fields, normalisation=normalisation,
        n_threads=n_threads, contact=contact, kinetic_reference=kinetic_reference,
    ).compute(positions, velocities, box_length=box_length, offset=offset)  # fmt: skip
    return grainer.grid, grainer.arrays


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
    r"""Coarse-grain one snapshot onto a periodic py-pde grid (Eqs. cgdn, cgvv, cgtm).

    Parameters
    ----------
    positions : array (N, 2) or Frame
        Disk centres ``(x, y)`` in ``[0, L)`` (units ``d``), or a
        :class:`shearband.io.Frame`, whose velocities, box length and Lees-Edwards offset are
        then used (and must not be given again).
    velocities : array (N, 2), optional
        Lab-frame velocities in :math:`U/2`; required unless ``fields == "nu"``.
    box_length : float
        Box side ``L`` in ``d`` (required with arrays).
    offset : float
        Lees-Edwards offset ``s`` of the frame (x-shift of the upper image, ``d``); taken mod
        ``L``.  Required with arrays (a ``TypeError`` without it: 0 would be right only for a
        frame at ``t = 0``).
    fields : str or iterable of str
        Any of ``"nu", "u", "w", "theta"``, the diagnostic ``"theta_bias"`` and the
        pressure-tensor components ``"sigma_xx", "sigma_xy", "sigma_yy"`` (kinetic + contact,
        compressive positive, :math:`m (U/2)^2/d^2`; :mod:`shearband.coarse.stress`)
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
        :math:`1 - \operatorname{erf}(\text{cutoff})^2` (``3.1e-8`` at the default 4).
    normalisation : {"grid", "continuous"}
        ``"grid"``: every particle's sampled kernel sums to 1 on the grid, so the grid
        integral of ``nu`` is :math:`N \pi/4` to round-off; ``"continuous"``: the literal
        :math:`1/(\pi w^2)` (see :mod:`shearband.coarse.kernel` for the size of the difference).
    n_threads : int, optional
        Private accumulation grids / threads (default: numba's thread count).
    contact : ContactLaw, optional
        The contact law of the frame; required for the stress fields (contacts and their
        forces are found from the positions and velocities).
    kinetic_reference : {"streaming", "local"}
        Reference velocity of the kinetic stress (:mod:`shearband.coarse.stress`):
        the linear streaming profile (default; the grid integral of the stress then equals
        the DEM's ``pressure_tensor`` times :math:`L^2`) or Goldhirsch's local coarse-grained
        velocity.

    Raises
    ------
    ValueError
        For invalid particles, kernel or grid, and for a grid over
        :data:`GRID_MEMORY_BUDGET` (refused before anything is allocated).

    Returns
    -------
    pde.FieldCollection
        ScalarFields labelled as requested: ``nu`` (area fraction), ``u``, ``w`` (velocity
        components in :math:`U/2`), ``theta`` (Eq. (cgtm), :math:`\langle \lvert V\rvert ^2 \rangle
        /2` in
        :math:`U^2/4`; half the hydrodynamic temperature); optionally ``theta_bias``, the
        expected ratio of ``theta`` to the true thermal temperature (module docstring), and
        the stress components ``sigma_*``.
    """
    return CoarseGrainer(
        GaussianKernel(width, cutoff), grid, fields, normalisation=normalisation,
        n_threads=n_threads, contact=contact, kinetic_reference=kinetic_reference,
    ).compute(positions, velocities, box_length=box_length, offset=offset).fields  # fmt: skip
