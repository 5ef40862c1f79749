"""The stage graph of a scene: which stages, their dependencies and configurations.

::

    dem ──► history (band-mode amplitudes of every snapshot group, from the particles)
     └────► coarse (sample-averaged 2D fields and the profiles of Eqs. barnu-baruy)
    theory (coefficient record, spectrum)
     └─► calibrate (fit to the DEM band-mode history; needs history)
    explicit (the scene's own coefficients)
    tdgl_<source> (hybrid TDGL run per coefficient source)
     └─► reconstruction_<source> (phi_TDGL(zeta, tau), Eqs. tdgl_nu-tdgl_th)
    compare (rates, scaling fits, Eq. err) ──► plots (figures), report (report.md/json)

:func:`build_stages` holds no stage body (those are in :mod:`shearband.scenes.stages`): it
reads the scene and gives each stage exactly the configuration it uses, which is what its
content hash covers (:mod:`shearband.scenes.planner`).

Conventions fixed here (stated in the report too):

* The DEM's ``theta`` is Eq. (cgtm), ``<|V|^2>/2``; the theory's ``theta_0`` and
  eigenvector are the hydrodynamic ``<|V|^2>``; the TDGL temperature is halved before it
  is compared.
* The band mode is ``dem.seed_mode`` (default 1, the box-scale band); its amplitude is
  ``2 |c_m|``, the relative layer amplitude (:mod:`shearband.compare.amplitude`);
  a random arrangement of N disks has ``2 |c_m| ~ sqrt(pi / N)``.
* The TDGL carrier is the theory's ``q_c`` (a box mode ``pi m_c``); the DEM initial
  envelope is demodulated from the density modes of the first snapshot group.
"""

from __future__ import annotations

import functools
from typing import Any

import numpy as np

from ..compare.paper import paper_case
from ..compare.statements import convention_notes
from .loader import Scene
from .planner import Stage
from .stages.coarse import CoarseOutput, coarse_stage
from .stages.compare import CompareOutput, compare_stage
from .stages.dem import DemOutput, HistoryOutput, dem_stage, history_stage
from .stages.plots import PlotsOutput, plots_stage
from .stages.report import ReportOutput, report_stage
from .stages.tdgl import ReconstructionOutput, TDGLOutput, reconstruction_stage, tdgl_stage
from .stages.theory import (
    CoefficientSource,
    TheoryOutput,
    calibrate_stage,
    explicit_stage,
    theory_stage,
)

__all__ = ["HISTORY_MODES", "build_stages", "group_taus", "targets"]

#: Highest density mode kept in the band-mode histories (DEM and TDGL).
HISTORY_MODES = 8

#: The stages each figure reads.
FIGURE_INPUTS: dict[str, tuple[str, ...]] = {
    "fig1_density": ("dem", "coarse", "tdgl"),  # "tdgl": the scene's first source
    "fig2_fields": ("coarse",),
    "profiles": ("coarse", "compare"),
    "errors": ("compare",),
    "amplitude_history": ("compare", "theory"),
    "spectrum": ("theory",),
}


def group_taus(scene: Scene) -> list[float]:
    """Snapshot times of the DEM: the compare taus plus the history times.

    History times (``compare.history_points`` evenly spaced from 0 to the DEM's end)
    closer to an earlier time than two sample spans are dropped, so the K-sample groups
    never overlap.
    """
    c = scene.compare
    until = scene.until_tau()
    eps2 = scene.box().eps ** 2
    span = 2.0 * c.samples * c.sample_every * scene.time_step() * eps2
    times = sorted(float(t) for t in c.taus)
    for t in np.linspace(0.0, until, c.history_points):
        if all(abs(t - s) > span for s in times):
            times.append(float(t))
            times.sort()
    return times


