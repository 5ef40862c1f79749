"""Amplitude dependence of the seeded n = 1 slow decay: DEM against the amplitude equation.

Reads the ``shearband spectrum --method seeded --amplitudes ...`` JSON files in ``DATA``
(``--data``, a folder made by the commands of docs/spectrum.md section 4) and prints, per
area fraction and layer amplitude ``a``, the measured ``n = 1`` slow rate (jackknife error
over the replicas) beside
what the Stuart-Watson amplitude equation of the package predicts for the same start and the
same fit window, for both dissipation options:

.. math:: \\dot A = s A + \\beta_t A |A|^2 + \\gamma_t A |A|^4

(``shearband.theory.compute_coefficients``: ``s = sigma_c eps^2``, ``beta_t``, ``gamma_t`` in
``1/(2d/U)``, time ``2d/U``; the mode is the box's least stable one, ``n = 1`` here).  ``A`` is
normalised by the package's critical eigenvector ``phi`` (``dnu = 1``: ``delta nu = A e^{i k y}
+ c.c.`` at first order).  The DEM start is a plain density layer ``nu_0 (1 + a cos k y)`` at
uniform temperature, i.e. the raw-field vector ``x_0 = (nu_0 a / 2, 0, 0, 0)``; its slow-mode
amplitude is the adjoint projection ``A_0 = psi^H x_0`` (``psi^H phi = 1``).  The equation is
integrated from ``A(0) = A_0`` and a single exponential ``c e^{r t}`` is fitted to ``A(t)``
(least squares in ``A`` with equal weights, as the DEM's seeded fit weighs its samples by a
stationary noise) on the samples of the DEM's fit window; ``shift`` is that rate minus ``s``,
in units of ``|s|``.  The measured counterpart is ``(rate(a) - r_0) / |r_0|`` with ``r_0`` the
intercept of a weighted fit ``rate = r_0 + c a^2`` over all amplitudes
(:func:`amplitude_slope`; with fewer than 3 amplitudes the smallest amplitude's rate);
negative = faster decay at larger amplitude.

    python docs/examples/spectrum_amplitude.py

Nothing is fitted to the DEM.  The quintic truncation is a small-amplitude expansion: at the
largest ``a`` (``|A_0|`` several times ``sqrt(|s/beta_t|)``) it is an extrapolation.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import curve_fit

from shearband.compare.spectrum import DISSIPATIONS
from shearband.theory import BaseState, compute_coefficients
from shearband.theory.linear import critical_mode


def coefficients(nu: float, e: float, L: float, dissipation: str) -> dict[str, float]:
    """``s``, ``beta_t``, ``gamma_t`` (``1/(2d/U)``) and ``conj(psi_nu)`` of the box mode."""
    eps = 2.0 / L
    c = compute_coefficients(nu, e, eps, dissipation, kelvin=False)
    mode = critical_mode(BaseState(nu, e, eps, dissipation), c.q_c)
    return {
        "s": c.sigma_c * eps**2,
        "beta_t": c.beta_t,
        "gamma_t": c.gamma_t,
        "psi_nu": float(np.conj(mode.psi[0]).real),
        "mode": float(c.mode_number or 0),
    }


def predicted_rate(coef: dict[str, float], A0: float, window: tuple[float, float], dt: float,
                   order: int = 5) -> float:  # fmt: skip
    """Rate ``r`` of ``c e^{r t}`` fitted to ``A(t)`` of the amplitude equation on ``window``."""
    s, b = coef["s"], coef["beta_t"]
    g = coef["gamma_t"] if order >= 5 else 0.0
    t = np.arange(window[0], window[1] + 0.5 * dt, dt)

    def rhs(_t: float, y: np.ndarray) -> np.ndarray:
        a2 = y * y
        return y * (s + b * a2 + g * a2 * a2)

    sol = solve_ivp(rhs, (0.0, t[-1]), [A0], t_eval=t, rtol=1e-10, atol=1e-14)
    y = sol.y[0]
    r0 = float(np.polyfit(t - t[0], np.log(np.abs(y)), 1)[0])
    (_, rate), _ = curve_fit(
        lambda tt, c, r: c * np.exp(r * tt), t - t[0], y, p0=(y[0], r0), maxfev=10000
    )
    return float(rate)


def load(data: Path) -> dict[tuple[float, float], list[dict]]:
    """(nu_0, e) -> list of n = 1 slow seeded records (with the run's sample interval)."""
    out: dict[tuple[float, float], list[dict]] = {}
    for path in sorted(data.glob("*.json")):
        doc = json.loads(path.read_text())
        dt = doc["run"]["sample_interval"]
        for r in doc["records"]:
            if r["mode"] == 1 and r["branch"] == "slow" and r["method"] == "seeded":
                key = (round(r["area_fraction"], 4), round(r["restitution"], 4))
                rr = dict(r, sample_interval=dt, replicas=doc["run"]["replicas"], file=path.name)
                out.setdefault(key, []).append(rr)
    for recs in out.values():
        recs.sort(key=lambda r: r["amplitude"])
    return out


def report(groups: dict[tuple[float, float], list[dict]], L: float) -> str:
    lines = []
    for (_, _), recs in sorted(groups.items()):
        nu, e = recs[0]["area_fraction"], recs[0]["restitution"]
        coefs = {d: coefficients(nu, e, L, d) for d in DISSIPATIONS}
        lines.append(f"**nu_0 = {nu:.4f}, e = {e:.4f}, L = {L:g}**\n")
        for d, c in coefs.items():
            lines.append(
                f"* {d}: box mode n = {c['mode']:.0f}, s = {c['s']:.3e}, beta_t = "
                f"{c['beta_t']:.3e}, gamma_t = {c['gamma_t']:.3e}, conj(psi_nu) = "
                f"{c['psi_nu']:.3f}, sqrt|s/beta_t| = {math.sqrt(abs(c['s'] / c['beta_t'])):.4f}"
            )
        preds: dict[str, list[float]] = {d: [] for d in DISSIPATIONS}
        cubic: dict[str, list[float]] = {d: [] for d in DISSIPATIONS}
        for r in recs:
            w, dt = tuple(r["window"]), r["sample_interval"]
            for d in DISSIPATIONS:
                A0 = coefs[d]["psi_nu"] * nu * r["amplitude"] / 2
                preds[d].append(predicted_rate(coefs[d], A0, w, dt, 5))
                cubic[d].append(predicted_rate(coefs[d], A0, w, dt, 3))
        a2 = np.array([r["amplitude"] ** 2 for r in recs])
        y = np.array([r["rate_re"] for r in recs])
        err = np.array([r["rate_re_err"] for r in recs])
        fit = None
        if len({r["amplitude"] for r in recs}) >= 3:
            fit = amplitude_slope(a2, y, err)
            ref, ref_err, ref_name = fit["r0"], 0.0, "r_0 of the fit"
        else:
            k = int(np.argmin(a2))
            ref, ref_err, ref_name = y[k], err[k], f"the a = {recs[k]['amplitude']:g} rate"
        lines.append(
            f"\n| a | R | window (2d/U) | A_0 paper / enskog | DEM Re ± err | DEM shift "
            f"(rel. to {ref_name}) | paper: pred. rate, shift (cubic) | enskog: pred. rate, "
            "shift (cubic) |\n|---|---|---|---|---|---|---|---|"
        )
        for i, r in enumerate(recs):
            w = r["window"]
            shift = (y[i] - ref) / abs(ref)
            shift_err = math.hypot(err[i], ref_err if abs(y[i] - ref) > 0 else 0.0) / abs(ref)
            cells, a0s = [], []
            for d in DISSIPATIONS:
                c = coefs[d]
                a0s.append(f"{c['psi_nu'] * nu * r['amplitude'] / 2:.4f}")
                p5, p3 = preds[d][i], cubic[d][i]
                cells.append(
                    f"{p5:.3e}, {(p5 - c['s']) / abs(c['s']):+.1%} "
                    f"({(p3 - c['s']) / abs(c['s']):+.1%})"
                )
            lines.append(
                f"| {r['amplitude']:g} | {r['replicas']} | {w[0]:.0f}-{w[1]:.0f} | "
                f"{' / '.join(a0s)} | {y[i]:.3e} ± {err[i]:.1e} | {shift:+.1%} ± {shift_err:.1%} "
                f"| {cells[0]} | {cells[1]} |"
            )
        if fit is None:
            lines.append("\n(fewer than 3 amplitudes: no slope fitted)\n")
            continue
        scale = max(1.0, math.sqrt(fit["chi2_dof"]))
        lines.append(
            f"\n* weighted fit rate = r_0 + c a^2 over the {len(recs)} points: r_0 = "
            f"{fit['r0']:.3e} ± {fit['r0_err']:.1e}, c / |r_0| = {fit['rel']:+.3f} ± "
            f"{fit['rel_err']:.3f} ({fit['rel'] / fit['rel_err']:+.1f} sigma from 0; chi2/dof "
            f"{fit['chi2_dof']:.2f}; with the errors scaled by sqrt(chi2/dof) = {scale:.2f}: "
            f"± {scale * fit['rel_err']:.3f}, {fit['rel'] / (scale * fit['rel_err']):+.1f} sigma)"
        )
        for d in DISSIPATIONS:
            pf = amplitude_slope(a2, np.array(preds[d]), err)
            lines.append(
                f"* predicted ({d}, quintic, same points and weights): c / |r_0| = "
                f"{pf['rel']:+.3f}; measured - predicted = "
                f"{(fit['rel'] - pf['rel']) / (scale * fit['rel_err']):+.1f} sigma (scaled)"
            )
        lines.append("")
    return "\n".join(lines)


def amplitude_slope(a2: np.ndarray, rate: np.ndarray, err: np.ndarray) -> dict[str, float]:
    """Weighted least squares ``rate = r_0 + c a^2``; ``rel = c/|r_0|`` (negative: faster
    decay at larger amplitude, the sign of a stabilising nonlinearity)."""
    X = np.column_stack([np.ones_like(a2), a2])
    w = 1.0 / err
    coef, *_ = np.linalg.lstsq(X * w[:, None], rate * w, rcond=None)
    cov = np.linalg.inv((X * w[:, None]).T @ (X * w[:, None]))
    r0, c = coef
    resid = (rate - X @ coef) * w
    dof = max(1, len(rate) - 2)
    # error of c/|r0| by linear propagation with the covariance of (r0, c)
    g = np.array([-c / (r0 * abs(r0)), 1.0 / abs(r0)])
    return {
        "r0": float(r0),
        "r0_err": float(math.sqrt(cov[0, 0])),
        "rel": float(c / abs(r0)),
        "rel_err": float(math.sqrt(g @ cov @ g)),
        "chi2_dof": float(resid @ resid / dof),
    }


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument(
        "--data", type=Path, required=True, help="folder of shearband spectrum JSON files"
    )
    p.add_argument("--box-length", type=float, default=60.0)
    args = p.parse_args()
    print(report(load(args.data), args.box_length))


if __name__ == "__main__":
    main()
