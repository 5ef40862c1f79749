r"""Constitutive functions of the Jenkins-Richman hydrodynamics (Table I of the paper).

All functions are vectorised: they accept floats or NumPy arrays (real or complex;
complex arguments are needed by :mod:`shearband.theory.amplitude`, which extracts
Taylor coefficients of the nonlinear equations on a complex contour).  Derivatives
are exact (hand-differentiated), never finite differences.

Units: the paper's (mass ``m``, length ``d``, time :math:`2d/U`); ``theta`` is the hydrodynamic
temperature :math:`\langle \lvert V\rvert ^2 \rangle` of Eqs. (hy4), (stress), (chi) (see
docs/findings.md, second finding: it is twice the coarse-grained Eq. (cgtm) value).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..params import check_range

#: Upper limit of the radial distribution function's validity, Eq. (radial).
NU_MAX: float = 0.7

#: Dissipation models: the paper's Eq. (chi) as printed, and twice it (Enskog).
DISSIPATION_MODELS: tuple[str, ...] = ("paper", "enskog")

_SQ2PI = math.sqrt(2.0 * math.pi)
_SQPI2 = math.sqrt(math.pi / 2.0)


def _check_nu(nu):
    """Refuse area fractions outside [0, 0.7) (real part for complex input)."""
    arr = np.asarray(nu)
    re = arr.real
    if np.any(~np.isfinite(re)) or np.any(re >= NU_MAX) or np.any(re < 0.0):
        bad = re[(re >= NU_MAX) | (re < 0.0) | ~np.isfinite(re)].ravel()[0]
        raise ValueError(
            f"nu = {float(bad)!r} is outside the valid range [0, {NU_MAX}) of the radial "
            "distribution function g(nu), Eq. (radial)"
        )
    return nu


def radial_distribution(nu):
    r"""Radial distribution at contact :math:`g(\nu) = (1 - 7 \nu/16) / (1 - \nu)^2`, Eq. (radial).

    Raises
    ------
    ValueError
        If :math:`\nu \ge 0.7` (the formula's stated range) or :math:`\nu < 0`.
    """
    _check_nu(nu)
    return (1.0 - 7.0 * nu / 16.0) / (1.0 - nu) ** 2


def radial_distribution_derivative(nu):
    r""":math:`dg/d\nu = (25/16 - 7 \nu/16) / (1 - \nu)^3` (exact)."""
    _check_nu(nu)
    return (25.0 / 16.0 - 7.0 * nu / 16.0) / (1.0 - nu) ** 3


def nu2g(nu):
    r""":math:`\nu^2 g(\nu)`."""
    return nu * nu * radial_distribution(nu)


def nu2g_derivative(nu):
    r""":math:`d(\nu^2 g)/d\nu = 2 \nu g + \nu^2 g'` (exact)."""
    return 2.0 * nu * radial_distribution(nu) + nu * nu * radial_distribution_derivative(nu)


def _table_form(pref, coeffs, nu):
    r""":math:`p (a/g + b \nu + c \nu^2 g)`: Table I's form of :math:`\eta`, :math:`\kappa`."""
    a, b, c = coeffs
    g = radial_distribution(nu)
    return pref * (a / g + b * nu + c * nu * nu * g)


def _table_form_derivative(pref, coeffs, nu):
    r""":math:`\nu`-derivative of :func:`_table_form` (exact)."""
    a, b, c = coeffs
    g = radial_distribution(nu)
    gp = radial_distribution_derivative(nu)
    return pref * (-a * gp / (g * g) + b + c * nu2g_derivative(nu))


@dataclass(frozen=True)
class Closures:
    r"""Table I of the paper for a restitution coefficient :math:`e`.

    Parameters
    ----------
    restitution : float
        Normal restitution coefficient :math:`e` in (0, 1).
    dissipation : {"paper", "enskog"}
        ``"paper"``: Eq. (chi) as printed.  ``"enskog"``: twice Eq. (chi), both its
        :math:`\theta^{3/2}` term and its :math:`\nabla \cdot v` term (the Enskog cooling
        rate of inelastic disks with :math:`\theta = \langle |V|^2 \rangle` is
        :math:`\sqrt{2/\pi}(1-e^2) \nu^2 g \theta^{3/2}`, twice the printed leading term; we
        scale the whole of Eq. (chi) so that the ratio of its two terms stays as printed).

    Notes
    -----
    .. math::

        \chi = C \nu^2 g \theta^{3/2} - C' \nu^2 g \theta \nabla \cdot v

    with :math:`C = (1-e^2)/\sqrt{2 \pi}` and :math:`C' = 3 (1-e^2)/8` (paper), both doubled
    for ``"enskog"``.
    """

    restitution: float
    dissipation: str = "paper"

    def __post_init__(self) -> None:
        e = check_range("restitution", self.restitution, 0.0, 1.0, low_open=True, high_open=True)
        object.__setattr__(self, "restitution", e)
        if self.dissipation not in DISSIPATION_MODELS:
            raise ValueError(
                f"dissipation = {self.dissipation!r} is not one of {DISSIPATION_MODELS}"
            )

    # ---- dissipation constants -------------------------------------------------
    @property
    def dissipation_factor(self) -> float:
        """1 for ``"paper"``, 2 for ``"enskog"``."""
        return 1.0 if self.dissipation == "paper" else 2.0

    @property
    def chi_theta_coefficient(self) -> float:
        r""":math:`C` in :math:`\chi = C \nu^2 g \theta^{3/2} - \dots`."""
        e = self.restitution
        return self.dissipation_factor * (1.0 - e * e) / _SQ2PI

    @property
    def chi_div_coefficient(self) -> float:
        r""":math:`C'` in :math:`\chi = \dots - C' \nu^2 g \theta \nabla \cdot v`."""
        e = self.restitution
        return self.dissipation_factor * 3.0 * (1.0 - e * e) / 8.0

    # ---- Table I ---------------------------------------------------------------
    def pressure(self, nu):
        r""":math:`p(\nu) = \nu [1 + (1+e) \nu g] / 2` (static pressure :math:`p \theta`)."""
        e = self.restitution
        return 0.5 * nu * (1.0 + (1.0 + e) * nu * radial_distribution(nu))

    def pressure_derivative(self, nu):
        r""":math:`dp/d\nu = [1 + (1+e) \, d(\nu^2 g)/d\nu] / 2`."""
        e = self.restitution
        return 0.5 * (1.0 + (1.0 + e) * nu2g_derivative(nu))

    def bulk_viscosity(self, nu):
        r""":math:`\xi(\nu) = (1+e) \nu^2 g / \sqrt{2 \pi}`."""
        return (1.0 + self.restitution) * nu2g(nu) / _SQ2PI

    def bulk_viscosity_derivative(self, nu):
        r""":math:`d\xi/d\nu`."""
        return (1.0 + self.restitution) * nu2g_derivative(nu) / _SQ2PI

    def _eta_coeffs(self):
        e = self.restitution
        a = 1.0 / (7.0 - 3.0 * e)
        b = (1.0 + e) * (3.0 * e + 1.0) / (4.0 * (7.0 - 3.0 * e))
        c = ((1.0 + e) * (3.0 * e - 1.0) / (8.0 * (7.0 - 3.0 * e)) + 1.0 / math.pi) * (1.0 + e)
        return a, b, c

    def shear_viscosity(self, nu):
        r""":math:`\eta(\nu)` of Table I.

        :math:`\eta \theta^{1/2}` multiplies :math:`e_{ij}` in Eq. (stress).
        """
        return _table_form(_SQPI2, self._eta_coeffs(), nu)

    def shear_viscosity_derivative(self, nu):
        r""":math:`d\eta/d\nu`."""
        return _table_form_derivative(_SQPI2, self._eta_coeffs(), nu)

    def _kappa_coeffs(self):
        e = self.restitution
        a = 1.0 / ((1.0 + e) * (19.0 - 15.0 * e))
        b = 3.0 * (2.0 * e * e + e + 1.0) / (8.0 * (19.0 - 15.0 * e))
        c = (9.0 * (1.0 + e) * (2.0 * e - 1.0) / (32.0 * (19.0 - 15.0 * e)) + 0.25 / math.pi) * (
            1.0 + e
        )
        return a, b, c

    def heat_conductivity(self, nu):
        r""":math:`\kappa(\nu)` of Table I."""
        return _table_form(_SQ2PI, self._kappa_coeffs(), nu)

    def heat_conductivity_derivative(self, nu):
        r""":math:`d\kappa/d\nu`."""
        return _table_form_derivative(_SQ2PI, self._kappa_coeffs(), nu)

    def density_heat_coefficient(self, nu):
        r""":math:`\lambda(\nu)` of Table I.

        It enters the heat flux as :math:`q = \dots - \lambda \theta^{3/2} \nabla \nu`.
        """
        e = self.restitution
        pref = -_SQPI2 * 3.0 * e * (1.0 - e) / (16.0 * (19.0 - 15.0 * e))
        g = radial_distribution(nu)
        return pref * (4.0 / (nu * g) + 3.0 * (1.0 + e)) * nu2g_derivative(nu)

    def transport(self, nu):
        r"""All of Table I at once, evaluating :math:`g` a single time (for hot loops).

        Returns
        -------
        tuple
            :math:`(p, \xi, \eta, \kappa, \lambda, \nu^2 g)` at ``nu``.
        """
        _check_nu(nu)
        e = self.restitution
        g = (1.0 - 7.0 * nu / 16.0) / (1.0 - nu) ** 2
        gp = (25.0 / 16.0 - 7.0 * nu / 16.0) / (1.0 - nu) ** 3
        n2g = nu * nu * g
        dn2g = 2.0 * nu * g + nu * nu * gp
        p = 0.5 * nu * (1.0 + (1.0 + e) * nu * g)
        xi = (1.0 + e) * n2g / _SQ2PI
        a, b, c = self._eta_coeffs()
        eta = _SQPI2 * (a / g + b * nu + c * n2g)
        a, b, c = self._kappa_coeffs()
        kap = _SQ2PI * (a / g + b * nu + c * n2g)
        pref = -_SQPI2 * 3.0 * e * (1.0 - e) / (16.0 * (19.0 - 15.0 * e))
        lam = pref * (4.0 / (nu * g) + 3.0 * (1.0 + e)) * dn2g
        return p, xi, eta, kap, lam, n2g

    def cooling_coefficient(self, nu):
        r""":math:`C(\nu)` in :math:`\chi = C(\nu) \nu^2 g \theta^{3/2} - \dots`: here a constant.

        Measured closures (:class:`MeasuredClosures`) make it a function of ``nu``; the base
        state, the linear matrix and the nonlinear equations read it through this method.
        """
        return self.chi_theta_coefficient

    def cooling_coefficient_derivative(self, nu):
        r""":math:`dC/d\nu`: 0 for Table I."""
        return 0.0

    def check_nu0(self, nu0: float) -> float:
        """Validate a base-state area fraction for these closures (Table I: any in (0, 0.7))."""
        return nu0

    def dissipation_rate(self, nu, theta, div_v=0.0):
        r"""Energy dissipation rate :math:`\chi`, Eq. (chi) (times 2 for ``"enskog"``).

        .. math::

            \chi = C(\nu) \nu^2 g(\nu) \theta^{3/2} - C' \nu^2 g(\nu) \theta \nabla \cdot v

        with :math:`C(\nu)` from :meth:`cooling_coefficient` (a constant for Table I, measured
        for :class:`MeasuredClosures`); the divergence coefficient :math:`C'` is the
        theoretical (Enskog) one.

        Parameters
        ----------
        nu : float or numpy.ndarray
            Area fraction :math:`\nu` (dimensionless).
        theta : float or numpy.ndarray
            Temperature :math:`\theta = \langle |V|^2 \rangle`, in :math:`U^2/4`.
        div_v : float or numpy.ndarray
            Velocity divergence :math:`\nabla \cdot v`, in :math:`1/(2d/U)`.

        Returns
        -------
        float or numpy.ndarray
            :math:`\chi` per unit area, in :math:`m (U/2)^3/d^3`.
        """
        n2g = nu2g(nu)
        return (
            self.cooling_coefficient(nu) * n2g * theta**1.5
            - self.chi_div_coefficient * n2g * theta * div_v
        )
