"""Eq. (scaling): the fit recovers known factors from synthetic data."""

import numpy as np
import pytest

from shearband.compare import fit_scaling, scaled


def models():
    return {
        "nu": lambda z, t: 0.2 + 0.05 * np.tanh(t) * np.cos(np.pi * z) + 0.01 * z**2,
        "u": lambda z, t: z - 0.1 * (1 - np.exp(-t)) * np.sin(np.pi * z),
    }


TRUE = {
    "tau_star": 0.7,
    "a": {"nu": 0.8, "u": 1.3},
    "zeta_star": {"nu": {1.0: 1.2, 2.0: 0.9, 3.0: 1.5}, "u": {1.0: 0.8, 2.0: 1.1, 3.0: 1.3}},
}


def synthetic(zeta_star=TRUE["zeta_star"]):
    z = np.linspace(0.02, 0.98, 25)
    m = models()
    return {
        n: {
            t: (z, scaled(m[n], z, t, TRUE["a"][n], zeta_star[n][t], TRUE["tau_star"]))
            for t in (1.0, 2.0, 3.0)
        }
        for n in m
    }


def test_fit_recovers_known_scaling_factors_to_1e_3():
    start = {"tau_star": 1.0, "a": {"nu": 1.0, "u": 1.0}, "zeta_star": {"nu": 1.0, "u": 1.0}}
    fit = fit_scaling(models(), synthetic(), initial=start)
    assert fit.tau_star == pytest.approx(TRUE["tau_star"], rel=1e-3)
    for n in ("nu", "u"):
        assert fit.a[n] == pytest.approx(TRUE["a"][n], rel=1e-3)
        for t, z in TRUE["zeta_star"][n].items():
            assert fit.zeta_star[n][t] == pytest.approx(z, rel=1e-3)
    assert fit.rms < 1e-8


def test_global_fit_recovers_a_single_zeta_star():
    zs = {"nu": dict.fromkeys((1.0, 2.0, 3.0), 1.2), "u": dict.fromkeys((1.0, 2.0, 3.0), 0.9)}
    fit = fit_scaling(models(), synthetic(zs), per_time=False)
    assert fit.zeta_star["nu"][2.0] == pytest.approx(1.2, rel=1e-3)
    assert fit.zeta_star["u"][3.0] == pytest.approx(0.9, rel=1e-3)
    assert fit.tau_star == pytest.approx(0.7, rel=1e-3)


def test_noisy_fit_reports_uncertainty_covering_truth():
    rng = np.random.default_rng(3)
    data = synthetic()
    noisy = {
        n: {t: (z, v + 1e-3 * rng.standard_normal(v.size)) for t, (z, v) in d.items()}
        for n, d in data.items()
    }
    fit = fit_scaling(models(), noisy)
    assert 0 < fit.stderr["tau_star"] < 0.1
    assert abs(fit.tau_star - 0.7) < 5 * fit.stderr["tau_star"]
    d = fit.to_dict()
    assert set(d) >= {"tau_star", "a", "zeta_star", "stderr"}
