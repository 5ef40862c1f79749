"""Initial states: non-overlapping, reproducible, linear profile, seeded density profile."""

import math

import numpy as np

from shearband import ShearBox
from shearband.dem import Simulation


def _min_distance(x, y, L):
    dx = np.abs(x[:, None] - x[None])
    dx = np.minimum(dx, L - dx)
    dy = np.abs(y[:, None] - y[None])
    dy = np.minimum(dy, L - dy)
    d2 = dx**2 + dy**2
    np.fill_diagonal(d2, np.inf)
    return math.sqrt(d2.min())


def test_random_initial_state_is_non_overlapping_and_reproducible():
    a = Simulation(ShearBox(400, area_fraction=0.4), seed=9, threads=1)
    b = Simulation(ShearBox(400, area_fraction=0.4), seed=9, threads=1)
    c = Simulation(ShearBox(400, area_fraction=0.4), seed=10, threads=1)
    assert _min_distance(a.x, a.y, a.box.L) >= 1.0
    assert np.array_equal(a.state()["position"], b.state()["position"])
    assert np.array_equal(a.state()["velocity"], b.state()["velocity"])
    assert not np.array_equal(a.state()["position"], c.state()["position"])


def test_initial_velocities_are_linear_profile_plus_mean_free_noise():
    sim = Simulation(ShearBox(2000, area_fraction=0.2), seed=1, threads=1, noise=0.05)
    st = sim.state()
    y = st["position"][:, 1]
    L = sim.box.L
    V = st["velocity"][:, 0] - 2.0 / L * (y - L / 2)
    assert abs(V.mean()) < 1e-14 and abs(st["velocity"][:, 1].mean()) < 1e-14
    assert abs(V.std() / 0.05 - 1) < 0.05
    assert abs(sim.diagnostics()["temperature"] / 0.05**2 - 1) < 0.06


def test_seeded_state_follows_the_cosine_density_profile():
    a, m = 0.4, 2
    sim = Simulation(
        ShearBox(4000, area_fraction=0.25),
        seed=3,
        threads=1,
        initial="seeded",
        seed_amplitude=a,
        seed_mode=m,
    )
    L = sim.box.L
    assert _min_distance(sim.x, sim.y, L) >= 1.0
    k = 2 * math.pi * m / L
    # Fourier amplitude of the density: <cos(k (y - L/2))> = a / 2
    c = np.cos(k * (sim.y - L / 2)).mean()
    s = np.sin(k * (sim.y - L / 2)).mean()
    assert abs(c - a / 2) < 0.02
    assert abs(s) < 0.02
