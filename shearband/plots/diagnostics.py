"""Diagnostic figures: the band amplitude's history with its rates, and the theory's spectrum.

As in :mod:`shearband.plots.figures`, ``draw_*`` returns the ``Figure`` and ``*_figure``
writes it (PNG, atomically).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ..docstrings import fill_in_docstring
from ._common import FIGURE_DPI, TAU_LABEL, new_figure, save

__all__ = [
    "amplitude_history_figure",
    "draw_amplitude_history",
    "draw_spectrum",
    "spectrum_figure",
]


def _rates_by_name(sigma_c: float | Mapping[str, float] | None) -> dict[str, float]:
    if sigma_c is None:
        return {}
    if isinstance(sigma_c, Mapping):
        return {k: float(v) for k, v in sigma_c.items() if v is not None and np.isfinite(v)}
    return {"": float(sigma_c)} if np.isfinite(sigma_c) else {}


def draw_amplitude_history(
    series: Mapping[str, tuple[np.ndarray, np.ndarray]],
    rates: Mapping[str, float | None] | None = None,
    *,
    errors: Mapping[str, np.ndarray] | None = None,
    fits: Mapping[str, tuple[float, float, float]] | None = None,
    sigma_c: float | Mapping[str, float] | None = None,
    noise_floor: float | None = None,
    noise_label: str = "noise level",
    ylabel: str = r"band amplitude $2|c_1|$",
) -> Any:
    r"""Band-mode amplitude against tau (log scale), DEM and TDGL runs.

    Parameters
    ----------
    series : mapping label -> (tau, amplitude)
        E.g. ``{"DEM": ..., "TDGL (theory)": ..., "TDGL (calibrated)": ...}``.  The first
        series (symbols) sets the time range; the others (lines) are cut at 1.1 times its
        last time.  Values <= 0 (a signed amplitude in the noise) are not drawn on the log
        axis.
    rates : mapping label -> float or None, optional
        Fitted exponential rates (per unit tau), shown in the legend.
    errors : mapping label -> array, optional
        Error bars of a series (e.g. the replicas' standard error of the DEM).
    fits : mapping label -> (tau_0, a_0, rate), optional
        Fitted exponentials :math:`a_0 \exp(\text{rate} (\tau - \tau_0))` drawn from ``tau_0``
        (dashed).
    sigma_c : float or mapping name -> float, optional
        Theory growth rates (e.g. ``{"paper": ..., "enskog": ...}``), drawn as slopes from the
        first fit's start (or the first point).
    noise_floor : float, optional
        The amplitude of noise alone, drawn as a horizontal line labelled ``noise_label``.
    """
    fig, axes = new_figure(1, 1, figsize=(8.2, 3.8))
    ax = axes[0, 0]
    anchor = None
    t_end = None
    for i, (label, (t, a)) in enumerate(series.items()):
        t, a = np.asarray(t, float), np.asarray(a, float)
        if i == 0 and t.size:
            t_end = float(np.max(t))
        elif t_end is not None:
            keep = t <= 1.1 * t_end
            t, a = t[keep], a[keep]
        lab = label
        rate = (rates or {}).get(label)
        if rate is not None and np.isfinite(rate):
            lab += f" (rate {rate:.3g})"
        color = f"C{i}"
        if i == 0:
            err = (errors or {}).get(label)
            pos = a > 0
            e = None if err is None else np.asarray(err, float)[pos]
            ax.errorbar(t[pos], a[pos], yerr=e, fmt="o", ms=3, color=color, lw=0.8, label=lab)
        else:
            ax.plot(t, np.where(a > 0, a, np.nan), "-", color=color, lw=1.3, label=lab)
        if anchor is None and t.size:
            anchor = (float(t[0]), float(a[0]))
        fit = (fits or {}).get(label)
        if fit is not None and all(np.isfinite(fit)):
            t0, a0, r = fit
            tt = np.linspace(t0, t_end if t_end is not None else t.max(), 50)
            ax.plot(tt, a0 * np.exp(r * (tt - t0)), "--", color=color, lw=1, label=f"{label} fit")
            if len(series) and label == next(iter(series)):
                anchor = (t0, a0)
    if anchor is not None and t_end is not None:
        tt = np.linspace(anchor[0], t_end, 50)
        for k, (name, s) in enumerate(_rates_by_name(sigma_c).items()):
            txt = rf"theory $\sigma_c$ = {s:.3g}" + (f" ({name})" if name else "")
            ax.plot(tt, anchor[1] * np.exp(s * (tt - anchor[0])), ":", color="k", lw=1.2,
                    alpha=1.0 - 0.45 * k, label=txt)  # fmt: skip
    if noise_floor is not None and np.isfinite(noise_floor):
        ax.axhline(noise_floor, color="0.6", lw=0.8, ls="--", label=noise_label)
    ax.set_yscale("log")
    if t_end is not None:
        ax.set_xlim(0, 1.05 * t_end)
    lows = [
        v
        for _, (t, a) in series.items()
        for tv, v in zip(np.asarray(t, float), np.asarray(a, float), strict=True)
        if v > 0 and (t_end is None or tv <= 1.05 * t_end)
    ]
    if lows:
        lo = min(min(lows), noise_floor or np.inf)
        ax.set_ylim(0.5 * lo, 2.0 * max(lows))
    ax.set_xlabel(TAU_LABEL)
    ax.set_ylabel(ylabel)
    fig.legend(loc="outside right upper", fontsize=7)  # outside the data
    return fig


@fill_in_docstring
def amplitude_history_figure(
    path: str | Path,
    series: Mapping[str, tuple[np.ndarray, np.ndarray]],
    rates: Mapping[str, float | None] | None = None,
    *,
    dpi: int = FIGURE_DPI,
    **kwargs: Any,
) -> Path:
    """Write :func:`draw_amplitude_history` to ``path`` (PNG).

    Parameters
    ----------
    path : str or Path
        {ARG_PNG_PATH}
    series, rates, **kwargs
        As for :func:`draw_amplitude_history`.
    dpi : int
        Resolution (dots per inch).

    Returns
    -------
    Path
        ``path``.
    """
    return save(draw_amplitude_history(series, rates, **kwargs), path, dpi)


def draw_spectrum(
    q: np.ndarray,
    sigma: np.ndarray,
    *,
    q_c: float | None = None,
    sigma_c: float | None = None,
    allowed: np.ndarray | None = None,
    other: Mapping[str, np.ndarray] | None = None,
    label: str = "theory",
    measured: tuple[float, float, float] | None = None,
    q_max: float | None = None,
) -> Any:
    r"""Real parts of the layering growth rates against wavenumber, zoomed on the slow branch.

    Parameters
    ----------
    q : array (n_q,)
        Wavenumbers (zeta units).
    sigma : array (n_q,) or (n_q, n_branches)
        Growth rates per unit tau (complex allowed; real part plotted).
    q_c, sigma_c : float, optional
        The critical mode, marked.
    allowed : array, optional
        Wavenumbers that fit the box (:math:`\pi m`), marked as vertical lines.
    other : mapping label -> array, optional
        Further spectra (e.g. the other dissipation option), their least stable branch drawn
        dashed.
    label : str
        Names ``sigma`` in the legend (e.g. ``"theory (paper)"``).
    measured : (q, rate, stderr), optional
        A measured rate (the DEM band's), drawn with its error bar.
    q_max : float, optional
        Right end of the window (default: the fourth box mode, or the largest q).

    The window shows the least stable branch over :math:`0 \le q \le q_{\mathrm{max}}` (the other
    branches, an order of magnitude faster, leave it through the bottom); a branch that does not
    enter the range of the data shown (the least stable branch, ``sigma_c``, the measured rate, the
    other spectra), but at most the margin below it, is neither drawn nor listed.
    """
    s = np.asarray(sigma)
    s = s[:, None] if s.ndim == 1 else s
    q = np.asarray(q, float)
    if q_max is None:  # the first two box modes (the band's and its neighbour)
        q_max = float(2.6 * np.pi) if allowed is None else float(np.sort(allowed)[:2][-1] * 1.3)
    q_max = min(q_max, float(q.max()))
    win = q <= q_max
    order = np.argsort(-s[win].real.max(axis=0))  # least stable branch first
    fig, axes = new_figure(1, 1, figsize=(8.0, 3.7))
    ax = axes[0, 0]
    # the window: the least stable branch, the critical mode and the measured rate
    lo = float(s[win][:, order[0]].real.min())
    hi = max(float(s[win][:, order[0]].real.max()), 0.0)
    if q_c is not None and sigma_c is not None:
        lo = min(lo, float(sigma_c))
    if measured is not None and all(np.isfinite(measured[:2])):
        lo = min(lo, measured[1] - (measured[2] if np.isfinite(measured[2]) else 0.0))
    for so in (other or {}).values():
        so = np.asarray(so)
        so = so[:, None] if so.ndim == 1 else so
        lo = min(lo, float(so[win].real.max(axis=1).min()))
    pad = 0.15 * (hi - lo if hi > lo else 1.0)
    ylo, yhi = lo - pad, hi + pad
    shown: list[np.ndarray] = []
    for rank, b in enumerate(order):
        re = s[win][:, b].real
        if any(np.allclose(re, o, rtol=1e-9, atol=1e-12) for o in shown):
            continue  # the other member of a complex pair (sound waves): same real part
        pair = any(
            np.allclose(re, s[win][:, c].real, rtol=1e-9, atol=1e-12) for c in order if c != b
        )
        name = f"{label}: least stable branch" if rank == 0 else f"{label}: branch {rank + 1}"
        name += " (complex pair)" if pair else ""
        shown.append(re)
        if rank > 0 and not np.any((re >= lo) & (re <= hi)):
            continue  # at most in the margin: not a branch of the window
        ax.plot(q[win], re, lw=1.4 if rank == 0 else 0.9, color=f"C{len(shown) - 1}",
                label=name)  # fmt: skip
    for name, so in (other or {}).items():
        so = np.asarray(so)
        so = so[:, None] if so.ndim == 1 else so
        best = int(np.argmax(so[win].real.max(axis=0)))
        ax.plot(q[win], so[win][:, best].real, "--", color="0.3", lw=1.1,
                label=f"{name}: least stable branch")  # fmt: skip
    ax.axhline(0, color="k", lw=0.6)
    if allowed is not None:
        for i, qa in enumerate(np.asarray(allowed)):
            if qa <= q_max:
                ax.axvline(
                    qa, color="0.75", lw=0.6, label=r"box modes $q = \pi m$" if i == 0 else "_"
                )
    if q_c is not None and sigma_c is not None:
        ax.plot(
            [q_c], [sigma_c], "r*", ms=10, label=rf"$q_c$ = {q_c:.3g}, $\sigma_c$ = {sigma_c:.3g}"
        )
    if measured is not None and all(np.isfinite(measured[:2])):
        qm, rm, em = measured
        ax.errorbar([qm], [rm], yerr=[em] if np.isfinite(em) else None, fmt="s", color="k",
                    ms=4, capsize=3, zorder=5, label=f"DEM band rate {rm:.3g}")  # fmt: skip
    ax.set_xlim(0, q_max)
    ax.set_ylim(ylo, yhi)
    ax.set_xlabel(r"$q$ ($\zeta$ units)")
    ax.set_ylabel(r"Re $\sigma$ (per unit $\tau$)")
    fig.legend(loc="outside right upper", fontsize=7)  # outside the data
    return fig


@fill_in_docstring
def spectrum_figure(
    path: str | Path,
    q: np.ndarray,
    sigma: np.ndarray,
    *,
    dpi: int = FIGURE_DPI,
    **kwargs: Any,
) -> Path:
    """Write :func:`draw_spectrum` to ``path`` (PNG).

    Parameters
    ----------
    path : str or Path
        {ARG_PNG_PATH}
    q, sigma, **kwargs
        As for :func:`draw_spectrum`.
    dpi : int
        Resolution (dots per inch).

    Returns
    -------
    Path
        ``path``.
    """
    return save(draw_spectrum(q, sigma, **kwargs), path, dpi)
