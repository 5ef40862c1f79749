"""The melted-lattice start of dense boxes (shearband.dem.dense_start)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial import cKDTree

from shearband.dem.dense_start import (
    MAX_DENSE_FRACTION,
    _reciprocal,
    dense_state,
    hexatic_order,
    lattice_bragg_peak,
    melt_lattice,
    triangular_lattice,
)

#: Bounds on the order a melted start may keep (N ~ 1000: a fluid gives |psi_6| ~ 0.01-0.07
#: and S(G)/N ~ 1e-3; the lattice gives ~1 for both).
PSI6_BOUND = 0.15
BRAGG_BOUND = 0.02


def _box(n: int, nu: float) -> float:
    return math.sqrt(n * math.pi / 4.0 / nu)


def _min_distance(pos: np.ndarray, L: float) -> float:
    d, _ = cKDTree(np.mod(pos, L), boxsize=L).query(np.mod(pos, L), k=2)
    return float(d[:, 1].min())


@pytest.mark.parametrize("nu", [0.55, 0.60])
def test_lattice_is_ordered_and_fits_the_periodic_box(nu: float) -> None:
    n = 1000
    L = _box(n, nu)
    sites, shape = triangular_lattice(n, L)
    assert len(sites) == shape[0] * shape[1] >= n
    assert shape[1] % 2 == 0
    assert _min_distance(sites, L) >= 1.0
    assert hexatic_order(sites, L) > 0.9
    assert lattice_bragg_peak(sites, _reciprocal(L, shape)) == pytest.approx(1.0, abs=1e-9)


@pytest.mark.parametrize(("nu", "n", "seed"), [(0.60, 1000, 0), (0.60, 1000, 1), (0.65, 1500, 2)])
def test_melted_start_keeps_no_crystalline_order(nu: float, n: int, seed: int) -> None:
    L = _box(n, nu)
    start = melt_lattice(n, L, seed)
    assert hexatic_order(start.positions, L) < PSI6_BOUND
    assert lattice_bragg_peak(start.positions, start.reciprocal) < BRAGG_BOUND


def test_melted_start_has_no_overlap_and_the_exact_area_fraction() -> None:
    n, nu = 1200, 0.60
    L = _box(n, nu)
    pos, vel = dense_state(n, L, 5)
    assert pos.shape == vel.shape == (n, 2)
    assert _min_distance(pos, L) >= 1.0  # hard disks: no overlap at all
    assert pos.min() >= 0.0
    assert pos.max() < L
    assert n * math.pi / 4.0 / L**2 == pytest.approx(nu, rel=1e-15)
    # the random start's velocities: zero peculiar momentum, the shear profile
    assert abs((vel[:, 0] - 2.0 / L * (pos[:, 1] - L / 2)).mean()) < 1e-12
    assert abs(vel[:, 1].mean()) < 1e-12


def test_melted_start_is_reproducible_per_seed() -> None:
    L = _box(600, 0.58)
    a = melt_lattice(600, L, 3, sweeps=200).positions
    b = melt_lattice(600, L, 3, sweeps=200).positions
    c = melt_lattice(600, L, 4, sweeps=200).positions
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)


def test_dem_accepts_the_dense_start_and_stays_fluid() -> None:
    from shearband.dem import Simulation
    from shearband.params import ContactLaw, ShearBox

    n, nu = 800, 0.60
    L = _box(n, nu)
    pos, vel = dense_state(n, L, 9)
    sim = Simulation.from_state(ShearBox(n, box_length=L), pos, vel, ContactLaw(), threads=1)
    sim.advance(4000)
    diag = sim.diagnostics()
    assert diag["max_overlap"] < 0.06  # the contact law's head-on overlap at 2U
    assert hexatic_order(sim.frame().positions, L) < PSI6_BOUND


def test_dense_start_refuses_bad_input() -> None:
    with pytest.raises(ValueError, match="area_fraction"):
        melt_lattice(1000, _box(1000, MAX_DENSE_FRACTION + 0.01), 0)
    with pytest.raises(ValueError, match="sweeps"):
        melt_lattice(100, 20.0, 0, sweeps=5)
    with pytest.raises(ValueError, match="seed"):
        melt_lattice(100, 20.0, -1)
    with pytest.raises(ValueError, match="box_length"):
        melt_lattice(10, 2.0, 0)
