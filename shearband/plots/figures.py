"""Figures of the paper (Figs. 1-4 analogues) from plain arrays or py-pde fields.

Every function takes data (numpy arrays, or py-pde fields whose ``.data`` is used),
writes one PNG atomically and returns its path.  Axes are in the paper's scaled
units: ``xi, zeta = eps (x, y) - 1`` in ``[-1, 1)``, velocities in ``U/2``, times ``tau``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from ._common import as_array, pyplot, save

FIELD_LABELS = {"nu": r"$\nu$", "u": r"$u$", "w": r"$w$", "theta": r"$\theta$"}


def fig1_density(
    path: str | Path,
    taus: Sequence[float],
    positions: Sequence[np.ndarray] | None,
    box_length: float,
    nu_dem: Sequence[object],
    nu_tdgl: Sequence[object] | None = None,
    *,
    dpi: int = 110,
) -> Path:
    """Fig. 1 analogue: particles (top), ``nu_DEM`` (middle), TDGL density (bottom).

    Parameters
    ----------
    path : path
        Output PNG.
    taus : sequence of float
        Times of the columns.
    positions : sequence of (N, 2) arrays, optional
        Particle positions (d) per time (top row; omitted if None).
    box_length : float
        ``L`` in d.
    nu_dem : sequence of 2D arrays or ScalarFields
        Coarse-grained area fraction on an ``(n_x, n_y)`` grid per time.
    nu_tdgl : sequence of 2D arrays, optional
        TDGL density ``nu_0 + phi_h`` per time (bottom row).
    """
    plt = pyplot()
    rows = [
        r
        for r in ("particles", "dem", "tdgl")
        if not ((r == "particles" and positions is None) or (r == "tdgl" and nu_tdgl is None))
    ]
    n = len(taus)
    fig, axes = plt.subplots(len(rows), n, figsize=(2.6 * n, 2.6 * len(rows)), squeeze=False)
    ext = [-1, 1, -1, 1]
    dem = [as_array(f) for f in nu_dem]
    vmin = min(float(a.min()) for a in dem)
    vmax = max(float(a.max()) for a in dem)
    for j, tau in enumerate(taus):
        r = 0
        if positions is not None:
            ax = axes[r, j]
            p = np.asarray(positions[j])
            ax.scatter(
                2 * p[:, 0] / box_length - 1,
                2 * p[:, 1] / box_length - 1,
                s=0.6 * (2.6 * 72 / box_length) ** 2,
                c="k",
                linewidths=0,
            )
            ax.set_xlim(-1, 1)
            ax.set_ylim(-1, 1)
            ax.set_aspect("equal")
            ax.set_title(rf"$\tau$ = {tau:g}")
            r += 1
        ax = axes[r, j]
        im = ax.imshow(dem[j].T, origin="lower", extent=ext, vmin=vmin, vmax=vmax, cmap="viridis")
        if positions is None:
            ax.set_title(rf"$\tau$ = {tau:g}")
        r += 1
        if nu_tdgl is not None:
            ax = axes[r, j]
            ax.imshow(
                as_array(nu_tdgl[j]).T,
                origin="lower",
                extent=ext,
                vmin=vmin,
                vmax=vmax,
                cmap="viridis",
            )
    for ax in axes.ravel():
        ax.set_xticks([])
        ax.set_yticks([])
    row_labels = {
        "particles": "DEM particles",
        "dem": r"$\nu_{\rm DEM}$",
        "tdgl": r"$\nu_{\rm TDGL}$",
    }
    for i, row in enumerate(rows):
        axes[i, 0].set_ylabel(row_labels[row])
    fig.colorbar(im, ax=axes[1 if positions is not None else 0, :].tolist(), shrink=0.8)
    return save(fig, path, dpi)


def fig2_fields(
    path: str | Path,
    taus: Sequence[float],
    fields: Mapping[str, Sequence[object]],
    *,
    dpi: int = 110,
) -> Path:
    """Fig. 2 analogue: ``u``, ``w``, ``theta`` of the DEM (rows) at the times (columns).

    ``fields`` maps ``"u"``, ``"w"``, ``"theta"`` (any subset) to one 2D array or
    ScalarField per time.
    """
    plt = pyplot()
    names = [k for k in ("u", "w", "theta") if k in fields]
    if not names:
        raise ValueError("fields must contain at least one of u, w, theta")
    n = len(taus)
    fig, axes = plt.subplots(len(names), n, figsize=(2.6 * n, 2.6 * len(names)), squeeze=False)
    for i, k in enumerate(names):
        arrs = [as_array(f) for f in fields[k]]
        lo = min(float(np.nanmin(a)) for a in arrs)
        hi = max(float(np.nanmax(a)) for a in arrs)
        cmap = "RdBu_r" if k in ("u", "w") else "inferno"
        if k in ("u", "w"):
            lo, hi = -max(abs(lo), abs(hi)), max(abs(lo), abs(hi))
        for j, tau in enumerate(taus):
            ax = axes[i, j]
            im = ax.imshow(
                arrs[j].T, origin="lower", extent=[-1, 1, -1, 1], vmin=lo, vmax=hi, cmap=cmap
            )
            ax.set_xticks([])
            ax.set_yticks([])
            if i == 0:
                ax.set_title(rf"$\tau$ = {tau:g}")
        axes[i, 0].set_ylabel(FIELD_LABELS[k] + r"$_{\rm DEM}$")
        fig.colorbar(im, ax=axes[i, :].tolist(), shrink=0.8)
    return save(fig, path, dpi)


def profiles_figure(
    path: str | Path,
    dem: Mapping[str, Mapping[float, tuple]],
    model: Mapping[str, Mapping[float, tuple]] | None = None,
    errors: Mapping[str, float] | None = None,
    *,
    title: str = "",
    dpi: int = 110,
) -> Path:
    """Figs. 3-4 analogue: (anti)symmetrised DEM profiles (symbols) and scaled TDGL (lines).

    Parameters
    ----------
    dem : mapping field -> {tau: (zeta, values[, stderr])}
        Eqs. (barnu)-(baruy) on ``0 < zeta < 1``.
    model : mapping field -> {tau: (zeta, values)}, optional
        Scaled TDGL profiles, Eq. (scaling).
    errors : mapping field -> float, optional
        Err of Eq. (err), shown in the panel titles.
    """
    plt = pyplot()
    names = [k for k in ("nu", "u", "w", "theta") if k in dem]
    if not names:
        raise ValueError("dem must contain at least one of nu, u, w, theta")
    fig, axes = plt.subplots(1, len(names), figsize=(3.4 * len(names), 3.0), squeeze=False)
    markers = "sov^dp"
    styles = ["-", "--", ":", "-."]
    for i, k in enumerate(names):
        ax = axes[0, i]
        for j, (tau, prof) in enumerate(sorted(dem[k].items())):
            z, v = np.asarray(prof[0]), np.asarray(prof[1])
            err = np.asarray(prof[2]) if len(prof) > 2 and prof[2] is not None else None
            color = f"C{j}"
            ax.errorbar(
                z,
                v,
                yerr=err,
                fmt=markers[j % 6],
                ms=3,
                color=color,
                lw=0.6,
                label=rf"DEM $\tau$={tau:g}",
            )
            if model is not None and k in model and tau in model[k]:
                mz, mv = model[k][tau]
                ax.plot(mz, mv, styles[j % 4], color=color, lw=1.2)
        t = FIELD_LABELS[k]
        if errors is not None and k in errors:
            t += f"   Err = {errors[k]:.3g}"
        ax.set_title(t)
        ax.set_xlabel(r"$\zeta$")
    axes[0, 0].legend(fontsize=7)
    if title:
        fig.suptitle(title)
    return save(fig, path, dpi)


def errors_figure(
    path: str | Path,
    ours: Mapping[str, Mapping[str, float]],
    paper: Mapping[str, float] | None = None,
    *,
    dpi: int = 110,
) -> Path:
    """Err of Eq. (err) by field: bars for each of our coefficient sources and the paper."""
    plt = pyplot()
    names = ["nu", "u", "w", "theta"]
    series = dict(ours)
    if paper is not None:
        series = {**series, "paper": paper}
    fig, ax = plt.subplots(figsize=(5, 3))
    width = 0.8 / max(len(series), 1)
    x = np.arange(len(names))
    for i, (label, errs) in enumerate(series.items()):
        vals = [errs.get(n, np.nan) for n in names]
        vals = [v if v is not None and np.isfinite(v) else np.nan for v in vals]
        ax.bar(x + i * width, vals, width, label=label)
    ax.set_xticks(x + 0.4 - width / 2)
    ax.set_xticklabels([FIELD_LABELS[n] for n in names])
    ax.set_ylabel("Err, Eq. (err)")
    ax.set_yscale("log")
    ax.legend(fontsize=7)
    return save(fig, path, dpi)
