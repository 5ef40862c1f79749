"""The TDGL coefficient record: layout, definitions, Kelvin-mode consistency, bad input."""

import json
import math

import numpy as np
import pytest

from shearband.params import ContactLaw
from shearband.tdgl import TDGLCoefficients
from shearband.theory.amplitude import (
    classify_regime,
    compute_coefficients,
    eigenvalue_derivatives,
    hybrid_linear_tables,
    kelvin_rate,
)
from shearband.theory.base_state import BaseState
from shearband.theory.linear import layering_spectrum

E_DEM = ContactLaw.from_u_units(500.0, 1.0).restitution
# the record must carry exactly the keys the TDGL consumer reads (COMMON layout)
TDGL_KEYS = set(TDGLCoefficients._RECORD_KEYS)


@pytest.fixture(scope="module")
def paper_case():
    return compute_coefficients(0.18, E_DEM, 2 / 189)


def test_record_has_exactly_the_common_tdgl_layout_and_is_json_safe(paper_case):
    d = paper_case.to_tdgl_dict()
    assert set(d) == TDGL_KEYS
    assert set(d["eigenvector"]) == {"nu", "u", "w", "theta"}
    for v in d["eigenvector"].values():
        assert len(v) == 2
        assert all(isinstance(x, float) for x in v)
    assert d["source"] == "theory"
    assert d["dissipation"] == "paper"
    assert len(d["tau_table"]) == len(d["D1_table"]) == len(d["D2_table"])
    json.loads(json.dumps(d))
    json.loads(json.dumps(paper_case.to_dict()))


def test_record_eigenvector_is_sqrt_eps_times_unit_density_eigenvector(paper_case):
    d = paper_case.to_tdgl_dict()
    assert d["eigenvector"]["nu"][0] == pytest.approx(math.sqrt(paper_case.eps), rel=1e-14)
    u = paper_case.eigenvector_unit["u"]
    assert d["eigenvector"]["u"][0] == pytest.approx(math.sqrt(paper_case.eps) * u.real)


def test_paper_supercritical_case_is_linearly_stable_in_the_stated_model(paper_case):
    """Finding: nu0 = 0.18, L = 189, e = 0.905 has no growing layering mode."""
    assert paper_case.sigma_c < 0
    assert paper_case.linearly_stable
    assert paper_case.to_dict()["formal_landau_constant"] is True


def test_scaled_coefficients_follow_the_documented_relations(paper_case):
    r = paper_case
    assert r.beta_bar == pytest.approx(r.beta_t / r.eps, rel=1e-14)
    assert r.gamma_bar == pytest.approx(r.gamma_t / r.eps, rel=1e-14)
    assert r.beta == pytest.approx(r.beta_t, rel=1e-14)


def test_D_is_minus_half_the_curvature_of_the_leading_eigenvalue():
    base = BaseState(0.5, E_DEM, 2 / 189)
    q = 4.0
    _s, s1, s2 = eigenvalue_derivatives(base, q)
    h = 1e-3
    f = [layering_spectrum(base, q + k * h)[0] for k in (-1, 0, 1)]
    assert s1.real == pytest.approx((f[2] - f[0]).real / (2 * h), rel=1e-6)
    assert s2.real == pytest.approx((f[2] + f[0] - 2 * f[1]).real / h**2, rel=1e-5)


def test_continuous_and_discrete_q_choices():
    rc = compute_coefficients(0.5, E_DEM, 2 / 189, q_choice="continuous", kelvin=False)
    rd = compute_coefficients(0.5, E_DEM, 2 / 189, kelvin=False)
    assert rc.q_c == pytest.approx(rd.q_c_continuous, rel=1e-6)
    assert rc.sigma_c >= rd.sigma_c
    assert rd.q_c / math.pi == pytest.approx(round(rd.q_c / math.pi), abs=1e-12)
    assert abs(rc.sigma_prime) < 1e-6  # at the continuous maximum


@pytest.mark.parametrize(
    ("beta", "gamma", "regime"),
    [
        (-1.0, 2.0, "supercritical"),
        (1.0, -2.0, "subcritical"),
        (1.0, 2.0, "neither"),
        (1.0, None, "neither"),
    ],
)
def test_regime_classification(beta, gamma, regime):
    assert classify_regime(beta, gamma) == regime


def test_kelvin_growth_matches_hybrid_linear_part_to_second_order_in_the_offset():
    """r_K(tau; k, dq) = sigma_c + V1 k + V2 dq - D1 k^2 - D2 k dq - Dzeta dq^2 + O(3)."""
    base = BaseState(0.26, E_DEM, 2 / 155)
    taus = np.array([0.0, 0.01, 0.1])
    tab = hybrid_linear_tables(base, math.pi, taus)
    errs, errs_paper = [], []
    for off in (0.02, 0.01):
        k, dq = off, -0.7 * off
        r = kelvin_rate(base, math.pi, k, dq, taus).real
        quad = tab["rate"].real - tab["D1"] * k * k - tab["D2"] * k * dq - tab["Dzeta"] * dq * dq
        errs.append(np.abs(r - quad - tab["V1"] * k - tab["V2"] * dq))
        errs_paper.append(np.abs(r - quad))
    # at tau = 0 the rate psi^H M(k) phi is exactly quadratic in the offset: remainder ~ 0
    assert errs[0][0] < 1e-9
    assert errs[1][0] < 1e-9
    ratio = errs[0][1:] / errs[1][1:]
    assert np.all(ratio > 6.0)
    assert np.all(ratio < 10.0)
    # the paper's hybrid form (no first-order terms) misses a first-order part
    assert np.all(errs_paper[0] / errs_paper[1] < 2.5)


def test_D1_D2_do_not_decay_with_tau_contrary_to_the_paper():
    """Finding: with this definition |D1| grows with tau (shearing of the wavevector)."""
    base = BaseState(0.18, E_DEM, 2 / 189)
    tab = hybrid_linear_tables(base, math.pi, np.array([0.0, 0.1, 1.0]))
    assert abs(tab["D1"][2]) > abs(tab["D1"][1]) > abs(tab["D1"][0])
    assert abs(tab["D2"][2]) > abs(tab["D2"][0])


@pytest.mark.parametrize(
    ("args", "name"),
    [
        ((0.0, 0.9, 0.01), "nu0"),
        ((0.7, 0.9, 0.01), "nu0"),
        ((0.75, 0.9, 0.01), "nu0"),
        ((0.2, 0.0, 0.01), "restitution"),
        ((0.2, 1.0, 0.01), "restitution"),
        ((0.2, 0.9, 0.0), "eps"),
        ((0.2, 0.9, -1.0), "eps"),
    ],
)
def test_compute_coefficients_rejects_bad_input(args, name):
    with pytest.raises(ValueError, match=name):
        compute_coefficients(*args, kelvin=False)


def test_q_grid_missing_the_maximum_gives_clear_error():
    with pytest.raises(ValueError, match="misses the maximum"):
        compute_coefficients(
            0.5, E_DEM, 2 / 189, q_choice="continuous", q_grid=np.linspace(6, 12, 30), kelvin=False
        )
