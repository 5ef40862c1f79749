"""The stage graph of a scene: which stages, their dependencies and configurations.

::

    dem ──► history (band-mode amplitudes of every snapshot group, from the particles)
     ├────► slow_rate (measured n = 1 slow rate of the recorded layering modes, theory-free)
     └────► coarse (sample-averaged 2D fields and the profiles of Eqs. barnu-baruy)
    theory (coefficient record, spectrum)
    closures (theory with paper, Enskog and measured closures; if theory.rheology is given)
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

import dataclasses
import functools
from collections.abc import Callable
from typing import Any

import numpy as np

from ..compare.paper import paper_case
from ..compare.statements import convention_notes
from ..modes.series import SERIES_NAME
from .loader import Scene
from .planner import Stage
from .results import StageContext
from .stages.closures import closures_stage, file_digest
from .stages.coarse import coarse_stage
from .stages.compare import compare_stage
from .stages.dem import dem_stage, history_stage, layering_every, slow_rate_stage
from .stages.plots import plots_stage
from .stages.report import report_stage
from .stages.spectrum import spectrum_stages
from .stages.tdgl import reconstruction_stage, tdgl_stage
from .stages.theory import calibrate_stage, explicit_stage, theory_stage

__all__ = ["HISTORY_MODES", "build_stages", "group_taus", "targets"]

#: Highest density mode kept in the band-mode histories (DEM and TDGL).
HISTORY_MODES = 8
#: The layering mode whose slow rate the report measures (theory-free, beside the fitted one).
SLOW_RATE_MODE = 1

#: The stages each figure reads.
FIGURE_INPUTS: dict[str, tuple[str, ...]] = {
    "fig1_density": ("dem", "coarse", "tdgl", "theory"),  # "tdgl": the scene's first source
    "fig2_fields": ("coarse", "tdgl", "theory"),
    "profiles": ("coarse", "compare"),
    "errors": ("compare",),
    "amplitude_history": ("compare", "theory", "history"),
    "spectrum": ("theory",),  # with the DEM's rate when compare is planned for another figure
    "movie": ("dem", "reconstruction"),  # outputs.movie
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
    """
    box, law = scene.box(), scene.contact_law()
    dt = scene.time_step()
    d, c, t = scene.dem, scene.compare, scene.tdgl
    until = scene.until_tau()
    seeded = d.initial == "seeded"
    cal = scene.calibration

    ctx = StageContext(progress=progress, scene=scene.name, workers=workers)
    if say is not None:
        ctx = dataclasses.replace(ctx, say=lambda msg: say(f"      {msg}"))

    def stage(name: str, func: Any, deps: tuple[str, ...], **cfg: Any) -> Stage:
        ann = func.__annotations__["return"]  # the stage's output class, by its annotation
        output = func.__globals__[ann] if isinstance(ann, str) else ann
        return Stage(name, functools.partial(func, ctx=ctx), deps, cfg, output=output)

    if scene.name == "spectrum":  # the layering-spectrum scene has its own three stages
        return spectrum_stages(scene, stage)
    st: dict[str, Stage] = {}
    dem_keys = ("seed", "initial", "seed_amplitude", "seed_mode", "checkpoint_seconds", "replicas")
    st["dem"] = stage(
        "dem",
        dem_stage,
        (),
        **{k: d[k] for k in dem_keys},
        **dict(n=box.n, box_length=box.L, k_n=law.k_n, eta_n=law.eta_n, dt=dt),
        **dict(until_tau=until, group_taus=group_taus(scene)),
        **dict(samples=c.samples, sample_every=c.sample_every),
        **dict(observables=[SERIES_NAME], observables_every=layering_every(until, box.eps, dt)),
    )
    st["slow_rate"] = stage(
        "slow_rate", slow_rate_stage, ("dem",), mode=SLOW_RATE_MODE, seeded=seeded,
        seed_mode=d.seed_mode, eps=box.eps,
    )  # fmt: skip
    st["history"] = stage(
        "history", history_stage, ("dem",), band_mode=d.seed_mode, modes=HISTORY_MODES
    )
    coarse = {k: scene.coarse[k] for k in ("grid", "width")}
    st["coarse"] = stage(
        "coarse", coarse_stage, ("dem",), taus=list(c.taus), samples=c.samples,
        fields=list(scene.coarse.fields), **coarse,
    )  # fmt: skip
    physics = dict(nu0=box.nu0, restitution=law.restitution, eps=box.eps)
    st["theory"] = stage(
        "theory", theory_stage, (), dissipation=scene.theory.dissipation, **physics
    )
    rheology = scene.rheology_path()
    if rheology is not None:  # the theory with paper, Enskog and measured closures
        st["closures"] = stage(
            "closures", closures_stage, (), rheology=str(rheology), sha256=file_digest(rheology),
            nu0=box.nu0, box_length=box.L, restitution=law.restitution,
        )  # fmt: skip
    cal_keys = ("fit", "start_tau", "modes", "fit_initial", "prior_width")
    st["calibrate"] = stage(
        "calibrate", calibrate_stage, ("history", "theory"), order=t.order,
        amplitude_scaling=c.amplitude_scaling, **{k: cal[k] for k in cal_keys},
    )  # fmt: skip
    explicit = dict(scene.section("tdgl.explicit"))
    st["explicit"] = stage("explicit", explicit_stage, (), explicit=explicit, **physics)
    tdgl_until = t.until_tau if t.until_tau is not None else 4.0 * until
    _check_tdgl_dt(scene, tdgl_until)
    coeff_stage = {"theory": "theory", "calibrated": "calibrate", "explicit": "explicit"}
    tdgl_keys = ("order", "dt", "initial", "noise", "seed", "projections")
    tdgl = {k: t[k] for k in tdgl_keys}
    tdgl.update(grid=list(t.grid), until_tau=tdgl_until, snapshot_taus=list(c.taus))
    tdgl.update(amplitude_scaling=c.amplitude_scaling, band_mode=d.seed_mode, modes=HISTORY_MODES)
    drift = dict(drift=c.wavenumber_drift, amplitude_scaling=c.amplitude_scaling)
    for src in t.sources:
        deps = (coeff_stage[src],) + (("history",) if t.initial == "dem" else ())
        deps = deps + (("coarse",) if t.initial == "dem2d" else ())
        name = f"tdgl_{src}"
        st[name] = stage(name, tdgl_stage, deps, coefficients_stage=coeff_stage[src], **tdgl)
        st[f"reconstruction_{src}"] = stage(
            f"reconstruction_{src}",
            reconstruction_stage,
            (name, "theory"),
            tdgl_stage=name,
            **drift,
        )
    st["compare"] = stage(
        "compare", compare_stage,
        ("coarse", "history", "theory") + tuple(f"tdgl_{s}" for s in t.sources),
        sources=list(t.sources), per_time=c.scaling == "per_time", error_mean=c.error_mean,
        start_tau=cal.start_tau, seeded=seeded, **drift,
    )  # fmt: skip
    figs = list(scene.outputs.figures)
    movie = bool(scene.outputs.movie)
    pdeps: list[str] = []
    for f in figs + (["movie"] if movie else []):
        for dep in FIGURE_INPUTS[f]:
            dep = {
                "tdgl": f"tdgl_{t.sources[0]}",
                "reconstruction": f"reconstruction_{t.sources[0]}",
            }.get(dep, dep)
            if dep not in pdeps:
                pdeps.append(dep)
    st["plots"] = stage(
        "plots", plots_stage, tuple(pdeps), figures=figs, dpi=scene.outputs.dpi,
        primary=t.sources[0], box_length=box.L, paper_case=paper_case(box.nu0),
        drift=c.wavenumber_drift, movie=movie, nu0=box.nu0,
    )  # fmt: skip
    # the report also waits for the reconstructions: their fields are results of the run
    rdeps = ["compare", "theory", "dem", "history", "coarse", "slow_rate"]
    rdeps += [f"tdgl_{s}" for s in t.sources] + [f"reconstruction_{s}" for s in t.sources]
    if "calibrated" in t.sources:
        rdeps.append("calibrate")
    if "explicit" in t.sources:
        rdeps.append("explicit")
    if "closures" in st:
        rdeps.append("closures")
    system = dict(n=box.n, L=box.L, nu0=box.nu0, eps=box.eps, restitution=law.restitution)
    system.update(dt=scene.time_step(), until_tau=until, initial=d.initial)
    system.update(seed_amplitude=d.seed_amplitude if seeded else 0.0)
    notes = convention_notes(c.wavenumber_drift, c.amplitude_scaling, c.error_mean)
    st["report"] = stage(
        "report", report_stage, tuple(rdeps), scene=scene.name,
        description=scene.section("scene").description, system=system,
        sources=list(t.sources), seeded=seeded, paper_case=paper_case(box.nu0),
        error_mean=c.error_mean, figures=figs, notes=notes,
    )  # fmt: skip
    return st


def targets(scene: Scene) -> list[str]:
    """The stages the scene's outputs need (plan roots)."""
    out = []
    if scene.outputs.figures:
        out.append("plots")
    if scene.outputs.report:
        out.append("report")
    return out


def _check_tdgl_dt(scene: Scene, until: float) -> None:
    """Refuse a ``tdgl.dt`` the TDGL stage would step past its recorded times with."""
    from ..tdgl.run import check_dt_resolves  # deferred: py-pde loads on use
    from .loader import SceneError  # deferred: the loader imports this module

    t = scene.tdgl
    try:
        check_dt_resolves(t.dt, 0.0, until, np.linspace(0.0, until, t.projections), name="")
    except ValueError as exc:
        raise SceneError(str(exc).lstrip(), "tdgl.dt", scene.path) from None
