"""Coarse-grained stress: Goldhirsch's contact line integral and the kinetic stress."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from shearband import ContactLaw, ShearBox
from shearband.coarse import coarse_grain, coarse_grain_arrays, x_average
from shearband.coarse.profiles import PARITY, symmetrise_collection
from shearband.coarse.stress import find_contacts
from shearband.dem import Simulation
from shearband.io import Frame

SIGMA = ("sigma_xx", "sigma_xy", "sigma_yy")
LAW = ContactLaw()


def _frame(pos, vel, L, s=0.0):
    return Frame(positions=pos, velocities=vel, box_length=L, offset=s, tau=0.0, time=0.0, step=0)


def _integral(data, L, grid):
    h2 = (L / grid) ** 2
    return np.array([data[k].sum() * h2 for k in SIGMA])


@pytest.fixture(scope="module")
def sheared():
    """A dense sheared frame (contacts across the Lees-Edwards boundary) and its DEM sums."""
    sim = Simulation(ShearBox(1024, area_fraction=0.45), seed=2, noise=0.1)
    sim.advance(12000)
    assert sim.offset > 1.0
    return sim.frame(), np.array(sim.stress_sums()), sim.box.box_length


def test_grid_integral_of_the_cg_stress_is_the_dem_pressure_tensor_to_round_off(sheared):
    frame, s, L = sheared
    want = np.array([s[0] + s[3], s[1] + s[4], s[2] + s[5]])
    for grid in (64, 96):
        _, d = coarse_grain_arrays(frame, fields=",".join(SIGMA), grid=grid, contact=LAW)
        np.testing.assert_allclose(_integral(d, L, grid), want, rtol=1e-12)
    # the continuous kernel: only the truncation and sampling errors (bounds of the kernel)
    _, d = coarse_grain_arrays(
        frame, fields=",".join(SIGMA), grid=96, contact=LAW, normalisation="continuous"
    )
    np.testing.assert_allclose(_integral(d, L, 96), want, rtol=1e-6)


def test_kinetic_and_contact_parts_integrate_to_the_dem_parts(sheared):
    from shearband.coarse.stress import stress_arrays

    frame, s, L = sheared
    x, y = frame.positions.T.copy()
    vx, vy = frame.velocities.T.copy()
    st = stress_arrays(
        x, y, vx, vy, box_length=L, offset=frame.offset, shape=(64, 64), radius=4.0, width=1.0,
        grid_norm=True, contact=LAW,
    )  # fmt: skip
    h2 = (L / 64) ** 2
    np.testing.assert_allclose(st["kinetic"].sum(axis=(1, 2)) * h2, s[0:3], rtol=1e-12)
    np.testing.assert_allclose(st["contact"].sum(axis=(1, 2)) * h2, s[3:6], rtol=1e-12)
    assert st["n_contacts"] == s[7]


def test_static_two_disk_contact_gives_r_f_along_the_branch_vector():
    """Two resting overlapping disks: the field integrates to k (1 - r) r; it is positive
    (compressive), symmetric about the contact point, and its point values are the line
    integral of the kernel (checked against adaptive quadrature)."""
    L, r = 20.0, 0.9
    ang = 0.3
    c = np.array([10.3, 9.7])
    d = r * np.array([math.cos(ang), math.sin(ang)])
    pos = np.array([c + d / 2, c - d / 2])
    vel = np.zeros((2, 2))
    vel[:, 0] = 2.0 / L * (pos[:, 1] - L / 2)  # at rest in the streaming frame
    vn = 2.0 / L * d[1] * d[0] / r  # the streaming profile's normal relative speed
    f = (LAW.k_n * (1 - r) - LAW.eta_n * vn) * d / r  # force on disk 0 from disk 1
    want = np.outer(d, f)
    grid = 80
    _, dat = coarse_grain_arrays(_frame(pos, vel, L), fields=SIGMA, grid=grid, contact=LAW)
    got = _integral(dat, L, grid)
    np.testing.assert_allclose(got, [want[0, 0], want[0, 1], want[1, 1]], rtol=1e-12)
    assert dat["sigma_xx"].min() >= 0.0
    assert dat["sigma_xx"].max() > 0.0
    # symmetric about the contact point: the grid is symmetric about c if c sits on a corner
    _, dat = coarse_grain_arrays(
        _frame(pos, vel, L), fields=SIGMA, grid=grid, contact=LAW, normalisation="continuous"
    )
    h = L / grid
    for ix, iy in ((41, 38), (44, 36), (36, 41)):
        z = np.array([(ix + 0.5) * h, (iy + 0.5) * h])
        a = z - pos[1]

        def kernel(t, a=a):
            return math.exp(-np.sum((a - t * d) ** 2)) / math.pi

        line = quad(kernel, 0.0, 1.0, epsabs=1e-15, epsrel=1e-13)[0]
        assert dat["sigma_xy"][ix, iy] == pytest.approx(want[0, 1] * line, rel=1e-10, abs=1e-13)


def test_a_compressed_square_lattice_has_the_uniform_known_stress_across_the_boundary():
    """Spacing a < 1 with the Lees-Edwards offset a whole number of spacings: the CG stress is
    N a k (1 - a) / A on the diagonal everywhere (the lattice's own harmonics are damped by
    exp(-(pi w/a)^2) ~ 3e-5), off-diagonal 0."""
    m, a = 16, 0.97
    L = m * a
    ii, jj = np.meshgrid(np.arange(m), np.arange(m), indexing="ij")
    pos = np.stack([(ii.ravel() + 0.5) * a, (jj.ravel() + 0.5) * a], axis=1)
    vel = np.zeros_like(pos)
    vel[:, 0] = 2.0 / L * (pos[:, 1] - L / 2)
    p = m * m * a * LAW.k_n * (1 - a) / L**2
    frame = _frame(pos, vel, L, s=3 * a)
    ci, _, geom = find_contacts(*pos.T.copy(), *vel.T.copy(), L, 3 * a, LAW, 2.0)
    assert ci.size == 2 * m * m
    np.testing.assert_allclose(geom[:, 4], 0.0, atol=1e-24)  # no dashpot: streaming profile
    _, d = coarse_grain_arrays(frame, fields=SIGMA, grid=64, contact=LAW)
    np.testing.assert_allclose(d["sigma_xx"], p, rtol=2e-4)
    np.testing.assert_allclose(d["sigma_yy"], p, rtol=2e-4)
    np.testing.assert_allclose(d["sigma_xy"], 0.0, atol=1e-6 * p)


def test_rigid_translation_and_a_galilean_boost_change_nothing(sheared):
    frame, _, L = sheared
    grid = 64
    h = L / grid
    _, d0 = coarse_grain_arrays(frame, fields=SIGMA, grid=grid, contact=LAW)
    # shift by 5 cells in x: the fields roll; any shift keeps the integral
    pos = frame.positions.copy()
    pos[:, 0] = (pos[:, 0] + 5 * h) % L
    moved = _frame(pos, frame.velocities, L, (frame.offset) % L)
    _, d1 = coarse_grain_arrays(moved, fields=SIGMA, grid=grid, contact=LAW)
    for k in SIGMA:
        np.testing.assert_allclose(d1[k], np.roll(d0[k], 5, axis=0), rtol=1e-9, atol=1e-12)
    pos[:, 0] = (frame.positions[:, 0] + 0.37) % L
    _, d2 = coarse_grain_arrays(_frame(pos, frame.velocities, L, frame.offset), fields=SIGMA,
                                grid=grid, contact=LAW)  # fmt: skip
    np.testing.assert_allclose(_integral(d2, L, grid), _integral(d0, L, grid), rtol=1e-12)
    # a uniform velocity added to every disk: Goldhirsch's local kinetic stress and the
    # contact stress do not change
    boosted = _frame(frame.positions, frame.velocities + [0.3, -0.2], L, frame.offset)
    kw = dict(fields=SIGMA, grid=grid, contact=LAW, kinetic_reference="local")
    _, a = coarse_grain_arrays(frame, **kw)
    _, b = coarse_grain_arrays(boosted, **kw)
    for k in SIGMA:
        np.testing.assert_allclose(b[k], a[k], rtol=1e-8, atol=1e-10 * np.abs(a[k]).max())


def test_local_kinetic_stress_of_a_rigidly_moving_shear_flow_is_only_the_profile_spread():
    """Disks moving exactly with the linear shear profile (no contacts): the streaming kinetic
    stress vanishes exactly; the local (Goldhirsch) one only by the profile's variation over
    the kernel, sum m (eps (y_i - <y>))^2 psi <= rho (eps r_c)^2; sigma_yy = 0."""
    from shearband.dem.initial import insert_positions

    L = ShearBox(400, area_fraction=0.2).box_length
    x, y = insert_positions(400, L, 5)  # non-overlapping for the offset 0
    pos = np.stack([x, y], axis=1)
    vel = np.zeros_like(pos)
    vel[:, 0] = 2.0 / L * (pos[:, 1] - L / 2)
    frame = _frame(pos, vel, L, 0.0)
    ci, _, _ = find_contacts(*pos.T.copy(), *vel.T.copy(), L, 0.0, LAW, 2.0)
    assert ci.size == 0
    _, st = coarse_grain_arrays(frame, fields=SIGMA, grid=64, contact=LAW)
    for k in SIGMA:
        np.testing.assert_allclose(st[k], 0.0, atol=1e-15)
    _, loc = coarse_grain_arrays(
        frame, fields="sigma_xx,sigma_yy,nu", grid=64, contact=LAW, kinetic_reference="local"
    )
    rho = 4 / math.pi * loc["nu"]
    assert np.all(loc["sigma_xx"] >= -1e-12)
    assert np.all(loc["sigma_xx"] <= rho * (2.0 / L * 4.0) ** 2 + 1e-12)
    assert loc["sigma_xx"].max() > 0
    np.testing.assert_allclose(loc["sigma_yy"], 0.0, atol=1e-15)


def test_stress_profiles_are_symmetrised_even_and_average_to_the_global_value(sheared):
    frame, s, L = sheared
    fc = coarse_grain(frame, fields="nu,sigma_xy,sigma_yy", grid=64, contact=LAW)
    assert PARITY["sigma_xy"] == PARITY["sigma_xx"] == PARITY["sigma_yy"] == 1
    prof = x_average(fc)
    assert prof["sigma_xy"].data.mean() == pytest.approx((s[1] + s[4]) / L**2, rel=1e-12)
    half = symmetrise_collection(prof)
    assert half["sigma_yy"].data.mean() == pytest.approx((s[2] + s[5]) / L**2, rel=1e-12)


def test_stress_fields_need_the_contact_law(sheared):
    frame, _, _ = sheared
    with pytest.raises(TypeError, match=r"contact .* is required for the stress fields"):
        coarse_grain_arrays(frame, fields="nu,sigma_xy", grid=64)
    with pytest.raises(ValueError, match="kinetic_reference = 'mean' is not one of"):
        coarse_grain_arrays(frame, fields="sigma_xy", grid=64, contact=LAW,
                            kinetic_reference="mean")  # fmt: skip


def test_trajectory_averaging_takes_the_contact_law_from_the_file(tmp_path):
    """The sample-averaged CG stress of stored frames equals the run's pressure_tensor
    observable at the same steps (contacts recomputed from positions and velocities)."""
    from shearband.coarse import average_snapshots
    from shearband.io import open_trajectory

    sim = Simulation(ShearBox(512, area_fraction=0.4), seed=1, noise=0.1)
    t0 = 1200 * sim.dt
    path = sim.run(until_t=t0 + 30 * sim.dt, snapshot_ts=[t0], samples=3, sample_every=10,
                   path=tmp_path / "t.h5", progress=False, observables_every=10)  # fmt: skip
    (res,) = average_snapshots(path, [sim.box.eps**2 * t0], 3, fields="sigma_xy,nu",
                               grid=64, progress=False)  # fmt: skip
    with open_trajectory(path) as tr:
        obs = tr.observable("pressure_tensor")
        steps = list(tr.steps)
    rows = [k for k, st in enumerate(obs.step) if st in steps]
    assert len(rows) == 3
    want = obs.value[rows, 0, 1].mean()
    assert res.fields["sigma_xy"].data.mean() == pytest.approx(want, rel=1e-10)
    assert res.profiles is not None
    assert "sigma_xy" in [f.label for f in res.profiles.mean]
