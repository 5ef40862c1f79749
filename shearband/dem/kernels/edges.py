r"""The edge list: the disks that can leave the box before its next refresh.

A drift moves every disk; only a disk that leaves :math:`[0, L)^2` needs a boundary map
(:func:`.steps._fold`).  Testing every disk costs the dense drift loop half its work, so
the kernels test only the disks that were within a band :math:`w` of the box's edges at the
edge list's refresh (:func:`edge_disks`; :data:`EDGE_BAND_SKINS` :math:`\times` the skin),
and drift the others without a test (:func:`.steps._advect_range`).  The boundary maps
applied are the same, disk by disk, so the bits are the same.

Refresh rule (proof that no exit is missed)
-------------------------------------------
With the notation of :mod:`.neighbours` (build at :math:`t_b`, bound :math:`B(t)` of the
non-affine displacements, growing by :math:`dt\, V_{cap}` a step), a disk's velocity in a
drift is :math:`v_i = W_i + (\epsilon (y^{b}_i - L/2), 0)` with :math:`\lvert W_i\rvert \le
V_{cap}` and :math:`y^{b}_i` its height at the build in the image it is in now, within
:math:`B` of :math:`[0, L)`, so the streaming part is at most :math:`U/2 + \epsilon B` (with
:math:`U = \epsilon L`).  From the refresh at :math:`t_e` to :math:`t` a disk therefore moves
less than

.. math::

    D(t) = B(t) - B(t_e) + (U/2 + \epsilon B(t))\, (t - t_e),

and a disk farther than :math:`w` from every edge at :math:`t_e` stays inside while
:math:`D(t) < w` (:func:`edge_list_valid`).  A disk of the edge list that crosses is mapped
and stays in the list.  The bound needs every drifted speed within the cap: a step whose
kick broke the speed cap (the Verlet list is rebuilt after it) tests every disk instead and
refreshes the list; so does every Verlet build (new :math:`t_b`, :math:`B`, :math:`V_{cap}`)
and the first step of every kernel call (the list is not kept between calls).
"""

from __future__ import annotations

from numba import njit

#: Width of the edge band :math:`w` in list skins (module docstring): the band is crossed in
#: about as many steps as the Verlet list lasts in the default boxes, and holds a few
#: percent of the disks or less.
EDGE_BAND_SKINS: float = 3.0


@njit(cache=True)
def edge_list_valid(
    bound: float, edge_bound: float, elapsed: float, stream: float, band: float
) -> bool:
    r"""The refresh rule :math:`D(t) < w` (module docstring).

    Parameters
    ----------
    bound : float
        The displacement bound :math:`B(t)` at the end of the coming drift (``d``).
    edge_bound : float
        The bound :math:`B(t_e)` at the refresh (``d``).
    elapsed : float
        :math:`t - t_e` (``2d/U``).
    stream : float
        The largest streaming speed :math:`U/2 + \epsilon B(t)` (``U/2``).
    band : float
        The band :math:`w` (``d``).

    Returns
    -------
    bool
        True while no disk outside the edge list can leave the box.
    """
    return (bound - edge_bound) + stream * elapsed < band


@njit(cache=True, nogil=True)
def edge_disks(x, y, lo, hi, L, band, edge):
    """The disks ``lo <= i < hi`` within ``band`` of an edge of the box, into ``edge[lo:]``.

    Parameters
    ----------
    x, y : ndarray
        Positions in ``[0, L)`` (``d``).
    lo, hi : int
        The disks examined.
    L, band : float
        Box side and band width :math:`w` (``d``).
    edge : ndarray of int32
        Output: the edge disks' indices (ascending) from entry ``lo`` on.

    Returns
    -------
    int
        End of the edge disks in ``edge`` (they are ``edge[lo:end]``).
    """
    xs = x[lo:hi]
    ys = y[lo:hi]
    out = edge[lo:hi]
    far = L - band
    m = 0
    for k in range(hi - lo):
        xi = xs[k]
        yi = ys[k]
        out[m] = lo + k
        m += not (xi >= band and xi < far and yi >= band and yi < far)  # branch-free append
    return lo + m
