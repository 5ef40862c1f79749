"""Figures of the measured layering spectrum: dispersion, area-fraction scan, amplitude test.

The functions take plain data (records of :func:`shearband.compare.spectrum.spectrum_records`
and theory curves of :func:`shearband.compare.spectrum.theory_curves`), so they hold no
physics.  Rates are in :math:`1/(2d/U)`, wavenumbers in :math:`1/d`.  One encoding throughout:
colour = branch (slow C0, acoustic C1, fourth C2), marker = DEM method (fluctuation circles,
seeded squares), line style = theory option (paper dissipation solid, Enskog dashed), and an
*open* marker means one thing only: an estimate its method flagged (e.g. no plateau).  The
legends sit outside the axes, the mode numbers ``n`` label the top axis, and the files are
written at 150 dpi.  ``draw_*`` returns the figure; ``*_figure`` writes it (PNG).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..docstrings import fill_in_docstring
from ._common import FIGURE_DPI, new_figure, save

__all__ = [
    "amplitude_figure",
    "dispersion_figure",
    "draw_amplitude",
    "draw_dispersion",
    "draw_nu_scan",
    "nu_scan_figure",
]

BRANCH_COLOURS = {"slow": "C0", "acoustic": "C1", "fourth": "C2"}
METHOD_MARKERS = {"fluctuation": "o", "seeded": "s"}
OPTION_STYLES = {"paper": "-", "enskog": "--"}
OPTION_NAMES = {"paper": "printed dissipation", "enskog": "Enskog dissipation"}


def _colour(branch: str) -> str:
    return BRANCH_COLOURS.get(branch, "C3")


def _mode_axis(ax: Any, modes: Mapping[int, float]) -> None:
    """Label the wavenumbers ``k_n`` of the box modes ``n`` on the top axis (thin grid)."""
    top = ax.secondary_xaxis("top")
    ks = [modes[n] for n in sorted(modes)]
    top.set_xticks(ks, labels=[f"n = {n}" for n in sorted(modes)], fontsize=8)
    top.set_xlabel("box mode", fontsize=8)
    for k in ks:
        ax.axvline(k, color="0.88", lw=0.6, zorder=0)


def _encoding_handles(branches: Sequence[str], methods: Sequence[str], options: Sequence[str],
                      flagged: bool) -> tuple[list[Any], list[str]]:  # fmt: skip
    """Legend proxies of the figure's one encoding (colour, marker, line style, open)."""
    from matplotlib.lines import Line2D  # deferred: matplotlib loads only when a figure is drawn

    handles: list[Any] = []
    labels: list[str] = []
    for b in branches:
        handles.append(Line2D([], [], color=_colour(b), marker="s", ls="", ms=7))
        labels.append(f"{b} branch")
    for m in methods:
        handles.append(Line2D([], [], color="0.2", marker=METHOD_MARKERS.get(m, "^"), ls=""))
        labels.append(f"DEM, {m}")
    if flagged:
        handles.append(Line2D([], [], color="0.2", marker="o", mfc="none", ls=""))
        labels.append("DEM, flagged estimate")
    for o in options:
        handles.append(Line2D([], [], color="0.2", ls=OPTION_STYLES.get(o, ":"), lw=1.2))
        labels.append(f"theory, {OPTION_NAMES.get(o, o)}")
    return handles, labels


