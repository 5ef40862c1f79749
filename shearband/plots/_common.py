"""Shared helpers of the figure functions: Agg backend, labels with units, saving, checks.

Every figure of :mod:`shearband.plots` is drawn by a ``draw_*`` function that returns the
matplotlib ``Figure`` (so that tests can inspect it: :func:`figure_problems`) and written by
a ``*_figure`` function that saves it as PNG atomically.  Figures use matplotlib's constrained
layout, which places titles, labels and colour bars without overlaps.
"""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any

import numpy as np

from ..io import save_figure

#: Axis and colour-bar labels of the fields, with the paper's units (velocities in U/2,
#: the temperature of Eq. (cgtm) ``<|V|^2>/2`` in ``(U/2)^2 = U^2/4``).
FIELD_LABELS = {
    "nu": r"$\nu$ (area fraction)",
    "u": r"$u$ [$U/2$]",
    "w": r"$w$ [$U/2$]",
    "theta": r"$\theta$ [$U^2/4$]",
}

#: Short symbols of the fields (panel titles).
FIELD_SYMBOLS = {"nu": r"$\nu$", "u": r"$u$", "w": r"$w$", "theta": r"$\theta$"}

#: Resolution of the PNG files the figure functions write (dots per inch).
FIGURE_DPI = 150

#: The slow coordinates of the box, ``(xi, zeta) = eps (x, y) - 1`` in ``[-1, 1)``.
XI_LABEL, ZETA_LABEL, TAU_LABEL = r"$\xi$", r"$\zeta$", r"$\tau = \epsilon^2 t$"


def pyplot() -> Any:
    """``matplotlib.pyplot`` on the non-interactive Agg backend."""
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def new_figure(nrows: int = 1, ncols: int = 1, **kwargs: Any) -> tuple[Any, np.ndarray]:
    """A figure with a grid of axes (always a 2D array) and constrained layout."""
    plt = pyplot()
    kwargs.setdefault("layout", "constrained")
    fig, axes = plt.subplots(nrows, ncols, squeeze=False, **kwargs)
    return fig, axes


def as_array(field: Any) -> np.ndarray:
    """Data of a py-pde field (``.data``) or an array-like, as an ndarray."""
    data = getattr(field, "data", field)
    return np.asarray(data)


def symmetric_limits(arrays: list[np.ndarray]) -> tuple[float, float]:
    """``(-m, m)`` with ``m`` the largest finite ``|value|`` (a diverging colour scale)."""
    m = max((float(np.nanmax(np.abs(a))) for a in arrays if np.any(np.isfinite(a))), default=1.0)
    m = m if m > 0 else 1.0
    return -m, m


def limits(arrays: list[np.ndarray]) -> tuple[float, float]:
    """The finite range of ``arrays`` (a degenerate range is widened slightly)."""
    lo = min((float(np.nanmin(a)) for a in arrays if np.any(np.isfinite(a))), default=0.0)
    hi = max((float(np.nanmax(a)) for a in arrays if np.any(np.isfinite(a))), default=1.0)
    if hi <= lo:
        pad = 1e-3 * max(abs(lo), 1.0)
        lo, hi = lo - pad, hi + pad
    return lo, hi


#: Percentiles of the pooled data that robust colour scales span.
ROBUST_PERCENTILES = (0.5, 99.5)


def _finite(arrays: list[np.ndarray]) -> np.ndarray:
    vals = [np.asarray(a, dtype=float).ravel() for a in arrays]
    pooled = np.concatenate(vals) if vals else np.zeros(0)
    return pooled[np.isfinite(pooled)]


def robust_limits(arrays: list[np.ndarray]) -> tuple[float, float]:
    """The :data:`ROBUST_PERCENTILES` range of the pooled finite values (a shared colour
    scale a few outlying cells do not stretch); :func:`limits` if that range is empty.
    """
    v = _finite(arrays)
    if v.size == 0:
        return limits(arrays)
    lo, hi = (float(x) for x in np.percentile(v, ROBUST_PERCENTILES))
    return (lo, hi) if hi > lo else limits(arrays)


