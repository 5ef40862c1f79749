r"""Figure of the Kelvin-mode density correlations: DEM with its error band, theory, TDGL.

Plain data in (the ``labels`` of ``docs/examples/kelvin_modes.py analyse --json``: per
sheared label ``(m, n)`` the DEM's :math:`C_{nn}(s)/C_{nn}(0)` against the strain ``s`` since the
start, its standard error and the models' predictions), so no physics here.  Strain is
dimensionless (:math:`\epsilon t`), the correlation normalised.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..docstrings import fill_in_docstring
from ._common import FIGURE_DPI, new_figure, save

__all__ = ["DEFAULT_KELVIN_LABELS", "draw_kelvin_modes", "kelvin_modes_figure"]

#: The labels shown by default: two of each streamwise wavenumber ``m``, one that grows
#: transiently and one that decays first (four panels, not eight).
DEFAULT_KELVIN_LABELS: tuple[tuple[int, int], ...] = ((1, 0), (1, 1), (2, -1), (2, 1))

#: Styles of the models (colour, line style, legend name).
MODEL_STYLES: dict[str, tuple[str, str, str]] = {
    "theory enskog": ("C0", "-", "theory (exact Kelvin), Enskog dissipation"),
    "theory paper": ("C0", ":", "theory (exact Kelvin), printed dissipation"),
    "TDGL quadratic enskog": ("C1", "--", "TDGL quadratic operator (Enskog)"),
    "TDGL exact enskog": ("C2", "-.", "TDGL exact operator (Enskog)"),
    "TDGL quadratic paper": ("C1", ":", "TDGL quadratic operator (printed)"),
    "TDGL exact paper": ("C2", ":", "TDGL exact operator (printed)"),
}


def draw_kelvin_modes(
    strain: np.ndarray,
    labels: Sequence[Mapping[str, Any]],
    *,
    show: Sequence[tuple[int, int]] = DEFAULT_KELVIN_LABELS,
    models: Sequence[str] = ("theory enskog", "theory paper", "TDGL quadratic enskog",
                             "TDGL exact enskog"),
) -> Any:  # fmt: skip
    r""":math:`\operatorname{Re} C_{nn}(s)/C_{nn}(0)` against the strain since the start, one panel
    per label.

    Parameters
    ----------
    strain : array (n_lags,)
        Strain ``s`` since the start of each lag (dimensionless).
    labels : sequence of dict
        Per label: ``m``, ``n``, ``dem`` (complex or real array, :math:`C_{nn}(s)/C_{nn}(0)`),
        ``err_re`` (standard error of its real part) and ``models`` (name -> array).
    show : sequence of (m, n)
        The labels drawn (those present in ``labels``), in order; a grid of two columns.
    models : sequence of str
        The models drawn (keys of :data:`MODEL_STYLES` present in a label's ``models``).

    Returns
    -------
    matplotlib.figure.Figure
        The DEM as a black line with its one-standard-error band (grey), the models as
        coloured lines; one legend outside the panels.
    """
    by_label = {(int(r["m"]), int(r["n"])): r for r in labels}
    chosen = [lab for lab in show if lab in by_label]
    if not chosen:
        raise ValueError(f"show = {list(show)!r} names none of the labels {sorted(by_label)}")
    ncols = 2 if len(chosen) > 1 else 1
    nrows = -(-len(chosen) // ncols)
    fig, axes = new_figure(nrows, ncols, figsize=(4.2 * ncols, 2.9 * nrows + 0.9),
                           sharex=True)  # fmt: skip
    s = np.asarray(strain, dtype=float)
    for ax in axes.ravel()[len(chosen) :]:
        ax.set_visible(False)
    for ax, lab in zip(axes.ravel(), chosen, strict=False):
        r = by_label[lab]
        d = np.real(np.asarray(r["dem"], dtype=complex))
        e = np.asarray(r["err_re"], dtype=float)
        ax.fill_between(s, d - e, d + e, color="0.55", alpha=0.45, lw=0,
                        label="DEM $\\pm$ 1 standard error")  # fmt: skip
        ax.plot(s, d, "k-", lw=1.3, label="DEM")
        for name in models:
            if name not in r["models"]:
                continue
            colour, ls, text = MODEL_STYLES.get(name, ("C3", "-", name))
            y = np.real(np.asarray(r["models"][name], dtype=complex))
            ax.plot(s, y, color=colour, ls=ls, lw=1.1, label=text)
        ax.axhline(0.0, color="0.8", lw=0.5)
        ax.set_title(f"label $(m, n)$ = ({lab[0]}, {lab[1]})", fontsize=9)
        ax.set_ylabel(r"Re $C_{nn}(s)/C_{nn}(0)$")
    for j in range(ncols):
        col = [axes[i, j] for i in range(nrows) if axes[i, j].get_visible()]
        if col:
            col[-1].set_xlabel("strain $s$ since the start")
            col[-1].xaxis.set_tick_params(labelbottom=True)
    handles, names = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, names, loc="outside lower center", ncols=2, fontsize=8)
    return fig


@fill_in_docstring
def kelvin_modes_figure(
    path: str | Path,
    strain: np.ndarray,
    labels: Sequence[Mapping[str, Any]],
    *,
    dpi: int = FIGURE_DPI,
    **kwargs: Any,
) -> Path:
    """Write :func:`draw_kelvin_modes` to ``path`` (PNG, ``dpi`` default 150).

    Parameters
    ----------
    path : str or Path
        {ARG_PNG_PATH}
    strain, labels, **kwargs
        As for :func:`draw_kelvin_modes`.
    dpi : int
        Resolution (dots per inch).

    Returns
    -------
    Path
        ``path``.
    """
    return save(draw_kelvin_modes(strain, labels, **kwargs), path, dpi)
