"""The ``plots`` stage: the scene's figures (:mod:`shearband.plots`) from the stored results.

Figures: ``fig1_density`` (particles, DEM and TDGL density), ``fig2_fields`` (u, w, theta),
``profiles`` (DEM profiles and the scaled TDGL of the scene's first source), ``errors``
(Eq. err beside the paper's), ``amplitude_history`` (band mode, DEM and TDGL) and
``spectrum`` (the theory's layering growth rates).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..results import CTX, Config, Inputs, StageContext, StageOutput

__all__ = ["PlotsOutput", "plots_stage"]


@dataclass(frozen=True)
class PlotsOutput(StageOutput):
    """The figures written (paths relative to the stage directory)."""

    figures: list[str]


def plots_stage(cfg: Config, inputs: Inputs, wd: Path, ctx: StageContext = CTX) -> PlotsOutput:
    """Draw the figures listed in ``cfg["figures"]``."""
    from ... import plots
    from ...compare.paper import PAPER_ERRORS
    from ...compare.reconstruction import reconstruct_fields

    figdir = wd / "figures"
    figdir.mkdir(exist_ok=True)
    made = []
    dpi = cfg["dpi"]
    want = cfg["figures"]
    coarse = inputs["coarse"].value if "coarse" in inputs else None
    ctaus = coarse.taus if coarse is not None else []
    fields = coarse.field_series() if coarse is not None else None
    if "fig1_density" in want and coarse is not None and fields is not None:
        tdgl_nu: list[np.ndarray] | None = None
        tk = inputs.get(f"tdgl_{cfg['primary']}")
        snaps = tk.value.snapshots() if tk is not None and not tk.value.skipped else None
        if snaps is not None:
            coeffs = tk.value.coefficients()  # type: ignore[union-attr]
            st = list(snaps.times)
            rows: list[np.ndarray] = []
            for t in ctaus:
                k = int(np.argmin(np.abs(np.asarray(st) - t))) if st else None
                if k is None or abs(st[k] - t) > 1e-3 * max(1.0, t):
                    break
                A = snaps.fields[k]
                zeta = A.grid.axes_coords[1]
                rec = reconstruct_fields(
                    A.data, zeta[None, :], t, coeffs, theta0=0.0, drift="none", fields=("nu",)
                )
                rows.append(rec["nu"])
            else:  # every compare time has its TDGL snapshot
                tdgl_nu = rows
        pos = _frame_positions(inputs["dem"].value.trajectory, coarse.frames)
        nu = [fc["nu"].data for fc in fields.fields]
        made.append(
            plots.fig1_density(
                figdir / "fig1_density.png", ctaus, pos, cfg["box_length"], nu, tdgl_nu, dpi=dpi
            )
        )
    if "fig2_fields" in want and coarse is not None and fields is not None:
        labels = [f.label for f in fields.fields[0]]
        fl = {f: [fc[f].data for fc in fields.fields] for f in ("u", "w", "theta") if f in labels}
        if fl:
            made.append(plots.fig2_fields(figdir / "fig2_fields.png", ctaus, fl, dpi=dpi))
    cmp_out = inputs["compare"].value if "compare" in inputs else None
    cmp = cmp_out.comparison if cmp_out is not None else None
    if "profiles" in want and cmp is not None and coarse is not None:
        prof, err = coarse.profiles(), coarse.profile_errors()
        zh = prof.fields[0].grid.axes_coords[0]
        labels = [f.label for f in prof.fields[0]]
        dem: dict[str, dict[float, tuple]] = {}
        for k, t in enumerate(ctaus):
            if t <= 0:
                continue
            for f in ("nu", "u", "w", "theta"):
                if f in labels:
                    dem.setdefault(f, {})[t] = (zh, prof.fields[k][f].data, err.fields[k][f].data)
        model = None
        ms = cmp_out.model_profiles(cfg["primary"], "per_time")  # type: ignore[union-attr]
        if ms is not None:
            mt = [float(t) for t in ms.times]
            mlabels = [f.label for f in ms.fields[0]]
            model = {
                f: {t: (zh, ms.fields[mt.index(t)][f].data) for t in dem[f] if t in mt}
                for f in dem
                if f in mlabels
            }
        made.append(
            plots.profiles_figure(
                figdir / "profiles.png",
                dem,
                model,
                cmp.err_table.get(cfg["primary"]),
                title=f"DEM vs TDGL ({cfg['primary']})",
                dpi=dpi,
            )
        )
    if "errors" in want and cmp is not None:
        ours = {f"{s} (per-time)": e for s, e in cmp.err_table.items()}
        ours.update({f"{s} (global)": e for s, e in cmp.err_table_global.items()})
        paper = PAPER_ERRORS.get(cfg["paper_case"])
        made.append(plots.errors_figure(figdir / "errors.png", ours, paper, dpi=dpi))
    if "amplitude_history" in want and cmp is not None:
        ah = cmp.amplitude_history
        series = {k: (np.asarray(v["tau"]), np.asarray(v["amplitude"])) for k, v in ah.items()}
        rates = {k: v.get("rate") for k, v in ah.items()}
        sc = inputs["theory"].value.record["sigma_c"] if "theory" in inputs else None
        made.append(
            plots.amplitude_history_figure(
                figdir / "amplitude_history.png",
                series,
                rates,
                sigma_c=sc,
                noise_floor=cmp.noise_level,
                dpi=dpi,
            )
        )
    if "spectrum" in want and "theory" in inputs:
        theory = inputs["theory"].value
        q, sigma = theory.spectrum()
        made.append(
            plots.spectrum_figure(
                figdir / "spectrum.png",
                q,
                sigma,
                q_c=theory.record["q_c"],
                sigma_c=theory.record["sigma_c"],
                allowed=np.pi * np.arange(1, 9),
                dpi=dpi,
            )
        )
    return PlotsOutput([str(Path(p).relative_to(wd)) for p in made])


def _frame_positions(trajectory: Path, frames: Sequence[int]) -> list[np.ndarray]:
    """Particle positions (d) of the given trajectory frames."""
    from ...io import open_trajectory

    with open_trajectory(trajectory) as traj:
        return [traj.frame(i, velocities=False).positions for i in frames]
