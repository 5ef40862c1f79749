"""Measured closures: fits, exact derivatives, and the theory driven by them."""

from __future__ import annotations

import math

import numpy as np
import pytest

from shearband.io import write_json
from shearband.theory import BaseState, compute_coefficients
from shearband.theory.closures import Closures
from shearband.theory.equations1d import SpectralDerivative, layering_rate
from shearband.theory.landau import _contour_taylor
from shearband.theory.linear import linear_matrix
from shearband.theory.measured_closures import (
    MeasuredClosures,
    RatioFit,
    fit_ratio,
    measured_closures_from_doc,
)

E = 0.905


def _fit(what, coef, lo=0.05, hi=0.6):
    nu = np.linspace(lo, hi, 6)
    return RatioFit(what, tuple(coef), tuple(nu), tuple(np.polyval(coef[::-1], nu)),
                    (0.01,) * 6, 0.0, 6 - len(coef))  # fmt: skip


def _closures(p=(1.0,), eta=(1.0,), chi=(1.0,)):
    return MeasuredClosures(
        E, "measured", _fit("pressure", p), _fit("viscosity", eta), _fit("cooling", chi)
    )


def test_unit_ratios_reproduce_table_one_with_the_enskog_dissipation():
    mc = _closures()
    a = compute_coefficients(0.3, E, 2 / 120, closures=mc, kelvin=False)
    b = compute_coefficients(0.3, E, 2 / 120, dissipation="enskog", kelvin=False)
    assert a.dissipation == "measured"
    assert b.dissipation == "enskog"
    for k in ("sigma_c", "q_c", "D", "beta_bar", "gamma_bar", "theta0"):
        assert getattr(a, k) == pytest.approx(getattr(b, k), rel=1e-12, abs=1e-15), k
    assert a.regime == b.regime


def test_base_temperature_scales_with_the_viscosity_and_inverse_cooling_ratios():
    """T_0 = eta / (2 C nu^2 g): a viscosity ratio 1.2 and a cooling ratio 0.8 give 1.5."""
    ref = BaseState(0.25, E, 0.01, "enskog").T0
    mc = _closures(eta=(1.2,), chi=(0.8,))
    got = BaseState(0.25, E, 0.01, "measured", closure_model=mc).T0
    assert got == pytest.approx(1.5 * ref, rel=1e-13)


@pytest.mark.parametrize("nu", [0.1, 0.33, 0.55])
def test_measured_derivatives_are_exact(nu):
    mc = _closures(p=(0.9, 0.4, -0.3), eta=(1.1, -0.5, 0.7), chi=(1.02, 0.3, -0.2))
    h = 1e-20
    for f, df in (
        (mc.pressure, mc.pressure_derivative),
        (mc.shear_viscosity, mc.shear_viscosity_derivative),
        (mc.cooling_coefficient, mc.cooling_coefficient_derivative),
    ):
        complex_step = f(nu + 1j * h).imag / h  # analytic in nu: exact to round-off
        assert df(nu) == pytest.approx(complex_step, rel=1e-12)
    p, xi, eta, *_ = mc.transport(nu)
    assert p == pytest.approx(mc.pressure(nu), rel=1e-14)
    assert eta == pytest.approx(mc.shear_viscosity(nu), rel=1e-14)
    assert xi == Closures(E).bulk_viscosity(nu)  # theoretical


def test_linear_matrix_with_measured_closures_is_the_jacobian_of_the_nonlinear_equations():
    mc = _closures(p=(0.9, 0.4, -0.3), eta=(1.1, -0.5, 0.7), chi=(1.02, 0.3, -0.2))
    base = BaseState(0.3, E, 0.02, "measured", closure_model=mc)
    k = 2 * math.pi / base.box_length
    ddy = SpectralDerivative(16, base.box_length)
    y = np.arange(16) * base.box_length / 16
    u0 = np.array([0.3, 0.0, 0.0, base.theta0])[:, None]
    wave = np.exp(1j * k * y)
    M = linear_matrix(base, 0.0, k)
    for j in range(4):
        v = np.zeros(4)
        v[j] = 1e-3 * (base.theta0 if j == 3 else 1.0)
        d1 = _contour_taylor(
            lambda r, v=v: layering_rate(u0 + r * v[:, None] * wave, mc, base.eps, ddy), 1, 1e-2, 16
        )
        col = np.mean(d1 * np.conj(wave), axis=-1)
        np.testing.assert_allclose(col, M @ v, rtol=1e-9, atol=1e-12 * np.abs(M @ v).max())
    assert abs(base.energy_residual()) < 1e-12


