"""Stages of the packaged ``spectrum`` scene: the layering spectrum of the scene's DEM box.

The scene's ``[dem]`` section gives the box (``n``, ``box_length`` or ``area_fraction``), the
contact law, the seed and the seeded amplitude; the spectroscopy itself is
:func:`shearband.compare.spectroscopy.run_spectrum` with its defaults (modes 1..4, eight
seeded replicas, run lengths from the theory's slowest rate).  ``spectrum`` writes
``spectrum.json``; ``plots`` the dispersion figure; ``report`` a ``report.md`` with the
dispersion table and ``report.json`` (the same records).  The stages hold no physics.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from ...docstrings import fill_in_docstring
from ..results import CTX, Inputs, StageContext, StageOutput
from .plots import PlotsOutput
from .report import ReportOutput

if TYPE_CHECKING:
    from ..loader import Scene

__all__ = [
    "SpectrumConfig",
    "SpectrumOutput",
    "SpectrumPlotsConfig",
    "SpectrumReportConfig",
    "spectrum_plots_stage",
    "spectrum_report_stage",
    "spectrum_stage",
]

#: Modes measured by the scene.
SCENE_MODES = 4
#: Seeded replicas of the scene.
SCENE_REPLICAS = 8


@dataclass(frozen=True)
class SpectrumConfig:
    """The spectroscopy of the scene's box: area fraction, box side (:math:`d`), restitution,
    seed, seeded amplitude, modes and replicas.
    """

    area_fraction: float
    box_length: float
    restitution: float
    seed: int
    amplitude: float
    modes: int
    replicas: int

    @classmethod
    def from_scene(cls, scene: Scene) -> SpectrumConfig:
        """The ``[dem]`` box, contact law and seed; the seeded amplitude (0.3 unless the scene
        seeds its own), :data:`SCENE_MODES` and :data:`SCENE_REPLICAS`.
        """
        box, law, d = scene.box(), scene.contact_law(), scene.dem
        return cls(
            area_fraction=box.area_fraction, box_length=box.box_length,
            restitution=law.restitution, seed=d.seed,
            amplitude=d.seed_amplitude if d.initial == "seeded" else 0.3, modes=SCENE_MODES,
            replicas=SCENE_REPLICAS,
        )  # fmt: skip


@dataclass(frozen=True)
class SpectrumPlotsConfig:
    """The highest mode the dispersion figure draws."""

    modes: int


@dataclass(frozen=True)
class SpectrumReportConfig:
    """The scene's name (the report's title)."""

    scene: str


@dataclass(frozen=True)
class SpectrumOutput(StageOutput):
    """The measured spectrum (``spectrum.json``)."""

    file: Path


@fill_in_docstring
def spectrum_stage(
    cfg: SpectrumConfig, inputs: Inputs, wd: Path, ctx: StageContext = CTX
) -> SpectrumOutput:
    """Run the spectroscopy of the scene's box (module docstring).

    Parameters
    ----------
    cfg : SpectrumConfig
        The spectroscopy's box, contact law, seed, amplitude, modes and replicas.
    inputs : Inputs
        None used.
    wd : Path
        {ARG_STAGE_DIR}
    ctx : StageContext
        {ARG_STAGE_CONTEXT}
    """
    from ...compare.spectroscopy import SpectrumSpec, run_spectrum  # deferred: loads the theory
    from ...io import write_json  # deferred: loads h5py

    spec = SpectrumSpec(
        area_fraction=cfg.area_fraction, box_length=cfg.box_length,
        restitution=cfg.restitution, modes=cfg.modes, replicas=cfg.replicas,
        method="both", amplitudes=(cfg.amplitude,), start="layer", seed=cfg.seed,
        progress=ctx.progress,
    )  # fmt: skip
    return SpectrumOutput(write_json(wd / "spectrum.json", run_spectrum(spec).to_dict()))


@fill_in_docstring
def spectrum_plots_stage(
    cfg: SpectrumPlotsConfig, inputs: Inputs, wd: Path, ctx: StageContext = CTX
) -> PlotsOutput:
    """The dispersion figure of the measured spectrum.

    Parameters
    ----------
    cfg : SpectrumPlotsConfig
        The highest mode drawn.
    inputs : Inputs
        ``spectrum``.
    wd : Path
        {ARG_STAGE_DIR}
    ctx : StageContext
        {ARG_STAGE_CONTEXT}
    """
    from ...compare.spectrum import dispersion_plot  # deferred: loads matplotlib
    from ...io import read_json  # deferred: loads h5py

    out = read_json(inputs["spectrum"].value.file, "spectrum")
    run = out["run"]
    (wd / "figures").mkdir(exist_ok=True)
    dispersion_plot(
        str(wd / "figures" / "dispersion.png"), out["records"], run["area_fraction"],
        run["restitution"], run["box_length"], cfg.modes,
    )  # fmt: skip
    return PlotsOutput(["figures/dispersion.png"])


@fill_in_docstring
def spectrum_report_stage(
    cfg: SpectrumReportConfig, inputs: Inputs, wd: Path, ctx: StageContext = CTX
) -> ReportOutput:
    """``report.md`` (dispersion table, agreement, conventions) and ``report.json``.

    Parameters
    ----------
    cfg : SpectrumReportConfig
        The scene's name.
    inputs : Inputs
        ``spectrum``.
    wd : Path
        {ARG_STAGE_DIR}
    ctx : StageContext
        {ARG_STAGE_CONTEXT}
    """
    from ...compare.measured_spectrum import summary_lines  # deferred: loads the theory
    from ...compare.spectrum import dispersion_table  # deferred: loads the theory
    from ...io import read_json, write_json, write_text_atomic  # deferred: loads h5py

    out = read_json(inputs["spectrum"].value.file, "spectrum")
    run = out["run"]
    text = [
        f"# {cfg.scene}: layering spectrum of the DEM",
        "",
        f"N = {run['n']}, L = {run['box_length']:g} d, nu_0 = {run['area_fraction']:.4g}, "
        f"e = {run['restitution']:.4f}; rates in 1/(2d/U), k in 1/d (docs/spectrum.md).",
        "",
        dispersion_table(out["records"]),
        *summary_lines(out),
        "",
        "rel. = (DEM - theory) / |theory|: positive for Re means the DEM decays slower.",
    ]
    md = write_text_atomic(wd / "report.md", "\n".join(text) + "\n")
    js = write_json(wd / "report.json", out)
    return ReportOutput(md, js)
