"""Table I, Eq. (radial) and Eq. (chi): hand values, exact derivatives, input checks."""

import math

import numpy as np
import pytest

from shearband.theory.closures import (
    Closures,
    nu2g,
    nu2g_derivative,
    radial_distribution,
    radial_distribution_derivative,
)


def test_radial_distribution_matches_hand_value():
    # nu = 0.2: (1 - 1.4/16) / 0.8^2 = 0.9125 / 0.64
    assert radial_distribution(0.2) == pytest.approx(1.42578125, rel=1e-15)
    # nu = 0.5: (1 - 3.5/16) / 0.25 = 0.78125 / 0.25
    assert radial_distribution(0.5) == pytest.approx(3.125, rel=1e-15)


@pytest.mark.parametrize("nu", [0.7, 0.75, -0.1])
def test_radial_distribution_refuses_nu_outside_validity(nu):
    with pytest.raises(ValueError, match=r"0.7"):
        radial_distribution(nu)


def test_closures_match_table_one_at_hand_computed_points():
    e = 0.9
    c = Closures(e)
    nu = 0.2
    g = 1.42578125
    # p = nu [1 + (1+e) nu g] / 2 = 0.1 * (1 + 1.9 * 0.2 * 1.42578125)
    assert c.pressure(nu) == pytest.approx(0.1 * (1 + 0.541796875), rel=1e-14)
    # xi = (1+e) nu^2 g / sqrt(2 pi) = 1.9 * 0.04 * 1.42578125 / 2.5066282746
    assert c.bulk_viscosity(nu) == pytest.approx(0.108359375 / 2.5066282746310002, rel=1e-12)
    # eta: sqrt(pi/2) [1/(g (7-3e)) + (1+e)(3e+1)/(4(7-3e)) nu
    #                  + ((1+e)(3e-1)/(8(7-3e)) + 1/pi)(1+e) nu^2 g]
    a = 1 / (g * 4.3)
    b = 1.9 * 3.7 / (4 * 4.3) * 0.2
    cc = (1.9 * 1.7 / (8 * 4.3) + 1 / math.pi) * 1.9 * 0.04 * g
    assert c.shear_viscosity(nu) == pytest.approx(1.2533141373155 * (a + b + cc), rel=1e-12)
    # kappa: sqrt(2 pi) [1/(g (1+e)(19-15e)) + 3(2e^2+e+1)/(8(19-15e)) nu
    #                    + (9(1+e)(2e-1)/(32(19-15e)) + 1/(4 pi))(1+e) nu^2 g]
    a = 1 / (g * 1.9 * 5.5)
    b = 3 * 3.52 / (8 * 5.5) * 0.2
    cc = (9 * 1.9 * 0.8 / (32 * 5.5) + 1 / (4 * math.pi)) * 1.9 * 0.04 * g
    assert c.heat_conductivity(nu) == pytest.approx(2.5066282746310002 * (a + b + cc), rel=1e-12)
    # lambda = -sqrt(pi/2) 3e(1-e)/(16(19-15e)) [4/(nu g) + 3(1+e)] d(nu^2 g)/dnu
    gp = -7 / 16 / 0.8**2 + 2 * 0.9125 / 0.8**3  # product rule on (1 - 7nu/16)(1 - nu)^-2
    dn2g = 2 * 0.2 * g + 0.04 * gp
    lam = -1.2533141373155 * 3 * 0.9 * 0.1 / (16 * 5.5) * (4 / (0.2 * g) + 5.7) * dn2g
    assert c.density_heat_coefficient(nu) == pytest.approx(lam, rel=1e-12)
    # chi = (1-e^2)/(4 sqrt(2 pi)) nu^2 g theta^(1/2) [4 theta - 3 sqrt(pi/2) theta^(1/2) div v]
    th, dv = 0.004, 0.01
    chi = (
        0.19
        / (4 * 2.5066282746310002)
        * 0.04
        * g
        * th**0.5
        * (4 * th - 3 * 1.2533141373155 * th**0.5 * dv)
    )
    assert c.dissipation_rate(nu, th, dv) == pytest.approx(chi, rel=1e-12)


def test_transport_bundle_equals_individual_functions():
    c = Closures(0.8)
    nu = np.linspace(0.05, 0.65, 7)
    p, xi, eta, kap, lam, n2g = c.transport(nu)
    np.testing.assert_allclose(p, c.pressure(nu), rtol=1e-14)
    np.testing.assert_allclose(xi, c.bulk_viscosity(nu), rtol=1e-14)
    np.testing.assert_allclose(eta, c.shear_viscosity(nu), rtol=1e-14)
    np.testing.assert_allclose(kap, c.heat_conductivity(nu), rtol=1e-14)
    np.testing.assert_allclose(lam, c.density_heat_coefficient(nu), rtol=1e-14)
    np.testing.assert_allclose(n2g, nu2g(nu), rtol=1e-14)


@pytest.mark.parametrize("nu", [0.05, 0.3, 0.6])
def test_exact_derivatives_match_complex_step(nu):
    c = Closures(0.7)
    h = 1e-30
    pairs = [
        (radial_distribution, radial_distribution_derivative),
        (nu2g, nu2g_derivative),
        (c.pressure, c.pressure_derivative),
        (c.bulk_viscosity, c.bulk_viscosity_derivative),
        (c.shear_viscosity, c.shear_viscosity_derivative),
        (c.heat_conductivity, c.heat_conductivity_derivative),
    ]
    for f, df in pairs:
        assert df(nu) == pytest.approx(f(nu + 1j * h).imag / h, rel=1e-13)


def test_enskog_option_doubles_both_terms_of_chi():
    p, en = Closures(0.9), Closures(0.9, "enskog")
    assert en.dissipation_rate(0.3, 0.01, 0.02) == pytest.approx(
        2 * p.dissipation_rate(0.3, 0.01, 0.02), rel=1e-15
    )
    # Enskog leading term sqrt(2/pi) (1-e^2) nu^2 g theta^(3/2)
    assert en.chi_theta_coefficient == pytest.approx(math.sqrt(2 / math.pi) * 0.19, rel=1e-14)


@pytest.mark.parametrize("e", [0.0, 1.0, 1.2, -0.1])
def test_closures_refuse_restitution_outside_unit_interval(e):
    with pytest.raises(ValueError, match="restitution"):
        Closures(e)


def test_closures_refuse_unknown_dissipation_model():
    with pytest.raises(ValueError, match="dissipation"):
        Closures(0.9, "lun")
