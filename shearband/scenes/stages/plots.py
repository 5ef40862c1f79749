"""The ``plots`` stage: the scene's figures (:mod:`shearband.plots`) from the stored results.

Figures: ``fig1_density`` (particles, DEM and TDGL density), ``fig2_fields`` (u, w, theta of
the DEM, each with the TDGL's row), ``profiles`` (DEM profiles and the scaled TDGL of the
scene's first source, with the wavenumber drift it uses), ``errors`` (Eq. err beside the
paper's), ``amplitude_history`` (the band, DEM with its replica errors and fit, the TDGL runs,
the theory's rates of both dissipation options) and ``spectrum`` (the theory's layering
growth rates with the DEM's band rate); ``movie.gif`` with ``outputs.movie``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ...compare.amplitude import mode_wavenumber
from ...compare.comparison import Comparison
from ...compare.decay import amplitude_at_rate
from ...compare.history import replica_mean_noise
from ...compare.paper import paper_case
from ..results import CTX, Inputs, StageContext, StageOutput, input_value, optional_input
from .compare import CompareOutput
from .history import HistoryOutput
from .outputs import CoarseOutput, DemOutput
from .tdgl import ReconstructionOutput, TDGLOutput
from .theory import TheoryOutput

if TYPE_CHECKING:
    from ..loader import Scene

__all__ = ["FIGURE_INPUTS", "PlotsConfig", "PlotsOutput", "plots_stage", "theta_note"]

#: The stages each figure reads ("tdgl", "reconstruction": those of the primary source).
FIGURE_INPUTS: dict[str, tuple[str, ...]] = {
    "fig1_density": ("dem", "coarse", "tdgl", "theory"),
    "fig2_fields": ("coarse", "tdgl", "theory"),
    "profiles": ("coarse", "compare"),
    "errors": ("compare",),
    "amplitude_history": ("compare", "theory", "history"),
    "spectrum": ("theory",),  # with the DEM's rate when compare is planned for another figure
    "movie": ("dem", "reconstruction"),  # outputs.movie
}

#: What the figures say about the wavenumber of the reconstruction (compare.wavenumber_drift).
DRIFT_TEXT = {
    "none": r"$q_\zeta = q_c$ (layering band: no drift)",
    "paper": r"$q_\zeta = q_c - \tau$ (as printed)",
}


@dataclass(frozen=True)
class PlotsConfig:
    """The figures and their options: resolution, the primary coefficient source (whose TDGL
    the figures show), the box side ``L`` (``d``), ``nu_0``, the paper's Err case, the
    wavenumber drift of the reconstruction and whether to write the movie.
    """

    figures: tuple[str, ...]
    dpi: int
    primary: str
    box_length: float
    paper_case: str
    drift: str
    movie: bool
    nu0: float

    @classmethod
    def from_scene(cls, scene: Scene) -> PlotsConfig:
        """``[outputs]`` with the scene's first TDGL source as the primary one."""
        o, box = scene.outputs, scene.box()
        return cls(
            figures=o.figures,
            dpi=o.dpi,
            primary=scene.tdgl.sources[0],
            box_length=box.box_length,
            paper_case=paper_case(box.area_fraction),
            drift=scene.compare.wavenumber_drift,
            movie=o.movie,
            nu0=box.area_fraction,
        )

    def inputs(self) -> tuple[str, ...]:
        """The stages the figures read (:data:`FIGURE_INPUTS`), in first-use order."""
        primary = {
            "tdgl": f"tdgl_{self.primary}",
            "reconstruction": f"reconstruction_{self.primary}",
        }
        out: list[str] = []
        for f in (*self.figures, *(("movie",) if self.movie else ())):
            for dep in FIGURE_INPUTS[f]:
                dep = primary.get(dep, dep)
                if dep not in out:
                    out.append(dep)
        return tuple(out)


@dataclass(frozen=True)
class PlotsOutput(StageOutput):
    """The figures written (paths relative to the stage directory)."""

    figures: list[str]


