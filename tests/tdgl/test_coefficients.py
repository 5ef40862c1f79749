"""TDGLCoefficients: record round trip, interpolation, validation."""

import json

import numpy as np
import pytest

from shearband.tdgl import TDGLCoefficients, TimeCoefficient, UnboundedEquationError


def _record():
    return {
        "sigma_c": 0.8,
        "q_c": 3.1,
        "D": 0.4,
        "beta_bar": [-1.0, 0.25],
        "gamma_bar": -0.5,
        "eps": 2 / 189,
        "nu0": 0.18,
        "restitution": 0.905,
        "regime": "supercritical",
        "tau_table": [0.0, 0.5, 2.0],
        "D1_table": [0.6, 0.3, 0.1],
        "D2_table": [0.2, 0.1, 0.0],
        "eigenvector": {"nu": [1.0, 0.0], "u": [0.0, 0.3], "w": [0.1, -0.2], "theta": [0.5, 0]},
        "source": "theory",
        "dissipation": "paper",
    }


class _FakeTheory:
    def to_tdgl_dict(self):
        return _record()


def test_record_json_round_trip_is_exact_including_complex(tmp_path):
    c = TDGLCoefficients.from_theory(_FakeTheory())
    assert c.beta_bar == complex(-1.0, 0.25)
    path = tmp_path / "c.json"
    c.to_json(path)
    back = TDGLCoefficients.from_json(path)
    assert back == c
    d = json.loads(path.read_text())
    assert d["beta_bar"] == [-1.0, 0.25]
    assert d["eigenvector"]["u"] == [0.0, 0.3]
    # a theory record's Taylor tables are diagnostics: the operator is the Lees-Edwards one
    assert d["kelvin"] == "quadratic"
    assert c.D1.is_zero
    assert c.D2.is_zero
    assert d["taylor_D1_table"] == [0.6, 0.3, 0.1]
    assert d["D1_table"] == [0.0]


def test_user_record_with_tables_keeps_the_paper_form_and_round_trips(tmp_path):
    rec = dict(_record(), source="user")
    c = TDGLCoefficients.from_dict(rec)
    assert c.kelvin == "none"
    assert c.D1(0.5) == pytest.approx(0.3)
    back = TDGLCoefficients.from_dict(json.loads(c.to_json()))
    assert back == c
    assert json.loads(c.to_json())["D1_table"] == [0.6, 0.3, 0.1]


def test_theory_tables_are_refused_as_the_operator_with_the_reason():
    with pytest.raises(ValueError, match="indefinite"):
        TDGLCoefficients.from_dict(dict(_record(), kelvin="none"))
    with pytest.raises(ValueError, match="Taylor-matched"):
        TDGLCoefficients(sigma_c=1, D=1, beta_bar=-1, kelvin="taylor", eps=2.0 / 189.0)
    with pytest.raises(ValueError, match="replaces the paper's D1, D2"):
        TDGLCoefficients(sigma_c=1, D=1, beta_bar=-1, D1=0.2, kelvin="quadratic", eps=2.0 / 189.0)
    with pytest.raises(ValueError, match="not one of"):
        TDGLCoefficients(sigma_c=1, D=1, beta_bar=-1, kelvin="lab", eps=2.0 / 189.0)


def test_expression_coefficients_round_trip_through_json():
    c = TDGLCoefficients(
        sigma_c=1, D=1, beta_bar=-1, D1="0.5*exp(-tau)", D2=0.1, eps=2.0 / 189.0, kelvin="none"
    )
    back = TDGLCoefficients.from_dict(json.loads(c.to_json()))
    assert back.D1 == c.D1
    assert back.D2(3.0) == pytest.approx(0.1)


def test_table_is_linear_between_nodes_and_constant_beyond_ends():
    f = TimeCoefficient.table([0.0, 1.0, 3.0], [1.0, 3.0, 2.0])
    assert f(0.5) == pytest.approx(2.0)
    assert f(2.0) == pytest.approx(2.5)
    assert f(-1.0) == 1.0
    assert f(10.0) == 2.0
    # exact integral of the piecewise-linear function incl. the constant extensions
    assert f.integral(-1.0, 4.0) == pytest.approx(1.0 + 2.0 + 5.0 + 2.0)
    assert f.integral(0.25, 0.75) == pytest.approx(1.0)


