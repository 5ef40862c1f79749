"""The linear-response prediction of the Kelvin-mode correlations the DEM measures.

The measurement is :func:`shearband.modes.kelvin.start_correlation` (the correlation
:math:`C(s) = \\langle b(t_0 + s) b(t_0)^H \\rangle` of the four mode sums ``b`` of a sheared label,
module docstring of :mod:`shearband.modes.kelvin`); linear fluctuating hydrodynamics with white
noise predicts

.. math::

    C(s) = T\\, G(s)\\, T^{-1}\\, C(0),

``G(s)`` the 4x4 propagator of the linearised equations along the sheared label
(:func:`kelvin_propagator`, from :func:`shearband.theory.kelvin_evolution`) and ``T`` the map
from the theory's fields :math:`(d\\nu, du, dw, d\\theta)` to the sums (:func:`fields_to_sums`,
docs/spectrum.md section 1).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..theory import kelvin_evolution

__all__ = ["fields_to_sums", "kelvin_propagator", "predicted_correlation"]


def fields_to_sums(nu0: float, theta: float) -> np.ndarray:
    r"""The 4x4 :math:`T` with :math:`b = T (\delta\nu, \delta u, \delta w, \delta\theta)`.

    To first order:

    .. math:: b = \left(\frac{\delta\nu}{\nu_0}, \delta u, \delta w,
              \frac{1}{2}\left(\theta \frac{\delta\nu}{\nu_0} + \delta\theta\right)\right)

    for unit mass, :math:`\theta = \langle|V|^2\rangle` (the theory's convention),
    :math:`\delta u, \delta w` in :math:`U/2`.

    Parameters
    ----------
    nu0 : float
        Base area fraction :math:`\nu_0` (dimensionless).
    theta : float
        Base temperature :math:`\theta = \langle|V|^2\rangle`, in :math:`U^2/4`.

    Returns
    -------
    numpy.ndarray
        Real, shape ``(4, 4)``.
    """
    T = np.zeros((4, 4))
    T[0, 0] = 1.0 / nu0
    T[1, 1] = T[2, 2] = 1.0
    T[3, 0] = 0.5 * theta / nu0
    T[3, 3] = 0.5
    return T


def kelvin_propagator(base: Any, kx: float, ky0: float, times: np.ndarray) -> np.ndarray:
    r"""The theory's 4x4 propagator ``G(t)`` of the sheared label :math:`k_y(t) = \text{ky0} -
    \epsilon kx t`.

    Parameters
    ----------
    base : shearband.theory.BaseState
    kx, ky0 : float
        Lab wavevector at ``t = 0`` (:math:`1/d`).
    times : array
        Increasing times from 0 (:math:`2d/U`).

    Returns
    -------
    array (len(times), 4, 4) complex
        :math:`a(t) = G(t) a(0)` for :math:`a = (d\nu, du, dw, d\theta)`.
    """
    t = np.asarray(times, dtype=float)
    cols = [kelvin_evolution(base, kx, ky0, t, np.eye(4)[j]) for j in range(4)]
    return np.stack(cols, axis=-1)


def predicted_correlation(G: np.ndarray, T: np.ndarray, c0: np.ndarray) -> np.ndarray:
    r""":math:`C(s) = T G(s) T^{-1} C(0)` (module docstring).

    Parameters
    ----------
    G : numpy.ndarray
        Propagators :math:`G(s)` of the linearised equations at K times, shape ``(K, 4, 4)``.
    T : numpy.ndarray
        The map from the fields to the sums (:func:`fields_to_sums`), shape ``(4, 4)``.
    c0 : numpy.ndarray
        The equal-time correlation :math:`C(0)` of the sums, shape ``(4, 4)``.

    Returns
    -------
    numpy.ndarray
        :math:`C(s)`, shape ``(K, 4, 4)`` (the units of ``c0``).
    """
    P = np.einsum("ij,ljk,km->lim", T, G, np.linalg.inv(T))
    return np.einsum("lij,jk->lik", P, c0)
