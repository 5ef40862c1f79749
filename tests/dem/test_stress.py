"""The pressure tensor and dissipation observables of the DEM (kinetic + contact parts)."""

from __future__ import annotations

import numpy as np
import pytest

from shearband import ContactLaw, ShearBox
from shearband.dem import Simulation
from shearband.dem.observables import (
    Dissipation,
    PressureTensor,
    PressureTensorContact,
    Temperature,
    registered_observables,
    stress_sums,
)
from shearband.io import open_trajectory


def _peculiar(sim):
    f = sim.frame()
    v = f.velocities.copy()
    v[:, 0] -= (
        sim.shear_velocity / sim.box.box_length * (f.positions[:, 1] - sim.box.box_length / 2)
    )
    return f, v


def test_static_two_disk_contact_gives_the_spring_force_times_the_branch_vector():
    box = ShearBox(2, box_length=20.0)
    r = 0.97
    pos = np.array([[9.0, 10.0], [9.0 + r, 10.0]])
    vel = np.zeros((2, 2))
    vel[:, 0] = 2.0 / 20.0 * (pos[:, 1] - 10.0)  # at rest in the streaming frame
    sim = Simulation.from_state(box, pos, vel)
    k = sim.contact.k_n
    want = np.array([[k * (1 - r) * r, 0.0], [0.0, 0.0]]) / 400.0
    np.testing.assert_allclose(PressureTensorContact().compute(sim), want, rtol=1e-12, atol=0)
    np.testing.assert_allclose(PressureTensor().compute(sim), want, rtol=1e-12, atol=1e-20)
    assert Dissipation().compute(sim) == pytest.approx(0.0, abs=1e-24)
    assert want[0, 0] > 0  # a repulsive contact is a positive (compressive) pressure


def test_a_compressed_square_lattice_across_the_sheared_boundary_has_the_known_pressure():
    """Spacing a < 1: each disk has one x- and one y-contact, P = N a k (1 - a) / A * I; the
    streaming profile makes no dashpot force (the image's velocity shift is accounted for)."""
    m, a = 10, 0.98
    L = m * a
    box = ShearBox(m * m, box_length=L)
    ii, jj = np.meshgrid(np.arange(m), np.arange(m), indexing="ij")
    pos = np.stack([(ii.ravel() + 0.5) * a, (jj.ravel() + 0.5) * a], axis=1)
    vel = np.zeros_like(pos)
    vel[:, 0] = 2.0 / L * (pos[:, 1] - L / 2)
    sim = Simulation.from_state(box, pos, vel)
    k = sim.contact.k_n
    p = m * m * a * k * (1 - a) / L**2
    s = stress_sums(sim)
    assert s[7] == 2 * m * m  # contacts
    np.testing.assert_allclose(PressureTensor().compute(sim), p * np.eye(2), rtol=1e-9, atol=1e-9)
    assert Dissipation().compute(sim) == pytest.approx(0.0, abs=1e-20)


def test_dashpot_power_is_eta_times_the_normal_speed_squared_and_adds_to_the_force():
    box = ShearBox(2, box_length=20.0)
    r, vn = 0.98, -0.3  # approaching
    pos = np.array([[9.0, 10.0], [9.0 + r, 10.0]])
    vel = np.array([[-0.5 * vn, 0.0], [0.5 * vn, 0.0]])
    sim = Simulation.from_state(box, pos, vel, shear_velocity=0.0)
    c = sim.contact
    # branch vector r_01 = x0 - x1 = -r e_x; v_01 . n = (v0 - v1) . (-e_x) = vn
    f = c.k_n * (1 - r) - c.eta_n * vn
    assert PressureTensorContact().compute(sim)[0, 0] == pytest.approx(f * r / 400.0, rel=1e-12)
    assert Dissipation().compute(sim) == pytest.approx(c.eta_n * vn**2, rel=1e-12)


def test_kinetic_part_is_the_momentum_flux_about_the_linear_profile(small_sim):
    small_sim.advance(3000)  # sheared, disks have crossed the boundary
    _f, v = _peculiar(small_sim)
    kin = PressureTensor().compute(small_sim) - PressureTensorContact().compute(small_sim)
    want = (v.T @ v) / small_sim.box.box_length**2
    np.testing.assert_allclose(kin, want, rtol=1e-11, atol=1e-16)
    # its trace is the temperature observable: tr(P_kin) A / N = <|V|^2> = 2 T
    assert np.trace(kin) * small_sim.box.box_length**2 / small_sim.n == pytest.approx(
        2 * Temperature().compute(small_sim), rel=1e-12
    )


def test_contact_part_matches_an_all_pairs_numpy_sum(small_sim):
    small_sim.advance(2500)
    f = small_sim.frame()
    L, s, c = small_sim.box.box_length, f.offset, small_sim.contact
    x, v = f.positions, f.velocities
    total = np.zeros((2, 2))
    power = 0.0
    for i in range(small_sim.n):
        d = x[i] - x[i + 1 :]
        dv = v[i] - v[i + 1 :]
        cross = np.round(d[:, 1] / L)  # j's image above (-1) or below (+1)
        d[:, 1] -= cross * L
        d[:, 0] -= cross * s
        dv[:, 0] -= cross * small_sim.shear_velocity
        d[:, 0] -= L * np.round(d[:, 0] / L)
        r = np.hypot(d[:, 0], d[:, 1])
        for k in np.flatnonzero(r < 1.0):
            n = d[k] / r[k]
            vn = dv[k] @ n
            force = (c.k_n * (1 - r[k]) - c.eta_n * vn) * n
            total += np.outer(d[k], force)
            power += c.eta_n * vn * vn
    assert power > 0
    np.testing.assert_allclose(
        PressureTensorContact().compute(small_sim), total / L**2, rtol=1e-9, atol=1e-14
    )
    assert Dissipation().compute(small_sim) == pytest.approx(power, rel=1e-9)


