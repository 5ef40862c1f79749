"""The DEM-vs-TDGL comparison of a scene: band growth rates, scaling fits and Err tables.

:func:`compare_runs` lays every TDGL run (one per coefficient source) beside the DEM:

* the band-mode amplitude histories with their exponential rates after the transient (from
  ``start_tau``; :func:`dem_amplitude_history`, :func:`tdgl_amplitude_history`,
  :func:`~shearband.compare.decay.fit_rate`), the DEM's with its error over the replicas;
* the scaling fit of Eq. (scaling) of the TDGL profile models to the DEM's profiles
  (:func:`~shearband.compare.scaling.fit_scaling`), first one global set of factors, then the
  per-time ``zeta*`` (the paper's reading) refined on top of it
  (:func:`~shearband.compare.scaling.refine_zeta_star`), so the per-time Err cannot come out
  worse than the global one;
* Eq. (err) of both fits (:func:`~shearband.compare.error.relative_error`), in the scene's
  reading of the bar and in the other one.

A TDGL run that did not run, or ended before the last DEM time, is listed under
``skipped`` with the reason.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .decay import RateFit, fit_rate
from .error import relative_error
from .paper import PAPER_ERRORS, PAPER_FACTORS
from .scaling import Model, fit_scaling, refine_zeta_star

__all__ = [
    "Comparison",
    "TDGLBand",
    "compare_runs",
    "dem_amplitude_history",
    "tdgl_amplitude_history",
    "usable_profiles",
]

#: DEM profiles: ``{field: {tau: (zeta, X_DEM)}}`` on ``0 < zeta < 1``.
Profiles = Mapping[str, Mapping[float, tuple[np.ndarray, np.ndarray]]]

#: Scaled model profiles of a fit: ``{field: {tau: X}}`` at the DEM's zeta points.
ModelProfiles = dict[str, dict[float, np.ndarray]]


def usable_profiles(
    taus: list[float], zeta: np.ndarray, values: Mapping[str, list[np.ndarray]]
) -> dict[str, dict[float, tuple[np.ndarray, np.ndarray]]]:
    """The DEM profiles the comparison uses: times :math:`\\tau > 0` with finite values only.

    Parameters
    ----------
    taus : list of float
        Times of the profiles, in :math:`\\tau = \\epsilon^2 t`.
    zeta : numpy.ndarray
        The points :math:`\\zeta` (dimensionless) every profile is given on.
    values : mapping of str to list of numpy.ndarray
        ``values[field][k]``: the profile of ``field`` at ``taus[k]`` on the points ``zeta``.

    Returns
    -------
    dict
        ``{field: {tau: (zeta, profile)}}`` for :math:`\\tau > 0` and finite profiles.
    """
    data = {f: {t: (zeta, v[k]) for k, t in enumerate(taus) if t > 0} for f, v in values.items()}
    return {
        f: {t: (z, v) for t, (z, v) in d.items() if np.all(np.isfinite(v))} for f, d in data.items()
    }


def dem_amplitude_history(
    tau: np.ndarray,
    amplitude: np.ndarray,
    *,
    noise: float,
    start_tau: float,
    projection: np.ndarray | None = None,
) -> dict[str, Any]:
    r"""The DEM band's history with its rate from ``start_tau`` on (:func:`~.decay.fit_rate`).

    Parameters
    ----------
    tau : array (G,)
        Group times.
    amplitude : array (G,) or (R, G)
        :math:`2 \lvert c_m\rvert` (replica mean, or per replica): shown, and fitted when there is
        no projection.
    noise : float
        :math:`\sqrt{\pi / N}`, the amplitude of one random arrangement.
    start_tau : float
        Start of the fitted window (end of the transient).
    projection : array (R, G), optional
        The signed projection on the seed's phase
        (:meth:`~shearband.compare.BandHistory.projection`) of every replica: the rate of a
        seeded band is fitted to it (unbiased near the noise).
    """
    tau, amplitude = np.asarray(tau), np.asarray(amplitude)
    shown = amplitude if amplitude.ndim == 1 else amplitude.mean(axis=0)
    out: dict[str, Any] = {"tau": tau.tolist(), "amplitude": shown.tolist()}
    if projection is not None:
        proj = np.atleast_2d(projection)
        out["projection"] = proj.mean(axis=0).tolist()
        fit = fit_rate(tau, proj, start_tau=start_tau, noise=noise)
        out["signal"] = "signed projection on the seed's phase, 2 Re[c_m exp(-i phi_0)]"
    else:
        amp = np.atleast_2d(amplitude)
        # 2 |c_m| does not average below the noise: the threshold is the noise itself
        fit = fit_rate(tau, amp, start_tau=start_tau, noise=noise * math.sqrt(amp.shape[0]))
        out["signal"] = "2 |c_m|"
    out.update(_rate_entries(fit))
    return out


def _rate_entries(fit: RateFit) -> dict[str, Any]:
    d = fit.to_dict()
    return {
        "rate": d["rate"],
        "rate_stderr": d["stderr"],
        "rate_method": d["method"],
        "rate_from": d["tau_from"],
        "rate_to": d["tau_to"],
        "n_points": d["n_points"],
        "n_replicas": d["n_replicas"],
        "replica_rates": d["replica_rates"],
        "rate_note": d["reason"],
    }


def tdgl_amplitude_history(
    tau: np.ndarray,
    amplitude: np.ndarray,
    *,
    until: float,
    start_tau: float,
    stopped: str | None = None,
) -> dict[str, Any]:
    """A TDGL band's history with its rate over the DEM's window (``start_tau``..``until``).

    Parameters
    ----------
    tau : numpy.ndarray
        Times of the TDGL run, in :math:`\\tau`.
    amplitude : numpy.ndarray
        The band amplitude at those times (dimensionless).
    until : float
        End of the fit window (the DEM's last time), in :math:`\\tau`.
    start_tau : float
        Start of the fit window (after the transient), in :math:`\\tau`.
    stopped : str, optional
        Why the TDGL run stopped early, if it did.

    Returns
    -------
    dict
        ``tau``, ``amplitude``, ``stopped`` and the rate entries of
        :func:`~shearband.compare.decay.fit_rate` (rate per :math:`\\tau`; a fitted noiseless
        run has ``rate_stderr`` NaN).
    """
    tt, ta = np.asarray(tau), np.asarray(amplitude)
    fit = fit_rate(tt, ta, start_tau=start_tau, end_tau=until)
    out: dict[str, Any] = {"tau": tt.tolist(), "amplitude": ta.tolist(), "stopped": stopped}
    out.update(_rate_entries(fit))
    if fit.fitted:  # a noiseless run: its rate has no statistical error
        out.update(rate_stderr=math.nan, rate_method="TDGL run (no noise)")
    return out


@dataclass(frozen=True)
class TDGLBand:
    r"""What the comparison needs of one TDGL run.

    Attributes
    ----------
    tau, amplitude : ndarray
        The band mode's :math:`2 \lvert c_m\rvert` of the TDGL (from its projections) and its times.
    model : callable
        ``model(field)`` is the field's (anti)symmetrised profile model
        :math:`X_{\mathrm{TDGL}}(\zeta, \tau)`
        (:class:`~shearband.compare.reconstruction.ProfileModel`); called only when the run is long
        enough to compare.
    stopped : str or None
        Why the run stopped early (its guard), if it did.
    """

    tau: np.ndarray
    amplitude: np.ndarray
    model: Callable[[str], Model]
    stopped: str | None = None


@dataclass
class Comparison:
    """Result of :func:`compare_runs` (the keys of ``report.json`` it fills).

    ``scaling_factors``/``err_table`` are the fits with the scene's ``zeta*`` choice
    (per time or global), ``global_*`` the single global set; ``hydro`` the 1D
    hydrodynamics beside them (:func:`shearband.compare.hydro.compare_hydro`, empty without
    it); ``models`` holds the scaled
    model profiles of every fit, ``{source: {"global" | "per_time": ModelProfiles}}``.
    """

    amplitude_history: dict[str, dict[str, Any]]
    noise_level: float
    scaling_factors: dict[str, Any] = field(default_factory=dict)
    global_scaling_factors: dict[str, Any] = field(default_factory=dict)
    err_table: dict[str, dict[str, float]] = field(default_factory=dict)
    err_table_other_mean: dict[str, dict[str, float]] = field(default_factory=dict)
    err_table_global: dict[str, dict[str, float]] = field(default_factory=dict)
    skipped: dict[str, str] = field(default_factory=dict)
    profile_taus: list[float] = field(default_factory=list)
    hydro: dict[str, Any] = field(default_factory=dict)
    models: dict[str, dict[str, ModelProfiles]] = field(default_factory=dict, repr=False)

    def to_dict(self) -> dict[str, Any]:
        """The JSON-safe summary (without the model profiles), with the paper's numbers."""
        return {
            "amplitude_history": self.amplitude_history,
            "noise_level": self.noise_level,
            "scaling_factors": self.scaling_factors,
            "global_scaling_factors": self.global_scaling_factors,
            "err_table": self.err_table,
            "err_table_other_mean": self.err_table_other_mean,
            "err_table_global": self.err_table_global,
            "skipped": self.skipped,
            "paper_err": PAPER_ERRORS,
            "paper_factors": PAPER_FACTORS,
            "profile_taus": self.profile_taus,
            "hydro": self.hydro,
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Comparison:
        """Inverse of :meth:`to_dict` (the model profiles are not part of it)."""
        keys = (
            "amplitude_history",
            "noise_level",
            "scaling_factors",
            "global_scaling_factors",
            "err_table",
            "err_table_other_mean",
            "err_table_global",
            "skipped",
            "profile_taus",
        )
        out = cls(**{k: d[k] for k in keys}, hydro=dict(d.get("hydro") or {}))
        # JSON holds no NaN (null instead): give the numbers back their float form
        out.amplitude_history = {
            label: {k: _floats(v) if k in _NUMERIC else v for k, v in h.items()}
            for label, h in out.amplitude_history.items()
        }
        for table in (out.err_table, out.err_table_other_mean, out.err_table_global):
            for src, errs in table.items():
                table[src] = {f: _floats(e) for f, e in errs.items()}
        return out


#: Entries of an amplitude history that hold numbers (or lists of numbers).
_NUMERIC = ("tau", "amplitude", "projection", "rate", "rate_stderr", "replica_rates")


def _floats(v: Any) -> Any:
    """``null`` (None) back to NaN, in a number or a list of numbers."""
    if isinstance(v, list):
        return [math.nan if x is None else float(x) for x in v]
    return math.nan if v is None else float(v)


def _other_mean(error_mean: str) -> str:
    return "mean_of_ratios" if error_mean == "ratio_of_means" else "ratio_of_means"


def compare_runs(
    profiles: Profiles,
    dem_history: Mapping[str, Any],
    runs: Mapping[str, TDGLBand | str],
    *,
    noise: float,
    until_dem: float,
    start_tau: float,
    per_time: bool = True,
    error_mean: str = "ratio_of_means",
    max_nfev: int | None = None,
) -> Comparison:
    r"""Compare every TDGL run with the DEM.

    Parameters
    ----------
    profiles : mapping
        The DEM profiles (:func:`usable_profiles`).
    dem_history : mapping
        :func:`dem_amplitude_history` of the DEM band.
    runs : mapping
        ``{source: TDGLBand}``, or ``{source: reason}`` for a run that did not happen.
    noise : float
        Noise level of the band amplitude, :math:`\sqrt{\pi / N}`.
    until_dem : float
        The last DEM time of the profiles (the TDGL must reach it, up to ``tau*``).
    start_tau : float
        End of the transient (start of the "late" rates).
    per_time : bool
        ``zeta*`` per field and time (the paper) or per field only, for ``err_table``.
    error_mean : str
        The reading of Eq. (err) (:data:`~shearband.compare.error.ERROR_MEANS`).
    max_nfev : int, optional
        Cap on the evaluations of each scaling fit (default: that of
        :func:`~shearband.compare.scaling.fit_scaling`); a fit that hits it is not converged.
    """
    amp: dict[str, dict[str, Any]] = {"DEM": dict(dem_history)}
    hist_tau = np.asarray(dem_history["tau"])
    out = Comparison(amplitude_history=amp, noise_level=noise)
    data = profiles
    for src, run in runs.items():
        if isinstance(run, str):
            out.skipped[src] = run
            continue
        tt = np.asarray(run.tau)
        amp[f"TDGL ({src})"] = tdgl_amplitude_history(
            tt, run.amplitude, until=float(hist_tau.max()), start_tau=start_tau, stopped=run.stopped
        )
        if not data or not tt.size or tt.max() < until_dem:
            out.skipped[src] = "TDGL run too short for the comparison"
            continue
        models = {f: run.model(f) for f in data}
        bounds = (until_dem / tt.max(), np.inf)
        start: dict[str, Any] = {"tau_star": max(1.0, bounds[0])}
        out.models[src] = {}
        # the global fit (one zeta* per field), then the per-time zeta*_X(tau) refined on top
        # of it (refine_zeta_star: each converges; its Err is never worse than the global)
        glob = fit_scaling(
            models, data, per_time=False, tau_star_bounds=bounds, initial=start, xtol=1e-10,
            max_nfev=max_nfev,
        )  # fmt: skip
        for this_per_time, fits, errs in (
            (False, out.global_scaling_factors, out.err_table_global),
            (per_time, out.scaling_factors, out.err_table),
        ):
            fit = refine_zeta_star(glob, data) if this_per_time else glob
            fits[src] = fit.to_dict()
            e1, e2 = {}, {}
            for f in data:
                dem_l = [data[f][t][1] for t in sorted(data[f])]
                mod_l = [fit.evaluate(f, data[f][t][0], t) for t in sorted(data[f])]
                e1[f] = relative_error(dem_l, mod_l, error_mean)
                e2[f] = relative_error(dem_l, mod_l, _other_mean(error_mean))
            errs[src] = e1
            if fits is out.scaling_factors:
                out.err_table_other_mean[src] = e2
            out.models[src]["per_time" if this_per_time else "global"] = {
                f: {t: fit.evaluate(f, data[f][t][0], t) for t in data[f]} for f in data
            }
    out.profile_taus = sorted({t for d in data.values() for t in d})
    return out
