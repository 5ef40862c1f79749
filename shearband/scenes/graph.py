r"""The stage graph of a scene: which stages, their dependencies and configurations.

::

    dem ──► history (band-mode amplitudes of every snapshot group, from the particles)
     ├────► slow_rate (measured n = 1 slow rate of the recorded layering modes, theory-free)
     └────► coarse (sample-averaged 2D fields and the profiles of Eqs. barnu-baruy)
    theory (coefficient record, spectrum)
    closures (theory with paper, Enskog and measured closures; if theory.rheology is given)
     └─► calibrate (fit to the DEM band-mode history; needs history)
    explicit (the scene's own coefficients)
    hydro (the 1D nonlinear hydrodynamics from the seeded band, per closure)
    tdgl_<source> (hybrid TDGL run per coefficient source)
     └─► reconstruction_<source> (phi_TDGL(zeta, tau), Eqs. tdgl_nu-tdgl_th)
    compare (rates, scaling fits, Eq. err) ──► plots (figures), report (report.md/json)

:func:`build_stages` holds no stage body and reads no scene key: each stage's module
(:mod:`shearband.scenes.stages`) has its configuration, a frozen dataclass built by its
``from_scene`` from the typed scene, which is exactly what the stage uses and what its
content hash covers (:mod:`shearband.scenes.planner`); the graph only wires the stages.  A
scene whose ``scene.workflow`` is ``"spectrum"`` has the three stages of
:mod:`shearband.scenes.stages.spectrum` instead.

Conventions fixed here (stated in the report too):

* The DEM's ``theta`` is Eq. (cgtm), :math:`\langle \lvert V\rvert ^2 \rangle /2`; the theory's
  ``theta_0`` and eigenvector are the hydrodynamic :math:`\langle \lvert V\rvert ^2 \rangle`; the
  TDGL temperature is halved before it is compared.
* The band mode is ``dem.seed_mode`` (default 1, the box-scale band); its amplitude is
  :math:`2 \lvert c_m\rvert`, the relative layer amplitude (:mod:`shearband.compare.amplitude`);
  a random arrangement of N disks has :math:`2 \lvert c_m\rvert \sim \sqrt{\pi / N}`.
* The TDGL carrier is the theory's ``q_c`` (a box mode :math:`\pi m_c`); the DEM initial
  envelope is demodulated from the density modes of the first snapshot group.
"""

from __future__ import annotations

import dataclasses
import functools
import typing
from collections.abc import Callable
from pathlib import Path
from typing import Protocol, TypeVar

from .loader import Scene
from .planner import Stage
from .results import Inputs, StageContext, StageOutput
from .stages.closures import ClosuresConfig, closures_stage
from .stages.coarse import CoarseConfig, coarse_stage
from .stages.compare import CompareConfig, compare_stage
from .stages.dem import (
    DemConfig,
    HistoryConfig,
    SlowRateConfig,
    dem_stage,
    history_stage,
    slow_rate_stage,
)
from .stages.hydro import HydroConfig, hydro_stage
from .stages.plots import PlotsConfig, plots_stage
from .stages.report import ReportConfig, report_stage
from .stages.spectrum import (
    SCENE_MODES,
    SpectrumConfig,
    SpectrumPlotsConfig,
    SpectrumReportConfig,
    spectrum_plots_stage,
    spectrum_report_stage,
    spectrum_stage,
)
from .stages.tdgl import ReconstructionConfig, TDGLConfig, reconstruction_stage, tdgl_stage
from .stages.theory import (
    CalibrateConfig,
    ExplicitConfig,
    MeasuredConfig,
    TheoryConfig,
    calibrate_stage,
    explicit_stage,
    measured_stage,
    theory_stage,
)

__all__ = ["build_stages", "group_taus", "targets", "typed_stage"]

C = TypeVar("C", contravariant=True)
O = TypeVar("O", bound=StageOutput, covariant=True)


class StageBody(Protocol[C, O]):
    """A typed stage function: ``func(cfg, inputs, wd, ctx) -> Output``."""

    def __call__(self, cfg: C, inputs: Inputs, wd: Path, ctx: StageContext = ...) -> O:
        """Run the stage."""
        ...


def group_taus(scene: Scene) -> list[float]:
    """Snapshot times of the DEM (:meth:`Scene.group_taus`)."""
    return scene.group_taus()


