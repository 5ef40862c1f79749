"""Eqs. (tdgl_nu)-(tdgl_th), and the profile model of the scaling fit built on them."""

import numpy as np
import pytest

from shearband.compare import (
    ProfileModel,
    amplitude_scale,
    project_amplitude,
    reconstruct_fields,
    wavenumber,
)
from shearband.tdgl import TDGLCoefficients

REC = TDGLCoefficients(
    sigma_c=-0.1,
    D=0.1,
    beta_bar=-1.0,
    q_c=3.0,
    eps=0.01,
    nu0=0.18,
    eigenvector={"nu": 0.5, "u": 0.2, "w": 0.1, "theta": 0.3},
    kelvin="none",
)


def test_real_amplitude_gives_the_printed_equations():
    z = np.linspace(-1, 1, 41)[:-1]
    A = 0.7 * np.exp(-(z**2))
    tau = 1.5
    out = reconstruct_fields(A, z, tau, REC, theta0=0.004)
    q = 3.0 - 1.5
    assert np.allclose(out["nu"], 0.18 + 2 * 0.5 * A * np.cos(q * z), atol=1e-15)
    assert np.allclose(out["u"], z - 2 * 0.2 * A * np.sin(q * z), atol=1e-15)
    assert np.allclose(out["w"], -2 * 0.1 * A * np.sin(q * z), atol=1e-15)
    assert np.allclose(out["theta"], 0.004 + 2 * 0.3 * A * np.cos(q * z), atol=1e-15)


def test_literal_scaling_undoes_sqrt_eps_and_cgtm_halves_theta():
    z = np.zeros(1)
    lit = reconstruct_fields(1.0, z, 0.0, REC, theta0=0.004, amplitude_scaling="literal")
    phy = reconstruct_fields(1.0, z, 0.0, REC, theta0=0.004, theta_convention="cgtm")
    assert phy["nu"][0] - 0.18 == pytest.approx(0.1 * (lit["nu"][0] - 0.18))
    assert phy["theta"][0] == pytest.approx(0.5 * (0.004 + 0.6))
    assert amplitude_scale(0.04, "literal") == pytest.approx(5.0)
    assert amplitude_scale(0.04) == 1.0


def test_wavenumber_drifts():
    assert wavenumber(3.0, 2.0) == 1.0
    assert wavenumber(3.0, 2.0, "none") == 3.0
    assert wavenumber(3.0, 2.0, "kelvin", q_xi=0.01, eps=0.01) == 1.0
    with pytest.raises(ValueError, match="drift"):
        wavenumber(3.0, 2.0, "sideways")


def test_complex_phase_shifts_the_profile():
    z = np.linspace(-1, 1, 9)
    a = reconstruct_fields(1j, z, 0.0, REC, theta0=0.0)
    assert np.allclose(a["nu"], 0.18 - 2 * 0.5 * np.sin(3.0 * z))


def test_projection_is_xi_mean():
    A = np.arange(12.0).reshape(3, 4)
    assert np.allclose(project_amplitude(A), A.mean(axis=0))


def _grid(n=32):
    return -1 + (np.arange(n) + 0.5) * 2 / n


def test_profile_model_is_the_symmetrised_reconstruction_at_the_stored_times():
    z = _grid()
    tau = np.array([0.0, 0.5, 1.0])
    A = np.array([(0.2 + 0.1j) * np.exp(-t) * (1 + 0.3 * np.cos(np.pi * z)) for t in tau])
    zp = z[z > 0]
    for field, parity in (("nu", 1), ("u", -1), ("w", -1), ("theta", 1)):
        m = ProfileModel(tau, z, A, REC, theta0=0.004, field=field, drift="none")
        for k, t in enumerate(tau):
            full = reconstruct_fields(
                A[k], z, t, REC, theta0=0.004, drift="none", theta_convention="cgtm"
            )[field]
            plus, minus = full[z > 0], full[z < 0][::-1]
            np.testing.assert_allclose(m(zp, t), 0.5 * (plus + parity * minus), atol=1e-14)


def test_profile_model_interpolates_the_amplitude_linearly_in_tau():
    z = _grid()
    tau = np.array([0.0, 1.0])
    A = np.array([0.1 * np.ones_like(z), 0.3 * np.ones_like(z)], dtype=complex)
    m = ProfileModel(tau, z, A, REC, theta0=0.0, field="nu", drift="none")
    half = reconstruct_fields(0.2, np.array([0.25]), 0.5, REC, theta0=0.0, drift="none")["nu"]
    assert m(np.array([0.25]), 0.5)[0] == pytest.approx(half[0], abs=1e-15)


def test_profile_model_needs_two_times():
    z = _grid(8)
    with pytest.raises(ValueError, match="two times"):
        ProfileModel(np.array([0.0]), z, np.zeros((1, 8)), REC, theta0=0.0, field="nu")
