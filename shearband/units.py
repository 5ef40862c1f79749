r"""The one unit system of shearband and its conversions.

Inside the package every quantity is expressed in the paper's units (Sec. II A):

* mass in :math:`m` (the disk mass),
* length in :math:`d` (the disk diameter),
* time in :math:`2d/U` (:math:`U` is the relative speed of the Lees-Edwards images).

Consequently velocities are in :math:`U/2` (the images move at :math:`\pm 1`), forces in
:math:`m U^2 / (4 d)`, spring constants in :math:`m U^2 / (4 d^2)`, damping constants in
:math:`m U / (2 d)` and the granular temperature :math:`\theta` in :math:`U^2/4`.  The shear
rate is :math:`\varepsilon = 2 d / L`, the slow time :math:`\tau = \varepsilon^2 t` and the slow
lengths :math:`(\xi, \zeta) = \varepsilon (x, y)`.

The paper quotes its contact law in the "U units" :math:`m U^2/d^2` (spring) and
:math:`m U/d` (dashpot); :func:`spring_from_u_units` and :func:`damping_from_u_units`
convert once, here.  The restitution coefficient
:math:`e = \exp(-\pi / \sqrt{2 m k_n / \eta_n^2 - 1})` (Eq. (e)) is invariant under the
conversion because :math:`m k_n / \eta_n^2` is dimensionless.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, TypeVar

from .docstrings import fill_in_docstring

if TYPE_CHECKING:  # numpy only for the annotations: importing shearband stays light
    import numpy as np

    # a time or an array of times
    _TimeLike = TypeVar("_TimeLike", float, np.ndarray)

#: Shear velocity ``U`` (relative speed of the upper and lower images) in paper units ``U/2``.
SHEAR_VELOCITY: float = 2.0

#: Time unit of the paper (``2d/U``) expressed in ``d/U``.
TIME_UNIT_IN_D_OVER_U: float = 2.0


def spring_from_u_units(k_n: float) -> float:
    """Convert a spring constant from :math:`m U^2/d^2` to paper units :math:`m U^2/(4 d^2)`.

    Parameters
    ----------
    k_n : float
        Spring constant in :math:`m U^2 / d^2` (paper Sec. III A: 500).

    Returns
    -------
    float
        The same spring constant in :math:`m / (2d/U)^2` (i.e. :math:`4 k_n`).
    """
    return 4.0 * k_n


def damping_from_u_units(eta_n: float) -> float:
    r"""Convert a dashpot constant from :math:`m U/d` to paper units :math:`m U/(2 d)`.

    Parameters
    ----------
    eta_n : float
        Damping constant in :math:`m U / d` (paper Sec. III A: 1.0).

    Returns
    -------
    float
        The same constant in :math:`m / (2d/U)` (i.e. :math:`2 \eta_n`).
    """
    return 2.0 * eta_n


def spring_to_u_units(k: float) -> float:
    """Inverse of :func:`spring_from_u_units` (paper units -> :math:`m U^2/d^2`)."""
    return k / 4.0


def damping_to_u_units(eta: float) -> float:
    """Inverse of :func:`damping_from_u_units` (paper units -> :math:`m U/d`)."""
    return eta / 2.0


def time_to_d_over_u(t: float) -> float:
    """Convert a time in paper units :math:`2d/U` to :math:`d/U`."""
    return TIME_UNIT_IN_D_OVER_U * t


def time_from_d_over_u(t: float) -> float:
    """Convert a time in :math:`d/U` to paper units :math:`2d/U`."""
    return t / TIME_UNIT_IN_D_OVER_U


@fill_in_docstring
def shear_rate(box_length: float) -> float:
    r"""Dimensionless shear rate :math:`\varepsilon = 2 d / L` for a box of side ``box_length``.

    Parameters
    ----------
    box_length : float
        {ARG_BOX_LENGTH}

    Returns
    -------
    float
        :math:`\varepsilon = 2/L` (dimensionless).
    """
    return 2.0 / box_length


def tau_from_t(t: _TimeLike, eps: float) -> _TimeLike:
    r"""Slow time :math:`\tau = \varepsilon^2 t`.

    Parameters
    ----------
    t : float or numpy.ndarray
        Time(s) in :math:`2d/U`.
    eps : float
        Shear rate :math:`\varepsilon = 2d/L` (dimensionless).

    Returns
    -------
    float or numpy.ndarray
        :math:`\tau` (dimensionless slow time), of the type of ``t``.
    """
    return eps * eps * t


def t_from_tau(tau: _TimeLike, eps: float) -> _TimeLike:
    r"""Time :math:`t = \tau / \varepsilon^2` for the slow time :math:`\tau`.

    Parameters
    ----------
    tau : float or numpy.ndarray
        Slow time(s) :math:`\tau` (dimensionless).
    eps : float
        Shear rate :math:`\varepsilon = 2d/L` (dimensionless).

    Returns
    -------
    float or numpy.ndarray
        :math:`t` in :math:`2d/U`, of the type of ``tau``.
    """
    return tau / (eps * eps)


def restitution_coefficient(k: float, eta: float, mass: float = 1.0) -> float:
    r"""Normal restitution coefficient of the linear spring-dashpot law, Eq. (e).

    .. math::

        e = \exp\left(-\frac{\pi}{\sqrt{2 m k / \eta^2 - 1}}\right)

    for a pair of equal disks of mass :math:`m` (reduced mass :math:`m/2`); valid in any
    consistent unit system.

    Parameters
    ----------
    k : float
        Normal spring constant :math:`k` (paper units :math:`m U^2/(4 d^2)`, or
        :math:`m U^2/d^2` together with ``eta`` in :math:`m U/d`).
    eta : float
        Normal damping constant :math:`\eta` in the matching unit (:math:`m U/(2d)` in paper
        units); 0 gives :math:`e = 1`.
    mass : float
        Disk mass :math:`m`, in :math:`m`.

    Returns
    -------
    float
        The restitution coefficient :math:`e` (dimensionless).

    Examples
    --------
    The paper's contact law in either unit system:

    >>> from shearband.units import (damping_from_u_units, restitution_coefficient,
    ...     spring_from_u_units)
    >>> round(restitution_coefficient(500.0, 1.0), 6)
    0.905384
    >>> round(restitution_coefficient(spring_from_u_units(500.0), damping_from_u_units(1.0)), 6)
    0.905384
    """
    if eta == 0.0:
        return 1.0
    return math.exp(-math.pi / math.sqrt(2.0 * mass * k / eta**2 - 1.0))


def contact_time(k: float, eta: float, mass: float = 1.0) -> float:
    r"""Duration of a binary contact of the linear spring-dashpot law.

    .. math::

        t_c = \frac{\pi}{\sqrt{2 k / m - (\eta / m)^2}}

    Parameters
    ----------
    k : float
        Normal spring constant (paper units :math:`m U^2/(4 d^2)`).
    eta : float
        Normal damping constant (paper units :math:`m U/(2d)`).
    mass : float
        Disk mass, in :math:`m`.

    Returns
    -------
    float
        :math:`t_c` in the time unit implied by ``k`` and ``eta`` (:math:`2d/U` in paper
        units).
    """
    return math.pi / math.sqrt(2.0 * k / mass - (eta / mass) ** 2)
