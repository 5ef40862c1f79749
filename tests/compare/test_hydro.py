"""The hydrodynamics beside the DEM and the TDGL: interpolation, Err, deviations, placement."""

import math

import numpy as np
import pytest

from shearband.compare.error import relative_error
from shearband.compare.hydro import (
    band_history_deviation,
    compare_hydro,
    density_modes,
    placement,
    profile_errors,
    symmetrised_profiles,
    trigonometric_interpolation,
)


def cells(n):
    return -1.0 + (2 * np.arange(n) + 1) / n


def test_trigonometric_interpolation_is_exact_for_band_limited_fields():
    z, out = cells(16), np.linspace(-1, 1, 37)

    def f(x):
        return 0.3 + np.cos(np.pi * x) - 0.2 * np.sin(3 * np.pi * x) + 0.1 * np.cos(5 * np.pi * x)

    np.testing.assert_allclose(trigonometric_interpolation(f(z), z), f(z), atol=1e-12)
    np.testing.assert_allclose(trigonometric_interpolation(f(z), out), f(out), atol=1e-12)


def test_symmetrised_profiles_keep_the_even_and_odd_parts():
    z, half = cells(32), cells(64)[32:]
    fields = {
        "nu": 0.3 + 0.1 * np.cos(np.pi * z) + 0.05 * np.sin(np.pi * z),
        "w": np.sin(np.pi * z) + 0.2,
    }
    sym = symmetrised_profiles(fields, half)
    np.testing.assert_allclose(sym["nu"], 0.3 + 0.1 * np.cos(np.pi * half), atol=1e-12)
    np.testing.assert_allclose(sym["w"], np.sin(np.pi * half), atol=1e-12)
    # the full u holds the (non-periodic) shear zeta: it is kept, not smeared by the series
    shear = symmetrised_profiles({"u": z + 0.1 * np.sin(np.pi * z)}, half)["u"]
    np.testing.assert_allclose(shear, half + 0.1 * np.sin(np.pi * half), atol=1e-12)


def test_density_modes_give_the_relative_layer_amplitude():
    z = cells(32)
    nu = 0.3 * (1 + 0.25 * np.cos(np.pi * z) + 0.05 * np.cos(2 * np.pi * z))
    c = density_modes(z, nu[None], 0.3, (1, 2))
    np.testing.assert_allclose(2 * np.abs(c[0]), [0.25, 0.05], atol=1e-12)


def test_profile_errors_are_eq_err_with_the_propagated_standard_error():
    rng = np.random.default_rng(1)
    z = cells(16)[8:]
    dem = {"nu": {1.0: (z, 0.3 + 0.01 * z), 2.0: (z, 0.3 - 0.01 * z)}}
    model = {"nu": {1.0: 0.31 + 0 * z, 2.0: 0.29 + 0 * z}}
    se = {"nu": {t: np.full(z.size, 1e-3) for t in (1.0, 2.0)}}
    e = profile_errors(dem, model, se, "ratio_of_means")
    want = relative_error(
        [dem["nu"][t][1] for t in (1.0, 2.0)], [model["nu"][t] for t in (1.0, 2.0)]
    )
    assert e["err"]["nu"] == pytest.approx(want)
    # the propagated error agrees with the scatter of Err over DEM profiles redrawn within se
    draws = [
        relative_error(
            [dem["nu"][t][1] + rng.normal(0, 1e-3, z.size) for t in (1.0, 2.0)],
            [model["nu"][t] for t in (1.0, 2.0)],
        )
        for _ in range(2000)
    ]
    assert e["err_stderr"]["nu"] == pytest.approx(np.std(draws), rel=0.1)
    assert math.isnan(profile_errors(dem, model, None, "ratio_of_means")["err_stderr"]["nu"])