def _tdgl_rows(
    tk: TDGLOutput | None, taus: Sequence[float], theta0: float, fields: tuple[str, ...]
) -> dict[str, list[np.ndarray]] | None:
    """The TDGL's fields at the compare times (None if a time has no stored snapshot)."""
    from ...compare.reconstruction import reconstruct_fields

    if tk is None or tk.skipped:
        return None
    snaps = tk.snapshots()
    if snaps is None:
        return None
    coeffs = tk.coefficients
    st = np.asarray(snaps.times)
    out: dict[str, list[np.ndarray]] = {f: [] for f in fields}
    for t in taus:
        k = int(np.argmin(np.abs(st - t))) if st.size else -1
        if k < 0 or abs(st[k] - t) > 1e-3 * max(1.0, t):
            return None
        A = snaps.fields[k]
        zeta = A.grid.axes_coords[1]
        rec = reconstruct_fields(
            A.data, zeta[None, :], t, coeffs, theta0=theta0, drift="none",
            theta_convention="cgtm", fields=fields,
        )  # fmt: skip
        for f in fields:
            out[f].append(np.broadcast_to(rec[f], A.data.shape))
    return out


def plots_stage(cfg: PlotsConfig, inputs: Inputs, wd: Path, ctx: StageContext = CTX) -> PlotsOutput:
    r"""Draw the figures listed in ``cfg.figures``.

    Parameters
    ----------
    cfg : PlotsConfig
        The figures and what they show (box side in :math:`d`, times in :math:`\tau`).
    inputs : Inputs
        ``dem``, ``coarse``, ``history``, ``theory`` and the TDGL and reconstruction stages the
        figures use.
    wd : Path
        The stage's own directory (its files are written there).
    ctx : StageContext
        Progress bars, announcements and worker cap (part of no hash).
    """
    from ... import plots
    from ...compare.paper import PAPER_ERRORS

    figdir = wd / "figures"
    figdir.mkdir(exist_ok=True)
    made = []
    dpi = cfg.dpi
    want = cfg.figures
    primary = cfg.primary
    label = f"TDGL ({primary})"
    coarse = optional_input(inputs, "coarse", CoarseOutput)
    ctaus = coarse.taus if coarse is not None else []
    fields = coarse.field_series().collections() if coarse is not None else None
    tk = optional_input(inputs, f"tdgl_{primary}", TDGLOutput)
    theory = optional_input(inputs, "theory", TheoryOutput)
    theta0 = theory.theta0 if theory is not None else 0.0
    theta0_cg = theory.theta0_cg if theory is not None else 0.0
    if "fig1_density" in want and coarse is not None and fields is not None:
        rows = _tdgl_rows(tk, ctaus, theta0, ("nu",))
        pos = _frame_positions(input_value(inputs, "dem", DemOutput).trajectory, coarse.frames)
        nu = [fc["nu"].data for fc in fields]
        made.append(
            plots.fig1_density(
                figdir / "fig1_density.png",
                ctaus,
                pos,
                cfg.box_length,
                nu,
                None if rows is None else rows["nu"],
                tdgl_label=label,
                dpi=dpi,
            )
        )
    if "fig2_fields" in want and coarse is not None and fields is not None:
        labels = [f.label for f in fields[0]]
        names = tuple(f for f in ("u", "w", "theta") if f in labels)
        fl: dict[str, list[np.ndarray]] = {f: [fc[f].data for fc in fields] for f in names}
        if fl:
            rows = _tdgl_rows(tk, ctaus, theta0, names)
            made.append(
                plots.fig2_fields(
                    figdir / "fig2_fields.png", ctaus, fl, rows, tdgl_label=label, dpi=dpi
                )
            )
    cmp_out = optional_input(inputs, "compare", CompareOutput)
    cmp = cmp_out.comparison if cmp_out is not None else None
    if "profiles" in want and cmp_out is not None and cmp is not None and coarse is not None:
        made.append(_profiles(cfg, coarse, cmp, cmp_out, figdir, dpi, theta0, theta0_cg))
    if "errors" in want and cmp is not None:
        ours = {f"{s} (per-time)": e for s, e in cmp.err_table.items()}
        ours.update({f"{s} (global)": e for s, e in cmp.err_table_global.items()})
        paper = PAPER_ERRORS.get(cfg.paper_case)
        made.append(plots.errors_figure(figdir / "errors.png", ours, paper, dpi=dpi))
    if "amplitude_history" in want and cmp is not None:
        made.append(_history(cfg, inputs, cmp, theory, figdir, dpi))
    if "spectrum" in want and theory is not None and theory.record is not None:
        q, sigma = theory.spectrum()
        dem = cmp.amplitude_history.get("DEM", {}) if cmp is not None else {}
        hist = optional_input(inputs, "history", HistoryOutput)
        mb = hist.band_mode if hist is not None else 1
        measured = None
        if dem.get("rate") is not None and math.isfinite(dem["rate"]):
            err = dem.get("rate_stderr")
            measured = (mode_wavenumber(mb), dem["rate"], math.nan if err is None else err)
        own = (theory.extras or {}).get("dissipation") or "paper"
        made.append(
            plots.spectrum_figure(
                figdir / "spectrum.png",
                q,
                sigma,
                q_c=theory.record["q_c"],
                sigma_c=theory.record["sigma_c"],
                allowed=mode_wavenumber(np.arange(1, 9)),
                other=theory.other_spectra(),
                label=f"theory ({own})",
                measured=measured,
                dpi=dpi,
            )
        )
    if cfg.movie:
        made.append(_movie(cfg, inputs, figdir, label))
    return PlotsOutput([str(Path(p).relative_to(wd)) for p in made])


