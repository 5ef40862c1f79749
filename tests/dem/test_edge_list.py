"""The edge list holds every disk that can leave the box while its refresh rule holds.

The physical fact: in a free flight at a speed within the cap ``V_cap`` relative to the
streaming velocity at its height, plus the streaming speed of at most ``U/2 + eps B``, a disk
farther than ``w`` from every edge does not reach one before ``D(t) = B(t) - B(t_e) + (U/2 +
eps B) (t - t_e)`` reaches ``w`` (``shearband.dem.kernels.edges``); and the fastest such disk
does reach it soon after.
"""

import numpy as np

from shearband import ShearBox
from shearband.dem import Simulation
from shearband.dem.kernels.edges import edge_disks, edge_list_valid

L = 20.0
U = 2.0  # the shear velocity in units of U/2
EPS = U / L


def test_edge_disks_are_exactly_those_within_the_band():
    rng = np.random.default_rng(3)
    x = rng.uniform(0, L, 4000)
    y = rng.uniform(0, L, 4000)
    band = 0.3
    edge = np.empty(x.size, dtype=np.int32)
    for lo, hi in ((0, 4000), (1000, 2500)):
        end = edge_disks(x, y, lo, hi, L, band, edge)
        i = np.arange(lo, hi)
        near = (x[i] < band) | (x[i] >= L - band) | (y[i] < band) | (y[i] >= L - band)
        assert list(edge[lo:end]) == list(i[near])
        assert 0 < end - lo < hi - lo


def test_no_disk_outside_the_band_reaches_an_edge_while_the_rule_holds():
    rng = np.random.default_rng(4)
    n, vcap, band, dt = 20000, 0.4, 0.3, 0.002
    x = rng.uniform(band, L - band, n)
    y = rng.uniform(band, L - band, n)
    ang = rng.uniform(0, 2 * np.pi, n)
    w = vcap * rng.uniform(0.9, 1.0, n)
    vx = w * np.cos(ang) + EPS * (y - L / 2)  # the streaming velocity at the start height
    vy = w * np.sin(ang)
    steps_valid = 0
    while edge_list_valid(
        vcap * dt * (steps_valid + 1), 0.0, dt * (steps_valid + 1),
        U / 2 + EPS * vcap * dt * (steps_valid + 1), band,
    ):  # fmt: skip
        steps_valid += 1
    assert steps_valid > 10
    t = steps_valid * dt
    xe, ye = x + vx * t, y + vy * t
    assert np.all((xe >= 0) & (xe < L) & (ye >= 0) & (ye < L))
    # the bound is nearly tight: twice as long, disks at the band's edge moving out leave
    x0 = np.array([band, L - band])
    v0 = np.array([-(vcap + U / 2), vcap + U / 2])
    assert np.all((x0 + v0 * 2 * t < 0) | (x0 + v0 * 2 * t >= L))


def test_a_sheared_run_with_boundary_crossings_keeps_every_disk_in_the_box():
    """Many exits through all four sides over short calls (each call refreshes the list)."""
    sim = Simulation(ShearBox(120, box_length=L), seed=7, threads=1)
    exits = 0
    for _ in range(200):
        ids, x0 = sim.ids.copy(), sim.x.copy()
        sim.advance(37)
        assert np.all((sim.x >= 0) & (sim.x < L) & (sim.y >= 0) & (sim.y < L))
        jump = sim.x[np.argsort(sim.ids)] - x0[np.argsort(ids)]
        exits += int(np.sum(np.abs(jump) > L / 2))  # through a side (37 steps move < 1 d)
    assert exits > 20
