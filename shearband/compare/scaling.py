r"""Least-squares fit of the scaling functions of Eq. (scaling).

:math:`\bar{X}_{\mathrm{TDGL}}(\zeta, \tau) = a \cdot _X X_{\mathrm{TDGL}}(\zeta / \zeta \cdot
_X(\tau), \tau / \tau^*)` with one amplitude factor ``a*_X`` per field, one length factor
``zeta*_X(tau)`` per field and time (``per_time=True``, as in the paper's captions) or per field
(``per_time=False``, a single global set), and one time factor ``tau*`` common to all fields.  The
fit minimises the sum of squared differences to the DEM profiles over all fields, times and zeta
points with ``scipy.optimize.least_squares`` (trust-region reflective, with ``tau* > 0`` and ``zeta*
> 0``), started from the ``a*_X`` that are optimal for the starting ``zeta*``, ``tau*`` (the
``a*_X`` enter linearly: closed form); the Jacobian is assembled from three evaluations of the
residual blocks (each block, one field at one time, depends only on ``tau*``, its ``a*_X`` and its
own ``zeta*``), so the fit runs to its tolerance instead of stopping on an evaluation cap
(``success`` says whether it did); uncertainties are the square roots of the diagonal of :math:`s^2
(J^T J)^{-1}`, :math:`s^2` the residual variance.  Fields enter with weight
:math:`1 / \langle X_{\mathrm{DEM}}^2 \rangle` (each field's residuals are divided by its RMS) so
the fit is not dominated by the field of largest magnitude; pass ``weights`` to change that.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.optimize import least_squares

#: A model profile ``X_TDGL(zeta, tau)``: array of zeta points and a time -> array.
Model = Callable[[np.ndarray, float], np.ndarray]


@dataclass
class ScalingFit:
    """Result of :func:`fit_scaling`.

    Attributes
    ----------
    tau_star : float
    a : dict of field -> float
    zeta_star : dict of field -> dict of tau -> float
    stderr : dict with the same layout (keys ``tau_star``, ``a``, ``zeta_star``)
    success : bool
    rms : float
        Weighted RMS residual.
    """

    tau_star: float
    a: dict[str, float]
    zeta_star: dict[str, dict[float, float]]
    stderr: dict = field(default_factory=dict)
    success: bool = True
    rms: float = 0.0
    models: Mapping[str, Model] = field(default_factory=dict, repr=False)

    def evaluate(self, name: str, zeta: np.ndarray, tau: float) -> np.ndarray:
        r"""The scaled model :math:`a^*_X X_\mathrm{TDGL}(\zeta / \zeta^*_X(\tau), \tau / \tau^*)`.

        Parameters
        ----------
        name : str
            The field (``"nu"``, ``"u"``, ``"w"``, ``"theta"``).
        zeta : numpy.ndarray
            Points :math:`\zeta` (dimensionless).
        tau : float
            A fitted time, in :math:`\tau` (a key of ``zeta_star[name]``).

        Returns
        -------
        numpy.ndarray
            The scaled profile at ``zeta``, in the field's units.
        """
        return scaled(
            self.models[name], zeta, tau, self.a[name], self.zeta_star[name][tau], self.tau_star
        )

    def to_dict(self) -> dict:
        """JSON-safe summary (times as strings)."""
        return {
            "tau_star": self.tau_star,
            "a": dict(self.a),
            "zeta_star": {
                k: {f"{t:g}": z for t, z in v.items()} for k, v in self.zeta_star.items()
            },
            "stderr": {
                "tau_star": self.stderr.get("tau_star"),
                "a": dict(self.stderr.get("a", {})),
                "zeta_star": {
                    k: {f"{t:g}": z for t, z in v.items()}
                    for k, v in self.stderr.get("zeta_star", {}).items()
                },
            },
            "success": self.success,
            "rms": self.rms,
        }


def scaled(
    model: Model, zeta: np.ndarray, tau: float, a: float, zeta_star: float, tau_star: float
) -> np.ndarray:
    r"""Eq. (scaling): :math:`a X(\zeta / \zeta^*, \tau / \tau^*)`.

    Parameters
    ----------
    model : callable
        :math:`X(\zeta, \tau)`, the TDGL profile model of one field.
    zeta : numpy.ndarray
        Points :math:`\zeta` (dimensionless).
    tau : float
        Time, in :math:`\tau`.
    a : float
        Amplitude factor :math:`a` (dimensionless).
    zeta_star : float
        Length factor :math:`\zeta^*` (dimensionless).
    tau_star : float
        Time factor :math:`\tau^*` (dimensionless).

    Returns
    -------
    numpy.ndarray
        The scaled profile, in the units of ``model``.
    """
    return a * np.asarray(model(np.asarray(zeta, dtype=float) / zeta_star, tau / tau_star))


def _field_weights(
    data: Mapping[str, Mapping[float, tuple[np.ndarray, np.ndarray]]],
    taus: Mapping[str, Sequence[float]],
    weights: Mapping[str, float] | None,
) -> dict[str, float]:
    """Residual weight of each field of ``taus``: ``weights[n]``, else ``1 / RMS(X_DEM)``.

    The RMS is over the profiles of ``data[n]`` at the times ``taus[n]``, in that order
    (1 where it is 0).
    """
    w = {}
    for n in taus:
        if weights and n in weights:
            w[n] = float(weights[n])
        else:
            allv = np.concatenate([np.asarray(data[n][t][1], float) for t in taus[n]])
            rms = float(np.sqrt(np.mean(allv**2)))
            w[n] = 1.0 / rms if rms > 0 else 1.0
    return w


def fit_scaling(
    models: Mapping[str, Model],
    data: Mapping[str, Mapping[float, tuple[np.ndarray, np.ndarray]]],
    *,
    per_time: bool = True,
    fit_tau_star: bool = True,
    initial: Mapping[str, object] | None = None,
    weights: Mapping[str, float] | None = None,
    tau_star_bounds: tuple[float, float] = (1e-9, np.inf),
    xtol: float = 1e-12,
    max_nfev: int | None = None,
) -> ScalingFit:
    r"""Fit ``a*_X``, ``zeta*_X(tau)`` and ``tau*`` of Eq. (scaling) to DEM profiles.

    Parameters
    ----------
    models : mapping field -> callable
        :math:`X_{\mathrm{TDGL}}(\zeta, \tau)` for each field (e.g. an interpolant of the
        reconstructed TDGL profiles, :mod:`shearband.compare.reconstruction`).
    data : mapping field -> {tau: (zeta, X_DEM)}
        The (anti)symmetrised DEM profiles.
    per_time : bool
        One ``zeta*`` per field and time (paper) or one per field.
    fit_tau_star : bool
        Fit ``tau*`` (else keep ``initial["tau_star"]``, default 1).
    initial : mapping, optional
        Start values: ``tau_star`` (float), ``a`` ({field: float}), ``zeta_star``
        ({field: float or {tau: float}}); default 1 for all.
    weights : mapping field -> float, optional
        Residual weights (default ``1 / RMS(X_DEM)`` per field).
    tau_star_bounds : (float, float)
        Range of ``tau*`` (e.g. ``tau*`` >= last DEM time / end of the TDGL run, so
        that ``X_TDGL`` is never evaluated beyond the computed times).
    xtol : float
        Tolerance (:math:`\text{xtol} = \text{ftol} = \text{gtol}` of ``least_squares``).
    max_nfev : int, optional
        Cap on function evaluations (default ``200 (n_parameters + 1)``); a fit that
        hits it is reported with ``success = False``.

    Returns
    -------
    ScalingFit
    """
    names = [n for n in data if n in models]
    if not names:
        raise ValueError("no field is in both models and data")
    start: dict[str, Any] = dict(initial or {})
    taus = {n: sorted(data[n]) for n in names}
    w = _field_weights(data, taus, weights)

    # parameter vector layout
    labels: list[tuple] = []
    x0: list[float] = []
    lo: list[float] = []
    if fit_tau_star:
        labels.append(("tau_star",))
        x0.append(float(start.get("tau_star", 1.0)))
        lo.append(float(tau_star_bounds[0]))
    a0 = dict(start.get("a", {}))
    z0 = dict(start.get("zeta_star", {}))
    for n in names:
        labels.append(("a", n))
        x0.append(float(a0.get(n, 1.0)))
        lo.append(-np.inf)
        zn = z0.get(n, 1.0)
        for t in taus[n] if per_time else [None]:
            labels.append(("zeta_star", n, t))
            if isinstance(zn, Mapping):
                x0.append(
                    float(zn.get(t, 1.0)) if t is not None else float(np.mean(list(zn.values())))
                )
            else:
                x0.append(float(zn))
            lo.append(1e-9)
    tau_star_fixed = float(start.get("tau_star", 1.0))

    def unpack(x: np.ndarray) -> tuple[float, dict[str, float], dict[str, dict]]:
        ts = tau_star_fixed
        a: dict[str, float] = {}
        zs: dict[str, dict] = {n: {} for n in names}
        for lab, v in zip(labels, x, strict=True):
            if lab[0] == "tau_star":
                ts = v
            elif lab[0] == "a":
                a[lab[1]] = v
            else:
                if lab[2] is None:
                    for t in taus[lab[1]]:
                        zs[lab[1]][t] = v
                else:
                    zs[lab[1]][lab[2]] = v
        return ts, a, zs

    # residual blocks: one per (field, time); each depends on tau*, its field's a* and its own
    # zeta* only, which gives the Jacobian in three block evaluations (below)
    blocks = [(n, t) for n in names for t in taus[n]]
    zcol = {}
    for k, lab in enumerate(labels):
        if lab[0] == "zeta_star":
            for t in taus[lab[1]] if lab[2] is None else [lab[2]]:
                zcol[(lab[1], t)] = k
    acol = {lab[1]: k for k, lab in enumerate(labels) if lab[0] == "a"}

    def units(ts: float, zs: Mapping[str, Mapping[float, float]]) -> list[np.ndarray]:
        """The unit-amplitude models ``X(zeta / zeta*, tau / tau*)`` of every block."""
        return [
            np.asarray(scaled(models[n], data[n][t][0], t, 1.0, zs[n][t], ts), float)
            for n, t in blocks
        ]

    def block_residuals(m: list[np.ndarray], a: Mapping[str, float]) -> np.ndarray:
        r = np.concatenate(
            [
                w[n] * (a[n] * mb - np.asarray(data[n][t][1], float))
                for (n, t), mb in zip(blocks, m, strict=True)
            ]
        )
        return np.where(np.isfinite(r), r, 1e6)

    def residuals(x: np.ndarray) -> np.ndarray:
        ts, a, zs = unpack(x)
        return block_residuals(units(ts, zs), a)

    def jacobian(x: np.ndarray) -> np.ndarray:
        ts, a, zs = unpack(x)
        m0 = units(ts, zs)
        rows = np.cumsum([0] + [mb.size for mb in m0])
        jac = np.zeros((int(rows[-1]), x.size))
        hz = 1e-7
        mz = units(ts, {n: {t: z * (1 + hz) for t, z in d.items()} for n, d in zs.items()})
        if fit_tau_star:
            ht = 1e-7 * max(abs(ts), 1e-3)
            mt = units(ts + ht, zs)
        for b, (n, t) in enumerate(blocks):
            sl = slice(int(rows[b]), int(rows[b + 1]))
            jac[sl, acol[n]] = w[n] * m0[b]
            jac[sl, zcol[(n, t)]] = w[n] * a[n] * (mz[b] - m0[b]) / (hz * zs[n][t])
            if fit_tau_star:
                jac[sl, 0] = w[n] * a[n] * (mt[b] - m0[b]) / ht
        return np.where(np.isfinite(jac), jac, 0.0)

    hi = np.full(len(x0), np.inf)
    if fit_tau_star:
        hi[0] = float(tau_star_bounds[1])
        x0[0] = float(np.clip(x0[0], lo[0], hi[0]))
        if not lo[0] < x0[0] < hi[0]:
            x0[0] = lo[0] * 1.01 if np.isinf(hi[0]) else 0.5 * (lo[0] + hi[0])
    x0a, lo_a = np.array(x0, float), np.array(lo, float)
    nl = np.array([k for k, lab in enumerate(labels) if lab[0] != "a"])

    def full_x(xn: np.ndarray) -> np.ndarray:
        """Variable projection: the a*_X minimising the residual for given zeta*, tau*."""
        x = x0a.copy()
        x[nl] = xn
        ts, _, zs = unpack(x)
        num = dict.fromkeys(names, 0.0)
        den = dict.fromkeys(names, 0.0)
        for (n, t), m in zip(blocks, units(ts, zs), strict=True):
            ok = np.isfinite(m)
            num[n] += float(np.dot(m[ok], np.asarray(data[n][t][1], float)[ok]))
            den[n] += float(np.dot(m[ok], m[ok]))
        for n in names:
            x[acol[n]] = num[n] / den[n] if den[n] > 0 else 0.0
        return x

    cap = max_nfev or 200 * (len(x0) + 1)
    # start: the a*_X of the starting zeta*, tau* (variable projection), then all together
    sol = least_squares(
        residuals,
        np.clip(full_x(x0a[nl]), lo_a, hi),
        jac=jacobian,
        bounds=(lo_a, hi),
        x_scale="jac",
        xtol=xtol,
        ftol=xtol,
        gtol=xtol,
        max_nfev=cap,
    )
    sol.success = bool(sol.status > 0)
    ts, a, zs = unpack(sol.x)
    dof = max(sol.fun.size - sol.x.size, 1)
    s2 = float(sol.fun @ sol.fun) / dof
    try:
        cov = np.linalg.pinv(sol.jac.T @ sol.jac) * s2
        err = np.sqrt(np.clip(np.diag(cov), 0, None))
    except np.linalg.LinAlgError:  # pragma: no cover
        err = np.full(sol.x.size, np.nan)
    _, ea, ez = unpack(err)
    stderr = {"tau_star": float(err[0]) if fit_tau_star else 0.0, "a": ea, "zeta_star": ez}
    return ScalingFit(
        tau_star=float(ts),
        a={k: float(v) for k, v in a.items()},
        zeta_star={k: {t: float(z) for t, z in v.items()} for k, v in zs.items()},
        stderr=stderr,
        success=bool(sol.success),
        rms=float(np.sqrt(np.mean(sol.fun**2))),
        models=dict(models),
    )


def refine_zeta_star(
    fit: ScalingFit,
    data: Mapping[str, Mapping[float, tuple[np.ndarray, np.ndarray]]],
    *,
    weights: Mapping[str, float] | None = None,
    span: float = 10.0,
    xatol: float = 1e-9,
) -> ScalingFit:
    """Per-time ``zeta*_X(tau)`` on top of a global fit: the paper's reading of Eq. (scaling).

    ``tau*`` and the ``a*_X`` stay those of ``fit``; each ``zeta*_X(tau)`` is then fitted alone to
    its own profile (the residual of one field at one time depends on no other ``zeta*``), a bounded
    one-dimensional minimisation in :math:`\\log \\zeta^*` within a factor ``span`` of the global
    value, started there, so the per-time Err is never worse than the global one.  Every such fit
    converges (Brent's method to ``xatol`` in :math:`\\log \\zeta^*`); the joint fit of all of them
    with ``tau*`` and ``a*`` does not in general, because a field without a TDGL signal (``w``) or
    with a linear profile (``u``, where only
    :math:`a^*/\\zeta^*` matters) leaves directions the data do not fix.

    The standard error of each ``zeta*`` is from the curvature of its residual (the others
    are those of ``fit``).

    Parameters
    ----------
    fit : ScalingFit
        The global fit (its ``models``, ``tau_star`` and ``a`` are kept).
    data : mapping
        ``{field: {tau: (zeta, profile)}}``: the DEM profiles (:math:`\\tau` and
        :math:`\\zeta` dimensionless, profiles in the field's units).
    weights : mapping of str to float, optional
        Weight of each field (None: :math:`1/\\langle X_\\mathrm{DEM}^2\\rangle`, module
        docstring).
    span : float
        Each :math:`\\zeta^*` is searched within this factor of the global value.
    xatol : float
        Tolerance of Brent's method in :math:`\\log \\zeta^*`.

    Returns
    -------
    ScalingFit
        ``fit`` with per-time ``zeta_star`` and their ``stderr``.
    """
    from scipy.optimize import minimize_scalar  # deferred: scipy is heavy, loaded on first use

    names = [n for n in data if n in fit.models]
    w = _field_weights(data, {n: list(data[n]) for n in names}, weights)
    zeta: dict[str, dict[float, float]] = {n: {} for n in names}
    err: dict[str, dict[float, float]] = {n: {} for n in names}
    res = []
    ok = True
    for n in names:
        for t in sorted(data[n]):
            z, v = (np.asarray(a, float) for a in data[n][t])
            g = float(fit.zeta_star[n][t])

            def cost(
                lz: float, n: str = n, t: float = t, z: np.ndarray = z, v: np.ndarray = v
            ) -> float:
                m = scaled(fit.models[n], z, t, fit.a[n], math.exp(lz), fit.tau_star)
                r = w[n] * (m - v)
                return float(np.sum(np.where(np.isfinite(r), r, 1e6) ** 2))

            c0 = cost(math.log(g))
            sol = minimize_scalar(
                cost,
                bounds=(math.log(g / span), math.log(g * span)),
                method="bounded",
                options={"xatol": xatol},
            )
            best = float(sol.x) if sol.fun <= c0 else math.log(g)
            ok = ok and bool(sol.success)
            zeta[n][t] = math.exp(best)
            h = 1e-4
            curv = (cost(best + h) - 2 * cost(best) + cost(best - h)) / h**2
            dof = max(z.size - 1, 1)
            s2 = cost(best) / dof
            # d zeta = zeta d log zeta; chi^2 = cost / s2 has curvature curv / s2
            err[n][t] = float(zeta[n][t] * math.sqrt(2.0 * s2 / curv)) if curv > 0 else math.inf
            m = scaled(fit.models[n], z, t, fit.a[n], zeta[n][t], fit.tau_star)
            res.append(w[n] * (m - v))
    r = np.concatenate(res)
    return ScalingFit(
        tau_star=fit.tau_star,
        a=dict(fit.a),
        zeta_star=zeta,
        stderr={
            "tau_star": fit.stderr.get("tau_star"),
            "a": dict(fit.stderr.get("a", {})),
            "zeta_star": err,
        },
        success=bool(ok and fit.success),
        rms=float(np.sqrt(np.mean(r[np.isfinite(r)] ** 2))),
        models=dict(fit.models),
    )
