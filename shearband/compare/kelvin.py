"""The linear-response prediction of the Kelvin-mode correlations the DEM measures.

The measurement is :func:`shearband.modes.kelvin.start_correlation` (the correlation
``C(s) = <b(t0 + s) b(t0)^H>`` of the four mode sums ``b`` of a sheared label, module
docstring of :mod:`shearband.modes.kelvin`); linear fluctuating hydrodynamics with white
noise predicts

.. math::

    C(s) = T\\, G(s)\\, T^{-1}\\, C(0),

``G(s)`` the 4x4 propagator of the linearised equations along the sheared label
(:func:`kelvin_propagator`, from :func:`shearband.theory.kelvin_evolution`) and ``T`` the map
from the theory's fields ``(dnu, du, dw, dtheta)`` to the sums (:func:`fields_to_sums`,
docs/spectrum.md section 1).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..theory import kelvin_evolution

__all__ = ["fields_to_sums", "kelvin_propagator", "predicted_correlation"]


def fields_to_sums(nu0: float, theta: float) -> np.ndarray:
    """The 4x4 ``T`` with ``b = T (dnu, du, dw, dtheta)`` to first order.

    ``b = (dnu/nu0, du, dw, (theta dnu/nu0 + dtheta)/2)`` for unit mass, ``theta =
    <|V|^2>`` (units ``U^2/4``; the theory's convention), ``du, dw`` in ``U/2``.
    """
    T = np.zeros((4, 4))
    T[0, 0] = 1.0 / nu0
    T[1, 1] = T[2, 2] = 1.0
    T[3, 0] = 0.5 * theta / nu0
    T[3, 3] = 0.5
    return T


def kelvin_propagator(base: Any, kx: float, ky0: float, times: np.ndarray) -> np.ndarray:
    """The theory's 4x4 propagator ``G(t)`` of the sheared label ``k_y(t) = ky0 - eps kx t``.

    Parameters
    ----------
    base : shearband.theory.BaseState
    kx, ky0 : float
        Lab wavevector at ``t = 0`` (``1/d``).
    times : array
        Increasing times from 0 (``2d/U``).

    Returns
    -------
    array (len(times), 4, 4) complex
        ``a(t) = G(t) a(0)`` for ``a = (dnu, du, dw, dtheta)``.
    """
    t = np.asarray(times, dtype=float)
    cols = [kelvin_evolution(base, kx, ky0, t, np.eye(4)[j]) for j in range(4)]
    return np.stack(cols, axis=-1)


def predicted_correlation(G: np.ndarray, T: np.ndarray, c0: np.ndarray) -> np.ndarray:
    """``C(s) = T G(s) T^{-1} C(0)`` (module docstring); ``G`` of shape (K, 4, 4)."""
    P = np.einsum("ij,ljk,km->lim", T, G, np.linalg.inv(T))
    return np.einsum("lij,jk->lik", P, c0)
