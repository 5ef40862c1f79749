"""The one frame type of the package: the particles of one instant, in the paper's units.

Every trajectory reader returns :class:`Frame` objects and the H5MD writer stores them; the
DEM hands its state out as one (:meth:`shearband.dem.Simulation.frame`) and the coarse
graining takes one (:func:`shearband.coarse.coarse_grain`), so the Lees-Edwards offset of a
frame always travels with its positions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..docstrings import fill_in_docstring

__all__ = ["Frame"]


@dataclass(frozen=True)
@fill_in_docstring
class Frame:
    r"""One frame of particle data (paper units), rows in a fixed particle order.

    Parameters
    ----------
    positions : ndarray, shape (N, 2)
        Disk centres ``(x, y)`` in ``[0, L)`` (units ``d``).
    velocities : ndarray, shape (N, 2) or None
        Lab-frame velocities (units :math:`U/2`, streaming profile included); ``None`` if not
        read.
    box_length : float
        {ARG_BOX_LENGTH}
    offset : float
        Lees-Edwards offset ``s`` in ``[0, L)``: the x-shift of the upper image (units ``d``).
    tau : float
        Slow time :math:`\tau = \epsilon^2 t` (NaN if unknown).
    time : float
        Time ``t`` in :math:`2d/U` (NaN if unknown).
    step : int
        Integration step (-1 if unknown).
    sample_group : int
        Index of the requested snapshot time the frame belongs to (-1 if none).
    ids : ndarray of int64, shape (N,), optional
        Particle ids of the rows (``None``: the rows are ids :math:`0 \ldots N-1`).

    Raises
    ------
    ValueError
        If ``positions`` is not ``(N, 2)``, ``velocities`` has another shape or ``ids``
        another length.

    Examples
    --------
    >>> import numpy as np
    >>> from shearband.io import Frame
    >>> f = Frame(np.zeros((3, 2)), None, box_length=10.0, offset=2.5)
    >>> f.n, f.offset
    (3, 2.5)
    """

    positions: np.ndarray
    velocities: np.ndarray | None
    box_length: float
    offset: float = 0.0
    tau: float = math.nan
    time: float = math.nan
    step: int = -1
    sample_group: int = -1
    ids: np.ndarray | None = None

    def __post_init__(self) -> None:
        pos = np.asarray(self.positions)
        if pos.ndim != 2 or pos.shape[1] != 2:
            raise ValueError(f"positions must have shape (N, 2), got {pos.shape}")
        if self.velocities is not None and np.shape(self.velocities) != pos.shape:
            raise ValueError(
                f"velocities must have shape {pos.shape} like positions, "
                f"got {np.shape(self.velocities)}"
            )
        if self.ids is not None and np.shape(self.ids) != (pos.shape[0],):
            raise ValueError(f"ids must have shape ({pos.shape[0]},), got {np.shape(self.ids)}")

    @property
    def n(self) -> int:
        """Number of particles."""
        return int(np.shape(self.positions)[0])

    @property
    def id(self) -> np.ndarray:
        r"""Particle ids of the rows (:math:`0 \ldots N-1` if the frame stores none)."""
        if self.ids is None:
            return np.arange(self.n, dtype=np.int64)
        return self.ids
