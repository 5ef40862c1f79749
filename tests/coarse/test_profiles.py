"""x-average, sample average and (anti)symmetrisation, Eqs. (barnu)-(baruy)."""

from __future__ import annotations

import math

import numpy as np
import pde
import pytest

from shearband.coarse import (
    PARITY,
    coarse_grain,
    paper_profiles,
    sample_average,
    symmetrise,
    x_average,
    zeta_grid,
)


def _synthetic(L, nx, ny, f):
    """FieldCollection with nu, u, w, theta = f(label, x, zeta) on the box grid."""
    grid = pde.CartesianGrid([[0, L], [0, L]], [nx, ny], periodic=True)
    x, y = grid.cell_coords[..., 0], grid.cell_coords[..., 1]
    zeta = (2.0 / L) * (y - L / 2)
    return pde.FieldCollection(
        [pde.ScalarField(grid, f(k, x, zeta), label=k) for k in ("nu", "u", "w", "theta")]
    )


def test_zeta_of_cell_centres_is_symmetric_about_box_centre():
    g = zeta_grid(16)
    z = g.axes_coords[0]
    np.testing.assert_allclose(z, -z[::-1], atol=1e-15)
    assert z[0] == pytest.approx(-1 + 1 / 16)
    half = zeta_grid(16, half=True)
    np.testing.assert_allclose(half.axes_coords[0], z[8:], atol=1e-15)
    with pytest.raises(ValueError, match="even"):
        zeta_grid(15, half=True)


def test_x_average_of_x_dependent_field():
    L = 10.0
    fc = _synthetic(L, 20, 8, lambda k, x, z: np.cos(2 * np.pi * x / L) + z**2)
    prof = x_average(fc)
    np.testing.assert_allclose(prof["nu"].data, prof["nu"].grid.axes_coords[0] ** 2, atol=1e-14)
    assert prof["nu"].grid.dim == 1


def test_symmetrisation_is_exact_on_synthetic_input():
    L = 10.0
    even = lambda z: 0.2 + 0.05 * np.cos(np.pi * z)  # noqa: E731
    odd = lambda z: z + 0.1 * np.sin(2 * np.pi * z)  # noqa: E731
    fc = _synthetic(
        L, 6, 32, lambda k, x, z: (even(z) + 0.3 * odd(z)) if PARITY[k] == 1 else (odd(z) + even(z))
    )
    prof = x_average(fc)
    zh = zeta_grid(32, half=True).axes_coords[0]
    for f in prof:
        out = symmetrise(f, PARITY[f.label])
        want = even(zh) if PARITY[f.label] == 1 else odd(zh)
        np.testing.assert_allclose(out.data, want, rtol=0, atol=1e-15)
        assert np.all(out.grid.axes_coords[0] > 0)
        assert np.all(out.grid.axes_coords[0] < 1)


def test_streaming_profile_survives_antisymmetrisation():
    L = 12.0
    fc = _synthetic(L, 4, 24, lambda k, x, z: z)
    out = symmetrise(x_average(fc)["u"], -1)
    np.testing.assert_allclose(out.data, out.grid.axes_coords[0], atol=1e-15)


def test_sample_average_mean_and_standard_error():
    L = 8.0
    rng = np.random.default_rng(3)
    noise = rng.normal(size=(5, 4, 4, 8))
    fcs = [
        _synthetic(L, 4, 8, lambda k, x, z, i=i: noise[i, ["nu", "u", "w", "theta"].index(k)])
        for i in range(5)
    ]
    stats = sample_average(fcs)
    assert stats.n_samples == 5
    np.testing.assert_allclose(stats.mean["u"].data, noise[:, 1].mean(0), atol=1e-15)
    np.testing.assert_allclose(
        stats.stderr["theta"].data, noise[:, 3].std(0, ddof=1) / math.sqrt(5), atol=1e-15
    )


def test_paper_profiles_of_sheared_gas():
    """Symmetrised nu ~ nu_0, antisymmetrised u ~ zeta within the standard errors."""
    rng = np.random.default_rng(4)
    L, n, K = 20.0, 110, 12
    snaps = []
    for _ in range(K):
        pos = rng.uniform(0, L, (n, 2))
        vel = rng.normal(0, 0.1, (n, 2))
        vel[:, 0] += (2 / L) * (pos[:, 1] - L / 2)
        snaps.append(coarse_grain(pos, vel, box_length=L, offset=3.0, grid=20))
    stats = paper_profiles(snaps)
    nu0 = n * math.pi / (4 * L * L)
    zh = stats.mean["u"].grid.axes_coords[0]
    assert stats.mean["nu"].grid.axes_bounds == ((0.0, 1.0),)
    z_nu = (stats.mean["nu"].data - nu0) / stats.stderr["nu"].data
    z_u = (stats.mean["u"].data - zh) / stats.stderr["u"].data
    assert np.sqrt(np.mean(z_nu**2)) < 3
    assert np.sqrt(np.mean(z_u**2)) < 3
    full = paper_profiles(snaps, symmetric=False)
    assert full.mean["nu"].grid.axes_bounds == ((-1.0, 1.0),)


def test_bad_profile_input_names_the_argument():
    L = 8.0
    fc = _synthetic(L, 4, 8, lambda k, x, z: z)
    with pytest.raises(ValueError, match="parity"):
        symmetrise(x_average(fc)["u"], 2)
    with pytest.raises(ValueError, match="zeta grid"):
        symmetrise(fc["u"], 1)
    with pytest.raises(ValueError, match="collections is empty"):
        sample_average([])


def test_x_average_skips_undefined_cells():
    L = 8.0
    fc = _synthetic(L, 4, 8, lambda k, x, z: 1.0 + 0 * x)
    fc["u"].data[1, 3] = np.nan
    fc["u"].data[:, 5] = np.nan
    prof = x_average(fc)["u"].data
    assert prof[3] == 1.0
    assert np.isnan(prof[5])
    assert np.all(prof[[0, 1, 2, 4, 6, 7]] == 1.0)
