"""The ``compare`` stage: every TDGL run beside the DEM (:func:`shearband.compare.compare_runs`).

Reads the DEM profiles (the coarse stage's storage), the band-mode history and each TDGL
run's projections, and stores the comparison (``compare.json``) and, per source and fit, the
scaled model profiles as py-pde storage on the half zeta grid
(``model_<source>_<global|per_time>.h5``, one entry per compare time; NaN where a field has
no DEM profile at that time).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ...compare.amplitude import density_scale, envelope_to_modes, layer_amplitude
from ...compare.comparison import (
    Comparison,
    TDGLBand,
    compare_runs,
    dem_amplitude_history,
    usable_profiles,
)
from ...compare.hydro import HYDRO_MODES, compare_hydro
from ...compare.reconstruction import FIELDS, ProfileModel
from ...io import write_json
from ..results import CTX, Inputs, StageContext, StageOutput, input_value, optional_input
from ..storage import UNITS, FieldSeries, read_fields, write_fields
from .history import HistoryOutput
from .outputs import CoarseOutput, HydroOutput, hydro_closures
from .tdgl import TDGLOutput
from .theory import TheoryOutput

if TYPE_CHECKING:
    from ..loader import Scene

__all__ = ["CompareConfig", "CompareOutput", "compare_stage"]


@dataclass(frozen=True)
class CompareConfig:
    """The TDGL sources compared, the fits (``per_time`` or one global zeta*), Eq. (err)'s
    mean, the first DEM time of the rates, whether the DEM was seeded, and the
    reconstruction's wavenumber drift and amplitude scaling.
    """

    sources: tuple[str, ...]
    per_time: bool
    error_mean: str
    start_tau: float
    seeded: bool
    drift: str
    amplitude_scaling: str
    hydro: bool = False
    own_closure: str = "paper"

    @classmethod
    def from_scene(cls, scene: Scene) -> CompareConfig:
        """``[compare]`` for the scene's ``tdgl.sources``."""
        c = scene.compare
        return cls(
            sources=scene.tdgl.sources,
            per_time=c.scaling == "per_time",
            error_mean=c.error_mean,
            start_tau=scene.calibration.start_tau,
            seeded=scene.dem.initial == "seeded",
            drift=c.wavenumber_drift,
            amplitude_scaling=c.amplitude_scaling,
            hydro=bool(hydro_closures(scene)[0]),
            own_closure=scene.theory.dissipation,
        )

    def inputs(self) -> tuple[str, ...]:
        """The DEM's profiles and history, the theory, every TDGL run and the hydrodynamics."""
        runs = (*(f"tdgl_{s}" for s in self.sources), *(("hydro",) if self.hydro else ()))
        return ("coarse", "history", "theory", *runs)


@dataclass(frozen=True)
class CompareOutput(StageOutput):
    """The comparison and its model-profile files ``{source: {"global"|"per_time": Path}}``."""

    comparison: Comparison
    model_files: dict[str, dict[str, Path]]

    def model_profiles(self, source: str, kind: str = "per_time") -> FieldSeries | None:
        """The scaled model profiles of one fit (None if that fit was not made).

        Parameters
        ----------
        source : str
            The TDGL coefficient source (``"theory"``, ``"calibrate"``, ``"explicit"``).
        kind : {"per_time", "global"}
            The scaling fit: one amplitude per compare time, or one for all.
        """
        path = self.model_files.get(source, {}).get(kind)
        return None if path is None else read_fields(path)

    def field_files(self) -> dict[str, Path]:
        """The py-pde storage files of this result."""
        return {f"model_{s}_{k}": p for s, d in self.model_files.items() for k, p in d.items()}


def compare_stage(
    cfg: CompareConfig, inputs: Inputs, wd: Path, ctx: StageContext = CTX
) -> CompareOutput:
    r"""Rates, scaling fits and Eq. (err) of every TDGL source against the DEM.

    Parameters
    ----------
    cfg : CompareConfig
        The sources, fields, times (:math:`\tau`) and scaling of the comparison.
    inputs : Inputs
        ``coarse``, ``theory``, ``history`` and ``tdgl_<source>`` of every source.
    wd : Path
        The stage's own directory (its files are written there).
    ctx : StageContext
        Progress bars, announcements and worker cap (part of no hash).
    """
    coarse = input_value(inputs, "coarse", CoarseOutput)
    profiles = coarse.profiles()
    fields = [f for f in FIELDS if f in coarse.fields]
    zgrid = profiles.fields[0].grid
    zh = zgrid.axes_coords[0]
    data = usable_profiles(
        coarse.taus, zh, {f: [fc[f].data for fc in profiles.collections()] for f in fields}
    )
    theta0 = input_value(inputs, "theory", TheoryOutput).theta0
    history = input_value(inputs, "history", HistoryOutput)
    noise = history.noise_level
    h = history.history
    dem = dem_amplitude_history(
        h.tau,
        layer_amplitude(h.per_replica()[:, :, history.band_mode]),
        noise=noise,
        start_tau=cfg.start_tau,
        projection=h.projection(history.band_mode) if cfg.seeded else None,
    )
    runs: dict[str, TDGLBand | str] = {}
    ran: dict[str, TDGLOutput] = {}
    for src in cfg.sources:
        t = input_value(inputs, f"tdgl_{src}", TDGLOutput)
        if t.skipped:
            runs[src] = t.skipped
            continue
        ran[src] = t
        runs[src] = TDGLBand(
            tau=np.asarray(t.band_tau),
            amplitude=np.asarray(t.band_amplitude),
            model=_models(t, theta0, cfg),
            stopped=t.stopped,
        )
    comparison = compare_runs(
        data,
        dem,
        runs,
        noise=noise,
        until_dem=max(coarse.taus),
        start_tau=cfg.start_tau,
        per_time=cfg.per_time,
        error_mean=cfg.error_mean,
    )
    hydro = optional_input(inputs, "hydro", HydroOutput)
    if hydro is not None:
        comparison.hydro = _hydro(cfg, hydro, data, coarse, history, comparison, dem, ran)
    write_json(wd / "compare.json", comparison.to_dict())
    files: dict[str, dict[str, Path]] = {}
    for src, fits in comparison.models.items():
        for kind, prof in fits.items():
            files.setdefault(src, {})[kind] = _write_models(
                wd / f"model_{src}_{kind}.h5", prof, zgrid, ctx.scene, src, kind
            )
    return CompareOutput(comparison, files)


