"""Constitutive functions of the Jenkins-Richman hydrodynamics (Table I of the paper).

All functions are vectorised: they accept floats or NumPy arrays (real or complex;
complex arguments are needed by :mod:`shearband.theory.amplitude`, which extracts
Taylor coefficients of the nonlinear equations on a complex contour).  Derivatives
are exact (hand-differentiated), never finite differences.

Units: the paper's (mass ``m``, length ``d``, time ``2d/U``); ``theta`` is the
hydrodynamic temperature ``<|V|^2>`` of Eqs. (hy4), (stress), (chi) (see THEORY.md,
second finding: it is twice the coarse-grained Eq. (cgtm) value).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field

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
    """Radial distribution at contact ``g(nu) = (1 - 7 nu/16) / (1 - nu)^2``, Eq. (radial).

    Raises
    ------
    ValueError
        If ``nu >= 0.7`` (the formula's stated range) or ``nu < 0``.
    """
    _check_nu(nu)
    return (1.0 - 7.0 * nu / 16.0) / (1.0 - nu) ** 2


def radial_distribution_derivative(nu):
    """``dg/dnu = (25/16 - 7 nu/16) / (1 - nu)^3`` (exact)."""
    _check_nu(nu)
    return (25.0 / 16.0 - 7.0 * nu / 16.0) / (1.0 - nu) ** 3


def nu2g(nu):
    """``nu^2 g(nu)``."""
    return nu * nu * radial_distribution(nu)


def nu2g_derivative(nu):
    """``d(nu^2 g)/dnu = 2 nu g + nu^2 g'`` (exact)."""
    return 2.0 * nu * radial_distribution(nu) + nu * nu * radial_distribution_derivative(nu)


@dataclass(frozen=True)
class Closures:
    """Table I of the paper for a restitution coefficient ``e``.

    Parameters
    ----------
    restitution : float
        Normal restitution coefficient ``e`` in (0, 1).
    dissipation : {"paper", "enskog"}
        ``"paper"``: Eq. (chi) as printed.  ``"enskog"``: twice Eq. (chi), both its
        ``theta^{3/2}`` term and its ``div v`` term (the Enskog cooling rate of
        inelastic disks with ``theta = <|V|^2>`` is ``sqrt(2/pi)(1-e^2) nu^2 g
        theta^{3/2}``, twice the printed leading term; we scale the whole of
        Eq. (chi) so that the ratio of its two terms stays as printed).

    Notes
    -----
    ``chi = C nu^2 g theta^{3/2} - C' nu^2 g theta div(v)`` with
    ``C = (1-e^2)/sqrt(2 pi)`` and ``C' = 3 (1-e^2)/8`` (paper), both doubled for
    ``"enskog"``.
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
        """``C`` in ``chi = C nu^2 g theta^{3/2} - ...``."""
        e = self.restitution
        return self.dissipation_factor * (1.0 - e * e) / _SQ2PI

    @property
    def chi_div_coefficient(self) -> float:
        """``C'`` in ``chi = ... - C' nu^2 g theta div(v)``."""
        e = self.restitution
        return self.dissipation_factor * 3.0 * (1.0 - e * e) / 8.0

    # ---- Table I ---------------------------------------------------------------
    def pressure(self, nu):
        """``p(nu) = nu [1 + (1+e) nu g] / 2`` (static pressure ``p theta``)."""
        e = self.restitution
        return 0.5 * nu * (1.0 + (1.0 + e) * nu * radial_distribution(nu))

    def pressure_derivative(self, nu):
        """``dp/dnu = [1 + (1+e) d(nu^2 g)/dnu] / 2``."""
        e = self.restitution
        return 0.5 * (1.0 + (1.0 + e) * nu2g_derivative(nu))

    def bulk_viscosity(self, nu):
        """``xi(nu) = (1+e) nu^2 g / sqrt(2 pi)``."""
        return (1.0 + self.restitution) * nu2g(nu) / _SQ2PI

    def bulk_viscosity_derivative(self, nu):
        """``dxi/dnu``."""
        return (1.0 + self.restitution) * nu2g_derivative(nu) / _SQ2PI

    def _eta_coeffs(self):
        e = self.restitution
        a = 1.0 / (7.0 - 3.0 * e)
        b = (1.0 + e) * (3.0 * e + 1.0) / (4.0 * (7.0 - 3.0 * e))
        c = ((1.0 + e) * (3.0 * e - 1.0) / (8.0 * (7.0 - 3.0 * e)) + 1.0 / math.pi) * (1.0 + e)
        return a, b, c

    def shear_viscosity(self, nu):
        """``eta(nu)`` of Table I (``eta theta^{1/2}`` multiplies ``e_ij`` in Eq. (stress))."""
        a, b, c = self._eta_coeffs()
        g = radial_distribution(nu)
        return _SQPI2 * (a / g + b * nu + c * nu * nu * g)

    def shear_viscosity_derivative(self, nu):
        """``deta/dnu``."""
        a, b, c = self._eta_coeffs()
        g = radial_distribution(nu)
        gp = radial_distribution_derivative(nu)
        return _SQPI2 * (-a * gp / (g * g) + b + c * nu2g_derivative(nu))

    def _kappa_coeffs(self):
        e = self.restitution
        a = 1.0 / ((1.0 + e) * (19.0 - 15.0 * e))
        b = 3.0 * (2.0 * e * e + e + 1.0) / (8.0 * (19.0 - 15.0 * e))
        c = (9.0 * (1.0 + e) * (2.0 * e - 1.0) / (32.0 * (19.0 - 15.0 * e)) + 0.25 / math.pi) * (
            1.0 + e
        )
        return a, b, c

    def heat_conductivity(self, nu):
        """``kappa(nu)`` of Table I."""
        a, b, c = self._kappa_coeffs()
        g = radial_distribution(nu)
        return _SQ2PI * (a / g + b * nu + c * nu * nu * g)

    def heat_conductivity_derivative(self, nu):
        """``dkappa/dnu``."""
        a, b, c = self._kappa_coeffs()
        g = radial_distribution(nu)
        gp = radial_distribution_derivative(nu)
        return _SQ2PI * (-a * gp / (g * g) + b + c * nu2g_derivative(nu))

    def density_heat_coefficient(self, nu):
        """``lambda(nu)`` of Table I (``q = ... - lambda theta^{3/2} grad nu``)."""
        e = self.restitution
        pref = -_SQPI2 * 3.0 * e * (1.0 - e) / (16.0 * (19.0 - 15.0 * e))
        g = radial_distribution(nu)
        return pref * (4.0 / (nu * g) + 3.0 * (1.0 + e)) * nu2g_derivative(nu)

    def transport(self, nu):
        """All of Table I at once, evaluating ``g`` a single time (for hot loops).

        Returns
        -------
        tuple
            ``(p, xi, eta, kappa, lambda, nu^2 g)`` at ``nu``.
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
        """``C(nu)`` in ``chi = C(nu) nu^2 g theta^{3/2} - ...``: here the constant ``C``.

        Measured closures (:class:`MeasuredClosures`) make it a function of ``nu``; the base
        state, the linear matrix and the nonlinear equations read it through this method.
        """
        return self.chi_theta_coefficient

    def cooling_coefficient_derivative(self, nu):
        """``dC/dnu``: 0 for Table I."""
        return 0.0

    def check_nu0(self, nu0: float) -> float:
        """Validate a base-state area fraction for these closures (Table I: any in (0, 0.7))."""
        return nu0

    def dissipation_rate(self, nu, theta, div_v=0.0):
        """Energy dissipation rate ``chi``, Eq. (chi) (times 2 for ``"enskog"``)."""
        n2g = nu2g(nu)
        return (
            self.chi_theta_coefficient * n2g * theta**1.5
            - self.chi_div_coefficient * n2g * theta * div_v
        )

    @classmethod
    def from_rheology(cls, path, degree: int = 2) -> MeasuredClosures:
        """Closures with the pressure, shear viscosity and cooling measured by the DEM.

        Reads a ``shearband rheology --json`` file and fits the ratios of the measured
        functions to Table I (with the Enskog dissipation) by :func:`fit_ratio`; see
        :class:`MeasuredClosures`.

        Parameters
        ----------
        path : path
            The rheology JSON file.
        degree : int
            Degree of the fitted polynomials in ``nu`` (0 .. 4).

        Returns
        -------
        MeasuredClosures
        """
        return measured_closures_from_file(path, degree)


# ---------------------------------------------------------------------------------------
# measured closures: the DEM's own pressure, viscosity and cooling (shearband rheology)
# ---------------------------------------------------------------------------------------
#: Closure functions a steady uniform shear measures (and their reference in Table I).
MEASURED_FUNCTIONS: tuple[str, ...] = ("pressure", "viscosity", "cooling")


@dataclass(frozen=True)
class RatioFit:
    """A weighted least-squares polynomial ``r(nu) = sum_k c_k nu^k`` fitted to DEM data.

    Attributes
    ----------
    what : str
        Which ratio (``"pressure"``: ``p_DEM / p_TableI``; ``"viscosity"``: ``eta_DEM /
        eta_TableI``; ``"cooling"``: ``C_DEM / C_Enskog``).
    coefficients : tuple of float
        ``c_0 .. c_degree`` (ascending powers of ``nu``).
    nu, ratio, error : tuple of float
        The data fitted: area fractions, measured ratios and their standard errors.
    chi2 : float
        ``sum ((ratio - r(nu)) / error)^2``.
    dof : int
        Data points minus coefficients.
    """

    what: str
    coefficients: tuple[float, ...]
    nu: tuple[float, ...]
    ratio: tuple[float, ...]
    error: tuple[float, ...]
    chi2: float
    dof: int

    @property
    def degree(self) -> int:
        """Polynomial degree."""
        return len(self.coefficients) - 1

    @property
    def nu_range(self) -> tuple[float, float]:
        """Smallest and largest fitted area fraction."""
        return min(self.nu), max(self.nu)

    def __call__(self, nu):
        """``r(nu)`` (Horner; real or complex ``nu``, scalar or array)."""
        acc = 0.0 * nu + self.coefficients[-1]
        for c in self.coefficients[-2::-1]:
            acc = acc * nu + c
        return acc

    def derivative(self, nu):
        """``dr/dnu`` (exact)."""
        n = len(self.coefficients)
        if n == 1:
            return 0.0 * nu
        acc = 0.0 * nu + (n - 1) * self.coefficients[-1]
        for k in range(n - 2, 0, -1):
            acc = acc * nu + k * self.coefficients[k]
        return acc

    @property
    def residuals(self) -> tuple[float, ...]:
        """Normalised residuals ``(ratio - r(nu)) / error`` at the data points."""
        return tuple(
            float((r - self(x)) / e)
            for x, r, e in zip(self.nu, self.ratio, self.error, strict=True)
        )

    def to_dict(self) -> dict:
        """JSON-safe form (with the residuals)."""
        return {
            "what": self.what,
            "form": "r(nu) = sum_k c_k nu^k (weighted least squares, 1/error^2)",
            "coefficients": list(self.coefficients),
            "nu": list(self.nu),
            "ratio": list(self.ratio),
            "error": list(self.error),
            "fitted": [float(self(x)) for x in self.nu],
            "residuals": list(self.residuals),
            "chi2": self.chi2,
            "dof": self.dof,
        }


def fit_ratio(nu, ratio, error, degree: int = 2, what: str = "ratio") -> RatioFit:
    """Fit ``r(nu) = sum_{k <= degree} c_k nu^k`` to measured ratios, weights ``1/error^2``.

    Parameters
    ----------
    nu, ratio, error : array_like
        Area fractions, measured ratios and their standard errors (> 0).
    degree : int
        0 .. 4, at most ``len(nu) - 1``.
    what : str
        Label of the ratio.

    Raises
    ------
    ValueError
        For mismatched, non-finite or too few data, non-positive errors, a bad degree.
    """
    x = np.asarray(nu, dtype=float)
    y = np.asarray(ratio, dtype=float)
    w = np.asarray(error, dtype=float)
    if not (x.shape == y.shape == w.shape and x.ndim == 1):
        raise ValueError(f"{what}: nu, ratio and error must be 1D arrays of one length")
    if isinstance(degree, bool) or not isinstance(degree, (int, np.integer)):
        raise TypeError(f"degree must be an integer, got {degree!r}")
    if not 0 <= degree <= 4 or degree > x.size - 1:
        raise ValueError(
            f"degree = {degree} is outside the valid range [0, {min(4, x.size - 1)}] for "
            f"{x.size} data points ({what})"
        )
    if not (np.isfinite(x).all() and np.isfinite(y).all() and np.isfinite(w).all()):
        raise ValueError(f"{what}: the data hold non-finite values")
    if np.any(w <= 0):
        raise ValueError(f"{what}: every error must be > 0")
    A = np.vander(x, degree + 1, increasing=True) / w[:, None]
    coef, *_ = np.linalg.lstsq(A, y / w, rcond=None)
    res = (y - np.vander(x, degree + 1, increasing=True) @ coef) / w
    return RatioFit(
        what=what,
        coefficients=tuple(float(c) for c in coef),
        nu=tuple(float(v) for v in x),
        ratio=tuple(float(v) for v in y),
        error=tuple(float(v) for v in w),
        chi2=float(res @ res),
        dof=int(x.size - degree - 1),
    )


@dataclass(frozen=True)
class MeasuredClosures(Closures):
    """Table I with the pressure, shear viscosity and cooling measured by the DEM.

    Each measured function is Table I times a fitted ratio (:class:`RatioFit`, a
    polynomial in ``nu``, exact derivatives):

    * ``p(nu) = r_p(nu) p_I(nu)`` (static pressure ``p theta``; measured as the mean normal
      stress of the sheared DEM over its temperature);
    * ``eta(nu) = r_eta(nu) eta_I(nu)`` (measured as ``-2 P_xy / (eps theta^{1/2})``);
    * ``chi = C(nu) nu^2 g theta^{3/2} - C' nu^2 g theta div v`` with
      ``C(nu) = r_chi(nu) sqrt(2/pi) (1 - e^2)`` (the Enskog value times the measured ratio;
      measured as the dashpots' dissipated power over ``nu^2 g theta^{3/2}``).

    Not determined by steady simple shear (``div v = 0``, uniform ``theta`` and ``nu``) and
    kept **theoretical** (Table I / Enskog): the bulk viscosity ``xi``, the heat
    conductivity ``kappa``, the density-gradient heat coefficient ``lambda`` and the ``div v``
    term of the cooling ``C' = 2 * 3 (1 - e^2)/8`` (the Enskog value of
    :class:`Closures`).  The measured normal-stress difference ``N1`` has no place in the
    Navier-Stokes-level equations (Eq. (stress) gives ``P_xx = P_yy``) and is not used.

    The fits are DEM data, valid only inside the measured range of ``nu``
    (:meth:`check_nu0` refuses a base state outside it), and at the DEM's contact law: in
    the hard-disk limit (``k_n`` large) the reduced functions depend on ``nu`` and ``e``
    only, which is what makes them portable between box sizes.

    Parameters
    ----------
    restitution : float
        The DEM's restitution coefficient.
    pressure_fit, viscosity_fit, cooling_fit : RatioFit
        The fitted ratios.
    source : str
        Where the data came from (a path), for records.
    """

    dissipation: str = "measured"
    pressure_fit: RatioFit | None = None
    viscosity_fit: RatioFit | None = None
    cooling_fit: RatioFit | None = None
    source: str = field(default="", compare=False)

    def __post_init__(self) -> None:
        e = check_range("restitution", self.restitution, 0.0, 1.0, low_open=True, high_open=True)
        object.__setattr__(self, "restitution", e)
        if self.dissipation != "measured":
            raise ValueError(f"dissipation = {self.dissipation!r} must be 'measured' here")
        for name in ("pressure_fit", "viscosity_fit", "cooling_fit"):
            if not isinstance(getattr(self, name), RatioFit):
                raise TypeError(f"{name} must be a RatioFit, got {getattr(self, name)!r}")

    def _fits(self) -> tuple[RatioFit, RatioFit, RatioFit]:
        assert self.pressure_fit is not None and self.viscosity_fit is not None
        assert self.cooling_fit is not None
        return self.pressure_fit, self.viscosity_fit, self.cooling_fit

    @property
    def nu_range(self) -> tuple[float, float]:
        """The area fractions every fit covers."""
        lo = max(f.nu_range[0] for f in self._fits())
        hi = min(f.nu_range[1] for f in self._fits())
        return lo, hi

    def check_nu0(self, nu0: float) -> float:
        """Refuse a base state outside the measured range of ``nu`` (no extrapolation)."""
        lo, hi = self.nu_range
        if not lo <= nu0 <= hi:
            raise ValueError(
                f"nu0 = {nu0!r} is outside the measured range [{lo:g}, {hi:g}] of the "
                f"measured closures ({self.source or 'rheology data'})"
            )
        return nu0

    # the Enskog constants: C' stays theoretical; C is nu dependent
    @property
    def dissipation_factor(self) -> float:
        """2: the theoretical ``div v`` term is the Enskog one."""
        return 2.0

    @property
    def chi_theta_coefficient(self) -> float:  # type: ignore[override]
        """Not a constant here: use :meth:`cooling_coefficient`."""
        raise TypeError(
            "measured closures have a nu-dependent cooling coefficient: use cooling_coefficient(nu)"
        )

    @property
    def enskog_cooling_coefficient(self) -> float:
        """``sqrt(2/pi) (1 - e^2)``, the reference of the cooling ratio."""
        e = self.restitution
        return 2.0 * (1.0 - e * e) / _SQ2PI

    def cooling_coefficient(self, nu):
        """``C(nu) = r_chi(nu) sqrt(2/pi) (1 - e^2)`` (measured)."""
        return self._fits()[2](nu) * self.enskog_cooling_coefficient

    def cooling_coefficient_derivative(self, nu):
        """``dC/dnu`` (exact)."""
        return self._fits()[2].derivative(nu) * self.enskog_cooling_coefficient

    def pressure(self, nu):
        """``r_p(nu) p_I(nu)`` (measured)."""
        return self._fits()[0](nu) * Closures.pressure(self, nu)

    def pressure_derivative(self, nu):
        """``r_p' p_I + r_p p_I'`` (exact)."""
        f = self._fits()[0]
        return f.derivative(nu) * Closures.pressure(self, nu) + f(
            nu
        ) * Closures.pressure_derivative(self, nu)

    def shear_viscosity(self, nu):
        """``r_eta(nu) eta_I(nu)`` (measured)."""
        return self._fits()[1](nu) * Closures.shear_viscosity(self, nu)

    def shear_viscosity_derivative(self, nu):
        """``r_eta' eta_I + r_eta eta_I'`` (exact)."""
        f = self._fits()[1]
        return f.derivative(nu) * Closures.shear_viscosity(self, nu) + f(
            nu
        ) * Closures.shear_viscosity_derivative(self, nu)

    def transport(self, nu):
        """:meth:`Closures.transport` with the measured ``p`` and ``eta``."""
        p, xi, eta, kap, lam, n2g = Closures.transport(self, nu)
        fp, fe, _ = self._fits()
        return fp(nu) * p, xi, fe(nu) * eta, kap, lam, n2g

    def dissipation_rate(self, nu, theta, div_v=0.0):
        """``chi`` with the measured ``C(nu)`` (and the theoretical Enskog ``C'``)."""
        n2g = nu2g(nu)
        return (
            self.cooling_coefficient(nu) * n2g * theta**1.5
            - self.chi_div_coefficient * n2g * theta * div_v
        )

    def describe(self) -> dict:
        """The fits (data, coefficients, residuals) and what stays theoretical (JSON-safe)."""
        return {
            "dissipation": "measured",
            "restitution": self.restitution,
            "source": self.source,
            "nu_range": list(self.nu_range),
            "fits": {f.what: f.to_dict() for f in self._fits()},
            "measured": {
                "pressure": "p(nu) = r_p(nu) x Table I p(nu)",
                "viscosity": "eta(nu) = r_eta(nu) x Table I eta(nu)",
                "cooling": "C(nu) = r_chi(nu) x sqrt(2/pi)(1 - e^2) in chi = C nu^2 g theta^1.5",
            },
            "theoretical": {
                "bulk_viscosity": "Table I xi (div v = 0 in steady simple shear)",
                "heat_conductivity": "Table I kappa (theta is uniform in steady simple shear)",
                "density_heat_coefficient": "Table I lambda (nu is uniform)",
                "cooling_div_v": "Enskog C' = 3(1-e^2)/4 (div v = 0)",
                "normal_stress_difference": "measured but not used: Eq. (stress) has no N1",
            },
        }


def measured_closures_from_file(path, degree: int = 2) -> MeasuredClosures:
    """:meth:`Closures.from_rheology`: read a rheology JSON file and fit the three ratios.

    The file (written by ``shearband rheology --json``) holds, per area fraction, the
    reduced measured functions ``reduced.p``, ``reduced.eta``, ``reduced.chi_coefficient``
    as ``[value, standard error]`` (theory units, ``theta = <|V|^2>``).  The ratios to Table I
    (``p``, ``eta``) and to the Enskog cooling coefficient are fitted by :func:`fit_ratio`.

    Raises
    ------
    FileNotFoundError, ValueError
        For a missing or unreadable file, or one that is not a rheology file (one line
        naming it).
    """
    from ..io import read_json

    doc = read_json(path, "rheology file")
    where = os.fspath(path)
    if not isinstance(doc, dict) or doc.get("kind") != "shearband rheology":
        raise ValueError(f"rheology file {where} is not a shearband rheology JSON file")
    try:
        e = float(doc["parameters"]["restitution"])
        pts = list(doc["points"])
        nu = np.array([float(p["area_fraction"]) for p in pts])
        red = {
            k: np.array([[float(v) for v in p["reduced"][k]] for p in pts])
            for k in ("p", "eta", "chi_coefficient")
        }
    except (KeyError, TypeError, ValueError, IndexError) as exc:
        raise ValueError(f"rheology file {where} lacks the reduced closures ({exc})") from None
    table = Closures(e, "enskog")
    fits = (
        fit_ratio(
            nu,
            red["p"][:, 0] / table.pressure(nu),
            red["p"][:, 1] / table.pressure(nu),
            degree,
            "pressure",
        ),
        fit_ratio(
            nu,
            red["eta"][:, 0] / table.shear_viscosity(nu),
            red["eta"][:, 1] / table.shear_viscosity(nu),
            degree,
            "viscosity",
        ),
        fit_ratio(
            nu,
            red["chi_coefficient"][:, 0] / table.chi_theta_coefficient,
            red["chi_coefficient"][:, 1] / table.chi_theta_coefficient,
            degree,
            "cooling",
        ),
    )
    return MeasuredClosures(e, "measured", *fits, source=where)
