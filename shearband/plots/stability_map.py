r"""Figure of the layering stability map: ``D_eff`` against ``nu_0`` per restitution.

Plain data in (the ``fits`` and ``onsets`` of ``shearband stability-map``'s JSON and the theory's
``D_eff(nu_0)`` curves of :func:`shearband.compare.stability_map. theory_d_eff_curves`), so no
physics here.  ``D_eff`` is in :math:`d^2` times the shear rate (:math:`s(k) = \text{rate}/\epsilon
= -D_{\mathrm{eff}} k^2 - B k^4`); ``D_eff < 0`` is a long-wave instability.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..docstrings import fill_in_docstring
from ._common import pyplot, save

__all__ = ["d_eff_figure", "draw_d_eff"]

OPTION_STYLES = {"paper": "-", "enskog": "--"}


def draw_d_eff(
    fits: Sequence[Mapping[str, Any]],
    onsets: Sequence[Mapping[str, Any]],
    theory: Mapping[float, Mapping[str, tuple[np.ndarray, np.ndarray]]] | None = None,
) -> Any:
    r"""The figure of the long-wave layering coefficient :math:`D_\mathrm{eff}` (not saved).

    The DEM's :math:`D_\mathrm{eff}` with errors, theory curves, the measured onset per
    restitution :math:`e` (vertical line, its error shaded) and the smallest banding box
    beside each unstable point; :math:`s(k) = -D_\mathrm{eff} k^2 - B k^4`, so
    :math:`D_\mathrm{eff}` is in :math:`d^2` times the shear rate.

    Parameters
    ----------
    fits : sequence of Mapping
        One per DEM point: ``restitution``, ``area_fraction``, ``d_eff``, ``d_eff_err`` and
        optionally ``l_min`` (the smallest banding box, ``d``); points without ``d_eff`` are
        not drawn.
    onsets : sequence of Mapping
        ``restitution``, ``onset`` (area fraction, or None) and ``onset_err``.
    theory : Mapping, optional
        Per restitution, per theory option (``"paper"``, ``"enskog"``), the curve
        ``(nu, D_eff)``.

    Returns
    -------
    matplotlib.figure.Figure
    """
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(8.0, 4.5), layout="constrained")
    es = sorted({float(f["restitution"]) for f in fits} | set(theory or {}), reverse=True)
    colours = {e: f"C{i}" for i, e in enumerate(es)}
    for e in es:
        c = colours[e]
        for opt, (nu, d) in (theory or {}).get(e, {}).items():
            ax.plot(nu, d, OPTION_STYLES.get(opt, ":"), color=c, lw=1.2,
                    label=f"theory {opt}, e = {e:.3f}")  # fmt: skip
        pts = [f for f in fits if float(f["restitution"]) == e and f.get("d_eff") is not None]
        if pts:
            ax.errorbar(
                [f["area_fraction"] for f in pts], [f["d_eff"] for f in pts],
                yerr=[f["d_eff_err"] for f in pts], fmt="o", color=c, capsize=3, ms=5,
                label=f"DEM, e = {e:.3f}",
            )  # fmt: skip
            for f in pts:
                if f.get("l_min") is not None:
                    ax.annotate(f"L_min = {f['l_min']:.0f} d", (f["area_fraction"], f["d_eff"]),
                                textcoords="offset points", xytext=(6, -12), fontsize=8,
                                color=c)  # fmt: skip
        for o in onsets:
            if float(o["restitution"]) == e and o.get("onset") is not None:
                x0, dx = o["onset"], o.get("onset_err") or 0.0
                ax.axvline(x0, color=c, ls=":", lw=1.2, label=f"DEM onset, e = {e:.3f}")
                if dx > 0:
                    ax.axvspan(x0 - dx, x0 + dx, color=c, alpha=0.12, lw=0)
    ax.axhline(0.0, color="0.5", lw=0.8)
    ax.set_xlabel(r"$\nu_0$ (area fraction)")
    ax.set_ylabel(r"$D_\mathrm{eff}$ [$d^2$ $\times$ shear rate]")
    ax.set_title(r"long-wave layering: $s(k) = -D_\mathrm{eff} k^2 - B k^4$")
    fig.legend(loc="outside right upper", fontsize=8)
    return fig


@fill_in_docstring
def d_eff_figure(
    path: str | Path,
    fits: Sequence[Mapping[str, Any]],
    onsets: Sequence[Mapping[str, Any]],
    theory: Mapping[float, Mapping[str, tuple[np.ndarray, np.ndarray]]] | None = None,
    *,
    dpi: int = 150,
) -> Path:
    """Draw :func:`draw_d_eff` and save it as PNG (``dpi`` >= 150).

    Parameters
    ----------
    path : str or Path
        {ARG_PNG_PATH}
    fits, onsets, theory
        As for :func:`draw_d_eff`.
    dpi : int
        Resolution (dots per inch).

    Returns
    -------
    Path
        ``path``.
    """
    return save(draw_d_eff(fits, onsets, theory), path, dpi=dpi)
