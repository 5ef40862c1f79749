"""Physics and exactness checks of the Gaussian coarse graining (issue 3 acceptance)."""

from __future__ import annotations

import math

import numpy as np
import pde
import pytest

from shearband.coarse import (
    FIELD_NAMES,
    GaussianKernel,
    coarse_grain,
    coarse_grain_arrays,
    make_grid,
    reference_coarse_grain,
)

ALL = "nu,u,w,theta,theta_bias"


def _gas(rng, n, L, temperature=0.04):
    pos = rng.uniform(0.0, L, (n, 2))
    vel = rng.normal(0.0, math.sqrt(temperature), (n, 2))
    vel[:, 0] += (2.0 / L) * (pos[:, 1] - L / 2)
    return pos, vel


@pytest.mark.parametrize("shape", [(10, 10), (16, 24), (64, 64)])
def test_grid_integral_of_nu_equals_total_disk_area(shape):
    rng = np.random.default_rng(1)
    L, n = 20.0, 150
    pos, _ = _gas(rng, n, L)
    fc = coarse_grain(pos, box_length=L, offset=6.3, fields="nu", grid=shape)
    assert fc["nu"].integral == pytest.approx(n * math.pi / 4, rel=1e-6)


def test_continuous_normalisation_integral_error_within_stated_bound():
    rng = np.random.default_rng(2)
    L, n = 20.0, 150
    pos, _ = _gas(rng, n, L)
    kernel = GaussianKernel(1.0)
    for cells in (16, 40):
        _g, d = coarse_grain_arrays(
            pos, box_length=L, offset=1.0, fields="nu", grid=cells, normalisation="continuous"
        )
        total = d["nu"].sum() * (L / cells) ** 2
        err = abs(total / (n * math.pi / 4) - 1)
        bound = kernel.sampled_truncation_error(L / cells) + kernel.aliasing_error(L / cells)
        assert err <= bound
        assert err > kernel.truncation_error / 10  # the normalisation really is the literal one
    assert kernel.truncation_error == pytest.approx(2 * math.erfc(4.0), rel=1e-7)


def test_returns_field_collection_of_requested_scalar_fields_on_box_grid():
    rng = np.random.default_rng(3)
    pos, vel = _gas(rng, 60, 12.0)
    fc = coarse_grain(pos, vel, box_length=12.0, offset=0.0, fields="theta,nu", grid=24)
    assert isinstance(fc, pde.FieldCollection)
    assert [f.label for f in fc] == ["theta", "nu"]
    assert all(isinstance(f, pde.ScalarField) for f in fc)
    assert fc.grid == make_grid(12.0, 24)
    assert fc.grid.periodic == [True, True]
    assert [f.label for f in coarse_grain(pos, vel, box_length=12.0, offset=0.0, grid=24)] == list(
        FIELD_NAMES
    )


def test_nu_alone_needs_no_velocities():
    rng = np.random.default_rng(4)
    pos, _ = _gas(rng, 60, 12.0)
    fc = coarse_grain(pos, None, box_length=12.0, offset=0.0, fields="nu", grid=24)
    assert [f.label for f in fc] == ["nu"]


def test_rigid_translation_gives_uniform_velocity_and_zero_theta():
    # particles kept away from the sheared boundary (whose images carry v_x +- 2)
    rng = np.random.default_rng(5)
    L, n = 24.0, 300
    pos = np.column_stack([rng.uniform(0, L, n), rng.uniform(5.0, L - 5.0, n)])
    v = np.array([0.37, -1.25])
    vel = np.tile(v, (n, 1))
    _, d = coarse_grain_arrays(pos, vel, box_length=L, offset=3.3, grid=48)
    defined = np.isfinite(d["u"])
    assert defined.sum() > 0.6 * defined.size
    np.testing.assert_allclose(d["u"][defined], v[0], rtol=0, atol=1e-13)
    np.testing.assert_allclose(d["w"][defined], v[1], rtol=0, atol=1e-13)
    np.testing.assert_allclose(d["theta"][defined], 0.0, rtol=0, atol=1e-25)


