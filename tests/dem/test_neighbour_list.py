"""The Verlet pair list with its rebuild rule misses no contact (also across the boundary)."""

import math

import numpy as np
import pytest
from numba import njit

from shearband import ShearBox
from shearband.dem import Simulation
from shearband.dem.kernels import lees_edwards_offset
from shearband.dem.reference import brute_force_forces


@njit(cache=True)
def _brute_force_run(x, y, vx, vy, fx, fy, nsteps, step0, dt, L, U, k, eta, m, corrector):
    """All-pairs reference integrator with the engine's exact arithmetic (velocity Verlet,
    predicted dashpot velocity and, with ``corrector``, the second dashpot pass; Lees-Edwards
    crossing); returns cross-boundary contact count."""
    n = x.size
    hdt = 0.5 * dt
    inv_L = 1.0 / L
    y_top = np.nextafter(L, 0.0)
    wx = np.empty(n)
    wy = np.empty(n)
    cross_contacts = 0
    for it in range(nsteps):
        step = step0 + it
        s_new = lees_edwards_offset(step + 1, dt, U, L)
        for i in range(n):
            axi = fx[i] * (1.0 / m)
            ayi = fy[i] * (1.0 / m)
            vxh = (vx[i] + hdt * axi) + hdt * axi
            vyh = (vy[i] + hdt * ayi) + hdt * ayi
            xi = x[i] + dt * vxh
            yi = y[i] + dt * vyh
            cross = np.floor(yi * inv_L)
            yi -= cross * L
            xi -= cross * s_new
            vxh -= cross * U
            yi = min(max(yi, 0.0), y_top)
            xi -= L * np.floor(xi * inv_L)
            xi = min(max(xi, 0.0), y_top)
            x[i] = xi
            y[i] = yi
            vx[i] = vxh
            vy[i] = vyh
            wx[i] = vxh + hdt * axi
            wy[i] = vyh + hdt * ayi
        fnx, fny = brute_force_forces(x, y, wx, wy, L, s_new, U, k, eta)
        if corrector:  # the dashpot again with w from the predicted forces
            for i in range(n):
                wx[i] = vx[i] + hdt * (fnx[i] * (1.0 / m))
                wy[i] = vy[i] + hdt * (fny[i] * (1.0 / m))
            fnx, fny = brute_force_forces(x, y, wx, wy, L, s_new, U, k, eta)
        for i in range(n):
            fx[i] = fnx[i]
            fy[i] = fny[i]
            for j in range(i + 1, n):
                dy = y[i] - y[j]
                if abs(dy) > 0.5 * L:
                    dx = x[i] - x[j] - math.copysign(s_new, dy)
                    dx -= L * np.round(dx / L)
                    dyy = abs(dy) - L
                    if dx * dx + dyy * dyy < 1.0:
                        cross_contacts += 1
    return cross_contacts


def _dense_sheared(reorder_every=0, skin=0.2, corrector=True):
    return Simulation(
        ShearBox(512, area_fraction=0.45),
        seed=11,
        threads=1,
        noise=0.3,
        reorder_every=reorder_every,
        skin=skin,
        corrector=corrector,
    )


@pytest.mark.parametrize("corrector", [True, False])
def test_pair_list_trajectory_equals_all_pairs_reference_over_1000_sheared_steps(corrector):
    sim = _dense_sheared(corrector=corrector)
    ref = [a.copy() for a in (sim.x, sim.y, sim.vx, sim.vy, sim.fx, sim.fy)]
    c = sim.contact
    crossings = _brute_force_run(
        *ref, 1000, 0, sim.dt, sim.box.box_length, 2.0, c.k_n, c.eta_n, c.mass, corrector
    )
    sim.advance(1000)
    assert crossings > 0  # contacts across the sheared boundary were exercised
    assert sim.diagnostics()["n_list_builds"] > 3  # the list was rebuilt on the way
    for a, b in zip((sim.x, sim.y, sim.vx, sim.vy), ref[:4], strict=True):
        assert np.max(np.abs(a - b)) <= 1e-12


def test_small_and_large_skin_give_bit_identical_trajectories():
    # the force sum is canonical, so any list that holds every contact gives the same bits
    a = _dense_sheared(reorder_every=500, skin=0.02)
    b = _dense_sheared(reorder_every=500, skin=0.6)
    a.advance(2000)
    b.advance(2000)
    assert a.diagnostics()["n_list_builds"] > 5 * b.diagnostics()["n_list_builds"]
    sa, sb = a.frame(), b.frame()
    assert np.array_equal(sa.positions, sb.positions)
    assert np.array_equal(sa.velocities, sb.velocities)


def test_reordering_changes_memory_order_but_not_the_physics():
    a = _dense_sheared(reorder_every=100)
    b = _dense_sheared(reorder_every=0)
    a.advance(300)
    b.advance(300)
    assert not np.array_equal(a.ids, b.ids)
    # summation order differs after a reorder, so agreement is to round-off, not bitwise
    assert np.max(np.abs(a.frame().positions - b.frame().positions)) < 1e-9


def test_disk_faster_than_the_skin_per_step_still_collides():
    # relative speed 10 U/2: one step moves 0.025 d, more than the skin 0.01
    sim = Simulation(
        ShearBox(2, box_length=10.0),
        threads=1,
        noise=0.0,
        shear_velocity=0.0,
        skin=0.01,
        reorder_every=0,
    )
    sim.x[:] = [2.0, 5.0]
    sim.y[:] = [5.0, 5.0]
    sim.vx[:] = [10.0, 0.0]
    sim.vy[:] = 0.0
    sim.fx[:] = 0.0
    sim.fy[:] = 0.0
    sim.state_changed()
    sim.advance(200)  # 5 d of travel: without the collision disk 0 would pass through
    vx, _ = sim.velocities_now()
    e = sim.contact.restitution
    assert vx[1] == pytest.approx(10.0 * (1 + e) / 2, rel=0.02)
    assert vx[0] == pytest.approx(10.0 * (1 - e) / 2, rel=0.1)


def test_a_velocity_changed_by_hand_beyond_the_speed_cap_has_the_list_rebuilt():
    """The rule trusts only the kernels' kicks: a velocity written between calls is checked."""
    sim = Simulation(ShearBox(300, area_fraction=0.2), seed=2, threads=1)
    sim.advance(50)
    builds = sim.diagnostics()["n_list_builds"]
    sim.vx[3] += 5.0  # far beyond the cap of the list in use
    sim.advance(1)
    assert sim.diagnostics()["n_list_builds"] == builds + 1


def test_the_row_order_after_a_reordering_does_not_depend_on_the_skin():
    """The summation order on a disk with three contacts follows the rows: skin-free too."""
    a = _dense_sheared(reorder_every=100, skin=0.02)
    b = _dense_sheared(reorder_every=100, skin=0.6)
    a.advance(250)
    b.advance(250)
    assert not np.array_equal(a.ids, np.arange(a.n))  # reordered
    assert np.array_equal(a.ids, b.ids)
