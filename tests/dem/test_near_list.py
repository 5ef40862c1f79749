"""The near list (a filtered Verlet list) holds every contact while its refresh rule holds.

The physical fact: a pair farther apart than ``r_n`` at the refresh cannot touch while each
disk has moved less than ``B'`` with ``2 B' < r_n - 1`` (the rule of
``shearband.dem.kernels.near`` without shear); disks displaced by up to ``B'`` in random and
in head-on directions, across the Lees-Edwards boundary, keep their contacts in the near
list, and the same construction just beyond the rule loses one.
"""

import numpy as np
import pytest

from shearband.dem.kernels import build_pair_list, cell_grid_size
from shearband.dem.kernels.forces import find_contacts
from shearband.dem.kernels.near import filter_contacts, near_contacts, near_list_valid

L = 16.0
RC = 1.1
RN = 1.03


def _fold(x, y, s):
    """Lees-Edwards boundary map of positions (the kernels' convention)."""
    cross = np.floor(y / L)
    y = y - cross * L
    x = x - cross * s
    return x - L * np.floor(x / L), y


def _gas(rng, n):
    """``n`` disks at random positions without overlaps closer than 0.95 d."""
    x, y = [], []
    while len(x) < n:
        a, b = rng.uniform(0, L, 2)
        dx = np.abs(np.array(x) - a)
        dy = np.abs(np.array(y) - b)
        dx = np.minimum(dx, L - dx)
        dy = np.minimum(dy, L - dy)
        if len(x) == 0 or np.min(dx * dx + dy * dy) > 0.95**2:
            x.append(a)
            y.append(b)
    return np.array(x), np.array(y)


def _lists(x, y, s):
    n = x.size
    pi = np.empty(8 * n, dtype=np.int32)
    pj = np.empty(8 * n, dtype=np.int32)
    nc = cell_grid_size(L, RC)
    cc = np.empty(nc * nc + 1, dtype=np.int32)
    cm = np.empty(n, dtype=np.int32)
    status, total = build_pair_list(x, y, L, s, RC, pi, pj, cc, cm)
    assert status == 0
    return pi, pj, total


def _contacts_full(x, y, pi, pj, total, s):
    cp = np.empty(max(total, 1), dtype=np.int64)
    nq = find_contacts(x, y, pi, pj, 0, total, L, s, cp, 0)
    return cp[:nq].copy()


def _contacts_near(x, y, pi, pj, near, nn, s):
    cp = np.empty(max(nn, 1), dtype=np.int64)
    nq = near_contacts(x, y, pi, pj, near, 0, nn, L, s, cp, 0)
    return cp[:nq].copy()


def test_filter_keeps_exactly_the_pairs_within_the_near_radius_and_finds_the_contacts():
    rng = np.random.default_rng(1)
    s = 5.3
    x, y = _gas(rng, 150)
    pi, pj, total = _lists(x, y, s)
    near = np.empty(total, dtype=np.int32)
    cp = np.empty(total, dtype=np.int64)
    nq, nn = filter_contacts(x, y, pi, pj, 0, total, L, s, cp, 0, near, RN * RN)
    dx = x[pi[:total]] - x[pj[:total]]
    dy = y[pi[:total]] - y[pj[:total]]
    up = dy > L / 2
    down = dy < -L / 2
    dx = np.where(up, dx - s, np.where(down, dx + s, dx))
    dy = np.where(up, dy - L, np.where(down, dy + L, dy))
    dx -= L * np.round(dx / L)
    r = np.hypot(dx, dy)
    assert list(near[:nn]) == list(np.flatnonzero(r < RN))
    assert list(cp[:nq]) == list(np.flatnonzero(r < 1.0))
    assert nq > 0  # the test sees contacts
    assert nn > nq  # and near pairs that are not contacts


@pytest.mark.parametrize("seed", range(4))
def test_displacements_within_the_rule_lose_no_contact_across_the_boundary(seed):
    rng = np.random.default_rng(seed)
    s = rng.uniform(0, L)
    x, y = _gas(rng, 150)
    pi, pj, total = _lists(x, y, s)
    near = np.empty(total, dtype=np.int32)
    cp = np.empty(total, dtype=np.int64)
    _, nn = filter_contacts(x, y, pi, pj, 0, total, L, s, cp, 0, near, RN * RN)
    b = 0.999 * (RN - 1.0) / 2
    assert near_list_valid(b, 0.0, 0.0, RN)
    for trial in range(30):
        if trial % 2 == 0:  # random directions, random lengths up to the bound
            ang = rng.uniform(0, 2 * np.pi, x.size)
            ln = b * rng.uniform(0, 1, x.size) ** 0.5
            ux, uy = ln * np.cos(ang), ln * np.sin(ang)
        else:  # every listed pair's partners pushed head-on toward each other
            ux = np.zeros(x.size)
            uy = np.zeros(x.size)
            for p in rng.permutation(total):
                i, j = pi[p], pj[p]
                dx = (x[i] - x[j] + L / 2) % L - L / 2
                dy = (y[i] - y[j] + L / 2) % L - L / 2
                r = np.hypot(dx, dy)
                ux[i], uy[i] = -b * dx / r, -b * dy / r
                ux[j], uy[j] = b * dx / r, b * dy / r
        x2, y2 = _fold(x + ux, y + uy, s)
        full = _contacts_full(x2, y2, pi, pj, total, s)
        assert list(_contacts_near(x2, y2, pi, pj, near, nn, s)) == list(full)


def test_a_head_on_pair_beyond_the_rule_is_missed():
    """The construction the rule guards against: just outside r_n, both moving in by B'."""
    gap = RN + 1e-3  # centre distance at the refresh, just outside the near radius
    x = np.array([3.0, 3.0 + gap, 9.0])
    y = np.array([8.0, 8.0, 2.0])
    pi, pj, total = _lists(x, y, 0.0)
    near = np.empty(total, dtype=np.int32)
    cp = np.empty(total, dtype=np.int64)
    _, nn = filter_contacts(x, y, pi, pj, 0, total, L, 0.0, cp, 0, near, RN * RN)
    assert total == 1
    assert nn == 0
    b_ok = 0.999 * (RN - 1.0) / 2
    b_bad = (gap - 0.999) / 2  # 2 B' > r_n - 1: the rule fails
    assert near_list_valid(b_ok, 0.0, 0.0, RN)
    assert not near_list_valid(b_bad, 0.0, 0.0, RN)
    for b, missed in ((b_ok, False), (b_bad, True)):
        x2 = x + np.array([b, -b, 0.0])
        full = _contacts_full(x2, y, pi, pj, total, 0.0)
        assert len(full) == (1 if missed else 0)
        assert len(_contacts_near(x2, y, pi, pj, near, nn, 0.0)) == 0


def test_the_rule_charges_the_shear_of_the_displacements_before_the_refresh():
    """``gamma' B_n`` enters: the same new displacement fails with a larger old bound."""
    gamma = 0.01  # sigma(gamma) r_n - 1 = 0.0249
    moved = 0.011  # B - B_n
    assert near_list_valid(0.1 + moved, 0.1, gamma, RN)  # 2 (0.011 + 0.001) = 0.024
    assert not near_list_valid(0.2 + moved, 0.2, gamma, RN)  # 2 (0.011 + 0.002) = 0.026
    assert near_list_valid(0.2 + moved, 0.2, 0.0, RN)  # no strain: B_n does not count
    assert not near_list_valid(0.2 + moved, 0.2, 0.02, RN)  # sigma alone: 0.0197 < 0.022
