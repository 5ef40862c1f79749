r"""Measured closures: the DEM's own pressure, shear viscosity and cooling (``shearband rheology``).

Steady uniform shear of the DEM measures, at each area fraction, the functions of Table I
that it can determine (:mod:`shearband.rheology`): the static pressure :math:`p(\nu)`, the shear
viscosity :math:`\eta(\nu)` and the cooling coefficient :math:`C(\nu)` of Eq. (chi).
:func:`fit_ratio` fits their ratios to Table I (Enskog dissipation for ``C``) by a low-order
polynomial in ``nu``; :class:`MeasuredClosures` is a :class:`~.closures.Closures` with those
three replaced (exact derivatives; real or complex ``nu``), everything else theoretical.
:meth:`MeasuredClosures.from_rheology(path) <MeasuredClosures.from_rheology>` is the
entry point.  Every fit is labelled as a fit to DEM data and carries its data and residuals.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

import numpy as np

from ..io import read_json
from ..params import check_range
from .closures import _SQ2PI, Closures

__all__ = [
    "MEASURED_FUNCTIONS",
    "MeasuredClosures",
    "RatioFit",
    "fit_ratio",
    "measured_closures_from_doc",
    "measured_closures_from_file",
]

#: Closure functions a steady uniform shear measures (and their reference in Table I).
MEASURED_FUNCTIONS: tuple[str, ...] = ("pressure", "viscosity", "cooling")


@dataclass(frozen=True)
class RatioFit:
    r"""A weighted least-squares polynomial :math:`r(\nu) = \sum_k c_k \nu^k` fitted to DEM data.

    Attributes
    ----------
    what : str
        Which ratio (``"pressure"``: :math:`p_\text{DEM} / p_\text{I}`; ``"viscosity"``:
        :math:`\eta_\text{DEM} / \eta_\text{I}`; ``"cooling"``:
        :math:`C_\text{DEM} / C_\text{Enskog}`; I for Table I).
    coefficients : tuple of float
        :math:`c_0, \dots, c_\text{degree}` (ascending powers of :math:`\nu`).
    nu, ratio, error : tuple of float
        The data fitted: area fractions, measured ratios and their standard errors.
    chi2 : float
        :math:`\chi^2 = \sum_i ((r_i - r(\nu_i)) / \sigma_i)^2` (measured ratios :math:`r_i`,
        errors :math:`\sigma_i`).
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
        r""":math:`dr/d\nu` (exact)."""
        n = len(self.coefficients)
        if n == 1:
            return 0.0 * nu
        acc = 0.0 * nu + (n - 1) * self.coefficients[-1]
        for k in range(n - 2, 0, -1):
            acc = acc * nu + k * self.coefficients[k]
        return acc

    @property
    def p_value(self) -> float:
        r"""Probability of a :math:`\chi^2` at least this large if model and errors are right."""
        from scipy.stats import chi2 as chi2_dist  # deferred: scipy is heavy, loaded on first use

        return float(chi2_dist.sf(self.chi2, self.dof)) if self.dof > 0 else float("nan")

    @property
    def residuals(self) -> tuple[float, ...]:
        r"""Normalised residuals :math:`(r_i - r(\nu_i)) / \sigma_i` at the data points."""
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
            "degree": self.degree,
            "p_value": self.p_value,
            "label": "fit to DEM data (shearband rheology)",
        }


#: ``degree="auto"``: the lowest degree whose chi^2 has at least this p-value.
AUTO_P_VALUE: float = 0.05

#: Highest polynomial degree of a fit.
MAX_DEGREE: int = 4


