"""Band histories: the replica mean's noise and standard error, the layer amplitude."""

import math

import numpy as np
import pytest

from shearband.compare.amplitude import layer_amplitude, mode_wavenumber
from shearband.compare.history import BandHistory, noise_level, replica_mean_noise


def _history(replica_modes):
    modes = replica_modes.mean(axis=0)
    amp = layer_amplitude(modes)
    return BandHistory(
        tau=np.arange(modes.shape[0], dtype=float),
        modes=modes,
        amplitude=amp,
        stderr=np.zeros_like(amp),
        n_particles=400,
        replica_modes=replica_modes,
    )


def test_the_projection_stderr_is_the_replica_scatter_over_sqrt_r():
    rng = np.random.default_rng(5)
    r, g = 6, 4
    # replicas of a band of phase 0.4 with independent noise
    c = 0.1 * np.exp(0.4j) + 0.01 * (rng.standard_normal((r, g)) + 1j * rng.standard_normal((r, g)))
    rm = np.zeros((r, g, 3), dtype=complex)
    rm[:, :, 1] = c
    h = _history(rm)
    phase = np.exp(-1j * np.angle(c.mean(axis=0)[0]))
    p = 2 * (c * phase).real  # the signed amplitude, computed here
    ref = [math.sqrt(np.sum((p[:, j] - p[:, j].mean()) ** 2) / (r - 1) / r) for j in range(g)]
    np.testing.assert_allclose(h.projection_stderr(1), ref, rtol=1e-12)
    one = _history(rm[:1])
    assert np.all(np.isnan(one.projection_stderr(1)))


def test_the_noise_of_a_replica_mean_falls_as_one_over_sqrt_r():
    rng = np.random.default_rng(11)
    level = noise_level(400)
    # the mean of 16 histories of unit-variance noise scaled to `level`
    means = (level * rng.standard_normal((20000, 16))).mean(axis=1)
    assert replica_mean_noise(level, 16) == pytest.approx(level / 4, rel=1e-15)
    assert np.std(means) == pytest.approx(replica_mean_noise(level, 16), rel=0.02)
    with pytest.raises(ValueError, match="replicas = 0"):
        replica_mean_noise(level, 0)


def test_layer_amplitude_and_mode_wavenumber():
    # a density 1 + 2 a cos(pi m zeta) has c_m = a: its layer amplitude is 2 a
    zeta = np.linspace(-1, 1, 64, endpoint=False)
    a, m = 0.15, 3
    rho = 1 + 2 * a * np.cos(mode_wavenumber(m) * zeta)
    c = np.fft.fft(rho)[m] / rho.size
    assert layer_amplitude(c) == pytest.approx(2 * a, rel=1e-12)
    np.testing.assert_allclose(mode_wavenumber(np.arange(1, 4)), np.pi * np.arange(1, 4))
