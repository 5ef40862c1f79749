"""Initial states: non-overlapping, reproducible, linear profile, seeded density profile."""

import math

import numpy as np
import pytest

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
    assert _min_distance(a.x, a.y, a.box.box_length) >= 1.0
    assert np.array_equal(a.frame().positions, b.frame().positions)
    assert np.array_equal(a.frame().velocities, b.frame().velocities)
    assert not np.array_equal(a.frame().positions, c.frame().positions)


def test_initial_velocities_are_linear_profile_plus_mean_free_noise():
    sim = Simulation(ShearBox(2000, area_fraction=0.2), seed=1, threads=1, noise=0.05)
    st = sim.frame()
    y = st.positions[:, 1]
    L = sim.box.box_length
    V = st.velocities[:, 0] - 2.0 / L * (y - L / 2)
    assert abs(V.mean()) < 1e-14
    assert abs(st.velocities[:, 1].mean()) < 1e-14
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
    L = sim.box.box_length
    assert _min_distance(sim.x, sim.y, L) >= 1.0
    k = 2 * math.pi * m / L
    # Fourier amplitude of the density: <cos(k (y - L/2))> = a / 2
    c = np.cos(k * (sim.y - L / 2)).mean()
    s = np.sin(k * (sim.y - L / 2)).mean()
    assert abs(c - a / 2) < 0.02
    assert abs(s) < 0.02


def test_from_state_starts_a_given_state_like_the_constructor():
    """A state handed to ``from_state`` evolves exactly as the same state built by the
    constructor (same forces at t = 0, same half-step convention), and survives a
    checkpoint round trip with ``initial = 'given'``."""
    box = ShearBox(64, area_fraction=0.2)
    ref = Simulation(box, seed=3)
    st = ref.frame()
    sim = Simulation.from_state(box, st.positions, st.velocities)
    assert sim.initial == "given"
    ref.advance(500)
    sim.advance(500)
    a, b = ref.frame(), sim.frame()
    np.testing.assert_array_equal(a.positions, b.positions)
    np.testing.assert_array_equal(a.velocities, b.velocities)


def test_from_state_checkpoint_round_trip(tmp_path):
    box = ShearBox(64, area_fraction=0.2)
    st = Simulation(box, seed=5).frame()
    sim = Simulation.from_state(box, st.positions, st.velocities)
    sim.advance(10)
    back = Simulation.load_checkpoint(sim.save_checkpoint(tmp_path / "ck.npz"))
    assert back.initial == "given"
    sim.advance(100)
    back.advance(100)
    np.testing.assert_array_equal(sim.frame().velocities, back.frame().velocities)


@pytest.mark.parametrize(
    ("pos_shape", "bad", "match"),
    [
        ((63, 2), None, "shape"),
        ((64, 2), "nan", "finite"),
        ((64, 2), "outside", r"\[0, L\)"),
    ],
)
def test_from_state_refuses_bad_states(pos_shape, bad, match):
    box = ShearBox(64, area_fraction=0.2)
    st = Simulation(box, seed=3).frame()
    pos = st.positions[: pos_shape[0]].copy()
    vel = st.velocities.copy()
    if bad == "nan":
        vel[0, 0] = np.nan
    elif bad == "outside":
        pos[0, 1] = box.box_length
    with pytest.raises(ValueError, match=match):
        Simulation.from_state(box, pos, vel)


def test_given_initial_is_not_a_constructor_option():
    with pytest.raises(ValueError, match="initial"):
        Simulation(ShearBox(64, area_fraction=0.2), initial="given")


def test_a_dense_layer_whose_strip_quotas_jam_is_still_inserted_without_overlap():
    """nu_0 = 0.50, a = 0.03 at L = 60 (peak 0.515 < 0.52): stratified quotas jam for seed 0.

    The insertion falls back to the unstratified draw of the same profile; the result is a
    valid packing of all disks (no pair closer than one diameter).
    """
    from scipy.spatial import cKDTree

    from shearband.dem.initial import insert_positions

    L, a = 60.0, 0.03
    n = int(round(0.5 * L * L * 4 / np.pi))
    x, y = insert_positions(n, L, 0, amplitude=a, mode=1, stratified=True)
    assert x.size == n
    pts = np.column_stack([x, y])
    tree = cKDTree(pts, boxsize=L)
    assert not tree.query_pairs(1.0 - 1e-9)
