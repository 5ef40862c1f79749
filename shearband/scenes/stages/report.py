"""The ``report`` stage: ``report.md`` and ``report.json`` (:func:`shearband.compare.write_report`).

Collects the coefficient records, the comparison and the statements of
:mod:`shearband.compare.statements`; every number comes from an earlier stage.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ... import __version__
from ...compare import statements
from ...compare.paper import PAPER_ERRORS, PAPER_FACTORS, paper_case
from ...compare.report import write_report
from ...docstrings import fill_in_docstring
from ..results import CTX, Inputs, StageContext, StageOutput, input_value, optional_input
from .closures import ClosuresOutput
from .compare import CompareOutput
from .outputs import DemOutput, SlowRateOutput
from .tdgl import TDGLOutput
from .theory import CoefficientSource, TheoryOutput

if TYPE_CHECKING:
    from ..loader import Scene

__all__ = ["ReportConfig", "ReportOutput", "SystemSummary", "report_stage"]


@dataclass(frozen=True)
class SystemSummary:
    """The report's ``system``: N, L (d), nu_0, eps, e, dt (2d/U), the DEM's end (tau), its
    start and the seeded amplitude (0 for a random start).
    """

    n: int
    L: float
    nu0: float
    eps: float
    restitution: float
    dt: float
    until_tau: float
    initial: str
    seed_amplitude: float

    @classmethod
    def from_scene(cls, scene: Scene) -> SystemSummary:
        """The DEM system of ``scene``."""
        box, d = scene.box(), scene.dem
        seeded = d.initial == "seeded"
        return cls(
            n=box.n,
            L=box.box_length,
            nu0=box.area_fraction,
            eps=box.eps,
            restitution=scene.contact_law().restitution,
            dt=scene.time_step(),
            until_tau=scene.until_tau(),
            initial=d.initial,
            seed_amplitude=d.seed_amplitude if seeded else 0.0,
        )


@dataclass(frozen=True)
class ReportConfig:
    """What the report states beside the stages' results: the scene, its system, sources,
    start, the paper's Err case, Eq. (err)'s mean, the figures and the convention notes.
    """

    scene: str
    description: str
    system: SystemSummary
    sources: tuple[str, ...]
    seeded: bool
    paper_case: str
    error_mean: str
    figures: tuple[str, ...]
    notes: tuple[str, ...]

    @classmethod
    def from_scene(cls, scene: Scene) -> ReportConfig:
        """The report of ``scene`` (:func:`shearband.compare.statements.convention_notes`)."""
        c = scene.compare
        notes = statements.convention_notes(c.wavenumber_drift, c.amplitude_scaling, c.error_mean)
        return cls(
            scene=scene.name,
            description=scene.scene.description,
            system=SystemSummary.from_scene(scene),
            sources=scene.tdgl.sources,
            seeded=scene.dem.initial == "seeded",
            paper_case=paper_case(scene.box().area_fraction),
            error_mean=c.error_mean,
            figures=scene.outputs.figures,
            notes=tuple(notes),
        )

    def inputs(self, closures: bool = False) -> tuple[str, ...]:
        """The stages the report reads (the reconstructions too: their fields are results)."""
        out = ["compare", "theory", "dem", "history", "coarse", "slow_rate"]
        out += [f"tdgl_{s}" for s in self.sources] + [f"reconstruction_{s}" for s in self.sources]
        out += [
            k
            for s, k in (
                ("calibrated", "calibrate"),
                ("explicit", "explicit"),
                ("measured", "measured"),
            )
            if s in self.sources
        ]
        return (*out, *(("closures",) if closures else ()))


@dataclass(frozen=True)
class ReportOutput(StageOutput):
    """The report files."""

    report_md: Path
    report_json: Path


@fill_in_docstring
def report_stage(
    cfg: ReportConfig, inputs: Inputs, wd: Path, ctx: StageContext = CTX
) -> ReportOutput:
    """Write the scene's report from the results of the other stages.

    Parameters
    ----------
    cfg : ReportConfig
        The scene, its system and what the report states beside the results.
    inputs : Inputs
        Every stage the report summarises (``compare``, ``theory``, ``dem``, ...).
    wd : Path
        {ARG_STAGE_DIR}
    ctx : StageContext
        {ARG_STAGE_CONTEXT}
    """
    cmp = input_value(inputs, "compare", CompareOutput).comparison
    th = input_value(inputs, "theory", TheoryOutput)
    coeffs: dict[str, Any] = {"theory": th.record}
    cal = None
    if "calibrate" in inputs:
        calibrated = input_value(inputs, "calibrate", CoefficientSource)
        coeffs["calibrated"] = calibrated.record
        cal = calibrated.calibration
    if "explicit" in inputs:
        coeffs["explicit"] = input_value(inputs, "explicit", CoefficientSource).record
    if "measured" in inputs:
        coeffs["measured"] = input_value(inputs, "measured", CoefficientSource).record
    notes = list(cfg.notes)
    equations: dict[str, Any] = {}
    for s in cfg.sources:
        t = optional_input(inputs, f"tdgl_{s}", TDGLOutput)
        if t is None:
            continue
        equations[s] = t.order
        if t.skipped:
            notes.append(f"TDGL ({s}) did not run: {t.skipped}")
        elif t.note:
            notes.append(f"TDGL ({s}): {t.note}")
        if t.stopped:
            notes.append(f"TDGL ({s}) was stopped: {t.stopped}")
    for src, why in cmp.skipped.items():
        run = optional_input(inputs, f"tdgl_{src}", TDGLOutput)
        if run is None or not run.skipped:  # a run that did not happen is noted above
            notes.append(f"TDGL ({src}) is not in the profile comparison: {why}")
    ah = cmp.amplitude_history
    notes.append(
        statements.temperature_statement(
            input_value(inputs, "dem", DemOutput).diagnostics["temperature"],
            th.theta0_by_dissipation(),
            (th.extras or {}).get("dissipation") or "paper",
        )
    )
    notes += statements.calibration_notes(cal)
    try:
        theory_coeffs = th.coefficients if th.record is not None else None
        theory_text = statements.theory_statement(
            theory_coeffs,
            cfg.system.nu0,
            (ah.get("TDGL (theory)") or {}).get("amplitude"),
        )
    except ValueError as exc:
        theory_text = f"the theory's coefficients are not usable: {exc}"
    dem = ah["DEM"]
    by_dissipation = (th.extras or {}).get("by_dissipation") or {
        (th.extras or {}).get("dissipation") or "paper": th.record
    }
    answer = statements.answer(
        dem,
        by_dissipation,
        {k: v for k, v in ah.items() if k != "DEM"},
        seeded=cfg.seeded,
        scene=cfg.scene,
    )
    rep = {
        "scene": cfg.scene,
        "description": cfg.description,
        "version": __version__,
        "answer": answer,
        "summary": answer["summary"],
        "system": dataclasses.asdict(cfg.system),
        "regime": th.record["regime"] if th.record else None,
        "theory_by_dissipation": by_dissipation,
        "theory_closures": closures.table
        if (closures := optional_input(inputs, "closures", ClosuresOutput))
        else None,
        "coefficient_sources": list(cfg.sources),
        "coefficients": coeffs,
        "equations": equations,
        "theory_band_statement": theory_text,
        "dem_band_statement": statements.dem_statement(
            dem["tau"], dem["amplitude"], noise=cmp.noise_level, seeded=cfg.seeded, history=dem
        ),
        "amplitude_history": ah,
        "dem_measured_slow_rate": (
            slow.measured if (slow := optional_input(inputs, "slow_rate", SlowRateOutput)) else None
        ),
        "calibration": cal,
        "err_table": cmp.err_table,
        "err_table_other_mean": cmp.err_table_other_mean,
        "err_table_global": cmp.err_table_global,
        "hydro": cmp.hydro or None,
        "paper_err": PAPER_ERRORS,
        "error_mean": cfg.error_mean,
        "scaling_factors": cmp.scaling_factors,
        "global_scaling_factors": cmp.global_scaling_factors,
        "paper_factors": PAPER_FACTORS,
        "fields": field_entries(inputs, wd.parent.parent),
        "stage_seconds": {k: {"seconds": r.seconds, "cached": r.cached} for k, r in inputs.items()},
        "figures": [f"figures/{n}.png" for n in cfg.figures],
        "notes": notes,
    }
    md, js = write_report(wd, rep)
    return ReportOutput(md, js)


def field_entries(inputs: Inputs, run_dir: Path) -> list[dict[str, Any]]:
    """Every py-pde storage file of the stages in ``inputs``: stage, name, path, quantity.

    ``path`` is relative to the run directory ``run_dir``; ``pde.FileStorage(run_dir / path)``
    opens it.

    Parameters
    ----------
    inputs : Inputs
        The finished results of the report's dependencies.
    run_dir : Path
        The run directory.
    """
    from ..storage import read_info

    out = []
    for name, res in inputs.items():
        files = getattr(res.value, "field_files", None)
        if files is None:
            continue
        for key, path in files().items():
            p = Path(path)
            rel = p.relative_to(run_dir) if p.is_relative_to(run_dir) else p
            out.append(
                {
                    "stage": name,
                    "name": key,
                    "path": str(rel),
                    "quantity": read_info(p).get("quantity"),
                }
            )
    return out
