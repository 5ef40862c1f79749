r"""Band amplitudes: density Fourier modes of the DEM, (de)modulation.

Conventions.  :math:`\zeta = \epsilon (y - L/2) = 2 y / L - 1` in :math:`[-1, 1)`.  The relative
density modes are :math:`c_m = (1/N) \sum_j \exp(-i \pi m \zeta_j)` (exact for point particles, no
coarse graining), equal to :math:`(1/2) \int \rho(\zeta) \exp(-i \pi m \zeta) d\zeta` of the
relative density :math:`\rho = \nu / \nu_0`; a layer :math:`\nu = \nu_0 (1 + a \cos(2 \pi m y / L))`
has :math:`\lvert c_m\rvert = a / 2`, so :math:`2 \lvert c_m\rvert` is its relative amplitude ``a``.

The TDGL amplitude :math:`\bar{A}(\zeta)` is the envelope of the carrier :math:`\exp(i q
\zeta)`:
:math:`\delta \nu / \nu_0 = (2 / \nu_0) \operatorname{Re}[s \bar{A} c_\nu \exp(i q \zeta)]` (see
:mod:`~shearband.compare.reconstruction` for ``s`` and ``c_nu``).  With
:math:`\bar{A} = \sum_j \alpha_j \exp(i \pi j \zeta)` and the carrier mode :math:`q = \pi m_b` the
density mode :math:`m \ge 1` is :math:`(s / \nu_0) [\mathtt{alpha\_}{m - m_b} c_\nu +
\operatorname{conj}(\mathtt{alpha\_}{-m - m_b} c_\nu)]`; demodulation assumes the envelope has no
modes :math:`j < -m_b` (the analytic signal), so :math:`\mathtt{alpha\_}{m - m_b} = \nu_0 c_m / (s
c_\nu)`.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from ..docstrings import fill_in_docstring
from .reconstruction import amplitude_scale, mode_vector

if TYPE_CHECKING:
    from ..tdgl.coefficients import TDGLCoefficients


@fill_in_docstring
def density_modes(y: np.ndarray, box_length: float, modes: int) -> np.ndarray:
    r"""Relative density modes ``c_m``, :math:`m = 0\ldots \text{modes}`, from particle heights.

    Parameters
    ----------
    y : array (N,) or (frames, N)
        Particle y in ``[0, L)`` (d).
    box_length : float
        {ARG_BOX_LENGTH}
    modes : int
        Highest mode.

    Returns
    -------
    ndarray (modes + 1,) or (frames, modes + 1), complex
        ``c_0 = 1``; :math:`2 \lvert c_m\rvert` is the relative layer amplitude of mode m.
    """
    y = np.asarray(y, dtype=float)
    zeta = 2.0 * y / box_length - 1.0
    m = np.arange(modes + 1)
    return np.exp(-1j * np.pi * zeta[..., None] * m).mean(axis=-2)


def profile_modes(zeta: np.ndarray, rho: np.ndarray, modes: int) -> np.ndarray:
    r"""``c_m`` of a relative profile :math:`\rho(\zeta)` on a uniform periodic grid of [-1, 1).

    Parameters
    ----------
    zeta : numpy.ndarray
        The grid points :math:`\zeta_k` (dimensionless, :math:`\zeta = \epsilon (y - L/2)`),
        uniform and periodic on :math:`[-1, 1)`, shape ``(n,)``.
    rho : numpy.ndarray
        The relative profile :math:`\rho = \nu/\nu_0` on the grid, shape ``(..., n)``.
    modes : int
        Highest mode :math:`m` returned.

    Returns
    -------
    numpy.ndarray
        Complex, shape ``(..., modes + 1)``:
        :math:`c_m = \langle \rho(\zeta_k) e^{-i\pi m \zeta_k} \rangle_k` (dimensionless).
    """
    zeta = np.asarray(zeta, dtype=float)
    rho = np.asarray(rho)
    m = np.arange(modes + 1)
    return (rho[..., None] * np.exp(-1j * np.pi * zeta[:, None] * m)).mean(axis=-2)


def carrier_mode(coefficients: TDGLCoefficients) -> int:
    r"""Box mode ``m_b`` of the TDGL carrier: :math:`q_c = \pi m_b` rounded, at least 1."""
    if coefficients.q_c is None:
        raise ValueError("the coefficients have no q_c: the carrier mode is undefined")
    return max(1, int(round(float(coefficients.q_c) / math.pi)))


def density_scale(coefficients: TDGLCoefficients, amplitude_scaling: str = "physical") -> complex:
    r""":math:`s c_\nu / \nu_0`, the factor turning the envelope into :math:`\delta\nu/\nu_0`.

    :math:`s` is :func:`~shearband.compare.reconstruction.amplitude_scale`, :math:`c_\nu` the
    density entry of the coefficients' eigenvector (module docstring).

    Parameters
    ----------
    coefficients : TDGLCoefficients
        Coefficients with an ``eigenvector`` and ``nu0``.
    amplitude_scaling : str
        ``"physical"`` or ``"literal"`` (:func:`~shearband.compare.reconstruction.amplitude_scale`).

    Returns
    -------
    complex
        The factor (dimensionless).

    Raises
    ------
    ValueError
        If the coefficients have no eigenvector or no ``nu0``.
    """
    if coefficients.eigenvector is None or coefficients.nu0 is None:
        raise ValueError("the coefficients need an eigenvector and nu0 for the density scale")
    c = mode_vector(coefficients.eigenvector)
    return amplitude_scale(coefficients.eps, amplitude_scaling) * c["nu"] / coefficients.nu0


def envelope_to_modes(
    abar: np.ndarray, *, carrier_mode: int, scale: complex, modes: int, zeta0: float = -1.0
) -> np.ndarray:
    r"""Density modes ``c_m`` (m = 0..modes) of :math:`\delta \nu/\nu_0` from an envelope on a grid.

    Parameters
    ----------
    abar : numpy.ndarray
        The envelope sampled on the uniform grid :math:`\zeta_k = \zeta_0 + 2k/n` (last axis,
        :math:`n` points; dimensionless).
    carrier_mode : int
        The carrier's mode :math:`m_b` (carrier :math:`e^{i\pi m_b \zeta}`).
    scale : complex
        :math:`s c_\nu / \nu_0` (:func:`density_scale`).
    modes : int
        Highest density mode returned.
    zeta0 : float
        First grid point: -1 for nodes, :math:`-1 + 1/n` for the cell centres of py-pde's
        grid.

    Returns
    -------
    numpy.ndarray
        Complex, shape ``(..., modes + 1)``, with :math:`c_0 = 1` (dimensionless).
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
    r"""Envelope ``Abar`` on the grid :math:`\zeta_k = \zeta_0 + 2k/n` from density modes
    (demodulation).

    Inverse of :func:`envelope_to_modes` under the analytic-signal assumption (see the
    module docstring); envelope modes that no density mode fixes are zero.

    Parameters
    ----------
    c : numpy.ndarray
        Density modes :math:`c_0 \ldots c_M`, shape :math:`(\ldots, M + 1)` (dimensionless).
    carrier_mode : int
        The carrier's mode :math:`m_b`.
    scale : complex
        :math:`s c_\nu / \nu_0` (:func:`density_scale`).
    n : int
        Number of grid points of the envelope.
    zeta0 : float
        First grid point (-1 for nodes, :math:`-1 + 1/n` for cell centres).

    Returns
    -------
    numpy.ndarray
        Complex envelope on the grid, shape ``(..., n)``.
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


def layer_amplitude(modes: Any) -> np.ndarray:
    r"""The relative layer amplitude :math:`2 |c_m|` of density modes :math:`c_m`.

    Parameters
    ----------
    modes : array_like
        Complex relative density modes :math:`c_m` (any shape; dimensionless).

    Returns
    -------
    numpy.ndarray
        :math:`2 |c_m|`, of the same shape (dimensionless).

    Examples
    --------
    >>> from shearband.compare.amplitude import layer_amplitude
    >>> layer_amplitude([0.3j, -0.1]).tolist()
    [0.6, 0.2]
    """
    return 2 * np.abs(modes)


def mode_wavenumber(mode: Any) -> Any:
    r"""The wavenumber :math:`q = \pi m` of layering mode :math:`m` (:math:`\zeta` units).

    On the periodic box :math:`\zeta \in [-1, 1)` mode :math:`m` has :math:`m` layers.

    Parameters
    ----------
    mode : int or array_like of int
        The mode number(s) :math:`m`.

    Returns
    -------
    float or numpy.ndarray
        :math:`\pi m`, per unit :math:`\zeta`.

    Examples
    --------
    >>> from shearband.compare.amplitude import mode_wavenumber
    >>> round(mode_wavenumber(2), 6)
    6.283185
    """
    return np.pi * np.asarray(mode) if np.ndim(mode) else np.pi * mode