def theta_note(dem_theta: Sequence[np.ndarray], theta0: float, theta0_cg: float) -> str | None:
    r"""Why the DEM's theta profile lies far below the report's ``theta_0`` (None without
    DEM theta or theory): Eq. (cgtm) is ``<|V|^2>/2``, half the hydrodynamic temperature,
    and biased low by the narrow coarse-graining kernel (docs/coarse.md).

    Parameters
    ----------
    dem_theta : sequence of ndarray
        The DEM's :math:`\theta` profiles (Eq. (cgtm), :math:`\langle|V|^2\rangle/2`,
        :math:`U^2/4`).
    theta0 : float
        The theory's hydrodynamic :math:`\theta_0` (:math:`\langle|V|^2\rangle`, :math:`U^2/4`).
    theta0_cg : float
        The same temperature in the convention of Eq. (cgtm)
        (:attr:`shearband.theory.base_state.BaseState.theta0_cg`, :math:`U^2/4`).
    """
    vals = [np.asarray(v, dtype=float) for v in dem_theta]
    vals = [v[np.isfinite(v)] for v in vals]
    if not vals or not any(v.size for v in vals) or not (theta0 and math.isfinite(theta0)):
        return None
    mean = float(np.mean(np.concatenate(vals)))
    return (
        r"the DEM's is Eq. (cgtm), $\langle|V|^2\rangle/2$, coarse-grained by a narrow "
        "kernel, which biases it low (docs/coarse.md): DEM mean "
        rf"{mean:.3g}, {theta0_cg / mean:.2g} times below the theory's $\theta_0/2$ = "
        rf"{theta0_cg:.3g} ($\theta_0$ = {theta0:.3g} in the report is $\langle|V|^2\rangle$)"
    )


def _profiles(
    cfg: PlotsConfig,
    coarse: CoarseOutput,
    cmp: Comparison,
    cmp_out: CompareOutput,
    figdir: Path,
    dpi: int,
    theta0: float,
    theta0_cg: float,
) -> Path:
    from ... import plots

    prof, err = coarse.profiles().collections(), coarse.profile_errors().collections()
    zh = prof[0].grid.axes_coords[0]
    labels = [f.label for f in prof[0]]
    dem: dict[str, dict[float, tuple]] = {}
    for k, t in enumerate(coarse.taus):
        if t <= 0:
            continue
        for f in ("nu", "u", "w", "theta"):
            if f in labels:
                dem.setdefault(f, {})[t] = (zh, prof[k][f].data, err[k][f].data)
    model = None
    primary = cfg.primary
    ms = cmp_out.model_profiles(primary, "per_time")
    if ms is not None:
        mt = [float(t) for t in ms.times]
        mc = ms.collections()
        mlabels = [f.label for f in mc[0]]
        model = {
            f: {t: (zh, mc[mt.index(t)][f].data) for t in dem[f] if t in mt}
            for f in dem
            if f in mlabels
        }
    drift = DRIFT_TEXT.get(cfg.drift, cfg.drift)
    note = theta_note([v[1] for v in dem.get("theta", {}).values()], theta0, theta0_cg)
    return plots.profiles_figure(
        figdir / "profiles.png", dem, model, cmp.err_table.get(primary),
        title=f"DEM vs scaled TDGL ({primary}), Eq. (scaling); reconstruction with {drift}",
        model_label=f"TDGL ({primary})", notes=None if note is None else {"theta": note},
        dpi=dpi,
    )  # fmt: skip


