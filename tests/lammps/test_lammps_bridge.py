"""LAMMPS bridge: the deck encodes the same contact law and Lees-Edwards shear as our DEM,
and LAMMPS dumps read back into shearband's conventions."""

import math

import numpy as np
import pytest

from shearband.lammps import lammps_available, parse_deck, read_dump, run_lammps, write_deck
from shearband.lammps.deck import read_data_file
from shearband.params import ContactLaw, ShearBox

needs_lammps = pytest.mark.skipif(not lammps_available(), reason="lammps not installed")


def lattice_state(box, seed=0, noise=0.05):
    rng = np.random.default_rng(seed)
    m = int(np.ceil(np.sqrt(box.n)))
    a = box.box_length / m
    grid = (np.array([(i + 0.5, j + 0.5) for i in range(m) for j in range(m)])[: box.n]) * a
    pos = grid + rng.uniform(-0.1, 0.1, grid.shape) * (a - 1.0)
    vel = noise * rng.standard_normal(pos.shape)
    vel[:, 0] += box.eps * (pos[:, 1] - box.box_length / 2)
    return pos, vel


def test_deck_round_trips_through_our_parser(tmp_path):
    box = ShearBox(100, area_fraction=0.2)
    contact = ContactLaw()
    pos, vel = lattice_state(box)
    deck = write_deck(tmp_path, box, contact, pos, vel, n_steps=1234, dump_every=100)
    got = parse_deck(deck.input_path)
    assert got["units"] == "lj"
    assert got["dimension"] == 2
    assert got["k_n"] == contact.k_n
    assert got["eta_n"] == contact.eta_n
    assert got["damping"] == "velocity"
    assert got["dt"] == pytest.approx(contact.contact_time / 20, rel=1e-15)
    # Lees-Edwards: the upper image moves at U = 2 (paper units), LAMMPS' own flip is off
    assert got["tilt_velocity"] == 2.0
    assert got["flip"] == "no"
    assert got["remap"] == "v"
    assert got["n_steps"] == 1234
    assert got["dump_every"] == 100
    L, p2, v2 = read_data_file(deck.data_path)
    assert box.box_length == L
    np.testing.assert_array_equal(p2, pos)
    np.testing.assert_array_equal(v2, vel)


def test_deck_contact_law_gives_our_restitution_by_formula(tmp_path):
    box = ShearBox(2, box_length=20.0)
    for e in (0.5, 0.9053844735147347, 0.99):
        contact = ContactLaw.from_restitution(e)
        deck = write_deck(
            tmp_path, box, contact, np.array([[5.0, 5.0], [7.0, 5.0]]), np.zeros((2, 2)), n_steps=1
        )
        got = parse_deck(deck.input_path)
        # LAMMPS' hooke + damping velocity: m_eff x'' = -k x - eta x', m_eff = 1/2
        e_lmp = math.exp(-math.pi / math.sqrt(2 * got["k_n"] / got["eta_n"] ** 2 - 1))
        assert e_lmp == pytest.approx(e, rel=1e-12)


def test_bad_deck_input_is_refused(tmp_path):
    box = ShearBox(4, box_length=10.0)
    c = ContactLaw()
    pos = np.array([[1.0, 1.0], [3.0, 3.0], [5.0, 5.0], [7.0, 7.0]])
    with pytest.raises(ValueError, match="shape"):
        write_deck(tmp_path, box, c, pos[:3], np.zeros((3, 2)), n_steps=1)
    with pytest.raises(ValueError, match=r"\[0, L\)"):
        write_deck(tmp_path, box, c, pos + 5.0, np.zeros((4, 2)), n_steps=1)
    with pytest.raises(ValueError, match="dt"):
        write_deck(tmp_path, box, c, pos, np.zeros((4, 2)), n_steps=1, dt=1.0)
    with pytest.raises(ValueError, match="n_steps"):
        write_deck(tmp_path, box, c, pos, np.zeros((4, 2)), n_steps=-1)


