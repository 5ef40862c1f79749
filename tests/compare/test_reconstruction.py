"""Eqs. (tdgl_nu)-(tdgl_th) and the symmetrisation of Eqs. (barnu)-(baruy)."""

import numpy as np
import pytest

from shearband.compare import (
    amplitude_scale,
    project_amplitude,
    reconstruct_fields,
    symmetrise,
    wavenumber,
)

REC = {
    "q_c": 3.0,
    "eps": 0.01,
    "nu0": 0.18,
    "eigenvector": {"nu": [0.5, 0.0], "u": [0.2, 0.0], "w": [0.1, 0.0], "theta": [0.3, 0.0]},
}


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


def test_symmetrisation_is_exact_on_synthetic_input():
    n = 64
    z = -1 + (np.arange(n) + 0.5) * 2 / n
    even, odd = np.cos(np.pi * z), np.sin(2 * np.pi * z)
    zp, s = symmetrise(z, even + odd)
    assert np.allclose(s, np.cos(np.pi * zp), atol=1e-14)
    zp, a = symmetrise(z, even + odd, antisymmetric=True)
    assert np.allclose(a, np.sin(2 * np.pi * zp), atol=1e-14)
    assert zp.min() > 0 and zp.size == n // 2
