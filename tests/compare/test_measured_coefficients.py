"""TDGL coefficients measured in the DEM (``shearband.compare.measured_coefficients``)."""

import json
import math

import numpy as np
import pytest

from shearband.compare.measured_coefficients import (
    KIND,
    interpolate_coefficients,
    linear_coefficients,
    measured_coefficients,
    read_measured,
)
from shearband.compare.stability_map import theory_slow_rates, theory_small_k
from shearband.theory.amplitude import compute_coefficients
from shearband.theory.base_state import BaseState
from shearband.theory.landau import landau_expansion

E = 0.9053844735147347
NU = 0.18


def spectrum_doc(rates, errs, box, nu=NU, method="seeded"):
    """A spectrum document (``shearband spectrum --out``) of slow rates per mode."""
    return {
        "records": [
            {
                "mode": n,
                "k": 2 * math.pi * n / box,
                "branch": "slow",
                "method": method,
                "rate_re": float(r),
                "rate_re_err": float(errs[n]),
                "area_fraction": nu,
                "box_length": float(box),
                "restitution": E,
            }
            for n, r in rates.items()
        ]
    }


def theory_spectrum(box, modes, rel_err=0.01, nu=NU):
    rates = theory_slow_rates(nu, E, box, modes)["enskog"]
    return spectrum_doc(rates, {n: rel_err * abs(r) for n, r in rates.items()}, box, nu)


def theory_record(box, nu=NU):
    return compute_coefficients(nu, E, 2.0 / box, dissipation="enskog", kelvin=False)


def test_sigma_c_of_the_theorys_own_two_rates_is_the_theorys_sigma_c():
    """Two modes fix the fitted s(k) exactly: the rate of mode 1 in 1/tau is sigma_c."""
    m = measured_coefficients(theory_spectrum(60.0, [1, 2]))
    th = theory_record(60.0)
    assert m.entries["sigma_c"].value == pytest.approx(th.sigma_c, rel=1e-9)
    assert m.coefficients.sigma_c == m.entries["sigma_c"].value
    assert m.coefficients.eps == pytest.approx(2 / 60.0)
    assert m.coefficients.source == "measured"


def test_D_of_the_theorys_own_rates_tends_to_the_theorys_curvature_in_large_boxes():
    """D = -eps s''(k_c)/2 of the conserved-mode fit is the theory's -sigma''(q_c)/2 up to the
    fit's truncation, which vanishes as the box's modes approach k = 0."""
    rel = []
    for box in (60.0, 200.0, 400.0):
        m = measured_coefficients(theory_spectrum(box, [1, 2, 3]), terms=2)
        rel.append(abs(m.entries["D"].value / theory_record(box).D - 1))
    assert rel[0] > rel[1] > rel[2]
    assert rel[2] < 0.03


def test_coefficients_moved_to_another_box_match_the_theory_there():
    """The theory's s(k) does not depend on the box: rates of L = 400 give L = 600's sigma_c."""
    m = measured_coefficients(theory_spectrum(400.0, [1, 2, 3]), box_length=600.0, terms=2)
    th = theory_record(600.0)
    assert m.entries["sigma_c"].value == pytest.approx(th.sigma_c, rel=0.02)
    assert m.entries["D"].value == pytest.approx(th.D, rel=0.03)
    assert m.coefficients.eps == pytest.approx(2 / 600.0)
    assert "moved from L = 400 d to L = 600 d" in m.entries["sigma_c"].source