def robust_symmetric_limits(arrays: list[np.ndarray]) -> tuple[float, float]:
    """``(-m, m)`` with ``m`` the upper :data:`ROBUST_PERCENTILES` point of ``|value|``."""
    v = _finite(arrays)
    m = float(np.percentile(np.abs(v), ROBUST_PERCENTILES[1])) if v.size else 0.0
    return (-m, m) if m > 0 else symmetric_limits(arrays)


def wrap_text(text: str, width: int) -> list[str]:
    """``text`` in lines of at most ``width`` characters, broken at spaces outside ``$...$``
    (never inside mathtext; a longer word stays whole).
    """
    words: list[str] = []
    for tok in text.split(" "):
        if words and words[-1].count("$") % 2 == 1:
            words[-1] += " " + tok  # inside math: keep together
        else:
            words.append(tok)
    lines: list[str] = []
    for w in words:
        if lines and len(lines[-1]) + 1 + len(w) <= width:
            lines[-1] += " " + w
        else:
            lines.append(w)
    return lines


def save(fig: Any, path: str | Path, dpi: int = FIGURE_DPI) -> Path:
    """Save ``fig`` as PNG to ``path`` atomically (:func:`shearband.io.save_figure`), close it."""
    return save_figure(fig, path, dpi=dpi, format="png")


def figure_problems(fig: Any) -> list[str]:
    """What a reader would object to in ``fig`` (empty: none found).

    Checked: every axes that shows data has x and y labels (an image panel may leave them to
    its row's and column's outer panels), every labelled line or collection appears in a
    legend, the layout engine reports no warning when the figure is drawn, no two titles,
    axis labels or legends overlap, none of them reaches outside the figure, and no legend
    covers a data point or a curve of any axes (:func:`legend_covers_data`).
    """
    problems: list[str] = []
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        fig.canvas.draw()
    problems += [f"warning while drawing: {w.message}" for w in caught]
    renderer = fig.canvas.get_renderer()
    axes = [ax for ax in fig.axes if ax.get_visible() and ax.get_label() != "<colorbar>"]
    for ax in axes:
        shows = ax.lines or ax.collections or ax.images or ax.patches or ax.containers
        if not shows:
            continue
        if not ax.get_xlabel() and not _shared_label(ax, "x"):
            problems.append(f"axes {ax.get_title()!r}: no x label")
        if not ax.get_ylabel() and not _shared_label(ax, "y"):
            problems.append(f"axes {ax.get_title()!r}: no y label")
        legend = ax.get_legend()
        names = set()
        if legend is not None:
            names = {t.get_text() for t in legend.get_texts()}
        legends = [lg for lg in fig.legends]
        for lg in legends:
            names |= {t.get_text() for t in lg.get_texts()}
        for art in list(ax.lines) + list(ax.collections):
            label = art.get_label()
            if label and not label.startswith("_") and label not in names:
                problems.append(f"axes {ax.get_title()!r}: line {label!r} not in a legend")
    texts = []
    for ax in fig.axes:
        if not ax.get_visible():
            continue
        for t in (ax.title, ax.xaxis.label, ax.yaxis.label):
            if t.get_text() and t.get_visible():
                texts.append((t.get_text(), t.get_window_extent(renderer)))
        if ax.get_legend() is not None:
            texts.append(("legend", ax.get_legend().get_window_extent(renderer)))
    if getattr(fig, "_suptitle", None) is not None and fig._suptitle.get_text():
        texts.append((fig._suptitle.get_text(), fig._suptitle.get_window_extent(renderer)))
    fb = fig.bbox
    for name, box in texts:
        if box.width * box.height > 0 and (
            box.x0 < fb.x0 - 3 or box.x1 > fb.x1 + 3 or box.y0 < fb.y0 - 3 or box.y1 > fb.y1 + 3
        ):  # 3 px: a text's box has some padding beyond its glyphs
            problems.append(f"{name!r} reaches outside the figure")
    for i, (a, ba) in enumerate(texts):
        for b, bb in texts[i + 1 :]:
            if ba.overlaps(bb) and (ba.width * ba.height) > 0 and (bb.width * bb.height) > 0:
                inter_w = min(ba.x1, bb.x1) - max(ba.x0, bb.x0)
                inter_h = min(ba.y1, bb.y1) - max(ba.y0, bb.y0)
                if inter_w > 1 and inter_h > 1:
                    problems.append(f"{a!r} overlaps {b!r}")
    problems += legend_covers_data(fig)
    return problems


