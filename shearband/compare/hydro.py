r"""The 1D nonlinear hydrodynamics beside the DEM and the TDGL: band, modes, Err and placement.

The hydrodynamics (:class:`shearband.theory.hydro1d.LayeringHydro1D`, Eqs. hy1-hy4 without
:math:`x` dependence) is the model the amplitude equation is reduced from.  Started from the
DEM's seeded band and run with the same closures, it places a disagreement between the DEM
and the TDGL:

* the hydrodynamics misses the DEM too: the disagreement lies in the hydrodynamics (its
  closures, or the 1D reduction), not in the amplitude equation;
* the hydrodynamics follows the DEM and the TDGL does not: it lies in the amplitude
  reduction.

A model *follows* the DEM when its band history (the band mode's amplitude against
:math:`\tau`, from ``start_tau`` on) lies within the DEM's replica errors: :math:`\chi^2/n`
over the :math:`n` DEM times at most two standard deviations above its mean for a model that
is right (:func:`band_history_deviation`).

The hydrodynamics is compared without fitted factors (no :math:`\tau^*`, :math:`a^*`,
:math:`\zeta^*` of Eq. (scaling)): its fields are the raw ones, in the DEM's units.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from .comparison import tdgl_amplitude_history
from .error import relative_error

__all__ = [
    "HYDRO_MODES",
    "band_history_deviation",
    "compare_hydro",
    "density_modes",
    "hydro_amplitude_history",
    "hydro_label",
    "placement",
    "profile_errors",
    "symmetrised_profiles",
    "trigonometric_interpolation",
]

#: The density modes compared mode by mode (the band and its first harmonic).
HYDRO_MODES: tuple[int, ...] = (1, 2)

#: Parity of each field under ``zeta -> -zeta`` (Eqs. barnu-baruy: nu, theta even; u, w odd).
PARITY: dict[str, int] = {"nu": 1, "u": -1, "w": -1, "theta": 1}


def hydro_label(closure: str) -> str:
    """The label of a hydrodynamics run in the tables (``"hydro (paper)"``)."""
    return f"hydro ({closure})"


def density_modes(zeta: np.ndarray, nu: np.ndarray, nu0: float, modes: Sequence[int]) -> np.ndarray:
    r"""Relative density modes :math:`c_m = \langle (\nu/\nu_0) e^{-i \pi m \zeta} \rangle_\zeta`.

    The continuum form of the DEM's :math:`c_m` (:mod:`shearband.compare.amplitude`):
    :math:`2 |c_m|` is the relative layer amplitude (``a`` for
    :math:`\nu = \nu_0 [1 + a \cos(\pi m \zeta)]`).

    Parameters
    ----------
    zeta : numpy.ndarray (n,)
        The uniform periodic grid on :math:`[-1, 1)`.
    nu : numpy.ndarray (T, n)
        Area-fraction profiles (dimensionless) at T times.
    nu0 : float
        Mean area fraction.
    modes : sequence of int
        The mode numbers :math:`m`.

    Returns
    -------
    numpy.ndarray
        Complex :math:`c_m`, shape (T, len(modes)).
    """
    z = np.asarray(zeta, float)
    waves = np.exp(-1j * math.pi * np.outer(np.asarray(modes, float), z))  # (M, n)
    return (np.atleast_2d(nu) / nu0) @ waves.T / z.size


def hydro_amplitude_history(
    tau: np.ndarray, modes: np.ndarray, *, until: float, start_tau: float
) -> dict[str, Any]:
    """A hydrodynamics band's history with its rate over the DEM's window.

    Parameters
    ----------
    tau : numpy.ndarray (T,)
        Times of the run, in :math:`\\tau`.
    modes : numpy.ndarray (T,)
        The band mode's complex :math:`c_m` at those times (:func:`density_modes`).
    until, start_tau : float
        End and start of the fitted window (the DEM's), in :math:`\\tau`.

    Returns
    -------
    dict
        The entries of :func:`~shearband.compare.comparison.tdgl_amplitude_history`
        (``amplitude`` is :math:`2|c_m|`) plus ``projection``, :math:`2\\,\\mathrm{Re}[c_m
        e^{-i\\phi_0}]` on the start's phase; the rate per :math:`\\tau`, noiseless (no error).
    """
    c = np.asarray(modes, complex)
    out = tdgl_amplitude_history(
        np.asarray(tau, float), 2.0 * np.abs(c), until=until, start_tau=start_tau
    )
    phase = np.exp(-1j * np.angle(c[0])) if c.size else 1.0
    out["projection"] = (2.0 * (c * phase).real).tolist()
    if math.isfinite(out.get("rate") or math.nan):
        out["rate_method"] = "hydrodynamics run (no noise)"
    return out


def trigonometric_interpolation(values: np.ndarray, points: np.ndarray) -> np.ndarray:
    r"""The trigonometric interpolant at ``points`` of values on the cells of :math:`[-1, 1)`.

    ``values[..., j]`` is given at :math:`\zeta_j = -1 + (2j + 1)/n` (the cell centres of
    :func:`shearband.theory.hydro1d.zeta_grid`); the interpolant is the Fourier series of the
    periodic grid function (the Nyquist term as a cosine), exact for band-limited fields.

    Parameters
    ----------
    values : numpy.ndarray (..., n)
        The grid values.
    points : numpy.ndarray (k,)
        Where to evaluate (any :math:`\zeta`, periodic with period 2).

    Returns
    -------
    numpy.ndarray (..., k)
    """
    f = np.asarray(values, float)
    n = f.shape[-1]
    z0 = -1.0 + 1.0 / n
    k = np.fft.fftfreq(n, 1.0 / n)
    coef = np.fft.fft(f, axis=-1) / n
    dz = np.asarray(points, float)[:, None] - z0
    waves = np.exp(1j * math.pi * k[None, :] * dz)
    if n % 2 == 0:
        waves[:, n // 2] = np.cos(math.pi * (n // 2) * dz[:, 0])
    return (coef @ waves.T).real


def symmetrised_profiles(
    fields: Mapping[str, np.ndarray], points: np.ndarray
) -> dict[str, np.ndarray]:
    r"""The (anti)symmetrised profiles of Eqs. (barnu)-(baruy) at ``points`` (:math:`\zeta > 0`).

    :math:`\bar X(\zeta) = [X(\zeta) + p_X X(-\zeta)]/2` with the parity :math:`p_X` (+1 for
    :math:`\nu, \theta`, -1 for :math:`u, w`), from the trigonometric interpolant of each
    field (:func:`trigonometric_interpolation`), as the DEM's profiles are made.  The full
    streamwise velocity ``u`` is not periodic (it holds the shear :math:`\zeta`): its periodic
    deviation :math:`u - \zeta` is interpolated and :math:`\zeta` added back.

    Parameters
    ----------
    fields : mapping of str to numpy.ndarray (..., n)
        The fields on the cell centres of :math:`[-1, 1)` (``u`` the full velocity, in
        :math:`U/2`).
    points : numpy.ndarray (k,)
        The DEM's profile points.
    """
    z = np.asarray(points, float)
    both = np.concatenate([z, -z])
    out = {}
    for name, v in fields.items():
        v = np.asarray(v, float)
        shear = name == "u"
        if shear:
            v = v - (-1.0 + (2 * np.arange(v.shape[-1]) + 1) / v.shape[-1])
        at = trigonometric_interpolation(v, both) + (both if shear else 0.0)
        out[name] = 0.5 * (at[..., : z.size] + PARITY[name] * at[..., z.size :])
    return out


def _err_stderr(dem: np.ndarray, model: np.ndarray, se: np.ndarray, mean: str) -> float:
    """Standard error of Eq. (err) propagated from the DEM profiles' standard errors."""
    d = dem - model
    if mean == "ratio_of_means":
        den = float(np.sum(model**2))
        err = math.sqrt(float(np.sum(d**2)) / den) if den > 0 else math.inf
        grad = d / (err * den) if err > 0 and math.isfinite(err) else np.full_like(d, math.nan)
    else:
        with np.errstate(divide="ignore", invalid="ignore"):
            err = math.sqrt(float(np.mean(d**2 / model**2)))
            grad = d / (d.size * model**2 * err)
    return float(np.sqrt(np.sum((grad * se) ** 2)))


def profile_errors(
    data: Mapping[str, Mapping[float, tuple[np.ndarray, np.ndarray]]],
    model: Mapping[str, Mapping[float, np.ndarray]],
    stderr: Mapping[str, Mapping[float, np.ndarray]] | None,
    error_mean: str,
) -> dict[str, dict[str, float]]:
    """Eq. (err) of an unscaled model against the DEM profiles, per field, with its error.

    Parameters
    ----------
    data : mapping
        The DEM profiles ``{field: {tau: (zeta, X_DEM)}}``
        (:func:`~shearband.compare.comparison.usable_profiles`).
    model : mapping
        ``{field: {tau: X_model}}`` at the same points and times.
    stderr : mapping, optional
        The DEM profiles' standard errors ``{field: {tau: se}}``.
    error_mean : str
        The reading of Eq. (err) (:data:`~shearband.compare.error.ERROR_MEANS`).

    Returns
    -------
    dict
        ``{"err": {field: Err}, "err_other_mean": {field: Err}, "err_stderr": {field: se}}``
        (dimensionless; the error propagated from the DEM's standard errors, NaN without).
    """
    other = "mean_of_ratios" if error_mean == "ratio_of_means" else "ratio_of_means"
    out: dict[str, dict[str, float]] = {"err": {}, "err_other_mean": {}, "err_stderr": {}}
    for f, by_tau in data.items():
        taus = sorted(t for t in by_tau if t in model.get(f, {}))
        if not taus:
            continue
        dem = [by_tau[t][1] for t in taus]
        mod = [np.asarray(model[f][t]) for t in taus]
        out["err"][f] = relative_error(dem, mod, error_mean)
        out["err_other_mean"][f] = relative_error(dem, mod, other)
        se = (stderr or {}).get(f, {})
        if all(t in se for t in taus):
            out["err_stderr"][f] = _err_stderr(
                np.concatenate(dem), np.concatenate(mod), np.concatenate([se[t] for t in taus]),
                error_mean,
            )  # fmt: skip
        else:
            out["err_stderr"][f] = math.nan
    return out


def band_history_deviation(
    dem_tau: np.ndarray,
    dem_signal: np.ndarray,
    model_tau: np.ndarray,
    model_amplitude: np.ndarray,
    *,
    start_tau: float,
    error_mean: str = "ratio_of_means",
) -> dict[str, Any]:
    r"""How far a model's band history lies from the DEM's, in the DEM's replica errors.

    Over the DEM times :math:`\tau \ge` ``start_tau`` that the model covers (up to 1 % of
    its span past its last time, where it is held at its last value): the DEM signal's
    replica mean :math:`\bar A` and its standard error :math:`s` (the replicas' variance pooled
    over those times, divided by :math:`R`), the model :math:`A_m` interpolated linearly in
    :math:`\tau`; :math:`\chi^2 = \sum (\bar A - A_m)^2 / s^2`, Eq. (err) of the history
    (:func:`~shearband.compare.error.relative_error`) and the verdict ``follows``:
    :math:`\chi^2/n \le 1 + 2\sqrt{2/n + 2/(n (R - 1))}`, two standard deviations above the
    mean of :math:`\chi^2/n` (an :math:`F(n, n(R-1))` variable) for a model that is right.

    Parameters
    ----------
    dem_tau : numpy.ndarray (G,)
        The DEM's group times, in :math:`\tau`.
    dem_signal : numpy.ndarray (R, G)
        The DEM band signal of every replica (the signed projection of a seeded band).
    model_tau, model_amplitude : numpy.ndarray
        The model's band amplitude against :math:`\tau`.
    start_tau : float
        First DEM time compared (after the transient), in :math:`\tau`.
    error_mean : str
        The reading of Eq. (err).

    Returns
    -------
    dict
        ``n_points``, ``chi2``, ``chi2_per_point``, ``threshold``, ``follows`` (None without
        replica errors), ``err`` (dimensionless), ``from``/``to`` (:math:`\tau`).
    """
    sig = np.atleast_2d(np.asarray(dem_signal, float))
    t = np.asarray(dem_tau, float)
    mt, ma = np.asarray(model_tau, float), np.asarray(model_amplitude, float)
    # the DEM's last group's frames lie a little past its end, where the model stops
    reach = mt.max() + 0.01 * (mt.max() - mt.min()) if mt.size else -np.inf
    keep = (t >= start_tau - 1e-12) & (t <= reach)
    n = int(keep.sum())
    out: dict[str, Any] = {"n_points": n, "from": math.nan, "to": math.nan, "chi2": math.nan}
    out.update(chi2_per_point=math.nan, threshold=math.nan, follows=None, err=math.nan)
    if n == 0 or mt.size < 2:
        return out
    mean = sig[:, keep].mean(axis=0)
    model = np.interp(t[keep], mt, ma)
    out.update({"from": float(t[keep][0]), "to": float(t[keep][-1])})
    out["err"] = relative_error(mean, model, error_mean)
    if sig.shape[0] < 2:
        return out
    r = sig.shape[0]
    # the replicas' variance pooled over the compared times (n (R - 1) degrees of freedom):
    # the noise of a band mode, about sqrt(pi / N), does not follow its amplitude, and a
    # per-time variance of a few replicas would make chi^2 heavy-tailed (3 for a right model
    # with R = 4, not 1)
    se = math.sqrt(float(np.mean(sig[:, keep].var(axis=0, ddof=1))) / r)
    chi2 = float(np.sum(((mean - model) / se) ** 2))
    threshold = 1.0 + 2.0 * math.sqrt(2.0 / n + 2.0 / (n * (r - 1)))
    out.update(chi2=chi2, chi2_per_point=chi2 / n, threshold=threshold)
    out["follows"] = bool(chi2 / n <= threshold)
    return out


def placement(
    deviations: Mapping[str, Mapping[str, Any]], tdgl: str, hydro: str, closure: str
) -> dict[str, Any]:
    """The sentence that places a DEM-vs-TDGL disagreement, computed from the deviations.

    Parameters
    ----------
    deviations : mapping
        ``{label: band_history_deviation(...)}`` of the TDGL and hydrodynamics runs.
    tdgl, hydro : str
        The labels of the TDGL run and of the hydrodynamics run with the same closures.
    closure : str
        Their closures (``"paper"``, ``"enskog"``, ...).

    Returns
    -------
    dict
        ``verdict`` (``"hydrodynamics"``, ``"amplitude reduction"``, ``"none"``,
        ``"not inherited"`` or ``"not placed"``), ``sentence``, ``tdgl``, ``hydro``.
    """
    t, h = deviations.get(tdgl), deviations.get(hydro)
    out: dict[str, Any] = {"tdgl": tdgl, "hydro": hydro, "closure": closure}
    if not t or not h or t.get("follows") is None or h.get("follows") is None:
        missing = tdgl if not t else hydro
        out.update(
            verdict="not placed",
            sentence=f"Not placed: no band history of {missing} within the DEM's replica errors "
            "to compare (it needs two or more DEM replicas and both runs).",
        )
        return out
    tf, hf = bool(t["follows"]), bool(h["follows"])
    verdict, why = {
        (False, False): (
            "hydrodynamics",
            "the disagreement lies in the hydrodynamics: the 1D hydrodynamics with the same "
            "closures misses the DEM too",
        ),
        (True, False): (
            "amplitude reduction",
            "the disagreement lies in the amplitude reduction: the hydrodynamics follows the "
            "DEM, the TDGL reduced from it does not",
        ),
        (True, True): ("none", "there is nothing to place: both follow the DEM"),
        (False, True): (
            "not inherited",
            "the TDGL follows the DEM although the hydrodynamics it is reduced from does not: "
            "its agreement is not inherited from the hydrodynamics",
        ),
    }[(hf, tf)]

    def cell(label: str, d: Mapping[str, Any]) -> str:
        return f"{label} chi^2/n = {d['chi2_per_point']:.3g}"

    out["verdict"] = verdict
    out["sentence"] = (
        f"With the {closure} closures {why} (band history from tau = {h['from']:.3g} to "
        f"{h['to']:.3g} against the DEM's replica errors: {cell(hydro, h)}, {cell(tdgl, t)}; "
        f"a model follows the DEM when chi^2/n <= {h['threshold']:.3g})."
    )
    return out


def _mode_table(
    dem_tau: np.ndarray, dem_modes: np.ndarray, runs: Mapping[str, tuple[np.ndarray, np.ndarray]]
) -> dict[str, Any]:
    """``2 |c_n|`` of the DEM (replica mean and error) and of every run at the DEM's times."""
    amp = 2.0 * np.abs(np.asarray(dem_modes))  # (R, G, M)
    r = amp.shape[0]
    out: dict[str, Any] = {"tau": np.asarray(dem_tau, float).tolist(), "modes": list(HYDRO_MODES)}
    out["DEM"] = {str(m): amp[:, :, m].mean(axis=0).tolist() for m in HYDRO_MODES}
    out["DEM_stderr"] = {
        str(m): (
            (amp[:, :, m].std(axis=0, ddof=1) / math.sqrt(r)).tolist()
            if r > 1
            else [math.nan] * amp.shape[1]
        )
        for m in HYDRO_MODES
    }
    for label, (tau, c) in runs.items():
        out[label] = {
            str(m): np.interp(dem_tau, tau, 2.0 * np.abs(c[:, k])).tolist()
            for k, m in enumerate(HYDRO_MODES)
        }
    return out


def compare_hydro(
    runs: Mapping[str, tuple[np.ndarray, np.ndarray, Mapping[str, np.ndarray]]],
    *,
    nu0: float,
    band_mode: int,
    data: Mapping[str, Mapping[float, tuple[np.ndarray, np.ndarray]]],
    stderr: Mapping[str, Mapping[float, np.ndarray]] | None,
    dem_tau: np.ndarray,
    dem_signal: np.ndarray,
    dem_modes: np.ndarray,
    tdgl_histories: Mapping[str, Mapping[str, Any]],
    own_closure: str,
    start_tau: float,
    until: float,
    error_mean: str,
    skipped: Mapping[str, str] | None = None,
    tdgl_modes: Mapping[str, tuple[np.ndarray, np.ndarray]] | None = None,
) -> dict[str, Any]:
    """The hydrodynamics block of a comparison (``report.json``'s ``hydro``).

    Parameters
    ----------
    runs : mapping
        ``{closure: (tau, zeta, fields)}``: the stored times (:math:`\\tau`), the periodic
        grid on :math:`[-1, 1)` and the fields :math:`\\nu, u, w, \\theta` (arrays (T, n), the DEM's
        conventions: full ``u``, ``theta`` as Eq. (cgtm)).
    nu0 : float
        Mean area fraction.
    band_mode : int
        The band mode ``m``.
    data, stderr : mapping
        The DEM profiles and their standard errors (:func:`profile_errors`).
    dem_tau : numpy.ndarray (G,)
        The DEM's group times.
    dem_signal : numpy.ndarray (R, G)
        The DEM band signal of every replica (as fitted: the signed projection when seeded).
    dem_modes : numpy.ndarray (R, G, M + 1)
        The DEM's complex density modes of every replica.
    tdgl_histories : mapping
        ``{label: amplitude history}`` of the TDGL runs (``tau``, ``amplitude``).
    own_closure : str
        The closures of the theory's TDGL (``theory.dissipation``): the pair that is placed.
    start_tau, until : float
        The DEM's fit window (:math:`\\tau`).
    error_mean : str
        The reading of Eq. (err).
    skipped : mapping, optional
        ``{closure: reason}`` of closures that did not run.
    tdgl_modes : mapping, optional
        ``{label: (tau, c)}``: the TDGL runs' complex density modes :math:`c_n` of
        :data:`HYDRO_MODES` (shape (T, 2)) at their times, for the mode table.

    Returns
    -------
    dict
        ``closures``, ``skipped``, ``amplitude_history`` (by label), ``err_table``,
        ``err_table_other_mean``, ``err_stderr`` (by closure, per field),
        ``band_history`` (the DEM signal with its replica error and every model's band
        amplitude at the DEM's times), ``band_history_error`` (by label, TDGL runs included),
        ``modes`` (n = 1, 2 against the DEM's times) and ``placement``.
    """
    out: dict[str, Any] = {"closures": list(runs), "skipped": dict(skipped or {})}
    hist: dict[str, Any] = {}
    errs: dict[str, dict[str, dict[str, float]]] = {"err": {}, "err_other_mean": {}}
    errs["err_stderr"] = {}
    mode_runs = dict(tdgl_modes or {})
    for closure, (tau, zeta, fields) in runs.items():
        label = hydro_label(closure)
        wanted = sorted({*HYDRO_MODES, band_mode})
        c = density_modes(zeta, fields["nu"], nu0, wanted)
        hist[label] = hydro_amplitude_history(
            tau, c[:, wanted.index(band_mode)], until=until, start_tau=start_tau
        )
        mode_runs[label] = (tau, c[:, [wanted.index(m) for m in HYDRO_MODES]])
        points = next((z for d in data.values() for z, _ in d.values()), None)
        if points is None:
            continue
        index = {float(t): k for k, t in enumerate(tau)}
        model: dict[str, dict[float, np.ndarray]] = {}
        for f, by_tau in data.items():
            at = [t for t in by_tau if float(t) in index]
            if f not in fields or not at:
                continue
            rows = np.stack([fields[f][index[float(t)]] for t in at])
            sym = symmetrised_profiles({f: rows}, points)[f]
            model[f] = {t: sym[k] for k, t in enumerate(at)}
        e = profile_errors(data, model, stderr, error_mean)
        for key in errs:
            errs[key][closure] = e[key]
    out["amplitude_history"] = hist
    out["err_table"] = errs["err"]
    out["err_table_other_mean"] = errs["err_other_mean"]
    out["err_stderr"] = errs["err_stderr"]
    dev = {}
    sig = np.atleast_2d(np.asarray(dem_signal, float))
    r = sig.shape[0]
    band: dict[str, Any] = {"tau": np.asarray(dem_tau, float).tolist()}
    band["DEM"] = sig.mean(axis=0).tolist()
    band["DEM_stderr"] = (
        (sig.std(axis=0, ddof=1) / math.sqrt(r)).tolist() if r > 1 else [math.nan] * sig.shape[1]
    )
    for label, h in {**tdgl_histories, **hist}.items():
        band[label] = np.interp(dem_tau, h["tau"], h["amplitude"]).tolist()
        dev[label] = band_history_deviation(
            dem_tau, dem_signal, np.asarray(h["tau"]), np.asarray(h["amplitude"]),
            start_tau=start_tau, error_mean=error_mean,
        )  # fmt: skip
    out["band_history"] = band
    out["band_history_error"] = dev
    out["modes"] = _mode_table(dem_tau, dem_modes, mode_runs)
    out["placement"] = placement(dev, "TDGL (theory)", hydro_label(own_closure), own_closure)
    return out
