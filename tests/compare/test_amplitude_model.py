"""The calibration's forward model: fixed-step batched ETDRK4 against the adaptive reference."""

import numpy as np
import pytest

from shearband.compare import AmplitudeModel, integrate_amplitude

N = 16
Z = -1 + 2 * np.arange(N) / N
ENV0 = 0.25 + 0.12 * np.exp(1j * np.pi * Z) + 0.06 * np.exp(2j * np.pi * Z)
TAUS = np.array([0.0, 0.3, 0.55, 1.0, 1.7, 2.5, 3.0])


@pytest.mark.parametrize(
    ("coeffs", "tol"),
    [
        ({"sigma_c": -0.43, "D": 0.13, "beta_bar": -0.7, "gamma_bar": None}, 1e-6),
        ({"sigma_c": 1.5, "D": 0.06, "beta_bar": -4.0, "gamma_bar": None}, 1e-4),
        ({"sigma_c": 0.8, "D": 0.04, "beta_bar": 2.0, "gamma_bar": -30.0}, 1e-3),
        ({"sigma_c": -0.4, "D": 2.0, "beta_bar": -1.0, "gamma_bar": None}, 1e-4),
    ],
)
def test_etdrk4_agrees_with_the_adaptive_reference(coeffs, tol):
    eps = 0.05
    ref = integrate_amplitude(ENV0, TAUS, eps=eps, rtol=1e-12, atol=1e-14, **coeffs)
    g = coeffs["gamma_bar"]
    out = AmplitudeModel(TAUS, N).run(
        ENV0, coeffs["sigma_c"], coeffs["D"], coeffs["beta_bar"], 0.0 if g is None else eps * g
    )[0]
    assert np.max(np.abs(out - ref)) < tol * np.max(np.abs(ref))


def test_etdrk4_error_falls_as_the_fourth_power_of_the_step():
    c = {"sigma_c": 1.5, "D": 0.06, "beta_bar": -4.0}
    ref = integrate_amplitude(ENV0, TAUS, rtol=1e-13, atol=1e-15, **c)
    errs = [
        np.max(np.abs(AmplitudeModel(TAUS, N, h_max=h).run(ENV0, 1.5, 0.06, -4.0)[0] - ref))
        for h in (0.1, 0.05)
    ]
    assert 10 < errs[0] / errs[1] < 24  # 2^4 = 16


def test_a_batch_is_its_members_run_one_by_one():
    m = AmplitudeModel(TAUS, N)
    sig, d, beta = np.array([-0.4, 0.2, 1.0]), np.array([0.1, 0.0, 0.3]), np.array([-1.0, 0.5, -2])
    batch = m.run(ENV0, sig, d, beta)
    for k in range(3):
        np.testing.assert_allclose(batch[k], m.run(ENV0, sig[k], d[k], beta[k])[0], rtol=1e-12)


def test_a_blow_up_leaves_nan_rows_and_spares_the_other_members():
    out = AmplitudeModel(TAUS, N).run(ENV0, [2.0, -0.4], 0.1, [80.0, -1.0])
    assert np.isnan(out[0, -1]).all()
    assert np.isfinite(out[0, 0]).all()
    assert np.isfinite(out[1]).all()


def test_bad_times_are_refused():
    with pytest.raises(ValueError, match="increasing"):
        AmplitudeModel([0.0, 1.0, 0.5], N)
    with pytest.raises(ValueError, match="h_max"):
        AmplitudeModel(TAUS, N, h_max=0.0)