def _hydro(
    cfg: CompareConfig,
    hydro: HydroOutput,
    data: Mapping[str, Mapping[float, tuple[np.ndarray, np.ndarray]]],
    coarse: CoarseOutput,
    history: HistoryOutput,
    comparison: Comparison,
    dem: Mapping[str, Any],
    tdgl_runs: Mapping[str, TDGLOutput],
) -> dict[str, Any]:
    """The hydrodynamics block (:func:`shearband.compare.hydro.compare_hydro`), with the
    density modes n = 1, 2 of every TDGL run that stored projections.
    """
    tdgl_modes = {}
    for src, t in tdgl_runs.items():
        if t.projections_file is None or t.carrier_mode is None:
            continue
        ptau, pzeta, abarbar = t.projections()
        c = envelope_to_modes(
            abarbar,
            carrier_mode=t.carrier_mode,
            scale=density_scale(t.coefficients, cfg.amplitude_scaling),
            modes=max(HYDRO_MODES),
            zeta0=float(pzeta[0]),
        )
        tdgl_modes[f"TDGL ({src})"] = (ptau, c[:, list(HYDRO_MODES)])
    runs = {}
    for closure in hydro.closures:  # the scene's order, fresh or rebuilt from the record
        s = hydro.profiles(closure)
        zeta = s.fields[0].grid.axes_coords[0]
        fields = {f: np.stack([fc[f].data for fc in s.collections()]) for f in FIELDS}
        runs[closure] = (s.times, zeta, fields)
    errors = coarse.profile_errors().collections()
    stderr = {
        f: {t: errors[k][f].data for k, t in enumerate(coarse.taus) if t in data.get(f, {})}
        for f in data
    }
    h = history.history
    signal = (
        h.projection(history.band_mode)
        if cfg.seeded
        else layer_amplitude(h.per_replica()[:, :, history.band_mode])
    )
    tdgl = {k: v for k, v in comparison.amplitude_history.items() if k.startswith("TDGL")}
    return compare_hydro(
        runs,
        nu0=hydro.nu0,
        band_mode=history.band_mode,
        data=data,
        stderr=stderr,
        dem_tau=h.tau,
        dem_signal=signal,
        dem_modes=h.per_replica(),
        tdgl_histories=tdgl,
        own_closure=cfg.own_closure,
        start_tau=cfg.start_tau,
        until=float(np.max(dem["tau"])),
        error_mean=cfg.error_mean,
        skipped=hydro.skipped,
        tdgl_modes=tdgl_modes,
    )


def _models(t: TDGLOutput, theta0: float, cfg: CompareConfig) -> Callable[[str], ProfileModel]:
    """``field -> ProfileModel`` of one TDGL run (projections read on first use)."""
    cache: dict[str, Any] = {}

    def model(field: str) -> ProfileModel:
        if not cache:
            cache["proj"] = t.projections()
            cache["coeffs"] = t.coefficients
        tau, zeta, abarbar = cache["proj"]
        return ProfileModel(
            tau,
            zeta,
            abarbar,
            cache["coeffs"],
            theta0=theta0,
            field=field,
            drift=cfg.drift,
            amplitude_scaling=cfg.amplitude_scaling,
        )

    return model


def _write_models(
    path: Path,
    profiles: Mapping[str, Mapping[float, np.ndarray]],
    grid: Any,
    scene: str,
    source: str,
    kind: str,
) -> Path:
    import pde

    taus = sorted({t for d in profiles.values() for t in d})
    n = grid.shape[0]
    nan = np.full(n, np.nan)
    series = [
        pde.FieldCollection(
            [pde.ScalarField(grid, profiles[f].get(t, nan), label=f) for f in profiles]
        )
        for t in taus
    ]
    info = {
        "scene": scene,
        "units": UNITS,
        "quantity": f"scaled TDGL profiles of Eq. (scaling), {source}, {kind} zeta*",
        "tau": taus,
    }
    return write_fields(path, series, taus, info)
