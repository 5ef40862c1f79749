"""Figures of the measured layering spectrum: dispersion, area-fraction scan, amplitude test.

The functions take plain data (records of :func:`shearband.compare.spectrum.spectrum_records`
and theory curves of :func:`shearband.compare.spectrum.theory_curves`), so they hold no
physics.  Rates are in ``1/(2d/U)``, wavenumbers in ``1/d``.  Branch colours: slow C0,
acoustic C1, fourth C2; DEM methods: fluctuation circles, seeded squares; theory: paper
dissipation solid, Enskog dashed.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ._common import pyplot, save

__all__ = ["amplitude_figure", "dispersion_figure", "nu_scan_figure"]

BRANCH_COLOURS = {"slow": "C0", "acoustic": "C1", "fourth": "C2"}
METHOD_MARKERS = {"fluctuation": "o", "seeded": "s"}
OPTION_STYLES = {"paper": "-", "enskog": "--"}


def _colour(branch: str) -> str:
    return BRANCH_COLOURS.get(branch, "C3")


def dispersion_figure(
    path: str | Path,
    records: Sequence[Mapping[str, Any]],
    theory: Mapping[str, Mapping[str, tuple[np.ndarray, np.ndarray]]] | None = None,
    *,
    title: str | None = None,
    dpi: int = 110,
) -> Path:
    """Decay rate ``-Re lambda`` and frequency ``Im lambda`` against ``k``.

    Parameters
    ----------
    records : sequence of dict
        Measured branches (keys ``k``, ``branch``, ``method``, ``rate_re``, ``rate_re_err``,
        ``rate_im``, ``rate_im_err``).
    theory : mapping option -> branch -> (k, rates), optional
        Theory curves (complex rates, ``Im >= 0`` for pairs; NaN where a branch is absent).
    title : str, optional
        Figure title (e.g. the area fraction and box).
    """
    plt = pyplot()
    fig, (ax_re, ax_im) = plt.subplots(1, 2, figsize=(10.0, 4.0))
    for opt, curves in (theory or {}).items():
        for branch, (k, lam) in curves.items():
            lam = np.asarray(lam, dtype=complex)
            style = OPTION_STYLES.get(opt, ":")
            label = f"theory {opt}: {branch}"
            ax_re.plot(k, -lam.real, style, color=_colour(branch), lw=1.2, label=label)
            if branch.startswith("acoustic"):
                ax_im.plot(k, np.abs(lam.imag), style, color=_colour(branch), lw=1.2, label=label)
    seen = set()
    for r in records:
        branch, method = r["branch"], r["method"]
        colour, marker = _colour(branch), METHOD_MARKERS.get(method, "^")
        label = f"DEM {method}: {branch}"
        first = label not in seen
        seen.add(label)
        flagged = bool(r.get("flags"))
        face = "none" if flagged else colour
        ax_re.errorbar(
            r["k"], -r["rate_re"], yerr=r["rate_re_err"], fmt=marker, color=colour,
            mfc=face, ms=6, capsize=3, label=label if first else None,
        )  # fmt: skip
        if branch.startswith("acoustic"):
            ax_im.errorbar(
                r["k"], r["rate_im"], yerr=r["rate_im_err"], fmt=marker, color=colour,
                mfc=face, ms=6, capsize=3, label=label if first else None,
            )  # fmt: skip
    ax_re.set_yscale("log")
    decays = [-r["rate_re"] for r in records if r["rate_re"] < 0]
    if decays:  # the theory curves go to zero at k = 0: show the measured range
        ax_re.set_ylim(0.2 * min(decays), 5.0 * max(decays))
    ax_re.set_xlabel("k [1/d]")
    ax_re.set_ylabel(r"decay rate $-\mathrm{Re}\,\lambda$ [$(2d/U)^{-1}$]")
    ax_im.set_xlabel("k [1/d]")
    ax_im.set_ylabel(r"frequency $\mathrm{Im}\,\lambda$ [$(2d/U)^{-1}$]")
    ax_re.legend(fontsize=6.5, ncol=1, loc="lower right")
    ax_im.legend(fontsize=6.5, loc="upper left")
    ax_re.set_title("real parts (open symbols: flagged)", fontsize=9)
    ax_im.set_title("acoustic pair", fontsize=9)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return save(fig, path, dpi)


def nu_scan_figure(
    path: str | Path,
    scan: Sequence[Mapping[str, Any]],
    theory: Mapping[tuple[float, str], tuple[np.ndarray, np.ndarray]] | None = None,
    onsets: Mapping[tuple[float, str], float | None] | None = None,
    *,
    dpi: int = 110,
) -> Path:
    """The slowest measured rate (``n = 1`` slow branch) against the area fraction.

    Parameters
    ----------
    scan : sequence of dict
        Points with ``area_fraction``, ``restitution``, ``rate_re``, ``rate_re_err``.
    theory : mapping (restitution, option) -> (nu, rate_re), optional
        Theory curves of the same branch.
    onsets : mapping (restitution, option) -> nu or None, optional
        The theory's finite-box onsets of ``n = 1`` (vertical lines).
    """
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    es = sorted({round(float(p["restitution"]), 6) for p in scan} | {k[0] for k in (theory or {})})
    colours = {e: f"C{i}" for i, e in enumerate(es)}
    for (e, opt), (nu, rate) in (theory or {}).items():
        ax.plot(
            nu, rate, OPTION_STYLES.get(opt, ":"), color=colours[round(e, 6)], lw=1.2,
            label=f"theory {opt}, e = {e:.3f}",
        )  # fmt: skip
    for e in es:
        pts = [p for p in scan if round(float(p["restitution"]), 6) == e]
        if not pts:
            continue
        ax.errorbar(
            [p["area_fraction"] for p in pts], [p["rate_re"] for p in pts],
            yerr=[p["rate_re_err"] for p in pts], fmt="o", color=colours[e], capsize=3,
            label=f"DEM seeded, e = {e:.3f}",
        )  # fmt: skip
    for (e, opt), nu_c in (onsets or {}).items():
        if nu_c is not None:
            ax.axvline(
                nu_c, color=colours[round(e, 6)], ls=OPTION_STYLES.get(opt, ":"), lw=0.8,
                alpha=0.7, label=f"onset n=1, {opt}, e = {e:.3f}: nu = {nu_c:.3f}",
            )  # fmt: skip
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_yscale("symlog", linthresh=1e-5)
    ax.set_xlabel(r"area fraction $\nu_0$")
    ax.set_ylabel(r"slowest rate Re $\lambda$ (n = 1) [$(2d/U)^{-1}$]")
    ax.legend(fontsize=6.5, loc="lower right")
    fig.tight_layout()
    return save(fig, path, dpi)


def amplitude_figure(
    path: str | Path,
    points: Sequence[Mapping[str, Any]],
    predictions: Mapping[str, tuple[np.ndarray, np.ndarray]] | None = None,
    *,
    title: str | None = None,
    dpi: int = 110,
) -> Path:
    """Slow decay rate against the seeded amplitude, DEM and amplitude-equation predictions.

    Parameters
    ----------
    points : sequence of dict
        ``amplitude`` (relative density amplitude ``a``), ``rate_re``, ``rate_re_err``.
    predictions : mapping label -> (amplitudes, rates), optional
        Predicted rates, e.g. per dissipation option (shifted to the DEM's small-amplitude
        rate if the caller wants to compare shapes only).
    """
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(5.5, 3.8))
    ax.errorbar(
        [p["amplitude"] for p in points], [p["rate_re"] for p in points],
        yerr=[p["rate_re_err"] for p in points], fmt="o", color="k", capsize=3,
        label="DEM seeded (slow branch)",
    )  # fmt: skip
    for i, (label, (a, r)) in enumerate((predictions or {}).items()):
        ax.plot(a, r, "-" if "paper" in label else "--", color=f"C{i}", label=label)
    ax.set_xlabel("seeded amplitude a (relative density)")
    ax.set_ylabel(r"slow rate Re $\lambda$ [$(2d/U)^{-1}$]")
    ax.legend(fontsize=7)
    if title:
        ax.set_title(title, fontsize=9)
    fig.tight_layout()
    return save(fig, path, dpi)
