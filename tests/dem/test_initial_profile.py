"""Profile starts (density, velocity and temperature of one layering mode)."""

import math

import numpy as np
import pytest

from shearband import ShearBox
from shearband.dem import Simulation
from shearband.dem.initial import LayerProfile, profile_state
from shearband.dem.kernels.modes import layering_mode_sums


def test_profile_start_has_the_prescribed_mode_amplitudes():
    n, L = 20000, 250.0
    prof = LayerProfile(
        mode=2, density=0.3 * np.exp(0.7j), velocity_x=0.05j, velocity_y=-0.03,
        temperature=-0.4, temperature_base=0.01,
    )  # fmt: skip
    pos, vel = profile_state(n, L, 5, prof)
    a = layering_mode_sums(pos, vel, L, 3)[1]  # mode 2
    # number: (1/N) sum e^{-i k (y - L/2)} = density / 2; momenta: <V_x> profile / 2 (at nu
    # weight 1 + Re(rho E)) to first order; energy: T_base Re(temperature E) + density T_base
    assert a[0] == pytest.approx(prof.density / 2, abs=0.01)
    assert a[1] == pytest.approx(prof.velocity_x / 2, abs=0.003)
    assert a[2] == pytest.approx(prof.velocity_y / 2, abs=0.003)
    e_expected = prof.temperature_base * (prof.temperature / 2 + prof.density / 2)
    assert a[3] == pytest.approx(e_expected, abs=0.001)


def test_profile_start_has_no_net_peculiar_momentum_and_the_base_temperature():
    n, L = 5000, 100.0
    pos, vel = profile_state(n, L, 1, LayerProfile(1, 0.2, 0.02j, 0, 0, 0.004))
    V = vel.copy()
    V[:, 0] -= 2.0 / L * (pos[:, 1] - L / 2)
    assert np.abs(V.mean(0)).max() < 1e-15
    assert 0.5 * np.mean((V**2).sum(1)) == pytest.approx(0.004 + 0.02**2 / 4, rel=0.05)


def test_profile_start_runs_in_the_dem_from_its_state():
    box = ShearBox(600, box_length=60.0)
    pos, vel = profile_state(box.n, box.box_length, 4, LayerProfile(1, 0.3, 0, 0, -0.3, 0.006))
    sim = Simulation.from_state(box, pos, vel)
    sim.advance(100)
    assert sim.initial == "given"
    assert math.isfinite(sim.diagnostics()["temperature"])


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        (dict(mode=0), "mode"),
        (dict(density=1.2), "density"),
        (dict(temperature=-1.0), "temperature"),
        (dict(temperature_base=0.0), "temperature_base"),
        (dict(velocity_x=float("nan")), "velocity_x"),
    ],
)
def test_profile_refuses_bad_values_naming_them(kw, match):
    with pytest.raises(ValueError, match=match):
        LayerProfile(**kw)


def test_profile_round_trips_through_a_dict():
    p = LayerProfile(3, 0.1 + 0.2j, 0.01j, -0.02, 0.3, 0.002)
    assert LayerProfile.from_dict(p.to_dict()) == p