def draw_dispersion(
    records: Sequence[Mapping[str, Any]],
    theory: Mapping[str, Mapping[str, tuple[np.ndarray, np.ndarray]]] | None = None,
    *,
    box_length: float | None = None,
    title: str | None = None,
) -> Any:
    r"""Decay rate ``-Re lambda`` and frequency :math:`\operatorname{Im} \lambda` against ``k`` (the
    figure).

    Parameters
    ----------
    records : sequence of dict
        Measured branches (keys ``mode``, ``k`` [1/d], ``branch``, ``method``, ``rate_re``,
        ``rate_re_err``, ``rate_im``, ``rate_im_err`` [1/(2d/U)], ``flags``).
    theory : mapping option -> branch -> (k, rates), optional
        Theory curves (complex rates [1/(2d/U)], ``Im >= 0`` for pairs; NaN where a branch is
        absent).
    box_length : float, optional
        Box side ``L`` [d]; labels the modes ``n`` at :math:`k_n = 2 \pi n / L` (default: the
        records' own ``mode`` and ``k``).
    title : str, optional
        Figure title (e.g. the area fraction and box).

    Returns
    -------
    matplotlib.figure.Figure
        Two panels (decay rates on a log axis; the acoustic pair's frequencies), one legend
        outside them.
    """
    fig, axes = new_figure(1, 2, figsize=(10.0, 4.2))
    ax_re, ax_im = axes[0]
    branches: list[str] = []
    options: list[str] = []
    for opt, curves in (theory or {}).items():
        options.append(opt)
        for branch, (k, lam) in curves.items():
            lam = np.asarray(lam, dtype=complex)
            style = OPTION_STYLES.get(opt, ":")
            ax_re.plot(k, -lam.real, style, color=_colour(branch), lw=1.2)
            if branch.startswith("acoustic"):
                ax_im.plot(k, np.abs(lam.imag), style, color=_colour(branch), lw=1.2)
            if branch not in branches:
                branches.append(branch)
    methods: list[str] = []
    flagged_any = False
    for r in records:
        branch, method = r["branch"], r["method"]
        branches += [] if branch in branches else [branch]
        methods += [] if method in methods else [method]
        colour, marker = _colour(branch), METHOD_MARKERS.get(method, "^")
        flagged = bool(r.get("flags"))
        flagged_any |= flagged
        face = "none" if flagged else colour
        kw = dict(fmt=marker, color=colour, mfc=face, ms=6, capsize=3)
        ax_re.errorbar(r["k"], -r["rate_re"], yerr=r["rate_re_err"], **kw)
        if branch.startswith("acoustic"):
            ax_im.errorbar(r["k"], r["rate_im"], yerr=r["rate_im_err"], **kw)
    ax_re.set_yscale("log")
    decays = [-r["rate_re"] for r in records if r["rate_re"] < 0]
    if decays:  # the theory curves go to zero at k = 0: show the measured range
        ax_re.set_ylim(0.3 * min(decays), 3.0 * max(decays))
    modes = {int(r["mode"]): float(r["k"]) for r in records if "mode" in r}
    if box_length is not None and modes:
        modes = {n: 2.0 * np.pi * n / box_length for n in modes}
    ks = list(modes.values()) or [float(r["k"]) for r in records]
    if ks:
        for ax in (ax_re, ax_im):
            ax.set_xlim(0.0, 1.12 * max(ks))
    if modes:
        _mode_axis(ax_re, modes)
        _mode_axis(ax_im, modes)
    ax_re.set_xlabel(r"$k$ [$1/d$]")
    ax_re.set_ylabel(r"decay rate $-\mathrm{Re}\,\lambda$ [$(2d/U)^{-1}$]")
    ax_im.set_xlabel(r"$k$ [$1/d$]")
    ax_im.set_ylabel(r"frequency $\mathrm{Im}\,\lambda$ [$(2d/U)^{-1}$]")
    ax_re.set_title("decay rates, all branches", fontsize=9)
    ax_im.set_title("frequencies, acoustic pair", fontsize=9)
    order = list(BRANCH_COLOURS)
    branches.sort(key=lambda b: order.index(b) if b in order else len(order))
    handles, labels = _encoding_handles(branches, methods, options, flagged_any)
    fig.legend(handles, labels, loc="outside right upper", fontsize=8)
    if title:
        fig.suptitle(title, fontsize=10)
    return fig


@fill_in_docstring
def dispersion_figure(
    path: str | Path,
    records: Sequence[Mapping[str, Any]],
    theory: Mapping[str, Mapping[str, tuple[np.ndarray, np.ndarray]]] | None = None,
    *,
    box_length: float | None = None,
    title: str | None = None,
    dpi: int = FIGURE_DPI,
) -> Path:
    """Write :func:`draw_dispersion` to ``path`` (PNG, ``dpi`` default 150).

    Parameters
    ----------
    path : str or Path
        {ARG_PNG_PATH}
    records, theory, box_length, title
        As for :func:`draw_dispersion` (lengths in ``d``).
    dpi : int
        Resolution (dots per inch).

    Returns
    -------
    Path
        ``path``.
    """
    return save(draw_dispersion(records, theory, box_length=box_length, title=title), path, dpi)


