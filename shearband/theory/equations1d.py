r"""Right-hand side of the 1D layering equations (Eqs. (hy1)-(hy4) with :math:`d/dx = 0`).

Shared by :mod:`shearband.theory.amplitude` (nonlinear terms of the weakly nonlinear
expansion, evaluated on complex fields) and :mod:`shearband.theory.hydro1d` (the
py-pde PDE).  Fields are the raw ones of the paper: :math:`\nu`,
:math:`u_d = u - \varepsilon y` (the deviation from the base shear, periodic), :math:`w` and
:math:`\theta` (units :math:`U/2` and :math:`U^2/4`); time :math:`2d/U`, length :math:`d`.
With :math:`u_y = \varepsilon + \partial_y u_d`:

.. math::

    \partial_t \nu &= -\partial_y (\nu w) \qquad \text{Eq. (hy1)} \\
    \partial_t u_d &= -w u_y - \nu^{-1} \partial_y P_{xy}, \quad
        P_{xy} = -\eta \theta^{1/2} u_y/2 \qquad \text{Eq. (hy2)} \\
    \partial_t w &= -w w_y - \nu^{-1} \partial_y P_{yy}, \quad
        P_{yy} = p \theta - (\xi + \eta/2) \theta^{1/2} w_y \\
    \tfrac{\nu}{2} (\partial_t \theta + w \theta_y) &= -P_{xy} u_y - P_{yy} w_y
        - \partial_y q_y - \chi \qquad \text{Eq. (hy4)}

with :math:`q_y = -\kappa \theta^{1/2} \theta_y - \lambda \theta^{3/2} \nu_y`.

Spatial derivatives are spectral (FFT) on a uniform periodic grid: the fields are
smooth and periodic, spectral accuracy lets the amplitude expansion extract exact
Taylor coefficients, and NumPy's FFT is faster here than py-pde's finite-difference
stencils would be accurate.
"""

from __future__ import annotations

import numpy as np

from .closures import Closures


class SpectralDerivative:
    r""":math:`d/dy` on a periodic grid of ``n`` points and period ``length`` (FFT based).

    Parameters
    ----------
    n : int
        Grid points (at least 4).
    length : float
        Period, in the unit of :math:`y` (:math:`d` for the layering equations).
    """

    def __init__(self, n: int, length: float) -> None:
        if n < 4:
            raise ValueError(f"n = {n} is outside the valid range [4, inf)")
        k = 2.0 * np.pi * np.fft.fftfreq(n, d=length / n)
        if n % 2 == 0:
            k[n // 2] = 0.0  # Nyquist mode: no antisymmetric derivative
        self.ik = 1j * k
        self.n = n
        self.length = length

    def __call__(self, f: np.ndarray) -> np.ndarray:
        out = np.fft.ifft(self.ik * np.fft.fft(f, axis=-1), axis=-1)
        if np.isrealobj(f):
            return out.real
        return out


def layering_rate(
    fields: np.ndarray, closures: Closures, eps: float, ddy: SpectralDerivative
) -> np.ndarray:
    r"""Time derivative of :math:`(\nu, u_d, w, \theta)` for layering (:math:`x`-independent) flow.

    Parameters
    ----------
    fields : array (4, n)
        :math:`\nu, u_d, w, \theta` on the periodic grid (real or complex; velocities in
        :math:`U/2`, :math:`\theta` in :math:`U^2/4`).
    closures : Closures
        Table I and Eq. (chi) for the chosen :math:`e` and dissipation model.
    eps : float
        Base shear rate :math:`\varepsilon = 2d/L`.
    ddy : SpectralDerivative
        :math:`d/dy` on the grid (:math:`y` in :math:`d`).

    Returns
    -------
    numpy.ndarray
        :math:`\partial_t` of the fields (time :math:`2d/U`), same shape and dtype kind as
        ``fields``.
    """
    nu, ud, w, th = fields
    c = closures
    s = np.sqrt(th)
    uy = eps + ddy(ud)
    wy = ddy(w)
    p, xi, eta, kap, lam, n2g = c.transport(nu)
    pxy = -0.5 * eta * s * uy
    pyy = p * th - (xi + 0.5 * eta) * s * wy
    qy = -kap * s * ddy(th) - lam * th * s * ddy(nu)
    chi = c.cooling_coefficient(nu) * n2g * th * s - c.chi_div_coefficient * n2g * th * wy
    out = np.empty_like(fields)
    out[0] = -ddy(nu * w)
    out[1] = -w * uy - ddy(pxy) / nu
    out[2] = -w * wy - ddy(pyy) / nu
    out[3] = -w * ddy(th) + (2.0 / nu) * (-pxy * uy - pyy * wy - ddy(qy) - chi)
    return out