def test_uniform_boost_shifts_u_and_leaves_w_theta_unchanged_across_boundary():
    rng = np.random.default_rng(6)
    L = 16.0
    pos, vel = _gas(rng, 120, L)
    _, a = coarse_grain_arrays(pos, vel, box_length=L, offset=5.1, grid=32)
    _, b = coarse_grain_arrays(pos, vel + [0.8, -0.3], box_length=L, offset=5.1, grid=32)
    np.testing.assert_allclose(b["u"], a["u"] + 0.8, rtol=0, atol=1e-13)
    np.testing.assert_allclose(b["w"], a["w"] - 0.3, rtol=0, atol=1e-13)
    np.testing.assert_allclose(b["theta"], a["theta"], rtol=1e-11, atol=1e-14)
    np.testing.assert_allclose(b["nu"], a["nu"], rtol=0, atol=0)


def test_translation_along_x_by_whole_cells_rolls_the_fields():
    rng = np.random.default_rng(7)
    L, cells, shift = 16.0, 32, 5
    pos, vel = _gas(rng, 120, L)
    _, a = coarse_grain_arrays(pos, vel, box_length=L, offset=2.2, grid=cells)
    moved = pos.copy()
    moved[:, 0] = (moved[:, 0] + shift * L / cells) % L
    _, b = coarse_grain_arrays(moved, vel, box_length=L, offset=2.2, grid=cells)
    for name in FIELD_NAMES:
        np.testing.assert_allclose(b[name], np.roll(a[name], shift, axis=0), atol=1e-11)


def _shift_window(pos, vel, L, offset, dy):
    """Same physical state seen in the window y in [dy, L + dy) (Lees-Edwards map)."""
    p, v = pos.copy(), vel.copy()
    p[:, 1] -= dy
    low = p[:, 1] < 0  # outside the new window: take the upper image
    p[low, 1] += L
    p[low, 0] = (p[low, 0] + offset) % L
    v[low, 0] += 2.0
    return p, v