def test_fit_recovers_a_polynomial_and_its_chi2_counts_the_noise():
    nu = np.linspace(0.05, 0.6, 12)
    true = 1.0 + 0.3 * nu - 0.5 * nu**2
    f = fit_ratio(nu, true, np.full(12, 1e-3), 2, "pressure")
    np.testing.assert_allclose(f.coefficients, [1.0, 0.3, -0.5], atol=1e-10)
    assert f.chi2 < 1e-12
    assert f.dof == 9
    rng = np.random.default_rng(1)
    chi2 = [
        fit_ratio(nu, true + rng.normal(0, 1e-3, 12), np.full(12, 1e-3), 2).chi2 for _ in range(200)
    ]
    assert np.mean(chi2) == pytest.approx(9.0, rel=0.15)  # E[chi2] = dof


def test_bad_fits_and_bad_rheology_files_are_refused(tmp_path):
    with pytest.raises(ValueError, match="degree = 3 is outside the valid range"):
        fit_ratio([0.1, 0.2, 0.3], [1, 1, 1], [0.1, 0.1, 0.1], 3)
    with pytest.raises(ValueError, match="every error must be > 0"):
        fit_ratio([0.1, 0.2, 0.3], [1, 1, 1], [0.1, 0.0, 0.1], 1)
    with pytest.raises(FileNotFoundError, match=r"rheology file .* does not exist"):
        MeasuredClosures.from_rheology(tmp_path / "missing.json")
    write_json(tmp_path / "other.json", {"kind": "something else"})
    with pytest.raises(ValueError, match="is not a shearband rheology JSON file"):
        MeasuredClosures.from_rheology(tmp_path / "other.json")
    write_json(tmp_path / "short.json", {"kind": "shearband rheology", "parameters": {}})
    with pytest.raises(ValueError, match="lacks the reduced closures"):
        MeasuredClosures.from_rheology(tmp_path / "short.json")


def _synthetic_doc(ratios, nus=(0.1, 0.2, 0.3, 0.4, 0.5)):
    """A rheology document whose reduced functions are Table I times given ratios."""
    t = Closures(E, "enskog")
    pts = []
    for nu in nus:
        rp, re, rc = (r(nu) for r in ratios)
        pts.append({
            "area_fraction": nu,
            "reduced": {
                "p": [rp * float(t.pressure(nu)), 1e-3],
                "eta": [re * float(t.shear_viscosity(nu)), 1e-3],
                "chi_coefficient": [rc * t.chi_theta_coefficient, 1e-3],
            },
        })  # fmt: skip
    return {"kind": "shearband rheology", "parameters": {"restitution": E}, "points": pts}


def test_from_rheology_fits_the_ratios_and_refuses_base_states_outside_the_data(tmp_path):
    ratios = (lambda nu: 1 + 0.1 * nu, lambda nu: 0.9 + 0.2 * nu**2, lambda nu: 1.05 - 0.1 * nu)
    write_json(tmp_path / "r.json", _synthetic_doc(ratios))
    mc = MeasuredClosures.from_rheology(tmp_path / "r.json")
    assert isinstance(mc, MeasuredClosures)
    assert mc.source.endswith("r.json")
    for nu in (0.12, 0.33, 0.48):
        assert mc.pressure(nu) / Closures(E).pressure(nu) == pytest.approx(ratios[0](nu), rel=1e-9)
        assert mc.cooling_coefficient(nu) == pytest.approx(
            ratios[2](nu) * Closures(E, "enskog").chi_theta_coefficient, rel=1e-9
        )
    d = mc.describe()
    assert set(d["fits"]) == {"pressure", "viscosity", "cooling"}
    assert "heat_conductivity" in d["theoretical"]
    with pytest.raises(ValueError, match=r"nu0 = 0.6 is outside the measured range \[0.1, 0.5\]"):
        compute_coefficients(0.6, E, 0.01, closures=mc, kelvin=False)
    with pytest.raises(ValueError, match=r"restitution = 0.8 differs from that of the closures"):
        compute_coefficients(0.3, 0.8, 0.01, closures=mc, kelvin=False)
    with pytest.raises(TypeError, match="nu-dependent cooling coefficient"):
        _ = mc.chi_theta_coefficient


def test_measured_closures_reach_the_tdgl_record():
    mc = measured_closures_from_doc(
        _synthetic_doc((lambda nu: 1.0, lambda nu: 1.1, lambda nu: 0.95)), 1
    )
    rec = compute_coefficients(0.3, E, 2 / 150, closures=mc, kelvin=False)
    d = rec.to_tdgl_dict()
    assert d["dissipation"] == "measured"
    ref = compute_coefficients(0.3, E, 2 / 150, dissipation="enskog", kelvin=False)
    assert rec.theta0 == pytest.approx(ref.theta0 * 1.1 / 0.95, rel=1e-9)