def fit_ratio(nu, ratio, error, degree: int | str = "auto", what: str = "ratio") -> RatioFit:
    r"""Fit :math:`r(\nu) = \sum_{k \le \text{degree}} c_k \nu^k` to measured ratios.

    The weights are :math:`1/\sigma_i^2` (the standard errors :math:`\sigma_i`).

    Parameters
    ----------
    nu, ratio, error : array_like
        Area fractions, measured ratios and their standard errors (> 0).
    degree : int or "auto"
        0 .. 4, at most :math:`\operatorname{len}(\nu) - 1`; ``"auto"``: the lowest degree (at most
        4, leaving at least one degree of freedom) whose :math:`\chi^2` has a p-value of at least
        :data:`AUTO_P_VALUE` = 0.05 (else the highest tried).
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
    if degree == "auto":
        from scipy.stats import chi2 as chi2_dist  # deferred: scipy is heavy, loaded on first use

        top = min(MAX_DEGREE, x.size - 2)
        if top < 0:
            raise ValueError(f"{what}: {x.size} data points are too few for a fit")
        best = None
        for d in range(top + 1):
            best = fit_ratio(x, y, w, d, what)
            if chi2_dist.sf(best.chi2, best.dof) >= AUTO_P_VALUE:
                break
        assert best is not None
        return best
    if isinstance(degree, bool) or not isinstance(degree, (int, np.integer)):
        raise TypeError(f"degree must be an integer or 'auto', got {degree!r}")
    if not 0 <= degree <= MAX_DEGREE or degree > x.size - 1:
        raise ValueError(
            f"degree = {degree} is outside the valid range [0, {min(MAX_DEGREE, x.size - 1)}] for "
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
    r"""Table I with the pressure, shear viscosity and cooling measured by the DEM.

    Each measured function is Table I times a fitted ratio (:class:`RatioFit`, a
    polynomial in :math:`\nu`, exact derivatives):

    * :math:`p(\nu) = r_p(\nu) p_I(\nu)` (static pressure :math:`p \theta`; measured as the
      mean normal stress of the sheared DEM over its temperature);
    * :math:`\eta(\nu) = r_\eta(\nu) \eta_I(\nu)` (measured as
      :math:`-2 P_{xy} / (\varepsilon \theta^{1/2})`);
    * :math:`\chi = C(\nu) \nu^2 g \theta^{3/2} - C' \nu^2 g \theta \nabla \cdot v` with
      :math:`C(\nu) = r_\chi(\nu) \sqrt{2/\pi} (1 - e^2)` (the Enskog value times the
      measured ratio; measured as the dashpots' dissipated power over
      :math:`\nu^2 g \theta^{3/2}`).

    Not determined by steady simple shear (:math:`\nabla \cdot v = 0`, uniform :math:`\theta`
    and :math:`\nu`) and kept **theoretical** (Table I / Enskog): the bulk viscosity
    :math:`\xi`, the heat conductivity :math:`\kappa`, the density-gradient heat coefficient
    :math:`\lambda` and the :math:`\nabla \cdot v` term of the cooling
    :math:`C' = 2 \cdot 3 (1 - e^2)/8` (the Enskog value of :class:`Closures`).  The measured
    normal-stress difference :math:`N_1` has no place in the Navier-Stokes-level equations
    (Eq. (stress) gives :math:`P_{xx} = P_{yy}`) and is not used.

    The fits are DEM data, valid only inside the measured range of :math:`\nu`
    (:meth:`check_nu0` refuses a base state outside it), and at the DEM's contact law: in
    the hard-disk limit (:math:`k_n` large) the reduced functions depend on :math:`\nu` and
    :math:`e` only, which is what makes them portable between box sizes.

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

    @classmethod
    def from_rheology(cls, path: str | os.PathLike, degree: int | str = "auto") -> MeasuredClosures:
        r"""Closures with the pressure, shear viscosity and cooling measured by the DEM.

        Reads a ``shearband rheology --out`` file and fits the ratios of the measured
        functions to Table I (with the Enskog dissipation) by :func:`fit_ratio`
        (:func:`measured_closures_from_file`).

        Parameters
        ----------
        path : path
            The rheology JSON file.
        degree : int or "auto"
            Degree of the fitted polynomials in ``nu`` (0 .. 4), or ``"auto"``: per function
            the lowest degree with an acceptable :math:`\chi^2` (:func:`fit_ratio`).
        """
        return measured_closures_from_file(path, degree)

    def __post_init__(self) -> None:
        e = check_range("restitution", self.restitution, 0.0, 1.0, low_open=True, high_open=True)
        object.__setattr__(self, "restitution", e)
        if self.dissipation != "measured":
            raise ValueError(f"dissipation = {self.dissipation!r} must be 'measured' here")
        for name in ("pressure_fit", "viscosity_fit", "cooling_fit"):
            if not isinstance(getattr(self, name), RatioFit):
                raise TypeError(f"{name} must be a RatioFit, got {getattr(self, name)!r}")

    def _fits(self) -> tuple[RatioFit, RatioFit, RatioFit]:
        assert self.pressure_fit is not None
        assert self.viscosity_fit is not None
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
    def chi_theta_coefficient(self) -> float:
        """Not a constant here: use :meth:`cooling_coefficient`."""
        raise TypeError(
            "measured closures have a nu-dependent cooling coefficient: use cooling_coefficient(nu)"
        )

    @property
    def enskog_cooling_coefficient(self) -> float:
        r""":math:`\sqrt{2/\pi} (1 - e^2)`, the reference of the cooling ratio."""
        e = self.restitution
        return 2.0 * (1.0 - e * e) / _SQ2PI

    def cooling_coefficient(self, nu):
        r""":math:`C(\nu) = r_\chi(\nu) \sqrt{2/\pi} (1 - e^2)` (measured)."""
        return self._fits()[2](nu) * self.enskog_cooling_coefficient

    def cooling_coefficient_derivative(self, nu):
        r""":math:`dC/d\nu` (exact)."""
        return self._fits()[2].derivative(nu) * self.enskog_cooling_coefficient

    def _ratio_derivative(self, fit: int, value, derivative, nu):
        """:math:`r' v + r v'` for the ratio ``self._fits()[fit]`` times Table I's ``value``."""
        f = self._fits()[fit]
        return f.derivative(nu) * value(self, nu) + f(nu) * derivative(self, nu)

    def pressure(self, nu):
        r""":math:`r_p(\nu) p_I(\nu)` (measured)."""
        return self._fits()[0](nu) * Closures.pressure(self, nu)

    def pressure_derivative(self, nu):
        r""":math:`r_p' p_I + r_p p_I'` (exact)."""
        return self._ratio_derivative(0, Closures.pressure, Closures.pressure_derivative, nu)

    def shear_viscosity(self, nu):
        r""":math:`r_\eta(\nu) \eta_I(\nu)` (measured)."""
        return self._fits()[1](nu) * Closures.shear_viscosity(self, nu)

    def shear_viscosity_derivative(self, nu):
        r""":math:`r_\eta' \eta_I + r_\eta \eta_I'` (exact)."""
        return self._ratio_derivative(
            1, Closures.shear_viscosity, Closures.shear_viscosity_derivative, nu
        )

    def transport(self, nu):
        """:meth:`Closures.transport` with the measured ``p`` and ``eta``."""
        p, xi, eta, kap, lam, n2g = Closures.transport(self, nu)
        fp, fe, _ = self._fits()
        return fp(nu) * p, xi, fe(nu) * eta, kap, lam, n2g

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


