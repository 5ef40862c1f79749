"""phi-functions of ETDRK4 for a scalar argument (cached numba; shared by :mod:`.etdrk4`
and :mod:`.kelvin_weights`).

``phi_k(z) = sum_n z^n / (n + k)!``: a 30-term Taylor series for ``|z| < 1``, the closed forms
otherwise; the ETDRK4 weights ``f1 = h(phi1 - 3 phi2 + 4 phi3)``, ``f2 = h(phi2 - 2 phi3)``,
``f3 = h(4 phi3 - phi2)`` in the Kassam-Trefethen form whose numerators do not cancel for large
``|z|`` (relative error <= 1e-13, tested in ``tests/tdgl/test_spectral.py``).
"""

from __future__ import annotations

import numba as nb
import numpy as np

__all__: list[str] = []

_TAYLOR_TERMS = 30


@nb.njit(cache=True)
def _phi123(z):
    """phi_1, phi_2, phi_3 of a scalar (real or complex) argument."""
    if abs(z) < 1.0:  # Taylor: phi_k(z) = sum_n z^n / (n+k)!
        p1 = 0.0 * z
        p2 = 0.0 * z
        p3 = 0.0 * z
        term = 1.0 + 0.0 * z  # z^n
        fact = 1.0  # n!
        for n in range(_TAYLOR_TERMS):
            f1 = fact * (n + 1)
            f2 = f1 * (n + 2)
            f3 = f2 * (n + 3)
            p1 += term / f1
            p2 += term / f2
            p3 += term / f3
            term = term * z
            fact *= n + 1
        return p1, p2, p3
    ez = np.exp(z)
    p1 = (ez - 1.0) / z
    p2 = (ez - 1.0 - z) / (z * z)
    p3 = (ez - 1.0 - z - 0.5 * z * z) / (z * z * z)
    return p1, p2, p3


@nb.njit(cache=True, inline="always")
def _f123(z, ez, h):
    """ETDRK4 weights ``f1, f2, f3`` of ``z = h L`` (``ez = exp(z)``).

    ``|z| < 1``: Taylor series of phi_1..phi_3; otherwise the Kassam-Trefethen closed
    forms, whose numerators do not cancel for large ``|z|`` (unlike phi_2 - 2 phi_3).
    """
    if abs(z) < 1.0:
        p1, p2, p3 = _phi123(z)
        return h * (p1 - 3.0 * p2 + 4.0 * p3), h * (p2 - 2.0 * p3), h * (4.0 * p3 - p2)
    z3 = z * z * z
    return (
        h * (-4.0 - z + ez * (4.0 - 3.0 * z + z * z)) / z3,
        h * (2.0 + z + ez * (z - 2.0)) / z3,
        h * (-4.0 - 3.0 * z - z * z + ez * (4.0 - z)) / z3,
    )
