"""The coefficient scan of ``shearband coeffs --scan`` and its regime boundaries."""

import pytest

from shearband.theory.amplitude import compute_coefficients
from shearband.theory.scan import regime_boundaries, scan_coefficients


def test_regime_boundaries_interpolate_each_sign_change_linearly():
    scan = {
        "nu0": [0.1, 0.2, 0.3],
        "sigma_c": [-1.0, 3.0, 1.0],  # - to + at 0.1 + 0.1 * 1/4
        "beta_bar": [2.0, 1.0, -1.0],  # + to - at 0.2 + 0.1 * 1/2
        "gamma_bar": [1.0, 1.0, 1.0],  # none
    }
    got = regime_boundaries(scan)
    assert [(k, how) for _, k, how in got] == [("sigma_c", "- to +"), ("beta_bar", "+ to -")]
    assert [x for x, _, _ in got] == pytest.approx([0.125, 0.25])


def test_scan_holds_the_coefficients_of_each_area_fraction():
    e, eps = 0.9, 2.0 / 189.0
    scan = scan_coefficients([0.18, 0.3], e, eps)
    assert scan["nu0"] == [0.18, 0.3]
    for i, nu in enumerate(scan["nu0"]):
        rec = compute_coefficients(nu, e, eps, kelvin=False)
        assert scan["sigma_c"][i] == rec.sigma_c
        assert scan["beta_bar"][i] == rec.beta_bar
        assert scan["gamma_bar"][i] == rec.gamma_bar
        assert scan["regime"][i] == rec.regime
