"""One description of a DEM run: SimulationConfig from plain values, and the run it starts."""

import numpy as np
import pytest

from shearband.dem import Simulation
from shearband.dem.config import SimulationConfig
from shearband.params import ContactLaw, ShearBox


def _config():
    return SimulationConfig(
        ShearBox(64, area_fraction=0.2), ContactLaw.from_restitution(0.8), seed=7,
        initial="seeded", seed_amplitude=0.2, seed_mode=2, noise=0.1, skin=0.2,
    )  # fmt: skip


def test_from_mapping_inverts_to_dict():
    cfg = _config()
    assert SimulationConfig.from_mapping(cfg.to_dict()) == cfg


def test_from_mapping_takes_the_box_and_law_by_their_physical_names():
    cfg = SimulationConfig.from_mapping({"n": 64, "area_fraction": 0.2, "restitution": 0.8})
    assert cfg.box == ShearBox(64, area_fraction=0.2)
    assert cfg.contact == ContactLaw.from_restitution(0.8)
    assert cfg == SimulationConfig(
        ShearBox(64, area_fraction=0.2), ContactLaw.from_restitution(0.8)
    )
    assert SimulationConfig.from_mapping({"n": 64, "box_length": 20.0}).contact == ContactLaw()


@pytest.mark.parametrize(
    ("mapping", "match"),
    [
        ({"n": 64, "box_length": 20.0, "until_tau": 1.0}, r"until_tau: not a DEM parameter"),
        ({"box_length": 20.0}, r"n \(the number of disks\) is missing"),
        ({"n": 64, "box_length": 20.0, "restitution": 0.9, "k_n": 2000.0}, r"either restitution"),
        ({"n": 64, "box_length": 20.0, "seed": -1}, r"seed = -1 is outside the valid range"),
        ({"n": 64, "box_length": 20.0, "area_fraction": 0.2}, r"exactly one of box_length"),
    ],
)
def test_from_mapping_refuses_what_is_not_a_valid_parameter(mapping, match):
    with pytest.raises(ValueError, match=match):
        SimulationConfig.from_mapping(mapping)


def test_from_config_starts_the_same_run_bit_for_bit():
    cfg = _config()
    a = Simulation(cfg.box, cfg.contact, seed=7, initial="seeded", seed_amplitude=0.2,
                   seed_mode=2, noise=0.1, skin=0.2)  # fmt: skip
    b = Simulation.from_config(cfg)
    assert b.config == a.config == cfg
    a.advance(50)
    b.advance(50)
    fa, fb = a.frame(), b.frame()
    assert np.array_equal(fa.positions, fb.positions)
    assert np.array_equal(fa.velocities, fb.velocities)
    c = Simulation.from_config(cfg.replace(seed=8))
    assert not np.array_equal(c.frame().positions, Simulation.from_config(cfg).frame().positions)