def typed_stage(
    name: str,
    func: StageBody[C, O],
    deps: tuple[str, ...],
    config: C,
    ctx: StageContext,
) -> Stage:
    """A :class:`~shearband.scenes.planner.Stage` of a typed stage function.

    ``func(config, inputs, wd, ctx)`` takes ``config``'s type (checked by mypy here) and
    returns its annotated output class, which rebuilds the stage's value from its record.

    Parameters
    ----------
    name : str
        The stage's name (its directory and its key among the inputs).
    func : callable
        The stage body ``func(config, inputs, wd, ctx) -> Output``.
    deps : tuple of str
        The stages whose results it reads.
    config : dataclass
        Its configuration (part of its content hash).
    ctx : StageContext
        What the body may know besides its configuration (part of no hash).
    """
    output = typing.get_type_hints(func)["return"]
    return Stage(name, functools.partial(func, ctx=ctx), deps, config, output=output)


def build_stages(
    scene: Scene,
    *,
    progress: bool = True,
    say: Callable[[str], object] | None = None,
    workers: int | None = None,
) -> dict[str, Stage]:
    """The stage graph of ``scene`` (only the stages its outputs can use).

    ``progress`` switches the per-stage tqdm bars, ``say`` receives the stages' one-line
    announcements (indented under the planner's stage lines), ``workers`` caps the local
    worker processes; none of them is part of any hash, nor is the scene's name (written into
    the info of the field files).

    Parameters
    ----------
    scene : Scene
        The validated scene.
    progress : bool
        Show the per-stage progress bars.
    say : callable, optional
        Receives the stages' one-line announcements (None: the log only).
    workers : int, optional
        Cap on the local worker processes (None: the machine's cores).
    """
    ctx = StageContext(progress=progress, scene=scene.name, workers=workers)
    if say is not None:
        ctx = dataclasses.replace(ctx, say=lambda msg: say(f"      {msg}"))
    if scene.scene.workflow == "spectrum":
        return {
            "spectrum": typed_stage(
                "spectrum", spectrum_stage, (), SpectrumConfig.from_scene(scene), ctx
            ),
            "plots": typed_stage(
                "plots", spectrum_plots_stage, ("spectrum",), SpectrumPlotsConfig(SCENE_MODES), ctx
            ),
            "report": typed_stage(
                "report",
                spectrum_report_stage,
                ("spectrum",),
                SpectrumReportConfig(scene.name),
                ctx,
            ),
        }
    st: dict[str, Stage] = {}

    def add(stage: Stage) -> None:
        st[stage.name] = stage

    add(typed_stage("dem", dem_stage, (), DemConfig.from_scene(scene), ctx))
    add(typed_stage("slow_rate", slow_rate_stage, ("dem",), SlowRateConfig.from_scene(scene), ctx))
    add(typed_stage("history", history_stage, ("dem",), HistoryConfig.from_scene(scene), ctx))
    add(typed_stage("coarse", coarse_stage, ("dem",), CoarseConfig.from_scene(scene), ctx))
    add(typed_stage("theory", theory_stage, (), TheoryConfig.from_scene(scene), ctx))
    closures = ClosuresConfig.from_scene(scene)
    if closures is not None:  # the theory with paper, Enskog and measured closures
        add(typed_stage("closures", closures_stage, (), closures, ctx))
    cal = CalibrateConfig.from_scene(scene)
    add(typed_stage("calibrate", calibrate_stage, ("history", "theory"), cal, ctx))
    add(typed_stage("explicit", explicit_stage, (), ExplicitConfig.from_scene(scene), ctx))
    measured = MeasuredConfig.from_scene(scene)
    if measured is not None:  # the TDGL coefficients measured in the DEM (tdgl.measured)
        add(typed_stage("measured", measured_stage, (), measured, ctx))
    for src in scene.tdgl.sources:
        run = TDGLConfig.from_scene(scene, src)
        add(typed_stage(f"tdgl_{src}", tdgl_stage, run.inputs(), run, ctx))
        rec = ReconstructionConfig.from_scene(scene, src)
        deps = (rec.tdgl_stage, "theory")
        add(typed_stage(f"reconstruction_{src}", reconstruction_stage, deps, rec, ctx))
    hydro = HydroConfig.from_scene(scene)
    if hydro is not None:  # the 1D hydrodynamics from the seeded band, per closure
        add(typed_stage("hydro", hydro_stage, (), hydro, ctx))
    cmp = CompareConfig.from_scene(scene)
    add(typed_stage("compare", compare_stage, cmp.inputs(), cmp, ctx))
    plots = PlotsConfig.from_scene(scene)
    add(typed_stage("plots", plots_stage, plots.inputs(), plots, ctx))
    report = ReportConfig.from_scene(scene)
    needs = report.inputs(closures is not None) + (("hydro",) if hydro is not None else ())
    add(typed_stage("report", report_stage, needs, report, ctx))
    return st


def targets(scene: Scene) -> list[str]:
    """The stages the scene's outputs need (plan roots)."""
    out = []
    if scene.outputs.figures:
        out.append("plots")
    if scene.outputs.report:
        out.append("report")
    return out