def draw_nu_scan(
    scan: Sequence[Mapping[str, Any]],
    theory: Mapping[tuple[float, str], tuple[np.ndarray, np.ndarray]] | None = None,
    onsets: Mapping[tuple[float, str], float | None] | None = None,
) -> Any:
    r"""The slowest measured decay rate (``n = 1`` slow branch) against the area fraction.

    The decay rate ``-Re lambda`` is drawn on a log axis (it spans two decades and is positive
    wherever the mode decays), so the theory curves stay smooth; where a theory curve's mode grows
    (:math:`\operatorname{Re} \lambda > 0`) the curve ends, and its onset is the vertical line of
    the same style.  A measured point compatible with zero growth is drawn at its upper error as a
    downward arrow (an upper bound of the decay rate).

    Parameters
    ----------
    scan : sequence of dict
        Points with ``area_fraction``, ``restitution``, ``rate_re``, ``rate_re_err``
        [1/(2d/U)].
    theory : mapping (restitution, option) -> (nu, rate_re), optional
        Theory curves of the same branch (``rate_re`` [1/(2d/U)]).
    onsets : mapping (restitution, option) -> nu or None, optional
        The theory's finite-box onsets of ``n = 1`` (vertical lines).

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = new_figure(1, 1, figsize=(7.6, 4.2))
    ax = axes[0, 0]
    es = sorted({round(float(p["restitution"]), 6) for p in scan} | {k[0] for k in (theory or {})})
    es = sorted({round(e, 6) for e in es})
    colours = {e: f"C{i}" for i, e in enumerate(es)}
    for (e, opt), (nu, rate) in (theory or {}).items():
        decay = -np.asarray(rate, dtype=float)
        ax.plot(nu, np.where(decay > 0, decay, np.nan), OPTION_STYLES.get(opt, ":"),
                color=colours[round(e, 6)], lw=1.2,
                label=f"theory, {OPTION_NAMES.get(opt, opt)}, e = {e:.3f}")  # fmt: skip
    for e in es:
        pts = [p for p in scan if round(float(p["restitution"]), 6) == e]
        if not pts:
            continue
        nu = np.array([p["area_fraction"] for p in pts], dtype=float)
        d = -np.array([p["rate_re"] for p in pts], dtype=float)
        err = np.array([p["rate_re_err"] for p in pts], dtype=float)
        resolved = d - err > 0
        ax.errorbar(nu[resolved], d[resolved], yerr=err[resolved], fmt="o", color=colours[e],
                    capsize=3, label=f"DEM seeded/fluctuation, e = {e:.3f}")  # fmt: skip
        if np.any(~resolved):
            ax.errorbar(nu[~resolved], (d + err)[~resolved], yerr=0.3 * (d + err)[~resolved],
                        uplims=True, fmt="v", color=colours[e], capsize=3, ls="",
                        label=f"DEM, compatible with 0 (upper bound), e = {e:.3f}")  # fmt: skip
    for (e, opt), nu_c in (onsets or {}).items():
        if nu_c is not None:
            ax.axvline(nu_c, color=colours[round(e, 6)], ls=OPTION_STYLES.get(opt, ":"), lw=0.8,
                       alpha=0.7, label=f"onset n = 1, {opt}, e = {e:.3f}: "
                       rf"$\nu_0$ = {nu_c:.3f}")  # fmt: skip
    ax.set_yscale("log")
    ax.set_xlabel(r"area fraction $\nu_0$")
    ax.set_ylabel(r"decay rate $-\mathrm{Re}\,\lambda$ ($n = 1$ slow) [$(2d/U)^{-1}$]")
    fig.legend(loc="outside right upper", fontsize=7)
    return fig


@fill_in_docstring
def nu_scan_figure(
    path: str | Path,
    scan: Sequence[Mapping[str, Any]],
    theory: Mapping[tuple[float, str], tuple[np.ndarray, np.ndarray]] | None = None,
    onsets: Mapping[tuple[float, str], float | None] | None = None,
    *,
    dpi: int = FIGURE_DPI,
) -> Path:
    """Write :func:`draw_nu_scan` to ``path`` (PNG, ``dpi`` default 150).

    Parameters
    ----------
    path : str or Path
        {ARG_PNG_PATH}
    scan, theory, onsets
        As for :func:`draw_nu_scan`.
    dpi : int
        Resolution (dots per inch).

    Returns
    -------
    Path
        ``path``.
    """
    return save(draw_nu_scan(scan, theory, onsets), path, dpi)


def draw_amplitude(
    points: Sequence[Mapping[str, Any]],
    predictions: Mapping[str, tuple[np.ndarray, np.ndarray]] | None = None,
    *,
    title: str | None = None,
) -> Any:
    """Slow decay rate against the seeded amplitude, DEM and amplitude-equation predictions.

    Parameters
    ----------
    points : sequence of dict
        ``amplitude`` (relative density amplitude ``a``), ``rate_re``, ``rate_re_err``
        [1/(2d/U)].
    predictions : mapping label -> (amplitudes, rates), optional
        Predicted rates [1/(2d/U)], e.g. per dissipation option (shifted to the DEM's
        small-amplitude rate if the caller wants to compare shapes only).
    title : str, optional
        Axes title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = new_figure(1, 1, figsize=(6.8, 3.8))
    ax = axes[0, 0]
    ax.errorbar(
        [p["amplitude"] for p in points], [p["rate_re"] for p in points],
        yerr=[p["rate_re_err"] for p in points], fmt="o", color="k", capsize=3,
        label="DEM seeded (slow branch)",
    )  # fmt: skip
    for i, (label, (a, r)) in enumerate((predictions or {}).items()):
        ax.plot(a, r, "-" if "paper" in label else "--", color=f"C{i}", label=label)
    ax.set_xlabel("seeded amplitude a (relative density)")
    ax.set_ylabel(r"slow rate Re $\lambda$ [$(2d/U)^{-1}$]")
    fig.legend(loc="outside right upper", fontsize=7)
    if title:
        ax.set_title(title, fontsize=9)
    return fig


@fill_in_docstring
def amplitude_figure(
    path: str | Path,
    points: Sequence[Mapping[str, Any]],
    predictions: Mapping[str, tuple[np.ndarray, np.ndarray]] | None = None,
    *,
    title: str | None = None,
    dpi: int = FIGURE_DPI,
) -> Path:
    """Write :func:`draw_amplitude` to ``path`` (PNG, ``dpi`` default 150).

    Parameters
    ----------
    path : str or Path
        {ARG_PNG_PATH}
    points, predictions, title
        As for :func:`draw_amplitude`.
    dpi : int
        Resolution (dots per inch).

    Returns
    -------
    Path
        ``path``.
    """
    return save(draw_amplitude(points, predictions, title=title), path, dpi)
