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
    "answer",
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
    r"""Whether the theory-derived TDGL grows a band at this ``nu0``: one sentence.

    Parameters
    ----------
    coefficients : TDGLCoefficients or None
        The theory's coefficients (None: the theory stage gave none).
    nu0 : float
        Base area fraction.
    tdgl_amplitude : sequence of float, optional
        Band amplitude :math:`2 \lvert c_m\rvert` of the theory TDGL started from the DEM's band.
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


def _rate_text(entry: Mapping[str, Any]) -> str:
    """``-0.29 +- 0.03 per tau (tau 0.75..6, replica scatter of 4)`` of an amplitude history."""
    rate, err = entry.get("rate"), entry.get("rate_stderr")
    if rate is None or not math.isfinite(rate):
        return str(entry.get("rate_note") or "not fitted")
    txt = f"{rate:.3g}"
    if err is not None and math.isfinite(err):
        txt += f" +- {err:.2g}"
    txt += f" per tau (tau {entry.get('rate_from', 0):.3g}..{entry.get('rate_to', 0):.3g}"
    n = entry.get("n_replicas") or 1
    if n > 1:
        txt += f", {n} replicas"
    method = entry.get("rate_method")
    if method and method != "none" and err is not None and math.isfinite(err):
        txt += f"; error from the {method}"
    return txt + ")"


def dem_statement(
    tau: Sequence[float],
    amplitude: Sequence[float],
    *,
    noise: float,
    seeded: bool,
    history: Mapping[str, Any] | None = None,
) -> str:
    r"""Did the DEM band grow or decay?  ``amplitude`` is :math:`2 |c_m|` at the times ``tau``.

    Parameters
    ----------
    tau : sequence of float
        Times, in :math:`\tau = \epsilon^2 t`.
    amplitude : sequence of float
        The band's relative density amplitude :math:`2 |c_m|` at those times
        (dimensionless).
    noise : float
        The noise level of the amplitude, :math:`\sqrt{\pi/N}` (dimensionless).
    seeded : bool
        Whether the DEM started from a seeded band (else a random start).
    history : mapping, optional
        The DEM's entry of the comparison's amplitude history (its fitted rate, per
        :math:`\tau`).

    Returns
    -------
    str
        One sentence: grew, decayed or neither, with the amplitudes and the rate.
    """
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
    if history is not None:
        txt += f"; rate {_rate_text(history)}"
    if last < 2 * noise:
        txt += "; it ends at the noise level"
    return txt + "."


def answer(
    dem: Mapping[str, Any],
    theory: Mapping[str, Mapping[str, Any]],
    tdgl: Mapping[str, Mapping[str, Any]],
    *,
    seeded: bool,
    scene: str,
) -> dict[str, Any]:
    """The report's first lines: whether the band decays (or grows) like the theory.

    Parameters
    ----------
    dem : mapping
        The DEM entry of the amplitude history (rate, stderr, window).
    theory : mapping
        ``{dissipation: {"sigma_c": ..., ...}}`` for both dissipation options.
    tdgl : mapping
        ``{label: amplitude history entry}`` of the TDGL runs that ran.
    seeded, scene
        The scene's start and name (for the one-line summary).

    Returns
    -------
    dict
        ``question``, ``lines`` (Markdown sentences), ``summary`` (one plain line for the end
        of ``shearband run``), ``verdicts`` (per dissipation: rate ratio and the distance in
        standard errors) and the DEM's ``rate``/``rate_stderr``.
    """
    band = "the seeded band" if seeded else "the band mode"
    question = f"Does {band} {'decay' if seeded else 'evolve'} like the theory?"
    rate, err = dem.get("rate"), dem.get("rate_stderr")
    rate = float(rate) if rate is not None else math.nan
    fitted = math.isfinite(rate)
    order = sorted(theory, key=lambda d: {"paper": 0, "enskog": 1}.get(d, 2))
    sig = {d: theory[d]["sigma_c"] for d in order if (theory[d] or {}).get("sigma_c") is not None}
    verdicts: dict[str, dict[str, float | bool]] = {}
    if not fitted:
        lines = [
            f"The DEM gives no rate for {band}: {dem.get('rate_note') or 'not fitted'}; "
            + ", ".join(f"the theory's sigma_c is {v:.3g} per tau ({d})" for d, v in sig.items())
            + "."
        ]
        summary = f"{scene}: DEM band {dem.get('rate_note') or 'not fitted'}; " + ", ".join(
            f"theory sigma_c {v:.3g} ({d})" for d, v in sig.items()
        )
        return {"question": question, "lines": lines, "summary": summary, "verdicts": {}}
    moves = "decays" if rate < 0 else "grows"
    lines = [f"In the DEM {band} {moves} at rate {_rate_text(dem)}."]
    parts = []
    for d, s in sig.items():
        z = abs(rate - s) / err if err and math.isfinite(err) and err > 0 else math.inf
        agree = z <= 2.0
        verdicts[d] = {"sigma_c": s, "ratio": rate / s if s else math.inf, "z": z, "agrees": agree}
        label = {"paper": "the printed dissipation", "enskog": "the Enskog dissipation"}.get(d, d)
        parts.append(
            f"{s:.3g} per tau with {label} (DEM/theory {rate / s:.2f}; "
            + (f"{z:.1f} standard errors apart" if math.isfinite(z) else "no error bar")
            + (": agrees" if agree else ": disagrees")
            + ")"
        )
    lines.append("The theory's linear rate sigma_c is " + " and ".join(parts) + ".")
    agreeing = [d for d, v in verdicts.items() if v["agrees"]]
    if not agreeing:
        below = [d for d, v in verdicts.items() if rate < float(v["sigma_c"])]
        between = 0 < len(below) < len(verdicts)
        lines.append(
            f"So {band} does not {'decay' if seeded else 'evolve'} like the theory with either "
            "dissipation" + (", its rate lies between the two." if between else ".")
        )
        verdict = "agrees with neither"
    else:
        lines.append(
            f"So {band} {'decays' if seeded else 'evolves'} like the theory with "
            + " and ".join(agreeing) + " dissipation (within two standard errors)."
        )  # fmt: skip
        verdict = "agrees with " + " and ".join(agreeing)
    runs = [
        f"{label} {_rate_text(h).split(' (')[0]}"
        for label, h in tdgl.items()
        if h.get("rate") is not None
    ]
    if runs:
        lines.append("Started from the DEM's band, the TDGL runs give: " + "; ".join(runs) + ".")
    err_txt = f" +- {err:.2g}" if err is not None and math.isfinite(err) else ""
    n = dem.get("n_replicas") or 1
    summary = (
        f"{scene}: DEM band rate {rate:.3g}{err_txt} per tau"
        + (f" ({n} replicas)" if n > 1 else "")
        + "; theory sigma_c "
        + ", ".join(f"{s:.3g} ({d})" for d, s in sig.items())
        + f": {verdict}"
    )
    return {
        "question": question,
        "lines": lines,
        "summary": summary,
        "verdicts": verdicts,
        "rate": rate,
        "rate_stderr": err,
    }


def temperature_statement(
    dem_temperature: float, theta0: Mapping[str, float | None], dissipation: str
) -> str:
    r"""The DEM's base-state temperature beside the theory's ``theta_0``.

    Parameters
    ----------
    dem_temperature : float
        The DEM's Eq. (cgtm) temperature :math:`\langle \lvert V\rvert ^2 \rangle /2` about the
        linear profile at the end of the run (paper units); it is doubled to the hydrodynamic
        :math:`\langle \lvert V\rvert ^2 \rangle`.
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
    """What the reader must know about a calibration: what it fitted, what it could not."""
    cal = calibration
    if not cal:
        return []
    notes = []
    if not cal.get("converged", cal.get("success", True)):
        notes.append(
            f"calibration: the least-squares fit did not converge ({cal.get('message')}); "
            "it gives no coefficients"
        )
    undetermined = list(cal.get("undetermined") or [])
    if undetermined:
        reasons = cal.get("reasons") or {}
        parts = [f"{k} ({reasons.get(k, 'profile interval not bounded')})" for k in undetermined]
        notes.append(
            "calibration: the DEM history does not determine "
            + "; ".join(parts)
            + "; they keep their theory values in the calibrated TDGL"
        )
    if cal.get("prior"):
        w = cal["prior"].get("width", {})
        c = cal["prior"].get("centre", {})
        notes.append(
            "calibration prior: Gaussian about the theory values, "
            + ", ".join(f"{k} = {c[k]:.4g} +- {w[k]:.3g}" for k in w if k in c)
            + "; error bars are 68 % profile-likelihood intervals"
        )
    return notes


def convention_notes(drift: str, amplitude_scaling: str, error_mean: str) -> list[str]:
    """The comparison's conventions, stated in every report.

    Parameters
    ----------
    drift : str
        The :math:`q_\\zeta(\\tau)` convention of the reconstruction (``"paper"``, ...).
    amplitude_scaling : str
        The amplitude scaling (``"physical"`` or ``"literal"``).
    error_mean : str
        Which reading of the mean of Eq. (err) the tables use.

    Returns
    -------
    list of str
        One sentence per convention.
    """
    return [
        "theta: the DEM's Eq. (cgtm) gives <|V|^2>/2; the TDGL's theta_0 + 2 theta_qc A cos "
        "is the hydrodynamic <|V|^2> and is halved before comparing (docs/theory.md).",
        f"q_zeta(tau): drift = {drift!r} ('paper' = q_c - tau as printed); "
        f"amplitude scaling {amplitude_scaling!r}.",
        f"Err: '{error_mean}' (mean over zeta points and the compare times tau > 0); "
        "the other reading is in report.json (err_table_other_mean).",
    ]