def test_errors_of_sigma_c_and_D_match_a_monte_carlo_of_the_rates():
    box, modes = 60.0, [1, 2, 3, 4]
    law = theory_small_k(NU, E, "enskog")
    eps = 2 / box
    k = {n: 2 * math.pi * n / box for n in modes}
    rates = {n: eps * (-law["d_eff"] * k[n] ** 2 - law["b4"] * k[n] ** 4) for n in modes}
    errs = {n: 0.05 * abs(r) for n, r in rates.items()}
    m = measured_coefficients(spectrum_doc(rates, errs, box), terms=2)
    assert m.inputs["error_scale"] == pytest.approx(1.0)  # exact law: chi^2 = 0
    rng = np.random.default_rng(1)
    draws = []
    for _ in range(300):
        noisy = {n: r + errs[n] * rng.standard_normal() for n, r in rates.items()}
        mm = linear_coefficients(spectrum_doc(noisy, errs, box), terms=2)
        draws.append((mm["sigma_c"].value, mm["D"].value))
    d = np.array(draws)
    # 300 draws: the standard deviation is known to about 4 %
    assert d[:, 0].std() == pytest.approx(m.entries["sigma_c"].err, rel=0.15)
    assert d[:, 1].std() == pytest.approx(m.entries["D"].err, rel=0.15)
    cov = np.cov(d.T)[0, 1]
    assert cov == pytest.approx(m.inputs["cov_sigma_c_D"], rel=0.3)


def test_the_cubic_coefficient_is_linear_in_the_second_harmonic():
    """The basis of beta_bar's error: beta_t(lambda) = beta_0 + lambda beta_1 exactly."""
    base = BaseState(NU, E, 2 / 60.0, "enskog")
    b = [
        landau_expansion(base, math.pi, n_harm=3, max_order=3, h20_scale=s).beta_t.real
        for s in (0.0, 0.7, 1.0)
    ]
    assert b[1] == pytest.approx(b[0] + 0.7 * (b[2] - b[0]), rel=1e-8)
    assert landau_expansion(base, math.pi, max_order=3).beta_t.real == pytest.approx(b[2])


def nonlinear_doc(value, err, h_theory, nu=NU, box=60.0):
    return {
        "records": [
            {
                "quantity": "harmonic_ratio",
                "area_fraction": nu,
                "box_length": box,
                "amplitude": 0.6,
                "value": value,
                "err": err,
                "theory_paper": h_theory,
                "theory_enskog": h_theory,
            }
        ]
    }


def test_a_harmonic_ratio_equal_to_the_theorys_gives_the_theorys_beta_bar():
    spec = theory_spectrum(60.0, [1, 2])
    th = theory_record(60.0)
    h_th = (
        NU
        * landau_expansion(BaseState(NU, E, 2 / 60.0, "enskog"), math.pi, max_order=3)
        .h[(2, 0)][0]
        .real
    )
    m = measured_coefficients(spec, nonlinear_doc(h_th, 0.05 * h_th, h_th))
    assert m.entries["beta_bar"].value == pytest.approx(th.beta_bar, rel=1e-8)
    b0, b1 = m.inputs["theory"]["beta_t_h20_parts"]
    assert m.entries["beta_bar"].err == pytest.approx(abs(b1) * 0.05 / (2 / 60.0), rel=1e-9)
    assert "h20 scaled" in m.entries["beta_bar"].source
    half = measured_coefficients(spec, nonlinear_doc(0.5 * h_th, 0.05 * h_th, h_th))
    assert half.entries["beta_bar"].value == pytest.approx((b0 + 0.5 * b1) / (2 / 60.0))
    plain = measured_coefficients(spec)
    assert plain.entries["beta_bar"].value == pytest.approx(th.beta_bar)
    assert plain.entries["beta_bar"].source.startswith("theory")


def test_the_file_round_trips_and_every_entry_has_value_err_source(tmp_path):
    m = measured_coefficients(theory_spectrum(60.0, [1, 2]))
    path = tmp_path / "m.json"
    m.write(path)
    data = json.loads(path.read_text())
    assert data["kind"] == KIND
    for e in data["entries"].values():
        assert set(e) == {"value", "err", "source"}
        assert e["source"]
    back = read_measured(path)
    assert back.coefficients == m.coefficients
    assert back.entries == m.entries