def measured_closures_from_file(path, degree: int | str = "auto") -> MeasuredClosures:
    r""":meth:`MeasuredClosures.from_rheology`: read a rheology JSON file and fit the three ratios.

    The file (written by ``shearband rheology --out``) holds, per area fraction, the
    reduced measured functions ``reduced.p``, ``reduced.eta``, ``reduced.chi_coefficient``
    as ``[value, standard error]`` (theory units, :math:`\theta = \langle |V|^2 \rangle`).  The
    ratios to Table I (:math:`p`, :math:`\eta`) and to the Enskog cooling coefficient are fitted
    by :func:`fit_ratio`.

    Parameters
    ----------
    path : str or os.PathLike
        The rheology JSON file.
    degree : int or "auto"
        Polynomial degree of the ratio fits (:func:`fit_ratio`).

    Returns
    -------
    MeasuredClosures
        Table I closures scaled by the fitted ratios.

    Raises
    ------
    FileNotFoundError, ValueError
        For a missing or unreadable file, or one that is not a rheology file (one line
        naming it).
    """
    doc = read_json(path, "rheology file")
    return measured_closures_from_doc(doc, degree, os.fspath(path))


def measured_closures_from_doc(
    doc, degree: int | str = "auto", source: str = ""
) -> MeasuredClosures:
    """:func:`measured_closures_from_file` of an already loaded rheology document.

    Parameters
    ----------
    doc : dict
        The parsed rheology JSON document (``kind`` ``"shearband rheology"``).
    degree : int or "auto"
        As in :func:`measured_closures_from_file`.
    source : str
        Where the document came from, for the error messages.

    Returns
    -------
    MeasuredClosures
        As :func:`measured_closures_from_file` returns it.

    Raises
    ------
    ValueError
        If the document is not a shearband rheology document or misses a field.
    """
    where = source or "(in memory)"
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
    if not pts:
        raise ValueError(f'rheology file {where} holds no points ("points": [])')
    for k, v in red.items():
        if v.shape != (len(pts), 2):
            raise ValueError(
                f"rheology file {where}: reduced.{k} must be [value, standard error] at each of "
                f"the {len(pts)} points"
            )
    table = Closures(e, "enskog")
    references = (
        ("p", table.pressure(nu), "pressure"),
        ("eta", table.shear_viscosity(nu), "viscosity"),
        ("chi_coefficient", table.chi_theta_coefficient, "cooling"),
    )
    p_fit, eta_fit, chi_fit = (
        fit_ratio(nu, red[k][:, 0] / ref, red[k][:, 1] / ref, degree, name)
        for k, ref, name in references
    )
    return MeasuredClosures(e, "measured", p_fit, eta_fit, chi_fit, source=source)
