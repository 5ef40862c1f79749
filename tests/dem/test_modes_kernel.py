"""The compiled mode sums: exact sums, Lees-Edwards invariance, Kelvin labels, cost."""

import math
import time

import numpy as np
import pytest

from shearband import ShearBox
from shearband.dem import Simulation
from shearband.dem.kernels.modes import (
    kelvin_mode_sums,
    layering_mode_sums,
    layering_mode_sums_of_state,
)


def _state(n=500, L=30.0, seed=0):
    rng = np.random.default_rng(seed)
    return rng.random((n, 2)) * L, rng.normal(size=(n, 2)), L


def _reference(pos, vel, L, kx, ky, U=2.0):
    """Direct numpy sums at wavevectors (kx, ky) with the box-centre phase origin."""
    V = vel.copy()
    V[:, 0] -= U / L * (pos[:, 1] - L / 2)
    ph = np.exp(-1j * (np.outer(pos[:, 0] - L / 2, kx) + np.outer(pos[:, 1] - L / 2, ky)))
    f = np.stack([np.ones(len(pos)), V[:, 0], V[:, 1], 0.5 * (V**2).sum(1)], axis=1)
    return (ph[:, :, None] * f[:, None, :]).mean(0)


def test_layering_sums_equal_direct_fourier_sums():
    pos, vel, L = _state()
    n = np.arange(1, 9)
    got = layering_mode_sums(pos, vel, L, 8)
    ref = _reference(pos, vel, L, 0 * n, 2 * math.pi * n / L)
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-13)


def test_kelvin_labels_with_m_zero_are_the_layering_sums():
    pos, vel, L = _state()
    lab = np.stack([np.zeros(6, int), np.arange(1, 7)], axis=1)
    np.testing.assert_allclose(
        kelvin_mode_sums(pos, vel, L, lab, strain=3.7),
        layering_mode_sums(pos, vel, L, 6),
        atol=1e-14,
    )


def test_kelvin_sums_equal_direct_sums_at_the_sheared_wavevector():
    pos, vel, L = _state()
    lab = np.array([[1, 0], [1, 2], [-2, 1], [3, -1]])
    gamma = 2.35
    kx = 2 * math.pi * lab[:, 0] / L
    ky = 2 * math.pi * lab[:, 1] / L - kx * gamma
    np.testing.assert_allclose(
        kelvin_mode_sums(pos, vel, L, lab, gamma), _reference(pos, vel, L, kx, ky), atol=1e-13
    )


@pytest.mark.parametrize("gamma", [0.0, 0.3, 1.75, 12.6])
def test_kelvin_sums_do_not_depend_on_which_lees_edwards_image_holds_a_disk(gamma):
    """Moving disks to their images (x + s, y + L) with v + U e_x changes no sum."""
    pos, vel, L = _state(seed=1)
    U = 2.0
    s = (gamma * L) % L  # the Lees-Edwards offset of the frame
    lab = np.array([[0, 1], [1, 0], [1, 3], [2, -1], [-1, 2]])
    ref = kelvin_mode_sums(pos, vel, L, lab, gamma, U)
    moved_p, moved_v = pos.copy(), vel.copy()
    up, down, side = slice(0, 100), slice(100, 200), slice(200, 300)
    moved_p[up] += [s, L]
    moved_v[up, 0] += U
    moved_p[down] -= [s, L]
    moved_v[down, 0] -= U
    moved_p[side, 0] += L
    np.testing.assert_allclose(
        kelvin_mode_sums(moved_p, moved_v, L, lab, gamma, U), ref, atol=1e-12
    )


def test_kelvin_labels_must_be_integer_pairs():
    pos, vel, L = _state(n=10)
    with pytest.raises(ValueError, match="labels"):
        kelvin_mode_sums(pos, vel, L, np.array([[0.5, 1.0]]), 0.0)


def test_momentum_sums_vanish_for_the_pure_shear_profile():
    pos, _, L = _state()
    vel = np.zeros_like(pos)
    vel[:, 0] = 2.0 / L * (pos[:, 1] - L / 2)
    a = layering_mode_sums(pos, vel, L, 4)
    assert np.abs(a[:, 1:]).max() < 1e-14


def test_state_sums_use_the_full_step_velocities(small_sim):
    small_sim.advance(300)
    f = small_sim.frame()
    p, m = small_sim.particle_arrays(), small_sim.contact.mass
    got = layering_mode_sums_of_state(
        p.x, p.y, p.vx, p.vy, p.fx, p.fy, 0.5 * small_sim.dt, 1 / m, m, f.box_length, 2.0, 5
    )
    ref = layering_mode_sums(f.positions, f.velocities, f.box_length, 5)
    np.testing.assert_allclose(got, ref, atol=1e-13)


def test_density_mode_of_a_seeded_layer_is_half_its_amplitude():
    sim = Simulation(
        ShearBox(4000, area_fraction=0.2), seed=3, initial="seeded", seed_amplitude=0.4
    )
    a = layering_mode_sums(sim.frame().positions, sim.frame().velocities, sim.box.box_length, 3)
    assert a[0, 0].real == pytest.approx(0.2, abs=0.01)  # c_1 = a / 2 (stratified insertion)
    assert abs(a[1, 0]) < 0.02
    assert abs(a[0, 0].imag) < 0.02


def test_mode_sums_cost_below_one_millisecond_at_8192_disks():
    rng = np.random.default_rng(0)
    n, L = 8192, 189.0
    x, y = rng.random((2, n)) * L
    vx, vy = rng.normal(size=(2, n))
    fz = np.zeros(n)
    layering_mode_sums_of_state(x, y, vx, vy, fz, fz, 0.001, 1.0, 1.0, L, 2.0, 16)
    best = math.inf
    for _ in range(30):
        t0 = time.perf_counter()
        layering_mode_sums_of_state(x, y, vx, vy, fz, fz, 0.001, 1.0, 1.0, L, 2.0, 16)
        best = min(best, time.perf_counter() - t0)
    assert best < 1e-3