def test_expression_integral_is_closed_form_and_matches_quadrature():
    f = TimeCoefficient.expression("0.3*exp(-tau/2) + sin(tau)**2")
    from scipy.integrate import quad

    ref = quad(lambda s: 0.3 * np.exp(-s / 2) + np.sin(s) ** 2, 0.2, 1.7, epsabs=1e-14)[0]
    assert f.integral(0.2, 1.7) == pytest.approx(ref, rel=1e-13)
    g = TimeCoefficient.from_callable(lambda s: 0.3 * np.exp(-s / 2) + np.sin(s) ** 2)
    assert g.integral(0.2, 1.7) == pytest.approx(ref, rel=1e-12)


def test_cubic_with_positive_beta_is_refused_unless_allowed():
    c = TDGLCoefficients(sigma_c=1, D=1, beta_bar=0.5, eps=2.0 / 189.0, kelvin="none")
    with pytest.raises(UnboundedEquationError, match="beta_bar"):
        c.check_bounded(3)
    c.check_bounded(3, allow_unbounded=True)


def test_quintic_with_nonnegative_gamma_and_positive_beta_is_refused():
    for gamma in (0.0, 0.3):
        c = TDGLCoefficients(
            sigma_c=1, D=1, beta_bar=0.5, gamma_bar=gamma, eps=2.0 / 189.0, kelvin="none"
        )
        with pytest.raises(UnboundedEquationError, match="gamma_bar"):
            c.check_bounded(5)
    TDGLCoefficients(
        sigma_c=1, D=1, beta_bar=0.5, gamma_bar=-1.0, eps=2.0 / 189.0, kelvin="none"
    ).check_bounded(5)
    with pytest.raises(ValueError, match="gamma_bar"):
        TDGLCoefficients(
            sigma_c=1, D=1, beta_bar=-0.5, eps=2.0 / 189.0, kelvin="none"
        ).check_bounded(5)


def test_bad_records_give_errors_naming_the_parameter():
    rec = _record()
    rec["D1_table"] = [0.1, 0.2]
    with pytest.raises(ValueError, match="D1_table"):
        TDGLCoefficients.from_dict(rec)
    with pytest.raises(ValueError, match="D = -1"):
        TDGLCoefficients(sigma_c=1, D=-1, beta_bar=-1, eps=2.0 / 189.0, kelvin="none")
    with pytest.raises(ValueError, match="eps"):
        TDGLCoefficients(sigma_c=1, D=1, beta_bar=-1, eps=0, kelvin="none")
    with pytest.raises(ValueError, match="strictly increasing"):
        TimeCoefficient.table([0, 0], [1, 2])
    with pytest.raises(ValueError, match="indefinite"):
        TDGLCoefficients(
            sigma_c=1, D=0.1, beta_bar=-1, D1=0.1, D2=0.5, eps=2.0 / 189.0, kelvin="none"
        )
    with pytest.raises(ValueError, match="required key 'D'"):
        TDGLCoefficients.from_dict({"sigma_c": 1, "beta_bar": -1})
    with pytest.raises(ValueError, match=r"name .x. is not allowed"):
        TimeCoefficient.expression("exp(-x)")


def test_eps_is_required_or_derived_from_the_box_length():
    with pytest.raises(ValueError, match="eps is required: eps = 2 d / L"):
        TDGLCoefficients(sigma_c=1, D=1, beta_bar=-1, kelvin="none")
    rec = {"sigma_c": 1, "D": 1, "beta_bar": -1}
    with pytest.raises(ValueError, match=r"eps is required.*box_length"):
        TDGLCoefficients.from_dict(rec)
    assert TDGLCoefficients.from_dict({**rec, "box_length": 50.0}).eps == 2.0 / 50.0
    assert TDGLCoefficients.from_dict({**rec, "eps": 0.1, "box_length": 50.0}).eps == 0.1
    with pytest.raises(ValueError, match="box_length = -2"):
        TDGLCoefficients.from_dict({**rec, "box_length": -2.0})


def test_the_constructor_and_from_dict_resolve_the_default_kelvin_alike():
    base = {"sigma_c": 1, "D": 1, "beta_bar": -1, "eps": 0.05}
    for extra, want in (({}, "quadratic"), ({"D1": 0.2}, "none"), ({"D1": 0.2, "D2": 0.1}, "none")):
        assert TDGLCoefficients(**base, **extra).kelvin == want
        assert TDGLCoefficients.from_dict({**base, **extra}).kelvin == want
        assert TDGLCoefficients.from_dict({**base, **extra, "kelvin": "auto"}).kelvin == want
    c = TDGLCoefficients(**base)
    assert TDGLCoefficients.from_dict(c.to_dict()) == c