def test_interpolation_in_the_area_fraction_lies_between_the_two_sets():
    a = measured_coefficients(theory_spectrum(60.0, [1, 2], nu=0.18))
    b = measured_coefficients(theory_spectrum(60.0, [1, 2], nu=0.30))
    m = interpolate_coefficients(a, b, 0.24)
    sa, sb = a.entries["sigma_c"], b.entries["sigma_c"]
    assert m.entries["sigma_c"].value == pytest.approx(0.5 * (sa.value + sb.value))
    assert m.entries["sigma_c"].err == pytest.approx(0.5 * math.hypot(sa.err, sb.err))
    assert m.coefficients.nu0 == 0.24
    with pytest.raises(ValueError, match=r"area_fraction = 0\.4"):
        interpolate_coefficients(a, b, 0.4)


def test_bad_inputs_are_refused_with_a_message(tmp_path):
    spec = theory_spectrum(60.0, [1, 2])
    with pytest.raises(ValueError, match=r"slow-branch rates of 1 mode"):
        measured_coefficients(theory_spectrum(60.0, [1]))
    with pytest.raises(ValueError, match="not a spectrum"):
        measured_coefficients(nonlinear_doc(1.0, 0.1, 1.4))
    with pytest.raises(ValueError, match="not a spectrum"):
        measured_coefficients({"records": [{"mode": 1}]})
    with pytest.raises(ValueError, match="method = 'both'"):
        measured_coefficients(spec, method="both")
    with pytest.raises(ValueError, match="of 0 mode"):
        measured_coefficients(spec, method="fluctuation")
    with pytest.raises(ValueError, match="mode = 0"):
        measured_coefficients(spec, mode=0)
    with pytest.raises(ValueError, match="box_length = -5"):
        measured_coefficients(spec, box_length=-5.0)
    with pytest.raises(ValueError, match="dissipation = 'x'"):
        measured_coefficients(spec, dissipation="x")
    with pytest.raises(ValueError, match=r"no harmonic ratio at area_fraction = 0\.18"):
        measured_coefficients(spec, nonlinear_doc(1.0, 0.1, 1.4, nu=0.30))
    with pytest.raises(ValueError, match="not a nonlinear measurement"):
        measured_coefficients(spec, spec)
    bad = json.loads(json.dumps(spec))
    bad["records"][0]["rate_re_err"] = 0.0
    with pytest.raises(ValueError, match="error must be finite and > 0"):
        measured_coefficients(bad)
    path = tmp_path / "x.json"
    path.write_text(json.dumps(spec))
    with pytest.raises(ValueError, match="kind = None is not 'measured_tdgl_coefficients'"):
        read_measured(path)
    with pytest.raises(FileNotFoundError):
        measured_coefficients(tmp_path / "missing.json")


def test_coeffs_from_dem_prints_value_err_source_per_entry(tmp_path, capsys):
    from shearband.cli import main

    spec = tmp_path / "spectrum.json"
    spec.write_text(json.dumps(theory_spectrum(60.0, [1, 2])))
    out = tmp_path / "measured.json"
    args = ["coeffs", "--from-dem", str(spec), "--dissipation", "enskog", "--json"]
    assert main([*args, "--out", str(out)]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["kind"] == KIND
    assert set(doc["entries"]) == {"sigma_c", "D", "beta_bar", "gamma_bar", "q_c", "eps"}
    for e in doc["entries"].values():
        assert {"value", "err", "source"} <= set(e)
    assert doc["entries"]["sigma_c"]["value"] == pytest.approx(theory_record(60.0).sigma_c)
    assert read_measured(out).entries["D"].value == doc["entries"]["D"]["value"]
    assert main(["coeffs", "--from-dem", str(spec), str(spec), str(spec)]) == 1
    assert "--from-dem takes SPECTRUM.json [NONLINEAR.json]" in capsys.readouterr().err
    assert main(["coeffs", "--from-dem", str(spec), "--out", str(out)]) == 1  # exists
