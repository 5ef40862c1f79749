"""Synthetic data with a known answer: a linear Ornstein-Uhlenbeck process in C^4.

:math:`dx = G x dt + dW`, :math:`\\langle dW dW^H \\rangle = D dt`, sampled exactly at interval
``h``:

.. math:: x_{k+1} = F x_k + w_k, \\qquad F = e^{G h}, \\qquad
          \\langle w w^H \\rangle = Q = \\int_0^h e^{G s} D e^{G^H s}\\, ds

(``Q`` by Van Loan's block-matrix exponential), started in the stationary law
``N(0, C)``, :math:`G C + C G^H + D = 0` (steady runs), or at a given ``x_0`` (seeded ensembles).
The eigenvalues of ``G`` are what the estimators of :mod:`.fluctuation` and :mod:`.seeded`
must recover.  :func:`hydrodynamic_generator` builds a real generator with the structure of
the layering modes (a slow real rate, a damped pair, a fast real rate) from given
eigenvalues.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import cholesky, expm, solve_continuous_lyapunov

__all__ = ["hydrodynamic_generator", "ou_discretisation", "simulate_ou"]


def hydrodynamic_generator(
    slow: float, acoustic: complex, fourth: float, seed: int = 0
) -> np.ndarray:
    """A real 4x4 generator with eigenvalues ``slow``, ``acoustic``, ``conj(acoustic)``,
    ``fourth`` and a random well-conditioned eigenbasis (rates in any unit).

    Parameters
    ----------
    slow : float
        The slow real eigenvalue (a rate; negative for decay).
    acoustic : complex
        One member of the complex pair (its conjugate is the other; the sign of the
        imaginary part does not matter).
    fourth : float
        The further real eigenvalue.
    seed : int
        Seed of the random eigenbasis :math:`I + 0.4 X`, :math:`X` standard normal.

    Returns
    -------
    numpy.ndarray
        Real, shape ``(4, 4)``, in the unit of the given rates.
    """
    rng = np.random.default_rng(seed)
    a, w = float(np.real(acoustic)), float(abs(np.imag(acoustic)))
    block = np.zeros((4, 4))
    block[0, 0] = slow
    block[1:3, 1:3] = [[a, w], [-w, a]]
    block[3, 3] = fourth
    basis = np.eye(4) + 0.4 * rng.standard_normal((4, 4))
    return basis @ block @ np.linalg.inv(basis)


def ou_discretisation(
    generator: np.ndarray, diffusion: np.ndarray, interval: float
) -> tuple[np.ndarray, np.ndarray]:
    r"""``(F, Q)`` of the exact sampling at ``interval`` (module docstring).

    Parameters
    ----------
    generator : numpy.ndarray
        The drift matrix :math:`G`, shape ``(n, n)`` (a rate, in the inverse unit of
        ``interval``).
    diffusion : numpy.ndarray
        The noise covariance rate :math:`D`, shape ``(n, n)`` (Hermitian).
    interval : float
        Sampling interval :math:`h`.

    Returns
    -------
    F : numpy.ndarray
        The propagator :math:`e^{G h}`, shape ``(n, n)``.
    Q : numpy.ndarray
        The covariance :math:`\int_0^h e^{G s} D e^{G^H s}\, ds` of the noise of one step
        (Hermitian, Van Loan's block exponential).
    """
    g = np.asarray(generator, dtype=complex)
    d = np.asarray(diffusion, dtype=complex)
    n = g.shape[0]
    block = np.zeros((2 * n, 2 * n), dtype=complex)
    block[:n, :n] = -g
    block[:n, n:] = d
    block[n:, n:] = g.conj().T
    e = expm(block * interval)
    f = e[n:, n:].conj().T
    q = f @ e[:n, n:]
    return f, 0.5 * (q + q.conj().T)


def simulate_ou(
    generator: np.ndarray,
    diffusion: np.ndarray,
    interval: float,
    steps: int,
    *,
    runs: int = 1,
    x0: np.ndarray | None = None,
    seed: int = 0,
    real: bool = False,
) -> np.ndarray:
    """Sample paths of the OU process, shape ``(runs, steps, 4)`` complex.

    Parameters
    ----------
    generator, diffusion : arrays (4, 4)
        ``G`` and the noise covariance rate ``D`` (Hermitian, positive definite).
    interval : float
        Sampling interval ``h``.
    steps : int
        Samples per path (the first is the start).
    runs : int
        Independent paths.
    x0 : array (4,), optional
        Start of every path (default: a draw from the stationary law).
    seed : int
        Seed of the noise.
    real : bool
        Real noise (for a real ``G``: real paths); otherwise circular complex noise.
    """
    g = np.asarray(generator, dtype=complex)
    d = np.asarray(diffusion, dtype=complex)
    f, q = ou_discretisation(g, d, interval)
    rng = np.random.default_rng(seed)
    lq = cholesky(q, lower=True)

    def noise(shape: tuple[int, ...]) -> np.ndarray:
        if real:
            return rng.standard_normal(shape) + 0j
        return (rng.standard_normal(shape) + 1j * rng.standard_normal(shape)) / np.sqrt(2.0)

    out = np.empty((runs, steps, 4), dtype=complex)
    if x0 is None:
        c = solve_continuous_lyapunov(g, -d)
        lc = cholesky(0.5 * (c + c.conj().T), lower=True)
        x = noise((runs, 4)) @ lc.T
    else:
        x = np.tile(np.asarray(x0, dtype=complex), (runs, 1))
    out[:, 0] = x
    z = noise((steps - 1, runs, 4)) @ lq.T
    ft = f.T
    for k in range(1, steps):
        x = x @ ft + z[k - 1]
        out[:, k] = x
    if real:
        out = out.real + 0j
    return out
