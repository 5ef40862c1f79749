"""Band amplitudes: density Fourier modes of the DEM, (de)modulation.

Conventions.  ``zeta = eps (y - L/2) = 2 y / L - 1`` in ``[-1, 1)``.  The relative
density modes are ``c_m = (1/N) sum_j exp(-i pi m zeta_j)`` (exact for point
particles, no coarse graining), equal to ``(1/2) int rho(zeta) exp(-i pi m zeta)
dzeta`` of the relative density ``rho = nu / nu_0``; a layer ``nu = nu_0 (1 + a cos(2 pi
m y / L))`` has ``|c_m| = a / 2``, so ``2 |c_m|`` is its relative amplitude ``a``.

The TDGL amplitude ``Abar(zeta)`` is the envelope of the carrier ``exp(i q zeta)``:
``delta nu / nu_0 = (2 / nu_0) Re[s Abar c_nu exp(i q zeta)]`` (see
:mod:`~shearband.compare.reconstruction` for ``s`` and ``c_nu``).  With
``Abar = sum_j alpha_j exp(i pi j zeta)`` and the carrier mode ``q = pi m_b`` the
density mode ``m >= 1`` is ``(s / nu_0) [alpha_{m - m_b} c_nu + conj(alpha_{-m - m_b}
c_nu)]``; demodulation assumes the envelope has no modes ``j < -m_b`` (the analytic
signal), so ``alpha_{m - m_b} = nu_0 c_m / (s c_nu)``.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from .reconstruction import amplitude_scale, mode_vector

if TYPE_CHECKING:
    from ..tdgl.coefficients import TDGLCoefficients


def density_modes(y: np.ndarray, box_length: float, modes: int) -> np.ndarray:
    """Relative density modes ``c_m``, ``m = 0..modes``, from particle heights.

    Parameters
    ----------
    y : array (N,) or (frames, N)
        Particle y in ``[0, L)`` (d).
    box_length : float
        ``L`` in d.
    modes : int
        Highest mode.

    Returns
    -------
    ndarray (modes + 1,) or (frames, modes + 1), complex
        ``c_0 = 1``; ``2 |c_m|`` is the relative layer amplitude of mode m.
    """
    y = np.asarray(y, dtype=float)
    zeta = 2.0 * y / box_length - 1.0
    m = np.arange(modes + 1)
    return np.exp(-1j * np.pi * zeta[..., None] * m).mean(axis=-2)


def profile_modes(zeta: np.ndarray, rho: np.ndarray, modes: int) -> np.ndarray:
    """``c_m`` of a relative profile ``rho(zeta)`` on a uniform periodic grid of [-1, 1)."""
    zeta = np.asarray(zeta, dtype=float)
    rho = np.asarray(rho)
    m = np.arange(modes + 1)
    return (rho[..., None] * np.exp(-1j * np.pi * zeta[:, None] * m)).mean(axis=-2)


def carrier_mode(coefficients: TDGLCoefficients) -> int:
    """Box mode ``m_b`` of the TDGL carrier: ``q_c = pi m_b`` rounded, at least 1."""
    if coefficients.q_c is None:
        raise ValueError("the coefficients have no q_c: the carrier mode is undefined")
    return max(1, int(round(float(coefficients.q_c) / math.pi)))


def density_scale(coefficients: TDGLCoefficients, amplitude_scaling: str = "physical") -> complex:
    """``s c_nu / nu_0``: the factor that turns the envelope ``Abar`` into ``delta nu / nu_0``.

    ``s`` is :func:`~shearband.compare.reconstruction.amplitude_scale`, ``c_nu`` the density
    entry of the coefficients' eigenvector (module docstring).
    """
    if coefficients.eigenvector is None or coefficients.nu0 is None:
        raise ValueError("the coefficients need an eigenvector and nu0 for the density scale")
    c = mode_vector(coefficients.eigenvector)
    return amplitude_scale(coefficients.eps, amplitude_scaling) * c["nu"] / coefficients.nu0


def envelope_to_modes(
    abar: np.ndarray, *, carrier_mode: int, scale: complex, modes: int, zeta0: float = -1.0
) -> np.ndarray:
    """Density modes ``c_m`` (m = 0..modes) of ``delta nu/nu_0`` from an envelope on a grid.

    ``abar`` is sampled on the uniform grid ``zeta_k = zeta0 + 2 k / n`` (last axis;
    ``zeta0 = -1`` for nodes, ``-1 + 1/n`` for the cell centres of py-pde's grid);
    ``scale = s c_nu / nu_0``.  Returns complex ``(..., modes + 1)`` with ``c_0 = 1``.
    """
    abar = np.asarray(abar)
    n = abar.shape[-1]
    alpha = np.fft.fft(abar, axis=-1) / n  # alpha_j on exp(i pi j (zeta + 1)) basis
    # grid zeta_k = -1 + 2k/n: exp(i pi j zeta_k) = (-1)^j exp(2 pi i j k / n)
    j = np.fft.fftfreq(n, 1.0 / n).astype(int)
    alpha = alpha * np.exp(-1j * np.pi * j * zeta0)
    out = np.zeros(abar.shape[:-1] + (modes + 1,), dtype=complex)
    out[..., 0] = 1.0
    lookup = {int(jj): i for i, jj in enumerate(j)}
    for m in range(1, modes + 1):
        jp, jm = m - carrier_mode, -m - carrier_mode
        val = 0.0
        if jp in lookup:
            val = val + scale * alpha[..., lookup[jp]]
        if jm in lookup:
            val = val + np.conj(scale * alpha[..., lookup[jm]])
        out[..., m] = val
    return out


def modes_to_envelope(
    c: np.ndarray, *, carrier_mode: int, scale: complex, n: int, zeta0: float = -1.0
) -> np.ndarray:
    """Envelope ``Abar`` on the grid ``zeta_k = zeta0 + 2k/n`` from density modes (demodulation).

    Inverse of :func:`envelope_to_modes` under the analytic-signal assumption (see the
    module docstring); envelope modes that no density mode fixes are zero.
    """
    c = np.asarray(c)
    modes = c.shape[-1] - 1
    j = np.fft.fftfreq(n, 1.0 / n).astype(int)
    alpha = np.zeros(c.shape[:-1] + (n,), dtype=complex)
    for i, jj in enumerate(j):
        m = int(jj) + carrier_mode
        if 1 <= m <= modes and -(n // 2) < jj < n // 2:
            alpha[..., i] = c[..., m] / scale
    alpha = alpha * np.exp(1j * np.pi * j * zeta0)
    return np.fft.ifft(alpha, axis=-1) * n
