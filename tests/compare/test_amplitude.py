"""Band amplitudes: density modes of particles, (de)modulation."""

import numpy as np
import pytest

from shearband.compare import (
    density_modes,
    envelope_to_modes,
    modes_to_envelope,
    profile_modes,
)


def test_layered_particles_have_mode_amplitude_a_over_2():
    rng = np.random.default_rng(0)
    L, a, n = 50.0, 0.4, 200000
    # inverse-CDF sample of nu(y) ~ 1 + a cos(2 pi y / L) by rejection
    y = rng.uniform(0, L, 3 * n)
    keep = rng.uniform(0, 1 + a, y.size) < 1 + a * np.cos(2 * np.pi * y / L)
    c = density_modes(y[keep], L, 3)
    assert 2 * abs(c[1]) == pytest.approx(a, abs=4 / np.sqrt(keep.sum()))
    assert abs(c[2]) < 4 / np.sqrt(keep.sum())
    assert c[0] == pytest.approx(1.0)


def test_profile_modes_match_particle_convention():
    n = 128
    z = -1 + 2 * np.arange(n) / n
    rho = 1 + 0.3 * np.cos(np.pi * (z + 1))  # a layer 1 + a cos(2 pi y / L)
    c = profile_modes(z, rho, 2)
    assert c[1] == pytest.approx(-0.15)
    assert abs(c[2]) < 1e-14


def test_demodulation_inverts_modulation_for_an_analytic_envelope():
    n = 32
    z = -1 + 2 * np.arange(n) / n
    env = 0.3 + 0.1 * np.exp(1j * np.pi * z) + 0.05j * np.exp(2j * np.pi * z)
    c = envelope_to_modes(env, carrier_mode=1, scale=0.5 + 0.1j, modes=8)
    back = modes_to_envelope(c, carrier_mode=1, scale=0.5 + 0.1j, n=n)
    assert np.allclose(back, env, atol=1e-14)
    # the carrier's density mode is s * alpha_0
    assert c[1] == pytest.approx((0.5 + 0.1j) * 0.3)


def test_cell_centred_grid_offset_is_handled():
    n = 16
    z = -1 + (np.arange(n) + 0.5) * 2 / n
    env = 0.2 * np.exp(1j * np.pi * z)
    c = envelope_to_modes(env, carrier_mode=1, scale=1.0, modes=4, zeta0=-1 + 1 / n)
    # delta rho = 2 Re[0.2 exp(2 i pi zeta)]: only mode 2, coefficient 0.2
    assert c[2] == pytest.approx(0.2)
    assert abs(c[1]) < 1e-14
    back = modes_to_envelope(c, carrier_mode=1, scale=1.0, n=n, zeta0=-1 + 1 / n)
    assert np.allclose(back, env, atol=1e-14)
