r"""An animated figure of a run: the DEM particles and the x-averaged density beside the TDGL.

:func:`density_movie` writes one frame per DEM snapshot time: the particles in the slow coordinates
:math:`(\xi, \zeta)` (left) and the x-averaged area fraction :math:`\nu(\zeta)` of the DEM (a
histogram of the particle heights) with the TDGL's reconstructed :math:`\nu_{\mathrm{TDGL}}(\zeta,
\tau)` at the nearest stored time (right).  It is written with matplotlib's animation writers: GIF
through Pillow (a dependency of matplotlib, always there), MP4 only if ``ffmpeg`` is on the PATH.
"""

from __future__ import annotations

import shutil
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..io import atomic_output
from ._common import FIELD_LABELS, XI_LABEL, ZETA_LABEL, new_figure, pyplot

__all__ = ["density_movie", "draw_density_movie", "movie_writer"]


def movie_writer(path: str | Path, fps: int = 5) -> Any:
    """The writer for ``path``: Pillow for ``.gif``, ffmpeg for ``.mp4`` (if installed).

    Parameters
    ----------
    path : str or Path
        The movie file (only its suffix is read).
    fps : int
        Frames per second.

    Returns
    -------
    matplotlib.animation.MovieWriter

    Raises
    ------
    ValueError
        For another suffix, or ``.mp4`` without ffmpeg.
    """
    from matplotlib import animation

    suffix = Path(path).suffix.lower()
    if suffix == ".gif":
        return animation.PillowWriter(fps=fps)
    if suffix == ".mp4":
        if shutil.which("ffmpeg") is None:
            raise ValueError(f"{path}: writing .mp4 needs ffmpeg, which is not installed; use .gif")
        return animation.FFMpegWriter(fps=fps)
    raise ValueError(f"{path}: a movie is a .gif or an .mp4 file, not {suffix or 'no suffix'!r}")


def _profile(y: np.ndarray, box_length: float, nu0: float, bins: int) -> np.ndarray:
    """x-averaged area fraction in ``bins`` slices of ``zeta`` from particle heights."""
    zeta = 2.0 * np.asarray(y) / box_length - 1.0
    counts, _ = np.histogram(zeta, bins=bins, range=(-1.0, 1.0))
    return nu0 * counts * bins / max(len(zeta), 1)


def draw_density_movie(
    taus: Sequence[float],
    positions: Sequence[np.ndarray],
    box_length: float,
    nu0: float,
    tdgl: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
    *,
    tdgl_label: str = "TDGL",
    bins: int = 32,
) -> Any:
    """The animation (a ``matplotlib.animation.FuncAnimation``); its ``_fig`` is the figure.

    Parameters
    ----------
    taus : sequence of float
        Times of the DEM frames.
    positions : sequence of (N, 2) arrays
        Particle positions (d) per time.
    box_length, nu0 : float
        ``L`` in d and the mean area fraction.
    tdgl : (tau (T,), zeta (n,), nu (T, n)), optional
        The TDGL's reconstructed density profiles.
    """
    from matplotlib import animation

    fig, axes = new_figure(1, 2, figsize=(7.6, 3.6), width_ratios=[1, 1.25])
    left, right = axes[0]
    p0 = np.asarray(positions[0])
    size = 0.5 * (3.4 * 72 / box_length) ** 2
    dots = left.scatter(2 * p0[:, 0] / box_length - 1, 2 * p0[:, 1] / box_length - 1, s=size,
                        c="k", linewidths=0, label="DEM particles")  # fmt: skip
    left.set_xlim(-1, 1)
    left.set_ylim(-1, 1)
    left.set_aspect("equal")
    left.set_xlabel(XI_LABEL)
    left.set_ylabel(ZETA_LABEL)
    centres = -1.0 + (np.arange(bins) + 0.5) * 2.0 / bins
    prof = [_profile(np.asarray(p)[:, 1], box_length, nu0, bins) for p in positions]
    (dem_line,) = right.plot(centres, prof[0], "o-", ms=3, lw=0.8, label="DEM (x-averaged)")
    tdgl_line = None
    if tdgl is not None:
        t_t, z_t, nu_t = (np.asarray(a) for a in tdgl)
        (tdgl_line,) = right.plot(z_t, nu_t[0], "-", lw=1.6, label=tdgl_label)
    right.axhline(nu0, color="0.6", lw=0.8, ls="--", label=rf"$\nu_0$ = {nu0:g}")
    hi = max(float(np.max(prof)), nu0 * 1.2)
    right.set_xlim(-1, 1)
    right.set_ylim(0, 1.1 * hi)
    right.set_xlabel(ZETA_LABEL)
    right.set_ylabel(FIELD_LABELS["nu"])
    right.legend(fontsize=7, loc="upper right")
    title = fig.suptitle(rf"$\tau$ = {taus[0]:.3g}")

    def update(k: int) -> list[Any]:
        p = np.asarray(positions[k])
        dots.set_offsets(np.c_[2 * p[:, 0] / box_length - 1, 2 * p[:, 1] / box_length - 1])
        dem_line.set_ydata(prof[k])
        if tdgl_line is not None:
            j = int(np.argmin(np.abs(t_t - taus[k])))
            tdgl_line.set_ydata(nu_t[j])
        title.set_text(rf"$\tau$ = {taus[k]:.3g}")
        return [dots, dem_line, title] + ([tdgl_line] if tdgl_line is not None else [])

    return animation.FuncAnimation(fig, update, frames=len(taus), blit=False)


def density_movie(
    path: str | Path,
    taus: Sequence[float],
    positions: Sequence[np.ndarray],
    box_length: float,
    nu0: float,
    tdgl: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
    *,
    tdgl_label: str = "TDGL",
    fps: int = 5,
    dpi: int = 80,
) -> Path:
    """Write :func:`draw_density_movie` to ``path`` (``.gif``, or ``.mp4`` with ffmpeg).

    Parameters
    ----------
    path : str or Path
        The movie file; its suffix chooses the writer (:func:`movie_writer`).
    taus, positions, box_length, nu0, tdgl, tdgl_label
        As for :func:`draw_density_movie` (lengths in ``d``).
    fps : int
        Frames per second.
    dpi : int
        Resolution (dots per inch).

    Returns
    -------
    Path
        ``path``.
    """
    writer = movie_writer(path, fps)
    anim = draw_density_movie(taus, positions, box_length, nu0, tdgl, tdgl_label=tdgl_label)
    path = Path(path)
    try:
        with atomic_output(path) as tmp:  # the temporary name keeps the suffix
            anim.save(str(tmp), writer=writer, dpi=dpi)
    finally:
        pyplot().close(anim._fig)
    return path
