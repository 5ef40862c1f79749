r"""The near list: the listed pairs that can touch before its next refresh.

The Verlet list (:mod:`.neighbours`) holds every pair closer than :math:`r_c = 1 + s` at its
build and stays valid for tens of steps; each step the pair pass tests every listed pair, of
which a few in a hundred touch.  The near list is the subsequence of listed pairs closer
than :math:`r_n` (:func:`near_radius`) at its refresh, a
filtering pass over the Verlet list (:func:`filter_contacts`, which finds the contacts of
that step too); the steps until the next refresh test only the near pairs
(:func:`near_contacts`).  The contacts found, and their order (the list order), are those of
a pass over the whole list, so the forces keep their bits (:mod:`.forces`).

Refresh rule (proof that no contact is missed)
----------------------------------------------
With the notation of :mod:`.neighbours` (non-affine displacements :math:`A_i` since the
Verlet build at :math:`t_b`, their bound :math:`B(t)`, growing by :math:`dt\, V_{cap}` a step,
strain :math:`\gamma = \epsilon (t - t_b)`, :math:`M(\gamma) = [[1, \gamma], [0, 1]]`), a
pair's separation in a fixed image is :math:`r(t) = M(\gamma) r(t_b) + \Delta A(t)`,
:math:`\Delta A = A_i - A_j`.  Writing the same at the refresh :math:`t_n` and eliminating
:math:`r(t_b)` (:math:`M(a) M(-b) = M(a - b)`):

.. math::

    r(t) = M(\gamma') r(t_n) + [\Delta A(t) - \Delta A(t_n)] - \gamma' \Delta A_y(t_n)\,
    \hat x, \qquad \gamma' = \epsilon (t - t_n),

and :math:`\lvert \Delta A(t) - \Delta A(t_n)\rvert \le 2 (B(t) - B(t_n))` (each disk's
:math:`A` moves by at most :math:`dt\, V_{cap}` a step), :math:`\lvert \Delta A_y(t_n)\rvert
\le 2 B(t_n)`.  A listed pair left out of the near list has :math:`\lvert r(t_n)\rvert \ge
r_n` in every image (the minimum image is the only one within :math:`L/2`), so with
:math:`\lvert M(\gamma') v\rvert \ge \sigma(\gamma') \lvert v\rvert`
(:func:`.neighbours.list_still_valid`) it is not in contact while

.. math::

    2 \left[ B(t) - B(t_n) + \gamma' B(t_n) \right] < \sigma(\gamma')\, r_n - 1

(:func:`near_list_valid`); a pair not in the Verlet list is not in contact by the Verlet
rule.  The near list is refreshed whenever the rule would fail at the step's contact test,
after every Verlet build (a new :math:`t_b`, :math:`B` and :math:`V_{cap}`), and at the
first step of every kernel call (it is not kept between calls: a pure speed-up, with no
state of its own in checkpoints).

Cost
----
A step tests the near pairs, a refresh every listed pair.  The near radius is set at each
refresh so that the list lasts about :data:`NEAR_STEPS` steps (:func:`near_radius`): the near
pairs are then a few in a hundred listed pairs beyond the contacts, and a refresh every ten
steps costs a tenth of a pass over the list a step; ``shearband bench dem --profile`` times
the step.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .geometry import _min_image

#: Steps :math:`K` a near list is meant to last: its radius (:func:`near_radius`) is what
#: the cap speed and the shear use up in :math:`K` steps (module docstring: cost; the
#: contacts, hence the bits, do not depend on it).
NEAR_STEPS: int = 10


@njit(cache=True)
def near_radius(rc: float, dt: float, vcap: float, eps: float) -> float:
    r"""Near radius :math:`r_n = 1 + \min(s, K\, dt\, (2 V_{cap} + \epsilon))`.

    :math:`K` = :data:`NEAR_STEPS`: two disks at the cap speed close :math:`2 K dt V_{cap}`
    in :math:`K` steps and the shear uses about :math:`K dt \epsilon r_n / 2` of the margin,
    so a list with this radius lasts about :math:`K` steps; never beyond the list skin
    :math:`s = r_c - 1`.

    Parameters
    ----------
    rc : float
        List cutoff :math:`r_c = 1 + s` (``d``).
    dt : float
        Time step (``2d/U``).
    vcap : float
        The speed cap :math:`V_{cap}` of the Verlet list (``U/2``, :mod:`.neighbours`).
    eps : float
        Shear rate :math:`\epsilon = U/L` (``U/(2d)``).

    Returns
    -------
    float
        :math:`r_n` (``d``).
    """
    return 1.0 + min(rc - 1.0, NEAR_STEPS * dt * (2.0 * vcap + eps))


@njit(cache=True)
def near_list_valid(bound: float, near_bound: float, gamma: float, rn: float) -> bool:
    r"""The refresh rule :math:`2 [B - B_n + \gamma' B_n] < \sigma(\gamma')\, r_n - 1`.

    Parameters
    ----------
    bound : float
        The displacement bound :math:`B` now (``d``, :mod:`.neighbours`).
    near_bound : float
        The bound :math:`B_n` at the near list's refresh (``d``).
    gamma : float
        Strain since the refresh, :math:`\gamma' = \epsilon (t - t_n)`.
    rn : float
        Near radius :math:`r_n` (``d``).

    Returns
    -------
    bool
        True while the near list holds every contact (module docstring).
    """
    sigma = math.sqrt(1.0 + 0.25 * gamma * gamma) - 0.5 * gamma
    return 2.0 * ((bound - near_bound) + gamma * near_bound) < sigma * rn - 1.0


@njit(cache=True, inline="always")
def _near_refresh(near, stale, bound, step, dt, eps, rc, vcap):
    """Whether the pair pass at ``step`` refreshes the near list, and the list's new state.

    ``near = (step, bound, rn)`` at the last refresh, ``stale`` true after a Verlet build (or
    before the first refresh); ``bound`` the displacement bound now, ``vcap`` the Verlet
    list's speed cap.  Returns ``(refresh, (step, bound, rn))``.
    """
    n_step, n_bound, rn = near
    if stale or not near_list_valid(bound, n_bound, eps * ((step - n_step) * dt), rn):
        return True, (step, bound, near_radius(rc, dt, vcap, eps))
    return False, near


@njit(cache=True, nogil=True)
def filter_contacts(x, y, pair_i, pair_j, p0, p1, L, s, cp, nq, near, rn2):
    """Refresh: the pairs ``p0 .. p1-1`` within ``sqrt(rn2)`` into ``near``, contacts into ``cp``.

    ``near`` receives the indices of the near pairs from entry ``p0`` on (ascending; it has
    room, as at most ``p1 - p0`` are written); the contacts (``r < 1``) are appended to ``cp``
    from entry ``nq`` on, as :func:`.forces.find_contacts` does.

    Parameters
    ----------
    x, y : ndarray
        Positions in ``[0, L)`` (``d``).
    pair_i, pair_j : ndarray of int32
        The Verlet list.
    p0, p1 : int
        The pairs filtered (one class of :mod:`.forces`).
    L, s : float
        Box side and Lees-Edwards offset (``d``).
    cp : ndarray of int64
        Output: the contacting pairs' indices (room for ``nq + p1 - p0`` entries: the
        appends are branch-free).
    nq : int
        Entries of ``cp`` already in use.
    near : ndarray of int32
        Output: the near pairs' indices, from entry ``p0`` on.
    rn2 : float
        Squared near radius :math:`r_n^2` (``d^2``).

    Returns
    -------
    nq : int
        Entries of ``cp`` in use.
    nn : int
        End of the near pairs in ``near`` (they are ``near[p0:nn]``).
    """
    half = 0.5 * L
    pis = pair_i[p0:p1]
    pjs = pair_j[p0:p1]
    out = near[p0:p1]
    m = 0
    for k in range(p1 - p0):
        i = np.uint64(pis[k])
        j = np.uint64(pjs[k])
        dx, dy, _ = _min_image(x[i] - x[j], y[i] - y[j], 0.0, L, half, s, 0.0)
        r2 = dx * dx + dy * dy
        out[np.uint64(m)] = p0 + k
        m += r2 < rn2  # branch-free appends (contacts are few, their branch mispredicts)
        cp[np.uint64(nq)] = p0 + k
        nq += r2 < 1.0
    return nq, p0 + m


@njit(cache=True, nogil=True)
def near_contacts(x, y, pair_i, pair_j, near, n0, n1, L, s, cp, nq):
    """Append the near pairs ``near[n0:n1]`` in contact (``r < 1``) to ``cp`` from entry ``nq`` on.

    The step's contact search between refreshes (:func:`.forces.find_contacts` over the near
    pairs only; the same minimum image).

    Parameters
    ----------
    x, y : ndarray
        Positions in ``[0, L)`` (``d``).
    pair_i, pair_j : ndarray of int32
        The Verlet list.
    near : ndarray of int32
        Indices into it of the near pairs (ascending).
    n0, n1 : int
        The near entries searched.
    L, s : float
        Box side and Lees-Edwards offset (``d``).
    cp : ndarray of int64
        Output: the contacting pairs' indices, ascending (room for ``nq + n1 - n0`` entries:
        the appends are branch-free).
    nq : int
        Entries of ``cp`` already in use.

    Returns
    -------
    int
        Entries of ``cp`` in use.
    """
    half = 0.5 * L
    ps = near[n0:n1]
    for k in range(n1 - n0):
        p = np.uint64(ps[k])
        i = np.uint64(pair_i[p])
        j = np.uint64(pair_j[p])
        dx, dy, _ = _min_image(x[i] - x[j], y[i] - y[j], 0.0, L, half, s, 0.0)
        cp[np.uint64(nq)] = p
        nq += dx * dx + dy * dy < 1.0  # branch-free append
    return nq
