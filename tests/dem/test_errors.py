"""Every invalid DEM parameter raises an error naming the parameter, value and range."""

import math

import numpy as np
import pytest

from shearband import ContactLaw, ShearBox
from shearband.dem import Simulation
from shearband.dem.initial import insert_positions

BOX = ShearBox(64, area_fraction=0.2)
TC = ContactLaw().contact_time


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"dt": TC / 5}, r"dt = .* outside the valid range \(0, "),
        ({"dt": 0.0}, r"dt = 0.0 is outside the valid range \(0, "),
        ({"dt": -1e-3}, r"dt = .* outside"),
        ({"dt": math.nan}, r"dt must be finite"),
        ({"dt": math.inf}, r"dt must be finite"),
        ({"seed": -1}, r"seed = -1 is outside the valid range \[0, 9223372036854775807\]"),
        ({"initial": "lattice"}, r"initial = 'lattice' is not one of"),
        ({"seed_amplitude": 0.2}, r"seed_amplitude = 0.2 needs initial='seeded'"),
        ({"initial": "seeded", "seed_amplitude": 1.0}, r"seed_amplitude = 1.0 is outside"),
        ({"initial": "seeded", "seed_amplitude": math.nan}, r"seed_amplitude must be finite"),
        ({"initial": "seeded", "seed_mode": 0}, r"seed_mode = 0 is outside the valid range"),
        ({"initial": "seeded", "seed_mode": 100}, r"seed_mode = 100 is outside"),
        ({"noise": -0.1}, r"noise = -0.1 is outside the valid range \[0, inf\)"),
        ({"threads": 0}, r"threads = 0 is outside the valid range \[1, "),
        ({"skin": 0.0}, r"skin = 0.0 is outside the valid range \(0, 1\]"),
        ({"skin": 1.5}, r"skin = 1.5 is outside"),
        ({"reorder_every": -5}, r"reorder_every = -5 is outside"),
        ({"shear_velocity": -2.0}, r"shear_velocity = -2.0 is outside"),
        ({"overlap_bound": 1.0}, r"overlap_bound = 1.0 is outside the valid range \(0, 1\)"),
    ],
)
def test_invalid_simulation_parameter_is_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        Simulation(BOX, **kwargs)


@pytest.mark.parametrize(
    ("kwargs", "exc"),
    [
        ({"box": (64, 0.2)}, TypeError),
        ({"box": BOX, "contact": {"k_n": 1}}, TypeError),
        ({"box": BOX, "seed": 1.5}, TypeError),
        ({"box": BOX, "threads": "2"}, TypeError),
    ],
)
def test_wrong_parameter_types_are_type_errors(kwargs, exc):
    with pytest.raises(exc):
        Simulation(**kwargs)


def test_skin_too_large_for_a_small_box_is_refused():
    with pytest.raises(ValueError, match=r"skin = 0.5 is too large for box_length"):
        Simulation(ShearBox(4, box_length=4.2), skin=0.5)


def test_contact_law_errors_reach_the_simulation():
    for bad in ({"k_n": 0.0}, {"k_n": -1.0}, {"eta_n": -0.1}, {"k_n": 1.0, "eta_n": 2.0}):
        with pytest.raises(ValueError):  # noqa: PT011
            Simulation(BOX, ContactLaw(**bad))


def test_box_errors():
    with pytest.raises(ValueError, match="n = 1 is outside"):
        ShearBox(1, area_fraction=0.1)
    with pytest.raises(ValueError, match="box_length"):
        ShearBox(100, box_length=5.0)  # cannot hold 100 disks
    with pytest.raises(ValueError, match="area_fraction must be finite"):
        ShearBox(100, area_fraction=math.nan)


def test_area_fraction_beyond_random_insertion_is_refused_clearly():
    with pytest.raises(ValueError, match=r"area_fraction = 0.6 is outside the range \(0, 0.52\]"):
        Simulation(ShearBox(400, area_fraction=0.6))
    with pytest.raises(ValueError, match=r"seed_amplitude\|\) = 0.6"):
        Simulation(ShearBox(400, area_fraction=0.4), initial="seeded", seed_amplitude=0.5)


def test_random_insertion_reaches_area_fraction_one_half():
    L = math.sqrt(2048 * math.pi / 4 / 0.5)
    x, y = insert_positions(2048, L, seed=1)
    d2 = (x[:, None] - x[None]) ** 2
    dx = np.abs(x[:, None] - x[None])
    dx = np.minimum(dx, L - dx)
    dy = np.abs(y[:, None] - y[None])
    dy = np.minimum(dy, L - dy)
    d2 = dx**2 + dy**2
    np.fill_diagonal(d2, np.inf)
    assert d2.min() >= 1.0


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"until_t": 1.0, "until_tau": 0.1}, "at most one of until_tau and until_t"),
        ({"snapshot_ts": [1.0], "snapshot_taus": [0.1]}, "at most one of snapshot_taus"),
        ({}, "give until_tau, until_t or snapshot times"),
        ({"until_t": -1.0}, r"until_t = -1.0 is outside the valid range \[0, inf\)"),
        ({"until_tau": math.nan}, "until_tau must be finite"),
        ({"snapshot_ts": [-2.0], "path": "x.h5"}, r"snapshot_ts = -2.0 is outside"),
        ({"snapshot_ts": [1.0]}, "path is required"),
        ({"snapshot_ts": [1.0], "samples": 0, "path": "x.h5"}, r"samples = 0 is outside"),
        ({"snapshot_ts": [1.0], "sample_every": 0, "path": "x.h5"}, "sample_every = 0"),
        (
            {"snapshot_ts": [1.0, 1.01], "samples": 10, "sample_every": 5, "path": "x.h5"},
            "snapshot groups overlap",
        ),
        ({"until_t": 1.0, "checkpoint_every_s": -1.0}, "checkpoint_every_s = -1.0"),
    ],
)
def test_invalid_run_arguments_are_refused(kwargs, match, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    sim = Simulation(BOX, threads=1)
    with pytest.raises(ValueError, match=match):
        sim.run(progress=False, **kwargs)


def test_snapshot_before_current_time_is_refused(tmp_path):
    sim = Simulation(BOX, threads=1)
    sim.advance(100)
    with pytest.raises(ValueError, match="lies before the current step 100"):
        sim.run(snapshot_ts=[0.0], path=tmp_path / "t.h5", progress=False)


def test_coincident_disks_in_a_given_state_are_refused_naming_the_pair():
    # used to be a ZeroDivisionError inside the force kernel
    box = ShearBox(10, box_length=20.0)
    rng = np.random.default_rng(0)
    pos = np.column_stack([np.arange(10) * 2.0 + 0.5, rng.uniform(0, 20.0, 10)])
    pos[7] = pos[3]
    vel = np.zeros((10, 2))
    with pytest.raises(ValueError, match="disks 3 and 7 coincide"):
        Simulation.from_state(box, pos, vel)
    pos[7, 0] += 0.5  # a deep overlap is refused as well, naming the pair
    with pytest.raises(ValueError, match=r"disks 3 and 7 overlap by 0.5 d .*overlap_bound"):
        Simulation.from_state(box, pos, vel)
    pos[7, 0] += 0.3  # overlap 0.2 < overlap_bound: a valid (if violent) start
    assert Simulation.from_state(box, pos, vel).diagnostics()["n_contacts"] == 1
