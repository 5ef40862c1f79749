"""Diagnostic figures: band amplitude history with fitted rates, and the theory spectrum."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

from ._common import pyplot, save


def amplitude_history_figure(
    path: str | Path,
    series: Mapping[str, tuple[np.ndarray, np.ndarray]],
    rates: Mapping[str, float | None] | None = None,
    *,
    sigma_c: float | None = None,
    noise_floor: float | None = None,
    dpi: int = 110,
) -> Path:
    """Band-mode amplitude against tau (log scale), DEM and TDGL runs.

    Parameters
    ----------
    series : mapping label -> (tau, amplitude)
        E.g. ``{"DEM": ..., "TDGL (theory)": ..., "TDGL (calibrated)": ...}``; the
        amplitude is the relative layer amplitude ``2 |c_m|``.  The first series sets
        the time range; the others are cut at 1.1 times its last time.
    rates : mapping label -> float or None, optional
        Fitted exponential rates (per unit tau), shown in the legend (None or NaN: none).
    sigma_c : float, optional
        Theory growth rate, drawn as a slope from the first DEM point.
    noise_floor : float, optional
        Level of a random arrangement (e.g. ``2 / sqrt(N)``), drawn as a line.
    """
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(5.5, 3.6))
    first = None
    t_end = None
    for i, (label, (t, a)) in enumerate(series.items()):
        if i == 0 and len(t):
            t_end = float(np.max(t))
        if t_end is not None and i > 0:
            keep = np.asarray(t, float) <= 1.1 * t_end
            t, a = np.asarray(t)[keep], np.asarray(a)[keep]
        t, a = np.asarray(t, float), np.abs(np.asarray(a))
        lab = label
        rate = (rates or {}).get(label)
        if rate is not None and np.isfinite(rate):
            lab += f" (rate {rate:.3g})"
        style = "o" if i == 0 else "-"
        ax.plot(t, a, style, ms=3, label=lab, color=f"C{i}")
        if first is None and t.size:
            first = (t[0], a[0])
    if sigma_c is not None and first is not None and np.isfinite(sigma_c):
        tt = np.array(ax.get_xlim())
        ax.plot(
            tt,
            first[1] * np.exp(sigma_c * (tt - first[0])),
            "k:",
            lw=1,
            label=rf"theory $\sigma_c$ = {sigma_c:.3g}",
        )
    if noise_floor is not None:
        ax.axhline(noise_floor, color="0.6", lw=0.8, ls="--", label="noise level")
    ax.set_yscale("log")
    ax.set_xlabel(r"$\tau$")
    ax.set_ylabel("band amplitude")
    ax.legend(fontsize=7)
    return save(fig, path, dpi)


def spectrum_figure(
    path: str | Path,
    q: np.ndarray,
    sigma: np.ndarray,
    *,
    q_c: float | None = None,
    sigma_c: float | None = None,
    allowed: np.ndarray | None = None,
    dpi: int = 110,
) -> Path:
    """Real parts of the layering growth rates against wavenumber.

    Parameters
    ----------
    q : array (n_q,)
        Wavenumbers (zeta units).
    sigma : array (n_q,) or (n_q, n_branches)
        Growth rates (complex allowed; real part plotted), scaled by eps^2.
    q_c, sigma_c : float, optional
        Critical mode, marked.
    allowed : array, optional
        Wavenumbers that fit the box (``pi m``), marked.
    """
    plt = pyplot()
    s = np.asarray(sigma)
    if s.ndim == 1:
        s = s[:, None]
    fig, ax = plt.subplots(figsize=(5, 3.4))
    for b in range(s.shape[1]):
        ax.plot(q, s[:, b].real, lw=1)
    ax.axhline(0, color="k", lw=0.6)
    if q_c is not None and sigma_c is not None:
        ax.plot([q_c], [sigma_c], "r*", ms=9, label=rf"$q_c$={q_c:.3g}, $\sigma_c$={sigma_c:.3g}")
        ax.legend(fontsize=7)
    if allowed is not None:
        for qa in np.asarray(allowed):
            ax.axvline(qa, color="0.8", lw=0.5)
    ax.set_xlabel(r"$q$ ($\zeta$ units)")
    ax.set_ylabel(r"Re $\sigma$ / $\epsilon^2$")
    return save(fig, path, dpi)
