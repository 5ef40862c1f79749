"""The Lees-Edwards geometry of the box (shared convention of the package).

The box is ``[0, L) x [0, L)``, periodic in ``x``, Lees-Edwards in ``y``: the image above the
box is shifted by the offset ``s(t) = (U_le t) mod L`` and moves at ``+U_le`` (``U_le = 2``, the
shear velocity ``U`` in units of ``U/2``, :data:`shearband.units.SHEAR_VELOCITY`).  A disk
leaving through the top gets ``y -= L, x -= s, vx -= U_le``; through the bottom
``y += L, x += s, vx += U_le``.  The minimum-image separation of a pair uses the same rule
(:func:`_min_image`).
"""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True)
def lees_edwards_offset(step: int, dt: float, shear_velocity: float, box_length: float) -> float:
    r"""Offset :math:`s = (U\, n\, dt) \bmod L` of the upper image at step :math:`n` (``d``).

    Parameters
    ----------
    step : int
        The step :math:`n`.
    dt : float
        Time step (``2d/U``).
    shear_velocity : float
        Velocity :math:`U` of the upper image (``U/2``).
    box_length : float
        ``L`` (``d``).

    Returns
    -------
    float
    """
    v = shear_velocity * (step * dt)
    r = v - box_length * math.floor(v / box_length)
    if r >= box_length:
        r -= box_length
    elif r < 0.0:
        r += box_length
    return r


@njit(cache=True, inline="always")
def _min_image(dx, dy, dvx, L, half, s, U):
    """Lees-Edwards minimum image of a separation ``(dx, dy)`` and x-velocity difference.

    Sign-symmetric: the result for ``(-dx, -dy, -dvx)`` is exactly the negated result, so the
    two sides of a pair see exactly opposite forces.
    """
    if dy > half:
        dy -= L
        dx -= s
        dvx -= U
    elif dy < -half:
        dy += L
        dx += s
        dvx += U
    if dx > half:
        dx -= L
        if dx > half:
            dx -= L
    elif dx < -half:
        dx += L
        if dx < -half:
            dx += L
    return dx, dy, dvx


@njit(cache=True)
def cell_grid_size(box_length: float, cutoff: float) -> int:
    r"""Number of cells per side with cell side :math:`\ge` ``cutoff``.

    Parameters
    ----------
    box_length, cutoff : float
        Box side ``L`` and list cutoff (``d``).

    Returns
    -------
    int
    """
    return int(math.floor(box_length / cutoff))