def write_dump(path, frames):
    with open(path, "w") as fh:
        for step, L, xy, ids, x, v in frames:
            fh.write(f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{len(ids)}\n")
            fh.write("ITEM: BOX BOUNDS xy xz yz pp pp pp\n")
            fh.write(f"{min(0.0, xy)} {L + max(0.0, xy)} {xy}\n0 {L} 0\n-0.5 0.5 0\n")
            fh.write("ITEM: ATOMS id x y vx vy\n")
            for i, (a, b) in zip(ids, zip(x, v)):
                fh.write(f"{i} {a[0]!r} {a[1]!r} {b[0]!r} {b[1]!r}\n")


def test_dump_reader_undoes_triclinic_bounds_and_wraps_with_lees_edwards(tmp_path):
    L, xy = 10.0, -3.0
    ids = [3, 1, 2]
    x = [(1.0, 2.0), (9.5, 10.2), (-2.5, 5.0)]  # atom 1 just above the top; atom 2 tilted cell
    v = [(0.1, 0.0), (1.5, 0.2), (-0.3, 0.1)]
    write_dump(tmp_path / "d.txt", [(7, L, xy, ids, x, v)])
    (f,) = read_dump(tmp_path / "d.txt")
    s = xy % L
    assert f.step == 7
    assert f.box_length == L
    assert f.offset == pytest.approx(s)
    np.testing.assert_array_equal(f.ids, [1, 2, 3])
    # atom 1 leaves through the top: y -= L, x -= s, vx -= 2 (the Lees-Edwards jump)
    np.testing.assert_allclose(f.positions[0], [(9.5 - s) % L, 10.2 - L])
    np.testing.assert_allclose(f.velocities[0], [1.5 - 2.0, 0.2])
    np.testing.assert_allclose(f.positions[1], [-2.5 % L, 5.0])
    assert (f.positions >= 0).all()
    assert (f.positions < L).all()


def test_truncated_dump_drops_the_partial_frame(tmp_path):
    ids = [1, 2]
    x = [(1.0, 2.0), (3.0, 4.0)]
    v = [(0.0, 0.0), (0.0, 0.0)]
    p = tmp_path / "d.txt"
    write_dump(p, [(0, 10.0, 0.0, ids, x, v), (10, 10.0, 0.5, ids, x, v)])
    lines = p.read_text().splitlines()
    p.write_text("\n".join(lines[:-1]) + "\n")
    frames = read_dump(p)
    assert [f.step for f in frames] == [0]
    with pytest.raises(FileNotFoundError):
        read_dump(tmp_path / "missing")


@needs_lammps
def test_lammps_two_disk_collision_reproduces_our_restitution(tmp_path):
    contact = ContactLaw()
    box = ShearBox(2, box_length=20.0)
    dt = contact.contact_time / 100
    pos = np.array([[9.0, 10.0], [10.2, 10.0]])
    vel = np.array([[0.5, 0.0], [-0.5, 0.0]])
    deck = write_deck(tmp_path, box, contact, pos, vel, dt=dt, n_steps=1000, dump_every=1000)
    run_lammps(deck.input_path)
    last = read_dump(deck.dump_path)[-1]
    e = (last.velocities[1, 0] - last.velocities[0, 0]) / 1.0
    assert e == pytest.approx(contact.restitution, rel=0.01)
    assert e == pytest.approx(contact.restitution, rel=2e-3)


@needs_lammps
def _our_run(box, contact, dt, pos, vel, nsteps):
    """Our DEM from a given full-step state (offset 0), advanced nsteps; final velocities."""
    from shearband.dem import Simulation

    sim = Simulation.from_state(box, pos, vel, contact, dt)
    sim.advance(nsteps)
    return sim.frame().velocities


@needs_lammps
@pytest.mark.parametrize(("frac", "tol"), [(20, 3e-4), (100, 1e-4)])
def test_lammps_cross_boundary_collision_matches_our_dem(tmp_path, frac, tol):
    """A collision through the Lees-Edwards boundary (disk 1 near the top, disk 2's upper
    image moving at +U): LAMMPS and our DEM give the same outgoing velocities.  What is left
    is LAMMPS' half-step dashpot velocity, first order in dt (1.8e-4 at t_c/20, 2e-5 at
    t_c/100).  Without the deck's tilt lead (LAMMPS' forces see the previous step's tilt) the
    impact parameter differs by U dt and the velocities by 1.6e-3 at t_c/20."""
    contact = ContactLaw()
    box = ShearBox(2, box_length=20.0)
    dt = contact.contact_time / frac
    n = int(round(3.0 / dt))
    pos = np.array([[5.0, 19.3], [5.2, 0.45]])
    vel = np.array([[0.94, 0.2], [-0.98, -0.2]])
    ours = _our_run(box, contact, dt, pos, vel, n)
    assert np.abs(ours - vel).max() > 0.05  # they did collide
    deck = write_deck(tmp_path / "lead", box, contact, pos, vel, dt=dt, n_steps=n, dump_every=n)
    run_lammps(deck.input_path)
    theirs = read_dump(deck.dump_path, deck.tilt_lead)[-1].velocities
    np.testing.assert_allclose(theirs, ours, rtol=0, atol=tol)
    # momentum: the pair's total x-momentum changes by U per crossing only, here none
    np.testing.assert_allclose(theirs.sum(axis=0), vel.sum(axis=0), atol=1e-12)
    if frac == 20:  # the same deck without the lead (initial tilt 0) is clearly worse
        lag = write_deck(
            tmp_path / "lag",
            box,
            contact,
            pos,
            vel,
            dt=dt,
            n_steps=n,
            dump_every=n,
            offset=box.box_length - deck.tilt_lead,
        )
        run_lammps(lag.input_path)
        lagged = read_dump(lag.dump_path)[-1].velocities
        assert np.abs(lagged - ours).max() > 5 * np.abs(theirs - ours).max()


@needs_lammps
def test_lammps_shear_run_flips_by_hand_and_keeps_lees_edwards_offset(tmp_path):
    box = ShearBox(200, area_fraction=0.2)
    contact = ContactLaw()
    pos, vel = lattice_state(box, seed=3)
    n = 6000  # the tilt passes +L/2 at least once
    deck = write_deck(tmp_path, box, contact, pos, vel, n_steps=n, dump_every=500)
    out = run_lammps(deck.input_path)
    assert out["step"] == n
    assert 2.0 * n * deck.dt > box.box_length / 2
    frames = read_dump(deck.dump_path, deck.tilt_lead)
    assert frames[0].step == 0
    assert frames[-1].step == n
    np.testing.assert_allclose(frames[0].positions, pos, atol=1e-12)
    for f in frames:
        assert f.offset == pytest.approx((2.0 * f.step * deck.dt) % box.box_length, abs=1e-9)
        assert (f.positions >= 0).all()
        assert (f.positions < box.box_length).all()
    # no energy injection at the flips: the fluctuation energy (still heating up towards
    # the sheared steady state) grows smoothly; a 13 % kick at a flip (LAMMPS' own flip)
    # would add ~0.12 to one increment of log T
    temps = []
    for f in frames:
        V = f.velocities.copy()
        V[:, 0] -= box.eps * (f.positions[:, 1] - box.box_length / 2)
        temps.append((V**2).sum(axis=1).mean())
    increments = np.diff(np.log(temps))
    assert np.abs(np.diff(increments)).max() < 0.06


@needs_lammps
def test_lammps_dump_coarse_grains_like_our_trajectory_of_the_same_state(tmp_path):
    from shearband.coarse import coarse_grain, open_trajectory
    from shearband.dem import Simulation

    box = ShearBox(300, area_fraction=0.25)
    sim = Simulation(box, seed=4)
    sim.advance(3000)  # a sheared state with a non-zero Lees-Edwards offset
    ours = tmp_path / "ours.h5"
    sim.run(until_t=sim.t, snapshot_ts=[sim.t], path=ours, progress=False)
    st = sim.frame()
    assert st.offset > 1.0
    deck = write_deck(
        tmp_path / "lmp",
        box,
        sim.contact,
        st.positions,
        st.velocities,
        n_steps=0,
        dump_every=1,
        offset=st.offset,
    )
    run_lammps(deck.input_path)
    a = open_trajectory(ours)
    b = open_trajectory(deck.dump_path)
    sa, sb = a.frame(a.n_frames - 1), b.frame(0)
    assert sb.offset == pytest.approx(sa.offset, abs=1e-12)
    fa = coarse_grain(sa, grid=32)
    fb = coarse_grain(sb, grid=32)
    for name in ("nu", "u", "w", "theta"):
        np.testing.assert_allclose(fb[name].data, fa[name].data, rtol=0, atol=1e-12)


def test_export_lammps_command_writes_the_scenes_deck(tmp_path, tiny_scene_file):
    from shearband.cli import main
    from shearband.scenes import load_scene

    scene_path = tiny_scene_file
    assert main(["export-lammps", str(scene_path), "--out", str(tmp_path / "deck")]) == 0
    scene = load_scene(scene_path)
    got = parse_deck(tmp_path / "deck" / "in.shear")
    law, box = scene.contact_law(), scene.box()
    assert got["k_n"] == law.k_n
    assert got["eta_n"] == law.eta_n
    assert got["dt"] == scene.time_step()
    assert got["n_steps"] == round(scene.until_tau() / box.eps**2 / scene.time_step())
    L, pos, _ = read_data_file(tmp_path / "deck" / "data.shear")
    assert box.box_length == L
    assert pos.shape == (box.n, 2)


def test_deck_with_pressure_output_parses_and_reader_refuses_bad_files(tmp_path):
    from shearband.lammps import read_pressure

    box = ShearBox(100, area_fraction=0.2)
    pos, vel = lattice_state(box)
    deck = write_deck(tmp_path, box, ContactLaw(), pos, vel, n_steps=100, pressure_every=20)
    assert parse_deck(deck.input_path)["pressure_every"] == 20
    assert deck.pressure_path == tmp_path / "pressure.txt"
    plain = write_deck(tmp_path / "b", box, ContactLaw(), pos, vel, n_steps=100)
    assert parse_deck(plain.input_path)["pressure_every"] == 0
    assert plain.pressure_path is None
    with pytest.raises(ValueError, match="pressure_every = -1"):
        write_deck(tmp_path, box, ContactLaw(), pos, vel, n_steps=1, pressure_every=-1)
    with pytest.raises(FileNotFoundError, match="does not exist"):
        read_pressure(tmp_path / "missing.txt")
    (tmp_path / "bad.txt").write_text("# header\n0 1 2\n")
    with pytest.raises(ValueError, match="a row has 3 columns, expected 10"):
        read_pressure(tmp_path / "bad.txt")


@needs_lammps
def test_lammps_pressure_tensor_of_the_same_state_is_ours(tmp_path):
    """Same sheared state in both codes: the pressure tensors agree at the start to round-off
    (kinetic part about our profile + LAMMPS' pair virial, compressive positive), and stay
    close over the first hundred steps; LAMMPS' own temp/deform pressure differs in xx by
    (N m - 2 sum m V_x) / A (its streaming profile is zero at ylo, ours at L/2)."""
    from shearband.dem import Simulation
    from shearband.lammps import read_pressure

    box = ShearBox(256, area_fraction=0.35)
    sim = Simulation(box, seed=3, noise=0.1)
    sim.advance(5000)
    f = sim.frame()
    deck = write_deck(
        tmp_path, box, sim.contact, f.positions, f.velocities, dt=sim.dt, n_steps=100,
        pressure_every=20, offset=f.offset,
    )  # fmt: skip
    run_lammps(deck.input_path)
    pr = read_pressure(deck.pressure_path)
    assert list(pr["step"]) == [0, 20, 40, 60, 80, 100]
    A = box.box_length**2
    s = sim.stress_sums()
    ours = np.array([s[0] + s[3], s[1] + s[4], s[2] + s[5]]) / A
    theirs = np.array([pr["Pxx"][0], pr["Pxy"][0], pr["Pyy"][0]])
    np.testing.assert_allclose(theirs, ours, rtol=1e-8, atol=1e-12)
    np.testing.assert_allclose([pr["Cxx"][0], pr["Cyy"][0]], [s[3] / A, s[5] / A], rtol=1e-8)
    vx = f.velocities[:, 0] - box.eps * (f.positions[:, 1] - box.box_length / 2)
    assert pr["Dxx"][0] - pr["Pxx"][0] == pytest.approx((box.n - 2 * vx.sum()) / A, rel=1e-9)
    assert pr["Dxy"][0] == pytest.approx(pr["Pxy"][0], rel=1e-12)
    sim.advance(100)
    s = sim.stress_sums()
    later = np.array([s[0] + s[3], s[1] + s[4], s[2] + s[5]]) / A
    np.testing.assert_allclose([pr["Pxx"][-1], pr["Pxy"][-1], pr["Pyy"][-1]], later, rtol=0.05)
