r"""How the two-thread kernel splits its disks between its threads: a split that follows them.

The two threads of :mod:`.team` own the disks below and above a split index ``S``.  On a
machine whose two cores run at the same speed ``S = N/2`` balances their work, but a shared
host may run one vCPU slower than the other for minutes (by up to a half per disk on the
machine this package was developed on), and a static split then runs at the slower
thread's pace.  Every
:data:`BALANCE_EVERY` steps each thread measures the cycles of its own work (its drift and
its pair passes, without the waits at the barriers; :func:`.sync.cycle_count`); at each list
build the two sums set the next split (:func:`balanced_split`), which the build then uses.
The split decides only which thread does which disk's work: every disk's force is the same
sum in the same order wherever the split lies (:mod:`.forces`), so the results stay the
serial kernel's, bit for bit, while the split follows the machine.
"""

from __future__ import annotations

from numba import njit

#: Steps between two measured steps of the balancing (a power of two).
BALANCE_EVERY: int = 16
#: The split stays within these fractions of N (a thread never gets less than 30 %).
SPLIT_RANGE: tuple[float, float] = (0.3, 0.7)
#: Splits are multiples of this many disks (one 64-byte line of float64 entries).
SPLIT_GRAIN: int = 8
#: The split moves only when the balanced one lies further than this fraction of N away
#: (a measured imbalance of about 10 % at N/2): the noise of the measurement moves nothing.
SPLIT_DEAD_BAND: float = 0.025


@njit(cache=True, inline="always")
def balanced_split(split, n, busy0, busy1):
    r"""The next split from the threads' measured work cycles ``busy0, busy1`` on the current one.

    With per-disk costs :math:`c_0 = b_0 / S` and :math:`c_1 = b_1 / (N - S)` the balanced
    split is :math:`S^* = N c_1 / (c_0 + c_1)`; the split moves half-way there (damped),
    within :data:`SPLIT_RANGE`, by multiples of :data:`SPLIT_GRAIN`, and stays where it is
    when :math:`S^*` lies within :data:`SPLIT_DEAD_BAND` of it or without a measurement
    (``busy <= 0``: no sample, or no cycle counter).  It decides only
    who does which work, never a result (:mod:`.forces`).

    Parameters
    ----------
    split : int
        The current split (thread 0 owns the disks below it).
    n : int
        Number of disks.
    busy0, busy1 : int
        Each thread's measured work cycles since the last balancing.

    Returns
    -------
    int
        The next split.
    """
    if busy0 <= 0 or busy1 <= 0 or split <= 0 or split >= n:
        return split
    c0 = busy0 / split
    c1 = busy1 / (n - split)
    target = n * c1 / (c0 + c1)
    if abs(target - split) < SPLIT_DEAD_BAND * n:
        return split
    lo = SPLIT_RANGE[0] * n
    hi = SPLIT_RANGE[1] * n
    new = min(max(0.5 * (split + target), lo), hi)
    s = int(new) // SPLIT_GRAIN * SPLIT_GRAIN
    if s <= 0 or s >= n or abs(s - split) < SPLIT_GRAIN:
        return split
    return s