def test_shear_work_balances_the_dissipated_power_in_steady_state():
    """Energy balance of a steady sheared gas: <-P_xy> eps' A = <Gamma> within the error."""
    sim = Simulation(ShearBox(512, area_fraction=0.3), seed=3, noise=0.1)
    eps = sim.shear_velocity / sim.box.box_length
    per_strain = int(round(1.0 / (eps * sim.dt)))
    sim.advance(15 * per_strain)  # warm-up: 15 strain units
    work, power = [], []
    for _ in range(60 * per_strain // 10):  # 60 strain units, every 10 steps
        sim.advance(10)
        s = stress_sums(sim)
        work.append(-(s[1] + s[4]) * eps)
        power.append(s[6])
    k = len(work) // 30 * 30
    w = np.array(work[:k]).reshape(30, -1).mean(axis=1)
    g = np.array(power[:k]).reshape(30, -1).mean(axis=1)
    ratio = w.mean() / g.mean()
    err = np.std(w - ratio * g, ddof=1) / np.sqrt(30) / g.mean()
    assert err < 0.02
    assert abs(ratio - 1.0) < 3 * err + 2e-3, (ratio, err)


def test_contact_part_is_galilean_invariant_and_the_kinetic_part_sees_the_boost(small_sim):
    """A uniform velocity c added to every disk: the contact sums see relative velocities
    only; the kinetic part (about the fixed streaming profile) gains sum m (2 c V + c c)."""
    from shearband.dem.kernels.stress import pressure_sums

    small_sim.advance(2000)
    vx, vy = small_sim.velocities_now()
    pi, pj = small_sim.pair_list()
    c, L, zero = small_sim.contact, small_sim.box.box_length, np.zeros(small_sim.n)

    def sums(wx, wy):
        state = (small_sim.x, small_sim.y, wx, wy, zero, zero)
        geom = (L, small_sim.offset, small_sim.shear_velocity, c.k_n, c.eta_n)
        return pressure_sums(state, (0.0, 1.0, 1.0), (pi, pj, pi.size), geom)

    a = sums(vx, vy)
    b = sums(vx + 0.2, vy - 0.3)
    np.testing.assert_allclose(b[3:7], a[3:7], rtol=1e-9, atol=1e-12)
    s = stress_sums(small_sim)
    np.testing.assert_allclose(a, s, rtol=1e-12, atol=1e-14)  # the frame's velocities
    assert b[2] == pytest.approx(a[2] + (2 * -0.3 * vy.sum() + small_sim.n * 0.09), rel=1e-9)


def test_a_checkpointed_state_records_the_same_pressure_bits(tmp_path, small_sim):
    small_sim.advance(1500)
    want = [PressureTensor().compute(small_sim), Dissipation().compute(small_sim)]
    ckpt = small_sim.save_checkpoint(tmp_path / "c.npz")
    back = Simulation.load_checkpoint(ckpt)  # no valid neighbour list: built on the side
    got = [PressureTensor().compute(back), Dissipation().compute(back)]
    assert np.array_equal(got[0], want[0])
    assert got[1] == want[1]
    assert back._meta[0] == -1  # the engine's own list state was not touched


def test_run_records_the_stress_series_with_their_shapes(tmp_path):
    sim = Simulation(ShearBox(256, area_fraction=0.3), seed=1, noise=0.2)
    path = sim.run(until_t=5.0, path=tmp_path / "t.h5", progress=False, observables_every=50)
    assert {"pressure_tensor", "pressure_tensor_contact", "dissipation"} <= set(
        registered_observables()
    )
    with open_trajectory(path) as tr:
        p = tr.observable("pressure_tensor")
        pc = tr.observable("pressure_tensor_contact")
        d = tr.observable("dissipation")
        assert p.value.shape == (len(p), 2, 2)
        assert pc.value.shape == p.value.shape
        assert d.value.shape == (len(p),)
        np.testing.assert_array_equal(p.value[:, 0, 1], p.value[:, 1, 0])
        assert np.all(d.value >= 0)
        assert list(p.step) == list(range(0, sim.step + 1, 50))


def test_default_contact_law_is_the_papers(small_sim):
    assert small_sim.contact == ContactLaw()


def test_the_stress_sums_are_evaluated_once_per_step_and_state(small_sim):
    a = small_sim.stress_sums()
    assert small_sim.stress_sums() is a  # shared by the three stress observables
    small_sim.advance(1)
    b = small_sim.stress_sums()
    assert b is not a
    small_sim.vy[:] += 0.1  # modified from outside, declared: a fresh evaluation
    small_sim.state_changed()
    c = small_sim.stress_sums()
    assert c is not b
    assert c[2] != b[2]
    with pytest.raises(ValueError):  # noqa: PT011
        c[0] = 1.0  # read only