def _history(
    cfg: PlotsConfig,
    inputs: Inputs,
    cmp: Comparison,
    theory: TheoryOutput | None,
    figdir: Path,
    dpi: int,
) -> Path:
    from ... import plots

    ah = cmp.amplitude_history
    dem = ah["DEM"]
    signed = "projection" in dem
    series = {}
    errors = {}
    tau = np.asarray(dem["tau"])
    if signed:
        series["DEM"] = (tau, np.asarray(dem["projection"]))
        h = optional_input(inputs, "history", HistoryOutput)
        if h is not None and h.history.n_replicas > 1:
            errors["DEM"] = h.history.projection_stderr(h.band_mode)
    else:
        series["DEM"] = (tau, np.asarray(dem["amplitude"]))
    for k, v in ah.items():
        if k != "DEM":
            series[k] = (np.asarray(v["tau"]), np.asarray(v["amplitude"]))
    hydro = cmp.hydro.get("amplitude_history") or {}  # the 1D hydrodynamics runs, per closure
    series.update({k: (np.asarray(v["tau"]), np.asarray(v["amplitude"])) for k, v in hydro.items()})
    rates = {k: v.get("rate") for k, v in {**ah, **hydro}.items()}
    fits = {}
    if dem.get("rate") is not None and math.isfinite(dem["rate"]):
        # the fitted exponential from the start of its window (its amplitude there)
        t0 = float(dem.get("rate_from") or 0.0)
        a0 = amplitude_at_rate(tau, series["DEM"][1], dem["rate"], t0)
        fits["DEM"] = (t0, a0, float(dem["rate"]))
    by = (theory.extras or {}).get("by_dissipation") if theory is not None else None
    sig = {d: v["sigma_c"] for d, v in (by or {}).items()} or (
        theory.record["sigma_c"] if theory is not None and theory.record is not None else None
    )
    n_rep = int(dem.get("n_replicas") or 1)
    noise = replica_mean_noise(cmp.noise_level, n_rep) if signed else cmp.noise_level
    noise_label = (
        r"noise level $\sqrt{\pi/N}$" + (rf"$/\sqrt{{{n_rep}}}$" if n_rep > 1 else "")
        if signed
        else r"noise level $\sqrt{\pi/N}$"
    )
    ylabel = (
        r"band amplitude $2\,\mathrm{Re}[c_1 e^{-i\phi_0}]$"
        if signed
        else r"band amplitude $2|c_1|$"
    )
    return plots.amplitude_history_figure(
        figdir / "amplitude_history.png", series, rates, errors=errors, fits=fits, sigma_c=sig,
        noise_floor=noise, noise_label=noise_label, ylabel=ylabel, dpi=dpi,
    )  # fmt: skip


def _movie(cfg: PlotsConfig, inputs: Inputs, figdir: Path, label: str) -> Path:
    from ... import plots
    from ...io import open_trajectory

    with open_trajectory(input_value(inputs, "dem", DemOutput).trajectory) as tr:
        groups = np.asarray(tr.sample_groups)
        first = [int(np.flatnonzero(groups == g)[0]) for g in np.unique(groups)]
        frames = [tr.frame(k, velocities=False) for k in first]
    taus = [float(f.tau) for f in frames]
    tdgl = None
    rec = optional_input(inputs, f"reconstruction_{cfg.primary}", ReconstructionOutput)
    if rec is not None and rec.file is not None:
        s = rec.fields()
        zeta = s.fields[0].grid.axes_coords[0]
        tdgl = (np.asarray(s.times), zeta, np.stack([fc["nu"].data for fc in s.collections()]))
    return plots.density_movie(
        figdir / "movie.gif", taus, [f.positions for f in frames], cfg.box_length,
        cfg.nu0, tdgl, tdgl_label=label,
    )  # fmt: skip


def _frame_positions(trajectory: Path, frames: Sequence[int]) -> list[np.ndarray]:
    """Particle positions (d) of the given trajectory frames."""
    from ...io import open_trajectory

    with open_trajectory(trajectory) as traj:
        return [traj.frame(i, velocities=False).positions for i in frames]
