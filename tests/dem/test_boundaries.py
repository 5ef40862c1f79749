"""Lees-Edwards boundary: crossing map and collisions across the sheared boundary."""

import numpy as np
import pytest

from shearband import ShearBox
from shearband.dem import Simulation
from shearband.dem.kernels import lees_edwards_offset


def _two_disks(L=20.0, dt=None):
    sim = Simulation(ShearBox(2, box_length=L), dt=dt, threads=1, noise=0.0, reorder_every=0)
    sim.fx[:] = 0.0
    sim.fy[:] = 0.0
    return sim


@pytest.mark.parametrize("direction", [+1, -1])
def test_disk_crossing_boundary_gets_offset_shift_and_velocity_jump(direction):
    sim = _two_disks()
    L = sim.box.box_length
    # disk 0 close to the top (bottom) moving out; disk 1 far away
    y0 = L - 0.01 if direction > 0 else 0.01
    sim.x[:] = [3.0, 13.0]
    sim.y[:] = [y0, L / 2]
    vx0, vy0 = 0.3, 0.5 * direction
    sim.vx[:] = [vx0, 0.0]
    sim.vy[:] = [vy0, 0.0]
    sim.state_changed()
    n = 40  # 40 * dt * 0.5 > 0.01: the disk crosses
    sim.advance(n)
    t = n * sim.dt
    s = lees_edwards_offset(n, sim.dt, 2.0, L)
    y_expected = y0 + vy0 * t - direction * L
    x_expected = (3.0 + vx0 * t - direction * s) % L
    assert sim.y[0] == pytest.approx(y_expected, abs=1e-12)
    assert sim.x[0] == pytest.approx(x_expected, abs=1e-12)
    vx, vy = sim.velocities_now()
    assert vx[0] == pytest.approx(vx0 - 2.0 * direction, abs=1e-14)
    assert vy[0] == pytest.approx(vy0, abs=1e-14)
    assert 0 <= sim.x[0] < L
    assert 0 <= sim.y[0] < L


def test_collision_across_sheared_boundary_conserves_momentum_and_restitution():
    from shearband import ContactLaw

    c = ContactLaw()
    sim = _two_disks(L=20.0, dt=c.contact_time / 100)
    L = sim.box.box_length
    # A just below the top, B just above the bottom; B's upper image sits at (x_B + s, y_B + L)
    s0 = lees_edwards_offset(0, sim.dt, 2.0, L)
    xa, ya = 5.0, L - 0.05
    yb = 0.05
    xb = (xa + 1.1 - s0) % L
    # streaming velocities +-1 plus an approach of 1 in the unfolded picture
    sim.x[:] = [xa, xb]
    sim.y[:] = [ya, yb]
    sim.vx[:] = [1.0 + 0.5, -1.0 - 0.5]
    sim.vy[:] = [0.0, 0.0]
    sim.state_changed()

    def unfolded_normal_velocity():
        vx, vy = sim.velocities_now()
        s = sim.offset
        dx = (sim.x[1] + s) - sim.x[0]
        dx -= L * np.round(dx / L)
        dy = (sim.y[1] + L) - sim.y[0]
        r = np.hypot(dx, dy)
        return ((vx[1] + 2.0 - vx[0]) * dx + (vy[1] - vy[0]) * dy) / r, r

    vn0, r0 = unfolded_normal_velocity()
    assert r0 > 1.0
    assert vn0 < 0
    p0 = np.array(sim.velocities_now()).sum(axis=1)
    touched = False
    for _ in range(400):
        sim.advance(1)
        touched |= sim.diagnostics()["n_contacts"] > 0
    assert touched
    vn1, r1 = unfolded_normal_velocity()
    assert r1 > 1.0  # separated again, no disk crossed the boundary
    assert sim.y[0] > L / 2
    assert sim.y[1] < L / 2
    p1 = np.array(sim.velocities_now()).sum(axis=1)
    # pair momentum in the streaming frame: V = v - u(y); without crossings the sum of the
    # lab velocities differs from it by the constant image shift, so it must be conserved
    assert np.allclose(p1, p0, rtol=0, atol=1e-12)
    assert -vn1 / vn0 == pytest.approx(c.restitution, rel=5e-3)
