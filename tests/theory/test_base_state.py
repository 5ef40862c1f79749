"""The uniform shear state: energy balance, eps scaling, paper cases."""

import math

import pytest

from shearband.params import ContactLaw
from shearband.theory.base_state import BaseState

E_DEM = ContactLaw.from_u_units(500.0, 1.0).restitution


@pytest.mark.parametrize("dissipation", ["paper", "enskog"])
@pytest.mark.parametrize("nu0", [0.05, 0.18, 0.268, 0.5, 0.69])
def test_base_state_energy_residual_below_1e_12(nu0, dissipation):
    assert abs(BaseState(nu0, E_DEM, 2 / 189, dissipation).energy_residual()) < 1e-12


def test_theta0_over_eps_squared_is_independent_of_eps():
    t = [BaseState(0.26, 0.8, eps).theta0 / eps**2 for eps in (1e-3, 2 / 189, 0.1, 0.5)]
    assert max(t) - min(t) <= 1e-14 * max(t)


def test_dem_restitution_is_about_0_905():
    assert pytest.approx(math.exp(-math.pi / math.sqrt(999)), rel=1e-14) == E_DEM


def test_enskog_base_temperature_is_half_the_printed_one():
    a = BaseState(0.18, E_DEM, 2 / 189)
    b = BaseState(0.18, E_DEM, 2 / 189, "enskog")
    assert b.theta0 == pytest.approx(a.theta0 / 2, rel=1e-14)


def test_enskog_base_temperature_matches_dem_measurement_of_theory_md():
    # docs/findings.md (section 2): DEM of the L = 189 case gives <|V|^2>/2 = 3.92e-4 U^2
    # +- 0.02e-4, i.e. theta = 8 * 3.92e-4 in paper units; the printed Eq. (chi) is 2x hotter.
    dem = 8 * 3.92e-4
    assert BaseState(0.18, E_DEM, 2 / 189, "enskog").theta0 == pytest.approx(dem, rel=0.05)
    assert BaseState(0.18, E_DEM, 2 / 189, "paper").theta0 / dem > 1.8


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"nu0": 0.0}, "nu0"),
        ({"nu0": 0.7}, "nu0"),
        ({"nu0": -0.1}, "nu0"),
        ({"restitution": 1.0}, "restitution"),
        ({"restitution": 0.0}, "restitution"),
        ({"eps": 0.0}, "eps"),
        ({"eps": -0.01}, "eps"),
    ],
)
def test_base_state_rejects_bad_input_naming_the_parameter(kwargs, name):
    args = {"nu0": 0.2, "restitution": 0.9, "eps": 0.01} | kwargs
    with pytest.raises(ValueError, match=name):
        BaseState(**args)
