"""The exact Kelvin amplitude (energy norm, Magnus integration) of shearband.theory.kelvin."""

import numpy as np
import pytest

from shearband.params import ContactLaw
from shearband.theory import BaseState, kelvin_evolution
from shearband.theory.kelvin import (
    adiabatic_rate,
    energy_weights,
    kelvin_log_amplitude,
    least_stable_mode,
    scaled_matrix,
)

E_DEM = ContactLaw.from_u_units().restitution


@pytest.fixture(scope="module", params=[(0.18, 189.0), (0.30, 60.0)])
def base(request):
    nu0, box = request.param
    return BaseState(nu0, E_DEM, 2 / box)


def test_energy_norm_makes_the_ideal_acoustic_part_skew(base):
    # at large q the pressure/compression couplings dominate the off-diagonal entries;
    # W M + (W M)^H keeps only the small dissipative (nu, w), (w, theta) remainders
    w = np.diag(energy_weights(base))
    m = scaled_matrix(base, 0.0, 50.0)
    herm = w @ m + (w @ m).conj().T
    anti = w @ m - (w @ m).conj().T
    assert abs(herm[0, 2]) < 0.05 * abs(anti[0, 2])
    assert abs(herm[2, 3]) < 0.05 * abs(anti[2, 3])


def test_kelvin_amplitude_matches_an_independent_dop853_integration(base):
    eps = base.eps
    ks = np.array([np.pi, -np.pi, 2 * np.pi])
    q0 = np.array([np.pi, np.pi, 2 * np.pi])
    taus = np.linspace(0, 0.15, 16)
    lam, _rate = kelvin_log_amplitude(base, ks, q0, taus)
    _, phi = least_stable_mode(base, ks, q0)
    w = energy_weights(base)
    for i in range(3):
        a = kelvin_evolution(
            base, eps * ks[i], eps * q0[i], taus / eps**2, phi[i], rtol=1e-12, atol=1e-30
        )
        ref = 0.5 * np.log(np.einsum("ti,i,ti->t", a.conj(), w, a).real)
        assert np.max(np.abs(lam[i] - ref)) < 1e-7
    # the rate is the derivative of ln A_K (central difference on a fine grid)
    t = np.array([0.05 - 1e-5, 0.05, 0.05 + 1e-5])
    lf, rf = kelvin_log_amplitude(base, ks, q0, t)
    assert np.allclose((lf[:, 2] - lf[:, 0]) / 2e-5, rf[:, 1], rtol=1e-5, atol=1e-3)


def test_layering_labels_grow_at_the_least_stable_eigenvalue_exactly(base):
    q0 = np.array([np.pi, 2 * np.pi, 7.0])
    lam, rate = kelvin_log_amplitude(base, 0.0, q0, np.array([0.0, 0.5, 2.0]))
    sig = adiabatic_rate(base, 0.0, q0)
    assert np.allclose(lam[:, -1], 2.0 * sig, rtol=1e-12, atol=1e-12)
    assert np.allclose(rate, sig[:, None], rtol=1e-10)


def test_far_sheared_amplitude_stays_finite_and_converges_in_dq(base):
    taus = np.array([0.0, 0.5, 1.0, 3.0])
    lam1, r1 = kelvin_log_amplitude(base, np.pi, np.pi, taus, dq=0.2)
    lam2, _ = kelvin_log_amplitude(base, np.pi, np.pi, taus, dq=0.1)
    assert np.all(np.isfinite(lam1))
    assert np.all(np.isfinite(r1))
    assert lam1[-1] < -100  # sheared away
    assert np.max(np.abs(lam1 - lam2)[:3]) < 1e-5
    # far downstream the rate has reached the least-stable plateau (finite, negative)
    q_end = np.pi - np.pi * 3.0 / base.eps
    assert r1[-1] == pytest.approx(adiabatic_rate(base, np.pi, q_end), rel=5e-3)


def test_bad_input_is_refused():
    b = BaseState(0.18, E_DEM, 2 / 189)
    with pytest.raises(ValueError, match="dq"):
        kelvin_log_amplitude(b, 1.0, 1.0, [0.0, 1.0], dq=0)
    with pytest.raises(ValueError, match="taus"):
        kelvin_log_amplitude(b, 1.0, 1.0, [1.0, 0.5])