@pytest.mark.parametrize("box_length", [16.0, 9.0])  # cell-list and all-pairs gathers
def test_fields_continuous_across_sheared_boundary(box_length):
    """The field at y -> L joins the offset-shifted field at y -> 0 (u with the +2 jump).

    Shifting the window by L/2 puts the sheared boundary in the interior, where no image is
    involved; the fields there must equal the box fields, the rows above the old boundary
    being the old bottom rows shifted by the offset.
    """
    rng = np.random.default_rng(8)
    L, cells = box_length, int(2 * box_length)
    h = L / cells
    offset = 7 * h
    n = int(0.35 * L * L)
    # a configuration straddling the boundary: dense near y = 0 and y = L
    y = np.concatenate([rng.uniform(0, 3.0, n // 2), rng.uniform(L - 3.0, L, n - n // 2)])
    pos = np.column_stack([rng.uniform(0, L, n), y])
    vel = rng.normal(0.0, 0.3, (n, 2))
    vel[:, 0] += (2.0 / L) * (pos[:, 1] - L / 2)
    _, old = coarse_grain_arrays(pos, vel, box_length=L, offset=offset, grid=cells, fields=ALL)
    m = cells // 2
    p2, v2 = _shift_window(pos, vel, L, offset, m * h)
    _, new = coarse_grain_arrays(p2, v2, box_length=L, offset=offset, grid=cells, fields=ALL)
    s = 7
    for name in ("nu", "u", "w", "theta", "theta_bias"):
        jump = 2.0 if name == "u" else 0.0
        below = old[name][:, m:]  # old rows up to y -> L
        above = np.roll(old[name][:, :m], s, axis=0) + jump  # old rows from y -> 0, shifted
        np.testing.assert_allclose(new[name][:, : cells - m], below, rtol=0, atol=1e-10)
        np.testing.assert_allclose(new[name][:, cells - m :], above, rtol=0, atol=1e-10)
    # the straddling blob really crosses the boundary: substantial density on both rows
    assert old["nu"][:, -1].mean() > 0.1
    assert old["nu"][:, 0].mean() > 0.1


def test_maxwellian_gas_theta_within_three_standard_errors():
    """E[theta(z)] = T b(z) for independent Maxwellian velocities (b = theta_bias).

    Positions fixed, K velocity draws of known temperature T (per component) around the
    shear profile; T is large against the shear so the profile's curvature term (relative
    size ~ eps^2 w^2 / T ~ 1e-5) is negligible.
    """
    rng = np.random.default_rng(9)
    L, n, T, K = 30.0, 330, 25.0, 40
    pos = rng.uniform(0.0, L, (n, 2))
    means, biases = [], []
    for _ in range(K):
        vel = rng.normal(0.0, math.sqrt(T), (n, 2))
        vel[:, 0] += (2.0 / L) * (pos[:, 1] - L / 2)
        _, d = coarse_grain_arrays(
            pos, vel, box_length=L, offset=4.0, grid=40, fields="theta,theta_bias"
        )
        means.append(np.nanmean(d["theta"]))
        biases.append(np.nanmean(d["theta_bias"]))
    assert np.ptp(biases) < 1e-12  # b depends on positions only
    mean = np.mean(means)
    se = np.std(means, ddof=1) / math.sqrt(K)
    expect = T * biases[0]
    assert abs(mean - expect) < 3 * se
    # the bias is real and large for the paper's kernel at this density (nu ~ 0.29)
    assert abs(mean - T) > 10 * se


def test_theta_bias_tends_to_one_for_wide_kernel():
    rng = np.random.default_rng(10)
    L, n = 40.0, 800
    pos, vel = _gas(rng, n, L)
    b = [
        np.nanmean(
            coarse_grain_arrays(
                pos, vel, box_length=L, offset=0.0, grid=80, fields="theta_bias", width=w
            )[1]["theta_bias"]
        )
        for w in (1.0, 2.0, 4.0)
    ]
    assert b[0] < b[1] < b[2] < 1.0
    assert b[2] > 0.9


def test_dense_triangular_lattice_gives_nu0():
    # 16 x 18 triangular lattice filling a square box: nu_0 = N pi / (4 L^2)
    nx, ny = 16, 18
    a = 1.02
    L = nx * a
    dy = L / ny  # rows spaced to fill the box exactly (near sqrt(3)/2 a... scaled)
    pts = [((i + 0.5 * (j % 2)) * a, (j + 0.5) * dy) for j in range(ny) for i in range(nx)]
    pos = np.array(pts)
    nu0 = len(pos) * math.pi / (4 * L * L)
    _, d = coarse_grain_arrays(pos, box_length=L, offset=0.0, fields="nu", grid=64)
    np.testing.assert_allclose(d["nu"], nu0, rtol=1e-3)
    assert nu0 > 0.8


@pytest.mark.parametrize("normalisation", ["grid", "continuous"])
@pytest.mark.parametrize(
    ("box_length", "shape"), [(12.0, (24, 20)), (9.0, (18, 18)), (21.0, (30, 36))]
)
def test_all_fields_equal_bruteforce_reference(normalisation, box_length, shape):
    rng = np.random.default_rng(11)
    L = box_length
    pos, vel = _gas(rng, int(0.3 * L * L), L, temperature=0.5)
    pos[0] = [0.1, L - 0.05]  # kernels across the corner of the sheared boundary
    pos[1] = [L - 0.2, 0.3]
    kw = dict(box_length=L, offset=0.61 * L, fields=ALL, normalisation=normalisation)
    _, got = coarse_grain_arrays(pos, vel, grid=shape, **kw)
    ref = reference_coarse_grain(pos, vel, shape=shape, **kw)
    for name in ALL.split(","):
        assert np.array_equal(np.isnan(got[name]), np.isnan(ref[name]))
        ok = np.isfinite(ref[name])
        np.testing.assert_allclose(got[name][ok], ref[name][ok], rtol=0, atol=1e-12)


def test_thread_count_does_not_change_the_result():
    rng = np.random.default_rng(12)
    pos, vel = _gas(rng, 200, 20.0)
    _, a = coarse_grain_arrays(pos, vel, box_length=20.0, offset=0.0, grid=40, n_threads=1)
    _, b = coarse_grain_arrays(pos, vel, box_length=20.0, offset=0.0, grid=40, n_threads=3)
    for name in FIELD_NAMES:
        np.testing.assert_allclose(a[name], b[name], rtol=1e-13, atol=1e-15)


@pytest.mark.slow
def test_paper_density_system_equals_bruteforce_reference():
    """nu_0 = 0.18 at N = 1500 (L = 81) on 128^2: all fields equal the dense reference."""
    rng = np.random.default_rng(13)
    n = 1500
    L = math.sqrt(n * math.pi / (4 * 0.18))
    pos, vel = _gas(rng, n, L, temperature=0.003)
    kw = dict(box_length=L, offset=0.3 * L, fields=ALL)
    _, got = coarse_grain_arrays(pos, vel, grid=128, **kw)
    ref = reference_coarse_grain(pos, vel, shape=(128, 128), chunk=32, **kw)
    for name in ALL.split(","):
        ok = np.isfinite(ref[name])
        assert np.array_equal(ok, np.isfinite(got[name]))
        np.testing.assert_allclose(got[name][ok], ref[name][ok], rtol=0, atol=1e-12)