def _display_points(ax: Any) -> np.ndarray:
    """Display coordinates (pixels) of the data an axes shows: the vertices of its curves
    (densified between neighbours), its markers and the ends of its error bars; reference
    lines spanning the axes (``axhline``, ``axvline``) are not data.
    """
    pts: list[np.ndarray] = []
    for line in ax.lines:
        if not line.get_visible() or line.get_transform() != ax.transData:
            continue  # a blended transform: a line across the axes
        xy = np.asarray(line.get_xydata(), dtype=float)
        if xy.size == 0:
            continue
        d = ax.transData.transform(xy)
        pts.append(d)
        if len(d) > 1 and line.get_linestyle() not in ("None", "", " "):
            for f in (0.25, 0.5, 0.75):  # points along each segment
                pts.append(d[:-1] + f * (d[1:] - d[:-1]))
    for coll in ax.collections:
        if not coll.get_visible():
            continue
        offsets = np.asarray(coll.get_offsets(), dtype=float)
        if offsets.size and offsets.ndim == 2:
            pts.append(coll.get_offset_transform().transform(offsets))
        for path in coll.get_paths():
            v = np.asarray(path.vertices, dtype=float)
            if v.size and v.ndim == 2 and len(v) <= 4:  # error-bar segments, not fills
                pts.append(coll.get_transform().transform(v))
    if not pts:
        return np.zeros((0, 2))
    out = np.concatenate([p for p in pts if p.ndim == 2 and p.shape[1] == 2])
    box = ax.bbox
    inside = (
        np.isfinite(out).all(axis=1)
        & (out[:, 0] >= box.x0) & (out[:, 0] <= box.x1)
        & (out[:, 1] >= box.y0) & (out[:, 1] <= box.y1)
    )  # fmt: skip
    return out[inside]


def legend_covers_data(fig: Any) -> list[str]:
    """Legends (of an axes or of the figure) that cover data of any axes of ``fig``.

    Data are the curves, markers and error bars (:func:`_display_points`) inside their axes;
    a legend covers them when one of those points lies inside its frame (1 px in).  Call it
    on a drawn figure (:func:`figure_problems` draws it first).
    """
    renderer = fig.canvas.get_renderer()
    legends = [(ax.get_title() or "axes", ax.get_legend()) for ax in fig.axes]
    legends += [("figure", lg) for lg in fig.legends]
    problems = []
    for where, lg in legends:
        if lg is None or not lg.get_visible():
            continue
        b = lg.get_window_extent(renderer)
        for ax in fig.axes:
            if not ax.get_visible():
                continue
            p = _display_points(ax)
            hit = (
                (p[:, 0] > b.x0 + 1) & (p[:, 0] < b.x1 - 1)
                & (p[:, 1] > b.y0 + 1) & (p[:, 1] < b.y1 - 1)
            )  # fmt: skip
            if np.any(hit):
                problems.append(
                    f"legend of {where!r} covers {int(hit.sum())} data points of axes "
                    f"{ax.get_title()!r}"
                )
    return problems


def _shared_label(ax: Any, which: str) -> bool:
    """Whether a panel of an image grid leaves its ``which`` label to an outer panel."""
    spec = ax.get_subplotspec()
    if spec is None:
        return False
    fig = ax.get_figure()
    row = spec.rowspan.start
    col = spec.colspan.start
    for other in fig.axes:
        s = other.get_subplotspec()
        if s is None or other is ax:
            continue
        if which == "x" and s.colspan.start == col and other.get_xlabel():
            return True
        if which == "y" and s.rowspan.start == row and other.get_ylabel():
            return True
    return False