def build_stages(scene: Scene, *, progress: bool = True) -> dict[str, Stage]:
    """The stage graph of ``scene`` (only the stages its outputs can use).

    ``progress`` switches the per-stage tqdm bars; it is not part of any hash, nor is the
    scene's name (written into the info of the field files).
    """
    box, law = scene.box(), scene.contact_law()
    d, c, t = scene.dem, scene.compare, scene.tdgl
    until = scene.until_tau()
    seeded = d.initial == "seeded"
    cal = scene.calibration

    def stage(name: str, func: Any, output: type, deps: tuple[str, ...], **cfg: Any) -> Stage:
        body = functools.partial(func, progress=progress, scene=scene.name)
        return Stage(name, body, deps, cfg, output=output)

    st: dict[str, Stage] = {}
    st["dem"] = stage(
        "dem",
        dem_stage,
        DemOutput,
        (),
        n=box.n,
        box_length=box.L,
        k_n=law.k_n,
        eta_n=law.eta_n,
        dt=scene.time_step(),
        seed=d.seed,
        initial=d.initial,
        seed_amplitude=d.seed_amplitude,
        seed_mode=d.seed_mode,
        until_tau=until,
        group_taus=group_taus(scene),
        samples=c.samples,
        sample_every=c.sample_every,
        checkpoint_seconds=d.checkpoint_seconds,
    )
    st["history"] = stage(
        "history",
        history_stage,
        HistoryOutput,
        ("dem",),
        band_mode=d.seed_mode,
        modes=HISTORY_MODES,
    )
    st["coarse"] = stage(
        "coarse",
        coarse_stage,
        CoarseOutput,
        ("dem",),
        taus=list(c.taus),
        samples=c.samples,
        fields=list(scene.coarse.fields),
        grid=scene.coarse.grid,
        width=scene.coarse.width,
    )
    st["theory"] = stage(
        "theory",
        theory_stage,
        TheoryOutput,
        (),
        nu0=box.nu0,
        restitution=law.restitution,
        eps=box.eps,
        dissipation=scene.theory.dissipation,
    )
    st["calibrate"] = stage(
        "calibrate",
        calibrate_stage,
        CoefficientSource,
        ("history", "theory"),
        fit=list(cal.fit),
        start_tau=cal.start_tau,
        modes=cal.modes,
        fit_initial=cal.fit_initial,
        order=t.order,
        amplitude_scaling=c.amplitude_scaling,
    )
    st["explicit"] = stage(
        "explicit",
        explicit_stage,
        CoefficientSource,
        (),
        explicit=dict(scene.section("tdgl.explicit")),
        eps=box.eps,
        nu0=box.nu0,
        restitution=law.restitution,
    )
    tdgl_until = t.until_tau if t.until_tau is not None else 4.0 * until
    coeff_stage = {"theory": "theory", "calibrated": "calibrate", "explicit": "explicit"}
    for src in t.sources:
        deps = (coeff_stage[src],) + (("history",) if t.initial == "dem" else ())
        st[f"tdgl_{src}"] = stage(
            f"tdgl_{src}",
            tdgl_stage,
            TDGLOutput,
            deps,
            coefficients_stage=coeff_stage[src],
            order=t.order,
            grid=list(t.grid),
            dt=t.dt,
            initial=t.initial,
            noise=t.noise,
            seed=t.seed,
            until_tau=tdgl_until,
            projections=t.projections,
            allow_unbounded=t.allow_unbounded,
            amplitude_scaling=c.amplitude_scaling,
            snapshot_taus=list(c.taus),
            band_mode=d.seed_mode,
            modes=HISTORY_MODES,
        )
        st[f"reconstruction_{src}"] = stage(
            f"reconstruction_{src}",
            reconstruction_stage,
            ReconstructionOutput,
            (f"tdgl_{src}", "theory"),
            tdgl_stage=f"tdgl_{src}",
            drift=c.wavenumber_drift,
            amplitude_scaling=c.amplitude_scaling,
        )
    st["compare"] = stage(
        "compare",
        compare_stage,
        CompareOutput,
        ("coarse", "history", "theory") + tuple(f"tdgl_{s}" for s in t.sources),
        sources=list(t.sources),
        drift=c.wavenumber_drift,
        amplitude_scaling=c.amplitude_scaling,
        per_time=c.scaling == "per_time",
        error_mean=c.error_mean,
        start_tau=cal.start_tau,
    )
    figs = list(scene.outputs.figures)
    pdeps: list[str] = []
    for f in figs:
        for dep in FIGURE_INPUTS[f]:
            dep = f"tdgl_{t.sources[0]}" if dep == "tdgl" else dep
            if dep not in pdeps:
                pdeps.append(dep)
    st["plots"] = stage(
        "plots",
        plots_stage,
        PlotsOutput,
        tuple(pdeps),
        figures=figs,
        dpi=scene.outputs.dpi,
        primary=t.sources[0],
        box_length=box.L,
        paper_case=paper_case(box.nu0),
    )
    # the report also waits for the reconstructions: their fields are results of the run
    rdeps = ["compare", "theory", "dem", "history", "coarse"]
    rdeps += [f"tdgl_{s}" for s in t.sources] + [f"reconstruction_{s}" for s in t.sources]
    if "calibrated" in t.sources:
        rdeps.append("calibrate")
    if "explicit" in t.sources:
        rdeps.append("explicit")
    st["report"] = stage(
        "report",
        report_stage,
        ReportOutput,
        tuple(rdeps),
        scene=scene.name,
        description=scene.section("scene").description,
        system={
            "n": box.n,
            "L": box.L,
            "nu0": box.nu0,
            "eps": box.eps,
            "restitution": law.restitution,
            "dt": scene.time_step(),
            "until_tau": until,
            "initial": d.initial,
            "seed_amplitude": d.seed_amplitude if seeded else 0.0,
        },
        sources=list(t.sources),
        seeded=seeded,
        paper_case=paper_case(box.nu0),
        error_mean=c.error_mean,
        figures=figs,
        notes=convention_notes(c.wavenumber_drift, c.amplitude_scaling, c.error_mean),
    )
    return st


def targets(scene: Scene) -> list[str]:
    """The stages the scene's outputs need (plan roots)."""
    out = []
    if scene.outputs.figures:
        out.append("plots")
    if scene.outputs.report:
        out.append("report")
    return out
