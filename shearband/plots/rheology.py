"""Figures of a rheology scan: each measured function against ``nu``, beside Jenkins-Richman.

Reduced (theory) units, in which the functions depend on ``nu`` alone in the hard-disk limit
(the DEM's raw stresses also depend on the box's shear rate, which changes with ``nu`` at
fixed N): ``T_0 = theta/eps^2``, Table I's ``p(nu)`` and ``eta(nu)``, Eq. (chi)'s ``C``,
``N1 / (p theta)``-like ``N1_red``, and the ratios to Table I / Enskog with the fitted
polynomials of the measured closures.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ._common import pyplot, save

__all__ = ["plot_rheology"]


def _col(points: list[dict], *keys: str) -> np.ndarray:
    out = []
    for p in points:
        v: Any = p
        for k in keys:
            v = v[k]
        out.append(v)
    return np.asarray(out, dtype=float)


def plot_rheology(doc: dict[str, Any], path: str | Path) -> Path:
    """Write the 2 x 3 panel figure of a rheology document (``shearband rheology --json``).

    Panels: (a) ``theta/eps^2`` with the base-state ``T_0`` (printed and Enskog
    dissipation); (b) ``p(nu)``; (c) ``eta(nu)``; (d) the cooling coefficient ``C`` (printed,
    Enskog); (e) the normal-stress difference ``N1_red`` (0 in the theory); (f) the ratios
    DEM / Table I (``p``, ``eta``) and DEM / Enskog (``C``) with the fits.  Error bars: one
    standard error.
    """
    from ..theory.closures import Closures  # deferred: loads scipy

    plt = pyplot()
    pts = doc["points"]
    e = float(doc["parameters"]["restitution"])
    nu = _col(pts, "area_fraction")
    grid = np.linspace(min(0.02, nu.min()), min(0.68, max(nu.max() + 0.02, 0.1)), 200)
    paper, enskog = Closures(e, "paper"), Closures(e, "enskog")
    fig, axes = plt.subplots(2, 3, figsize=(13, 7.5))
    ax = axes.ravel()

    def dem(a, key, label="DEM", **kw):
        v = _col(pts, "reduced", key)
        a.errorbar(nu, v[:, 0], yerr=v[:, 1], fmt="o", ms=4, capsize=2, label=label, **kw)

    dem(ax[0], "T")
    from ..theory.closures import nu2g  # deferred: loads scipy

    # the base state's T_0 = eta / (2 C nu^2 g) (shearband.theory.BaseState.T0), vectorised
    tg = {
        d: c.shear_viscosity(grid) / (2.0 * c.chi_theta_coefficient * nu2g(grid))
        for d, c in (("paper", paper), ("enskog", enskog))
    }
    ax[0].plot(grid, tg["paper"], "C1--", lw=1, label="JR T_0, printed chi")
    ax[0].plot(grid, tg["enskog"], "C2-", lw=1, label="JR T_0, Enskog chi")
    ax[0].set_yscale("log")
    ax[0].set_ylabel("theta / eps^2  (theta = <|V|^2>)")
    dem(ax[1], "p")
    ax[1].plot(grid, paper.pressure(grid), "k-", lw=1, label="Table I p(nu)")
    ax[1].set_yscale("log")
    ax[1].set_ylabel("p = (pi/4) (P_xx + P_yy) / (2 theta)")
    dem(ax[2], "eta")
    ax[2].plot(grid, paper.shear_viscosity(grid), "k-", lw=1, label="Table I eta(nu)")
    ax[2].set_yscale("log")
    ax[2].set_ylabel("eta = (pi/4) 2 (-P_xy) / (eps theta^1/2)")
    dem(ax[3], "chi_coefficient")
    ax[3].axhline(
        paper.chi_theta_coefficient, color="C1", ls="--", label="printed (1-e^2)/sqrt(2pi)"
    )
    ax[3].axhline(
        enskog.chi_theta_coefficient, color="C2", ls="-", label="Enskog sqrt(2/pi)(1-e^2)"
    )
    ax[3].set_ylabel("C = (pi/4) (Gamma/A) / (nu^2 g theta^3/2)")
    dem(ax[4], "N1")
    ax[4].axhline(0.0, color="k", lw=1, label="JR (Navier-Stokes): 0")
    ax[4].set_ylabel("N1 = (pi/4) (P_xx - P_yy) / theta")
    fits = doc.get("closures", {}).get("fits", {})
    for k, (name, ref) in enumerate(
        (("pressure", "p / Table I"), ("viscosity", "eta / Table I"), ("cooling", "C / Enskog"))
    ):
        f = fits.get(name)
        if f is None:
            continue
        ax[5].errorbar(
            f["nu"], f["ratio"], yerr=f["error"], fmt="o", ms=4, capsize=2, color=f"C{k}", label=ref
        )
        c = np.asarray(f["coefficients"])
        inside = grid[(grid >= min(f["nu"])) & (grid <= max(f["nu"]))]  # no extrapolation
        ax[5].plot(inside, np.polynomial.polynomial.polyval(inside, c), color=f"C{k}", lw=1)
    ax[5].axhline(1.0, color="k", lw=0.5)
    ax[5].set_ylabel("DEM / theory (fits: measured closures)")
    for a in ax:
        a.set_xlabel("nu")
        a.legend(fontsize=7)
    p = doc["parameters"]
    fig.suptitle(
        f"steady shear rheology of the DEM: e = {e:.4f}, N = {p['n']}, seeds {p['seeds']}, "
        f"strain {p['warmup_strain']:g} warm-up + {p['measure_strain']:g} measured per seed",
        fontsize=10,
    )
    fig.tight_layout()
    return save(fig, path)
