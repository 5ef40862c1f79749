r"""Figures of a rheology scan: each measured function against ``nu``, beside Jenkins-Richman.

Reduced (theory) units, in which the functions depend on ``nu`` alone in the hard-disk limit (the
DEM's raw stresses also depend on the box's shear rate, which changes with ``nu`` at fixed N):
:math:`T_0 = \theta/\epsilon^2`, Table I's :math:`p(\nu)` and :math:`\eta(\nu)`, Eq. (chi)'s ``C``,
:math:`N_1 / (p \theta)`-like ``N1_red``, and the ratios to Table I / Enskog with the fitted
polynomials of the measured closures.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ..docstrings import fill_in_docstring
from ._common import FIGURE_DPI, new_figure, save

__all__ = ["draw_rheology", "draw_rheology_ratios", "plot_rheology", "rheology_ratios_figure"]


def _col(points: list[dict], *keys: str) -> np.ndarray:
    out = []
    for p in points:
        v: Any = p
        for k in keys:
            v = v[k]
        out.append(v)
    return np.asarray(out, dtype=float)


@fill_in_docstring
def plot_rheology(doc: dict[str, Any], path: str | Path, *, dpi: int = FIGURE_DPI) -> Path:
    """Write :func:`draw_rheology` of ``doc`` to ``path`` (PNG, ``dpi`` default 150).

    Parameters
    ----------
    doc : dict
        A rheology document (``shearband rheology --json``; :func:`draw_rheology`).
    path : str or Path
        {ARG_PNG_PATH}
    dpi : int
        Resolution (dots per inch).

    Returns
    -------
    Path
        ``path``.
    """
    return save(draw_rheology(doc), path, dpi)


def draw_rheology(doc: dict[str, Any]) -> Any:
    r"""The 2 x 3 panel figure of a rheology document (``shearband rheology --json``).

    Panels: (a) :math:`\theta/\epsilon^2` with the base-state ``T_0`` (printed and Enskog
    dissipation); (b) :math:`p(\nu)`; (c) :math:`\eta(\nu)`; (d) the cooling coefficient ``C``
    (printed, Enskog); (e) the normal-stress difference ``N1_red`` (0 in the theory); (f) the ratios
    DEM / Table I (``p``, ``eta``) and DEM / Enskog (``C``) with the fits.  Error bars: one standard
    error.  Each panel's legend sits under it, off the data; the area fraction axis is linear.
    """
    from ..theory.closures import Closures  # deferred: loads scipy

    pts = doc["points"]
    e = float(doc["parameters"]["restitution"])
    nu = _col(pts, "area_fraction")
    grid = np.linspace(min(0.02, nu.min()), min(0.68, max(nu.max() + 0.02, 0.1)), 200)
    paper, enskog = Closures(e, "paper"), Closures(e, "enskog")
    fig, axes = new_figure(2, 3, figsize=(13, 9.0))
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
    ax[0].plot(grid, tg["paper"], "C1--", lw=1, label=r"JR $T_0$, printed $\chi$")
    ax[0].plot(grid, tg["enskog"], "C2-", lw=1, label=r"JR $T_0$, Enskog $\chi$")
    ax[0].set_yscale("log")
    ax[0].set_ylabel(r"$\theta/\epsilon^2$ ($\theta = \langle|V|^2\rangle$)")
    dem(ax[1], "p")
    ax[1].plot(grid, paper.pressure(grid), "k-", lw=1, label=r"Table I $p(\nu)$")
    ax[1].set_yscale("log")
    ax[1].set_ylabel(r"$p = (\pi/4)(P_{xx} + P_{yy})/(2\theta)$")
    dem(ax[2], "eta")
    ax[2].plot(grid, paper.shear_viscosity(grid), "k-", lw=1, label=r"Table I $\eta(\nu)$")
    ax[2].set_yscale("log")
    ax[2].set_ylabel(r"$\eta = (\pi/4)\,2(-P_{xy})/(\epsilon\theta^{1/2})$")
    dem(ax[3], "chi_coefficient")
    ax[3].axhline(
        paper.chi_theta_coefficient, color="C1", ls="--", label=r"printed $(1-e^2)/\sqrt{2\pi}$"
    )
    ax[3].axhline(
        enskog.chi_theta_coefficient, color="C2", ls="-", label=r"Enskog $\sqrt{2/\pi}(1-e^2)$"
    )
    ax[3].set_ylabel(r"$C = (\pi/4)(\Gamma/A)/(\nu^2 g\,\theta^{3/2})$")
    dem(ax[4], "N1")
    ax[4].axhline(0.0, color="k", lw=1, label="JR (Navier-Stokes): 0")
    ax[4].set_ylabel(r"$N_1 = (\pi/4)(P_{xx} - P_{yy})/\theta$")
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
        a.set_xlabel(r"area fraction $\nu$")
        a.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncols=2)
    p = doc["parameters"]
    fig.suptitle(
        f"steady shear rheology of the DEM: e = {e:.4f}, N = {p['n']}, seeds {p['seeds']}, "
        f"strain {p['warmup_strain']:g} warm-up + {p['measure_strain']:g} measured per seed",
        fontsize=10,
    )
    return fig


#: The quantities of :func:`draw_rheology_ratios`: key prefix, panel title.
RATIO_PANELS = (
    ("temperature", r"temperature $T$"),
    ("pressure", r"pressure $p$"),
    ("viscosity", r"shear viscosity $\eta$"),
    ("cooling", r"cooling rate $\zeta$"),
)


def draw_rheology_ratios(points: list[dict[str, Any]]) -> Any:
    """DEM against Jenkins-Richman, quantity by quantity, over the area fraction (the figure).

    Parameters
    ----------
    points : list of dict
        Per area fraction: ``area_fraction`` and, for each quantity ``Q`` of
        :data:`RATIO_PANELS`, ``Q_rel_paper`` and ``Q_rel_enskog`` (the relative difference
        DEM/JR - 1 in per cent, JR's steady state at the same ``nu`` and ``eps`` with the
        printed and the Enskog dissipation) and the DEM's value ``Q`` (or ``cooling_rate``)
        with its standard error ``Q_err`` (the error bars: relative error in per cent).

    Returns
    -------
    matplotlib.figure.Figure
        Four panels on a linear ``nu`` axis: the difference to JR with the Enskog
        dissipation (symbols with the DEM's error), the range of the difference to the printed
        dissipation (tens of per cent off) in each panel's title; one legend outside.
    """
    fig, axes = new_figure(2, 2, figsize=(9.6, 6.4), sharex=True)
    nu = _col(points, "area_fraction")
    for a, (key, title) in zip(axes.ravel(), RATIO_PANELS, strict=True):
        value_key = "cooling_rate" if key == "cooling" else key
        value, err = _col(points, value_key), _col(points, f"{value_key}_err")
        rel_err = 100.0 * err / np.abs(value)
        rel = _col(points, f"{key}_rel_enskog")
        a.errorbar(nu, rel, yerr=rel_err, fmt="o", ms=4, capsize=2, color="C2",
                   label="DEM vs JR with the Enskog dissipation")  # fmt: skip
        a.axhline(0.0, color="k", lw=0.6, label="JR (Table I)")
        printed = _col(points, f"{key}_rel_paper")
        a.set_title(
            f"{title}; vs printed dissipation: {printed.min():+.0f} to {printed.max():+.0f} %",
            fontsize=9,
        )
        a.set_ylabel("DEM / JR - 1 [%]")
    for a in axes[-1]:
        a.set_xlabel(r"area fraction $\nu$")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncols=2, fontsize=8)
    return fig


@fill_in_docstring
def rheology_ratios_figure(
    path: str | Path, points: list[dict[str, Any]], *, dpi: int = FIGURE_DPI
) -> Path:
    """Write :func:`draw_rheology_ratios` to ``path`` (PNG, ``dpi`` default 150).

    Parameters
    ----------
    path : str or Path
        {ARG_PNG_PATH}
    points : list of dict
        As for :func:`draw_rheology_ratios`.
    dpi : int
        Resolution (dots per inch).

    Returns
    -------
    Path
        ``path``.
    """
    return save(draw_rheology_ratios(points), path, dpi)
