r"""Figures of the paper (Figs. 1-4 analogues) from plain arrays or py-pde fields.

Every figure has a ``draw_*`` function returning the matplotlib ``Figure`` and a ``*_figure``
function writing it as PNG (atomically) and returning its path.  Axes are in the paper's scaled
units: :math:`(\xi, \zeta) = \epsilon (x, y) - 1` in :math:`[-1, 1)`, velocities in :math:`U/2`, the
Eq. (cgtm) temperature in :math:`U^2/4`, times ``tau``; every panel has its labels, every row of
images of one field (the DEM's and the TDGL's rows alike) one shared colour scale and one colour
bar, so that the rows compare by eye; every curve a legend entry.  Colour scales span the 0.5-99.5
percentiles of the pooled data (the bar's arrows mark values beyond), so that a few noisy
coarse-graining cells do not wash out a band.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..docstrings import fill_in_docstring
from ._common import (
    FIELD_LABELS,
    FIELD_SYMBOLS,
    FIGURE_DPI,
    XI_LABEL,
    ZETA_LABEL,
    as_array,
    new_figure,
    robust_limits,
    robust_symmetric_limits,
    save,
    wrap_text,
)

__all__ = [
    "draw_errors",
    "draw_fig1_density",
    "draw_fig2_fields",
    "draw_profiles",
    "errors_figure",
    "fig1_density",
    "fig2_fields",
    "profiles_figure",
]

_EXTENT = (-1.0, 1.0, -1.0, 1.0)
_CMAPS = {"nu": "viridis", "u": "RdBu_r", "w": "RdBu_r", "theta": "inferno"}


def _image_grid(n_rows: int, n_cols: int, panel: float = 2.1) -> tuple[Any, np.ndarray]:
    fig, axes = new_figure(
        n_rows,
        n_cols,
        figsize=(panel * n_cols + 1.2, panel * n_rows + 0.4),
        sharex=True,
        sharey=True,
    )
    for ax in axes.ravel():
        ax.set_xticks([-1, 0, 1])
        ax.set_yticks([-1, 0, 1])
        ax.set_aspect("equal")
    for ax in axes[-1, :]:
        ax.set_xlabel(XI_LABEL)
    return fig, axes


def _image_rows(
    fig: Any,
    rows: Sequence[tuple[Sequence[Any], Sequence[Any], str]],
    *,
    field: str,
    label: str,
    diverging: bool = False,
) -> None:
    """Rows of images of one field (``(axes, images, row label)`` each: the DEM's, the
    TDGL's) on one shared colour scale with one colour bar spanning them.
    """
    arrays = [[as_array(a) for a in images] for _, images, _ in rows]
    pooled = [a for row in arrays for a in row]
    lo, hi = robust_symmetric_limits(pooled) if diverging else robust_limits(pooled)
    im = None
    panels = []
    for (axes, _, name), row in zip(rows, arrays, strict=True):
        for ax, a in zip(axes, row, strict=True):
            im = ax.imshow(
                a.T, origin="lower", extent=_EXTENT, vmin=lo, vmax=hi, cmap=_CMAPS[field]
            )
            panels.append(ax)
        axes[0].set_ylabel(f"{name}\n{ZETA_LABEL}")
    extend = "both" if any(np.nanmin(a) < lo or np.nanmax(a) > hi for a in pooled) else "neither"
    cb = fig.colorbar(im, ax=panels, shrink=0.9, pad=0.02, extend=extend)
    cb.set_label(label)


@fill_in_docstring
def draw_fig1_density(
    taus: Sequence[float],
    positions: Sequence[np.ndarray] | None,
    box_length: float,
    nu_dem: Sequence[Any],
    nu_tdgl: Sequence[Any] | None = None,
    *,
    tdgl_label: str = "TDGL",
) -> Any:
    r"""Fig. 1 analogue: particles (top), ``nu_DEM`` (middle), TDGL density (bottom).

    Parameters
    ----------
    taus : sequence of float
        Times of the columns.
    positions : sequence of (N, 2) arrays, optional
        Particle positions (d) per time (top row; omitted if None).
    box_length : float
        {ARG_BOX_LENGTH}
    nu_dem : sequence of 2D arrays or ScalarFields
        Coarse-grained area fraction on an ``(n_x, n_y)`` grid per time.
    nu_tdgl : sequence of 2D arrays, optional
        TDGL density :math:`\nu_0 + \phi_h` per time (bottom row, on the DEM row's colour scale).
    tdgl_label : str
        Names the TDGL row (its coefficient source).
    """
    rows = (["particles"] if positions is not None else []) + ["dem"]
    rows += ["tdgl"] if nu_tdgl is not None else []
    fig, axes = _image_grid(len(rows), len(taus))
    for j, tau in enumerate(taus):
        axes[0, j].set_title(rf"$\tau$ = {tau:g}")
    r = 0
    if positions is not None:
        size = 0.6 * (2.1 * 72 / 2 / box_length * 2) ** 2
        for j in range(len(taus)):
            p = np.asarray(positions[j])
            axes[0, j].scatter(
                2 * p[:, 0] / box_length - 1,
                2 * p[:, 1] / box_length - 1,
                s=size,
                c="k",
                linewidths=0,
            )
            axes[0, j].set_xlim(-1, 1)
            axes[0, j].set_ylim(-1, 1)
        axes[0, 0].set_ylabel(f"DEM particles\n{ZETA_LABEL}")
        r = 1
    shown: list[tuple[Any, Sequence[Any], str]] = [(axes[r], list(nu_dem), r"$\nu_{\rm DEM}$")]
    if nu_tdgl is not None:
        shown.append((axes[r + 1], list(nu_tdgl), rf"$\nu$ {tdgl_label}"))
    _image_rows(fig, shown, field="nu", label=FIELD_LABELS["nu"])
    return fig


@fill_in_docstring
def fig1_density(
    path: str | Path,
    taus: Sequence[float],
    positions: Sequence[np.ndarray] | None,
    box_length: float,
    nu_dem: Sequence[Any],
    nu_tdgl: Sequence[Any] | None = None,
    *,
    tdgl_label: str = "TDGL",
    dpi: int = FIGURE_DPI,
) -> Path:
    """Write :func:`draw_fig1_density` to ``path`` (PNG).

    Parameters
    ----------
    path : str or Path
        {ARG_PNG_PATH}
    taus, positions, box_length, nu_dem, nu_tdgl, tdgl_label
        As for :func:`draw_fig1_density` (lengths in ``d``).
    dpi : int
        Resolution (dots per inch).

    Returns
    -------
    Path
        ``path``.
    """
    return save(
        draw_fig1_density(taus, positions, box_length, nu_dem, nu_tdgl, tdgl_label=tdgl_label),
        path,
        dpi,
    )


def draw_fig2_fields(
    taus: Sequence[float],
    fields: Mapping[str, Sequence[Any]],
    tdgl: Mapping[str, Sequence[Any]] | None = None,
    *,
    tdgl_label: str = "TDGL",
) -> Any:
    """Fig. 2 analogue: ``u``, ``w``, ``theta`` of the DEM, each followed by the TDGL's row.

    Each field's DEM and TDGL rows share one colour scale and bar (diverging about 0 for the
    velocities).

    Parameters
    ----------
    taus : sequence of float
        Times of the columns (:math:`\\tau`).
    fields : Mapping of str to sequence
        ``"u"``, ``"w"`` (:math:`U/2`), ``"theta"`` (:math:`U^2/4`), any non-empty subset, each
        mapped to one 2D array or ScalarField per time (the DEM rows).
    tdgl : Mapping of str to sequence, optional
        The same for the TDGL rows.
    tdgl_label : str
        Names the TDGL rows (their coefficient source).

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ValueError
        If ``fields`` holds none of ``u``, ``w``, ``theta``.
    """
    names = [k for k in ("u", "w", "theta") if k in fields]
    if not names:
        raise ValueError("fields must contain at least one of u, w, theta")
    n_rows = sum(1 + (tdgl is not None and k in tdgl) for k in names)
    fig, axes = _image_grid(n_rows, len(taus), panel=1.9)
    for j, tau in enumerate(taus):
        axes[0, j].set_title(rf"$\tau$ = {tau:g}")
    i = 0
    for k in names:
        rows = [(axes[i], list(fields[k]), rf"{FIELD_SYMBOLS[k]} DEM")]
        if tdgl is not None and k in tdgl:
            rows.append((axes[i + 1], list(tdgl[k]), rf"{FIELD_SYMBOLS[k]} {tdgl_label}"))
        _image_rows(fig, rows, field=k, label=FIELD_LABELS[k], diverging=k in ("u", "w"))
        i += len(rows)
    return fig


@fill_in_docstring
def fig2_fields(
    path: str | Path,
    taus: Sequence[float],
    fields: Mapping[str, Sequence[Any]],
    tdgl: Mapping[str, Sequence[Any]] | None = None,
    *,
    tdgl_label: str = "TDGL",
    dpi: int = FIGURE_DPI,
) -> Path:
    """Write :func:`draw_fig2_fields` to ``path`` (PNG).

    Parameters
    ----------
    path : str or Path
        {ARG_PNG_PATH}
    taus, fields, tdgl, tdgl_label
        As for :func:`draw_fig2_fields`.
    dpi : int
        Resolution (dots per inch).

    Returns
    -------
    Path
        ``path``.
    """
    return save(draw_fig2_fields(taus, fields, tdgl, tdgl_label=tdgl_label), path, dpi)


def draw_profiles(
    dem: Mapping[str, Mapping[float, tuple]],
    model: Mapping[str, Mapping[float, tuple]] | None = None,
    errors: Mapping[str, float] | None = None,
    *,
    title: str = "",
    model_label: str = "TDGL",
    notes: Mapping[str, str] | None = None,
) -> Any:
    r"""Figs. 3-4 analogue: (anti)symmetrised DEM profiles (symbols) and scaled TDGL (lines).

    Parameters
    ----------
    dem : mapping field -> {tau: (zeta, values[, stderr])}
        Eqs. (barnu)-(baruy) on :math:`0 < \zeta < 1`.
    model : mapping field -> {tau: (zeta, values)}, optional
        Scaled TDGL profiles, Eq. (scaling).
    errors : mapping field -> float, optional
        Err of Eq. (err), shown in the panel titles.
    title : str
        The figure's title (e.g. the source and the wavenumber drift used).
    model_label : str
        Names the model lines in the legend.
    notes : mapping field -> str, optional
        What a reader must know about a field's values (e.g. why the DEM's theta lies far
        below the theory's theta_0), one line each under the title, field by field.
    """
    names = [k for k in ("nu", "u", "w", "theta") if k in dem]
    if not names:
        raise ValueError("dem must contain at least one of nu, u, w, theta")
    fig, axes = new_figure(1, len(names), figsize=(3.1 * len(names), 3.3))
    markers, styles = "sov^dp", ["-", "--", ":", "-."]
    for i, k in enumerate(names):
        ax = axes[0, i]
        for j, (tau, prof) in enumerate(sorted(dem[k].items())):
            z, v = np.asarray(prof[0]), np.asarray(prof[1])
            err = np.asarray(prof[2]) if len(prof) > 2 and prof[2] is not None else None
            color = f"C{j}"
            lab = rf"DEM $\tau$ = {tau:g}" if i == 0 else f"_dem{j}"
            ax.errorbar(z, v, yerr=err, fmt=markers[j % 6], ms=3, color=color, lw=0.6, label=lab)
            if model is not None and k in model and tau in model[k]:
                mz, mv = model[k][tau]
                lab = rf"{model_label} $\tau$ = {tau:g}" if i == 0 else f"_model{j}"
                ax.plot(mz, mv, styles[j % 4], color=color, lw=1.2, label=lab)
        t = FIELD_SYMBOLS[k]
        if errors is not None and errors.get(k) is not None and np.isfinite(errors[k]):
            t += f"   Err = {errors[k]:.3g}"
        ax.set_title(t)
        ax.set_xlabel(ZETA_LABEL)
        ax.set_ylabel(FIELD_LABELS[k])
        ax.set_xlim(0, 1)
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncols=min(len(labels), 6), fontsize=8)
    lines = [title] if title else []
    width = int(fig.get_figwidth() * 72 / (0.6 * 9))  # characters of 9 pt across the figure
    for k in names:
        if notes and notes.get(k):
            lines += wrap_text(f"{FIELD_SYMBOLS[k]}: {notes[k]}", width)
    if lines:
        fig.suptitle("\n".join(lines), fontsize=9 if len(lines) > 1 else 10)
    return fig


@fill_in_docstring
def profiles_figure(
    path: str | Path,
    dem: Mapping[str, Mapping[float, tuple]],
    model: Mapping[str, Mapping[float, tuple]] | None = None,
    errors: Mapping[str, float] | None = None,
    *,
    title: str = "",
    model_label: str = "TDGL",
    notes: Mapping[str, str] | None = None,
    dpi: int = FIGURE_DPI,
) -> Path:
    """Write :func:`draw_profiles` to ``path`` (PNG).

    Parameters
    ----------
    path : str or Path
        {ARG_PNG_PATH}
    dem, model, errors, title, model_label, notes
        As for :func:`draw_profiles`.
    dpi : int
        Resolution (dots per inch).

    Returns
    -------
    Path
        ``path``.
    """
    fig = draw_profiles(dem, model, errors, title=title, model_label=model_label, notes=notes)
    return save(fig, path, dpi)


def draw_errors(
    ours: Mapping[str, Mapping[str, float]], paper: Mapping[str, float] | None = None
) -> Any:
    """Err of Eq. (err) by field: bars for each of our coefficient sources and the paper.

    Parameters
    ----------
    ours : Mapping of str to Mapping of str to float
        Per coefficient source (the bar's label), the Err of each field (``nu``, ``u``,
        ``w``, ``theta``; dimensionless, a missing or non-finite one is not drawn).
    paper : Mapping of str to float, optional
        The paper's Err per field.

    Returns
    -------
    matplotlib.figure.Figure
    """
    names = ["nu", "u", "w", "theta"]
    series = dict(ours)
    if paper is not None:
        series = {**series, "paper": paper}
    fig, axes = new_figure(1, 1, figsize=(6.2, 3.3))
    ax = axes[0, 0]
    width = 0.8 / max(len(series), 1)
    x = np.arange(len(names))
    for i, (label, errs) in enumerate(series.items()):
        vals = [errs.get(n, np.nan) for n in names]
        vals = [v if v is not None and np.isfinite(v) else np.nan for v in vals]
        ax.bar(x + i * width, vals, width, label=label)
    ax.set_xticks(x + 0.4 - width / 2)
    ax.set_xticklabels([FIELD_SYMBOLS[n] for n in names])
    ax.set_xlabel("field")
    ax.set_ylabel("Err, Eq. (err)")
    ax.set_yscale("log")
    fig.legend(loc="outside right upper", fontsize=7)  # outside the bars
    return fig


@fill_in_docstring
def errors_figure(
    path: str | Path,
    ours: Mapping[str, Mapping[str, float]],
    paper: Mapping[str, float] | None = None,
    *,
    dpi: int = FIGURE_DPI,
) -> Path:
    """Write :func:`draw_errors` to ``path`` (PNG).

    Parameters
    ----------
    path : str or Path
        {ARG_PNG_PATH}
    ours, paper
        As for :func:`draw_errors`.
    dpi : int
        Resolution (dots per inch).

    Returns
    -------
    Path
        ``path``.
    """
    return save(draw_errors(ours, paper), path, dpi)
