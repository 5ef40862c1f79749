"""The report's plain statements: what the theory, the DEM and the calibration say.

Each function turns numbers into one or two sentences for ``report.md`` (and the
``*_statement`` and ``notes`` entries of ``report.json``); none computes anything new.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from ..tdgl.coefficients import TDGLCoefficients

__all__ = [
    "calibration_notes",
    "convention_notes",
    "dem_statement",
    "temperature_statement",
    "theory_statement",
]


def theory_statement(
    coefficients: TDGLCoefficients | None,
    nu0: float,
    tdgl_amplitude: Sequence[float] | None = None,
) -> str:
    """Does the theory-derived TDGL grow a band at this ``nu0``?

    Parameters
    ----------
    coefficients : TDGLCoefficients or None
        The theory's coefficients (None: the theory stage gave none).
    nu0 : float
        Base area fraction.
    tdgl_amplitude : sequence of float, optional
        Band amplitude ``2 |c_m|`` of the theory TDGL started from the DEM's band.
    """
    if coefficients is None:
        return "no theory coefficients"
    s = float(np.real(coefficients.sigma_c))
    beta = float(np.real(coefficients.beta_bar))
    gamma = coefficients.gamma_bar
    grow = s > 0
    txt = (
        f"at nu_0 = {nu0:.4g} the theory-derived TDGL {'grows' if grow else 'does not grow'} a "
        f"band from small amplitude: sigma_c = {s:.4g} per tau "
        f"({'linearly unstable' if grow else 'linearly stable'}, q_c = {coefficients.q_c:.4g}), "
        f"betabar = {beta:.4g}, gammabar = "
        f"{'-' if gamma is None else format(float(np.real(gamma)), '.4g')} "
        f"(regime: {coefficients.regime})."
    )
    if not grow and beta > 0:
        thr = math.sqrt(-s / beta)
        txt += (
            f" With betabar > 0 a band of |Abar| above sqrt(-sigma_c/betabar) = {thr:.3g} "
            "would grow in the cubic equation (subcritical threshold)."
        )
    a = list(tdgl_amplitude or [])
    if len(a) > 1:
        txt += (
            f" Started from the DEM's band, the theory TDGL's band amplitude goes "
            f"{a[0]:.3g} -> {a[-1]:.3g}."
        )
    return txt


def dem_statement(
    tau: Sequence[float],
    amplitude: Sequence[float],
    *,
    noise: float,
    seeded: bool,
    rate: float | None = None,
    rate_stderr: float | None = None,
) -> str:
    """Did the DEM band grow or decay?  ``amplitude`` is ``2 |c_m|`` at the times ``tau``."""
    first, last = amplitude[0], amplitude[-1]
    kind = "seeded band" if seeded else "band mode (random start)"
    if last > 1.5 * first and last > 2 * noise:
        verdict = "GREW"
    elif last < first / 1.5:
        verdict = "DECAYED"
    else:
        verdict = "neither grew nor decayed clearly"
    txt = (
        f"the DEM {kind} {verdict}: amplitude 2|c_m| {first:.3g} -> {last:.3g} over tau "
        f"{tau[0]:.3g}..{tau[-1]:.3g} (noise level sqrt(pi/N) = {noise:.3g})"
    )
    if rate is not None and np.isfinite(rate):
        err = float("nan") if rate_stderr is None else rate_stderr
        txt += f"; fitted rate {rate:.3g} +- {err:.2g} per tau"
    if last < 2 * noise:
        txt += "; it ends at the noise level"
    return txt + "."


def temperature_statement(
    dem_temperature: float, theta0: Mapping[str, float | None], dissipation: str
) -> str:
    """The DEM's base-state temperature beside the theory's ``theta_0``.

    Parameters
    ----------
    dem_temperature : float
        The DEM's Eq. (cgtm) temperature ``<|V|^2>/2`` about the linear profile at the end
        of the run (paper units); it is doubled to the hydrodynamic ``<|V|^2>``.
    theta0 : mapping
        ``theta_0`` of the theory by dissipation option (``{"paper": ..., "enskog": ...}``).
    dissipation : str
        The option the scene's theory used (named first).
    """
    dem = 2.0 * float(dem_temperature)
    ordered = {dissipation: theta0.get(dissipation)}
    ordered.update(theta0)
    parts = ", ".join(
        f"{k} {v:.4g} (DEM/theory {dem / v:.3g})" for k, v in ordered.items() if v is not None
    )
    return (
        f"base-state temperature: the DEM's <|V|^2> about the linear profile at the end of the "
        f"run is {dem:.4g} (paper units); theory theta_0: {parts}. The coarse-grained "
        "Eq. (cgtm) temperature with w = 1 is biased low by the self-term factor b (docs/"
        "coarse.md), which the fitted a*_theta absorbs."
    )


def calibration_notes(calibration: Mapping[str, Any] | None) -> list[str]:
    """What the reader must know about a calibration (not converged, not determined)."""
    cal = calibration
    if not cal:
        return []
    notes = []
    if not cal.get("success", True):
        notes.append(
            f"calibration: the least-squares fit did not converge ({cal.get('message')}); "
            "its values are where it stopped, not a fit result"
        )

    def determined(k: str) -> bool:
        err, value = cal["stderr"].get(k), cal["values"].get(k)
        err = float("nan") if err is None else float(err)  # null in JSON: no error bar
        return abs(err) < 0.5 * abs(value or 0.0)

    loose = [k for k in cal["fitted"] if not determined(k)]
    if loose:
        notes.append(
            "calibration: the DEM history does not determine "
            + ", ".join(loose)
            + " (standard error above half the value); read those calibrated values as "
            "unconstrained"
        )
    return notes


def convention_notes(drift: str, amplitude_scaling: str, error_mean: str) -> list[str]:
    """The comparison's conventions, stated in every report."""
    return [
        "theta: the DEM's Eq. (cgtm) gives <|V|^2>/2; the TDGL's theta_0 + 2 theta_qc A cos "
        "is the hydrodynamic <|V|^2> and is halved before comparing (docs/theory.md).",
        f"q_zeta(tau): drift = {drift!r} ('paper' = q_c - tau as printed); "
        f"amplitude scaling {amplitude_scaling!r}.",
        f"Err: '{error_mean}' (mean over zeta points and the compare times tau > 0); "
        "the other reading is in report.json (err_table_other_mean).",
    ]
