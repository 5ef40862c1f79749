"""Kelvin-label correlations: the estimator on an OU process, the propagator, the starts."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import expm, solve_continuous_lyapunov

from shearband.compare.kelvin import fields_to_sums, kelvin_propagator, predicted_correlation
from shearband.modes.kelvin import kelvin_starts, start_correlation
from shearband.theory import BaseState, linear_matrix


def _ou(A: np.ndarray, h: float, steps: int, rng: np.random.Generator) -> np.ndarray:
    """Exact discretisation of ``db = A b dt + dW`` (complex, unit noise) at interval ``h``."""
    F = expm(A * h)
    Q = solve_continuous_lyapunov(A, -np.eye(A.shape[0]))  # stationary covariance
    S = Q - F @ Q @ F.conj().T
    Lc = np.linalg.cholesky(S)
    b = np.empty((steps, A.shape[0]), dtype=complex)
    b[0] = np.linalg.cholesky(Q) @ (rng.normal(size=4) + 1j * rng.normal(size=4)) / math.sqrt(2)
    for i in range(1, steps):
        w = (rng.normal(size=4) + 1j * rng.normal(size=4)) / math.sqrt(2)
        b[i] = F @ b[i - 1] + Lc @ w
    return b


def test_start_correlation_of_an_ou_process_follows_its_propagator():
    rng = np.random.default_rng(3)
    A = np.array(
        [[-0.2, 1.0, 0, 0], [-1.0, -0.3, 0.2, 0], [0, 0.1, -0.5, 0], [0.3, 0, 0, -0.4]],
        dtype=complex,
    )
    h, lags = 0.25, 12
    b = _ou(A, h, 40000, rng)
    starts = np.arange(0, b.shape[0] - lags, 2)
    series = np.stack([b[s : s + lags + 1] for s in starts])
    pooled, per = start_correlation(series, blocks=10)
    G = np.stack([expm(A * h * k) for k in range(lags + 1)])
    pred = predicted_correlation(G, np.eye(4), pooled[0])
    ratio = pooled[:, 0, 0] / pooled[0, 0, 0]
    expect = pred[:, 0, 0] / pred[0, 0, 0]
    err = np.std(per[:, :, 0, 0] / per[:, :1, 0, 0], axis=0, ddof=1) / math.sqrt(10)
    assert np.all(np.abs(ratio - expect)[1:] < 4 * err[1:] + 1e-3)
    # the oscillation is resolved: the ratio changes sign (a fit-free check of the phase)
    assert expect.real.min() < -0.1
    assert ratio.real.min() < -0.1


def test_predicted_correlation_is_invariant_under_the_field_map():
    rng = np.random.default_rng(1)
    G = rng.normal(size=(3, 4, 4)) + 1j * rng.normal(size=(3, 4, 4))
    c0 = np.eye(4) + 0.1 * rng.normal(size=(4, 4))
    T = fields_to_sums(0.3, 0.016)
    # in field variables: C_a(s) = G C_a(0); mapped to sums with T on both sides
    ca0 = np.linalg.inv(T) @ c0 @ np.linalg.inv(T).T
    direct = np.einsum("ij,ljk,km->lim", T, np.einsum("lij,jk->lik", G, ca0), T.T)
    assert np.allclose(predicted_correlation(G, T, c0), direct, rtol=1e-12, atol=1e-12)


def test_kelvin_propagator_of_a_layering_label_is_the_matrix_exponential():
    base = BaseState(0.3, 0.905, 2.0 / 51.0)
    t = np.array([0.0, 5.0, 20.0])
    G = kelvin_propagator(base, 0.0, 2 * math.pi / 51.0, t)
    M = linear_matrix(base, 0.0, 2 * math.pi / 51.0)
    for k, tk in enumerate(t):
        assert np.allclose(G[k], expm(M * tk), rtol=1e-8, atol=1e-9)


def test_kelvin_propagator_composes_along_the_sheared_label():
    base = BaseState(0.3, 0.905, 2.0 / 51.0)
    kx, ky0, t1, t2 = 2 * math.pi / 51.0, 2 * math.pi / 51.0, 13.0, 29.0
    G = kelvin_propagator(base, kx, ky0, np.array([0.0, t1, t1 + t2]))
    G2 = kelvin_propagator(base, kx, ky0 - base.eps * kx * t1, np.array([0.0, t2]))
    assert np.allclose(G[2], G2[1] @ G[1], rtol=1e-7, atol=1e-9)


def test_kelvin_starts_pick_the_strains_of_the_target_wavevector():
    strain = np.linspace(0.0, 3.0, 301)
    idx, label, delta = kelvin_starts(strain, 2, 1, 0.05)
    assert np.all(np.abs(label - 2 * strain[idx] - 1 - delta) < 1e-12)
    assert np.all(np.abs(delta) <= 0.05 + 1e-12)
    # m gamma0 within 0.05 of an integer: 7 strains (0, 0.5, ..., 3) with 2-3 records each
    assert set(np.rint(2 * strain[idx]).astype(int)) == set(range(7))
    with pytest.raises(ValueError, match="window"):
        kelvin_starts(strain, 1, 0, 0.7)
    with pytest.raises(ValueError, match="m = 0"):
        kelvin_starts(strain, 0, 0, 0.1)