def test_band_history_deviation_tells_a_model_within_the_replica_errors_from_one_outside():
    rng = np.random.default_rng(2)
    tau = np.linspace(0, 6, 25)
    truth = 0.2 * np.exp(-0.3 * tau)
    dem = truth + rng.normal(0, 0.01, (8, tau.size))
    ok = band_history_deviation(tau, dem, tau, truth, start_tau=0.75)
    off = band_history_deviation(tau, dem, tau, 0.2 * np.exp(-0.45 * tau), start_tau=0.75)
    assert ok["follows"] is True
    assert off["follows"] is False
    assert ok["n_points"] == int(np.sum(tau >= 0.75))
    assert ok["from"] == pytest.approx(0.75)
    assert ok["chi2_per_point"] < ok["threshold"] < off["chi2_per_point"]
    assert ok["err"] < off["err"]
    assert band_history_deviation(tau, dem[:1], tau, truth, start_tau=0.75)["follows"] is None


@pytest.mark.parametrize(
    ("hydro", "tdgl", "verdict"),
    [
        (False, False, "hydrodynamics"),
        (True, False, "amplitude reduction"),
        (True, True, "none"),
        (False, True, "not inherited"),
    ],
)
def test_placement_follows_from_the_two_deviations(hydro, tdgl, verdict):
    def dev(follows, chi2):
        return {"follows": follows, "chi2_per_point": chi2, "threshold": 1.8, "from": 0.75, "to": 6}

    devs = {
        "TDGL (theory)": dev(tdgl, 1.0 if tdgl else 9.0),
        "hydro (paper)": dev(hydro, 1.2 if hydro else 7.0),
    }
    p = placement(devs, "TDGL (theory)", "hydro (paper)", "paper")
    assert p["verdict"] == verdict
    assert "paper closures" in p["sentence"]
    assert "9" in p["sentence"] or "1" in p["sentence"]
    assert placement({}, "TDGL (theory)", "hydro (paper)", "paper")["verdict"] == "not placed"


def test_compare_hydro_places_a_hydrodynamics_that_follows_the_dem():
    """A DEM band that decays like the hydrodynamics, a TDGL that decays faster: the placement
    puts the disagreement in the amplitude reduction; the block holds every table."""
    rng = np.random.default_rng(3)
    z = cells(16)
    tau = np.linspace(0, 6, 61)
    a = 0.3 * np.exp(-0.3 * tau)
    nu = 0.3 * (1 + a[:, None] * np.cos(np.pi * z)[None])
    fields = {"nu": nu, "u": np.tile(z, (tau.size, 1)), "w": 0 * nu, "theta": 0.01 + 0 * nu}
    gtau = np.linspace(0, 6, 25)
    truth = 0.3 * np.exp(-0.3 * gtau)
    signal = truth + rng.normal(0, 0.005, (4, gtau.size))
    modes = np.zeros((4, gtau.size, 3), complex)
    modes[:, :, 1] = signal / 2
    tdgl = {
        "TDGL (theory)": {"tau": gtau.tolist(), "amplitude": (0.3 * np.exp(-0.5 * gtau)).tolist()}
    }
    half = cells(32)[16:]
    data = {"nu": {3.0: (half, 0.3 * (1 + 0.3 * np.exp(-0.9) * np.cos(np.pi * half)))}}
    out = compare_hydro(
        {"paper": (tau, z, fields)}, nu0=0.3, band_mode=1, data=data, stderr=None,
        dem_tau=gtau, dem_signal=signal, dem_modes=modes, tdgl_histories=tdgl,
        own_closure="paper", start_tau=0.75, until=6.0, error_mean="ratio_of_means",
        tdgl_modes={"TDGL (theory)": (gtau, np.stack([signal.mean(0) / 2, 0 * gtau], 1))},
    )  # fmt: skip
    assert out["placement"]["verdict"] == "amplitude reduction"
    assert out["amplitude_history"]["hydro (paper)"]["rate"] == pytest.approx(-0.3, rel=1e-3)
    assert out["err_table"]["paper"]["nu"] == pytest.approx(0.0, abs=1e-3)
    assert set(out["band_history"]) >= {
        "tau",
        "DEM",
        "DEM_stderr",
        "TDGL (theory)",
        "hydro (paper)",
    }
    assert out["modes"]["modes"] == [1, 2]
    np.testing.assert_allclose(out["modes"]["hydro (paper)"]["1"], truth, rtol=1e-2)
    np.testing.assert_allclose(out["modes"]["TDGL (theory)"]["1"], signal.mean(0), rtol=1e-12)
    assert list(out["modes"])[-2:] == ["TDGL (theory)", "hydro (paper)"]
