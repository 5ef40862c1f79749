r"""A rheology scan: steady-shear runs over area fractions and seeds, analysed and fitted.

:func:`plan_scan` lays the runs out (one :class:`~.runs.ShearPoint` per area fraction and
seed), :func:`run_scan` carries them out through :func:`shearband.farm.map_tasks` (the
package's task farm: local processes or Dask; every run resumable from its files in the work
directory) and :func:`assemble` turns the results into the rheology document written by
``shearband rheology --json``: per area fraction the DEM's :math:`p, P_{xy}, N_1, \eta, T`, cooling
and dissipation rates beside Jenkins-Richman with the printed and the Enskog dissipation
(:mod:`.analysis`), and the measured-closure fits
(:mod:`shearband.theory.measured_closures`).

Defaults (:data:`DEFAULTS`), chosen so that the 12-point scan of ``0.05:0.60:12`` at
``e = 0.905`` takes a few minutes on 2 cores: N = 2048, seeds 0, 1, 2, warm-up strain 10 (the
runs start with the Enskog temperature, so two strain units already bring ``T`` within 1 %),
measured strain 60 in 10 blocks per seed, stress samples every 50 steps.  Measured
2026-12-15: 8.7e10 particle-steps, 436 CPU-s (2.0e8 particle-steps per CPU-second with the
observables), 12 wall-minutes on the shared machine at load 2-6; about 4 wall-minutes on 2
idle cores.
"""

from __future__ import annotations

import logging
import math
import os
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from .. import __version__
from ..docstrings import fill_in_docstring
from ..farm import map_tasks
from .analysis import QUANTITIES, REDUCED, analyse_point
from .runs import ShearPoint, run_point

logger = logging.getLogger(__name__)

__all__ = ["DEFAULTS", "assemble", "plan_scan", "run_scan", "scan_cost"]

#: Defaults of ``shearband rheology`` (module docstring).
DEFAULTS: dict[str, Any] = {
    "n": 2048,
    "seeds": (0, 1, 2),
    "warmup_strain": 10.0,
    "measure_strain": 60.0,
    "observables_every": 50,
    "blocks": 10,
}

#: Throughput assumed by :func:`scan_cost` (particle-steps per CPU-second, with the stress
#: observables every 50 steps; measured 1.0e8 at nu = 0.6, 2.7e8 at nu = 0.05, 2.0e8 over the
#: default scan, N = 2048, on a loaded machine).
NOMINAL_RATE: float = 2.0e8


def initial_noise(area_fraction: float, restitution: float, eps: float) -> float:
    r"""Initial velocity noise per component: the Enskog base state's :math:`\sqrt{\theta_0/2}`.

    Only a starting point (it shortens the warm-up; the warm-up strain is cut anyway).

    Parameters
    ----------
    area_fraction : float
        Area fraction :math:`\nu` (dimensionless; capped at 0.69 for the base state).
    restitution : float
        Normal restitution :math:`e` in (0, 1).
    eps : float
        Shear rate :math:`\epsilon = 2d/L` of the box, in :math:`1/(2d/U)`.

    Returns
    -------
    float
        Standard deviation of the peculiar velocity per component, in :math:`U/2`.
    """
    from ..theory import BaseState  # deferred: loads scipy

    nu = min(area_fraction, 0.69)
    return math.sqrt(BaseState(nu, restitution, eps, "enskog").theta0 / 2.0)


def plan_scan(
    restitution: float,
    area_fractions: Sequence[float],
    *,
    n: int = DEFAULTS["n"],
    seeds: Sequence[int] = DEFAULTS["seeds"],
    warmup_strain: float = DEFAULTS["warmup_strain"],
    measure_strain: float = DEFAULTS["measure_strain"],
    observables_every: int = DEFAULTS["observables_every"],
    blocks: int = DEFAULTS["blocks"],
) -> list[ShearPoint]:
    r"""One :class:`ShearPoint` per area fraction and seed (validated).

    Parameters
    ----------
    restitution : float
        Normal restitution :math:`e` in (0, 1) of every run.
    area_fractions : sequence of float
        Distinct area fractions :math:`\nu` (dimensionless).
    n : int
        Number of disks per run.
    seeds : sequence of int
        Distinct seeds of the initial states (one run per area fraction and seed).
    warmup_strain, measure_strain : float
        Strain cut at the start and strain measured after it (dimensionless).
    observables_every : int
        Steps between observable rows.
    blocks : int
        Blocks the measurement is split into.

    Returns
    -------
    list of ShearPoint
        Area fractions in the given order, seeds inner; each with the Enskog
        :func:`initial_noise`.

    Raises
    ------
    ValueError
        For an empty or repeated list of area fractions or seeds, or any invalid parameter.
    """
    nus = [float(v) for v in area_fractions]
    if not nus:
        raise ValueError("area_fractions is empty")
    if len(set(nus)) != len(nus):
        raise ValueError(f"area_fractions {nus} repeat a value")
    seeds = [int(s) for s in seeds]
    if not seeds or len(set(seeds)) != len(seeds):
        raise ValueError(f"seeds = {seeds} must be a non-empty list of distinct integers")
    from ..dem.config import MAX_SEED  # deferred: keeps the scan module light

    for s in seeds:
        if not 0 <= s <= MAX_SEED:
            raise ValueError(f"seed {s} is outside the valid range [0, {MAX_SEED}]")
    points = []
    for nu in nus:
        probe = ShearPoint(
            nu, restitution, n, 0, warmup_strain, measure_strain, observables_every, blocks
        )
        noise = initial_noise(nu, restitution, probe.box().eps)
        for s in seeds:
            points.append(
                ShearPoint(
                    nu,
                    restitution,
                    n,
                    s,
                    warmup_strain,
                    measure_strain,
                    observables_every,
                    blocks,
                    noise,
                )
            )
    return points


def scan_cost(points: Sequence[ShearPoint], rate: float = NOMINAL_RATE) -> dict[str, float]:
    """Particle-steps of a scan and its predicted CPU seconds at ``rate`` particle-steps/s.

    Parameters
    ----------
    points : sequence of ShearPoint
        The runs of the scan.
    rate : float
        Throughput in particle-steps per CPU-second (default :data:`NOMINAL_RATE`).

    Returns
    -------
    dict
        ``particle_steps`` (the sum of :meth:`ShearPoint.cost`) and ``predicted_cpu_seconds``.
    """
    steps = sum(p.cost() for p in points)
    return {"particle_steps": steps, "predicted_cpu_seconds": steps / rate}


def _task(point: dict[str, Any], workdir: str) -> dict[str, Any]:
    return run_point(point, workdir)


@fill_in_docstring
def run_scan(
    points: Sequence[ShearPoint],
    workdir: str | os.PathLike,
    *,
    workers: int | None = None,
    dask: Any = None,
    progress: bool = True,
) -> list[dict[str, Any]]:
    """Run every point (:func:`~.runs.run_point`) through :func:`shearband.farm.map_tasks`.

    The most expensive runs go first (better packing on the workers); results come back in
    the order of ``points``.

    Parameters
    ----------
    points : sequence of ShearPoint
        The runs.
    workdir : str or os.PathLike
        Work directory of the run files (``STEM.json``, ``STEM.npz``, ``STEM.h5``); runs found
        finished there are reused, checkpointed ones resumed.
    workers : int, optional
        Local worker processes (None: the farm's default).
    dask : optional
        A Dask scheduler address or client to run on instead of local processes.
    progress : bool
        {ARG_PROGRESS}

    Returns
    -------
    list of dict
        One run record (:func:`~.runs.run_point`) per point, in the order of ``points``.
    """
    work = str(Path(workdir).resolve())
    return map_tasks(
        "shearband.rheology.scan:_task",
        [(p.to_dict(), work) for p in points],
        workers=workers,
        dask=dask,
        progress=progress,
        desc="rheology",
        unit="run",
        costs=[p.cost() for p in points],
    )


def temperature_check(doc: dict[str, Any], closures: Any) -> list[dict[str, float]]:
    r"""The base-state temperature with the measured closures against the DEM, per point.

    .. math:: \theta_0 = \frac{\epsilon^2 \eta(\nu)}{2 C(\nu) \nu^2 g}

    at each scanned :math:`\nu` and the box's :math:`\epsilon`; the measured :math:`\eta` and
    :math:`C` come from the same runs, so this matches the DEM's :math:`\theta = 2T` up to the
    energy balance of the runs (shear work = dissipation) and the fit residuals: agreement
    here is by construction, not a prediction.

    Parameters
    ----------
    doc : dict
        The rheology document (:func:`assemble`), whose ``points`` give ``area_fraction``,
        ``eps`` (in :math:`1/(2d/U)`) and the DEM's ``T`` with its error.
    closures : MeasuredClosures
        The measured closures; points outside their ``nu_range`` are skipped.

    Returns
    -------
    list of dict
        Per point: ``area_fraction``, ``T_dem`` and ``T_measured_closures`` (in
        :math:`(U/2)^2`), ``relative_difference`` and ``dem_error`` (the DEM's relative error),
        both dimensionless.
    """
    from ..theory import BaseState  # deferred: loads scipy

    out = []
    lo, hi = closures.nu_range
    for p in doc["points"]:
        nu = p["area_fraction"]
        if not lo <= nu <= hi:
            continue
        base = BaseState(nu, closures.restitution, p["eps"], "measured", closure_model=closures)
        t, e = p["dem"]["T"]
        out.append(
            {
                "area_fraction": nu,
                "T_dem": t,
                "T_measured_closures": base.theta0 / 2.0,
                "relative_difference": base.theta0 / 2.0 / t - 1.0,
                "dem_error": e / t,
            }
        )
    return out


def assemble(
    records: Sequence[dict[str, Any]],
    *,
    fit_degree: int | str = "auto",
    wall_seconds: float | None = None,
) -> dict[str, Any]:
    """The rheology document of a scan's run records (module docstring).

    Parameters
    ----------
    records : sequence of dict
        Run records of :func:`run_scan` (any number of seeds per area fraction).
    fit_degree : int or "auto"
        Polynomial degree of the measured-closure fits ("auto": chosen by the fit).
    wall_seconds : float, optional
        Wall time of the scan in s, recorded under ``cost``.

    Returns
    -------
    dict
        ``kind = "shearband rheology"``, ``units``, ``parameters``, ``points`` (one
        :func:`~.analysis.analyse_point` per area fraction, ascending), ``closures`` (the
        measured-closure fits, :meth:`MeasuredClosures.describe`, or the reason they could not
        be made), ``cost`` (CPU and wall seconds, particle-steps, runs reused).
    """
    from ..theory.measured_closures import measured_closures_from_doc  # deferred: loads scipy

    if not records:
        raise ValueError("records is empty: nothing to assemble")
    by_nu: dict[float, list[dict[str, Any]]] = {}
    for r in records:
        by_nu.setdefault(float(r["point"]["area_fraction"]), []).append(r)
    pts = [analyse_point(by_nu[nu]) for nu in sorted(by_nu)]
    first = records[0]
    params = {
        "restitution": float(first["contact"]["restitution"]),
        "restitution_requested": float(first["point"]["restitution"]),
        "k_n": float(first["contact"]["k_n"]),
        "eta_n": float(first["contact"]["eta_n"]),
        "dt": float(first["dt"]),
        **{
            k: first["point"][k]
            for k in ("n", "warmup_strain", "measure_strain", "observables_every", "blocks")
        },
        "seeds": sorted({int(r["point"]["seed"]) for r in records}),
        "area_fractions": sorted(by_nu),
        "fit_degree": fit_degree,
    }
    doc: dict[str, Any] = {
        "kind": "shearband rheology",
        "shearband_version": __version__,
        "description": (
            "steady uniform (Lees-Edwards) shear of the DEM at each area fraction: "
            "DEM measurements with jackknife errors over blocks of all seeds, beside the "
            "Jenkins-Richman steady state with the printed (jr_paper) and the Enskog "
            "(jr_enskog) dissipation; reduced: the measured closure functions in theory "
            "units (theta = <|V|^2> = 2T); closures: polynomial fits to the DEM data"
        ),
        "units": {
            **QUANTITIES,
            "reduced": REDUCED,
            "system": "paper units: mass m, length d, time 2d/U, velocity U/2; "
            "stress compressive positive (LAMMPS' sign); theory stresses are (pi/4) x DEM",
        },
        "parameters": params,
        "points": pts,
    }
    try:
        mc = measured_closures_from_doc(doc, fit_degree, "this file")
    except ValueError as exc:
        doc["closures"] = {"error": str(exc)}
    else:
        doc["closures"] = mc.describe()
        doc["closures"]["temperature_check"] = temperature_check(doc, mc)
    cpu = sum(float(r.get("cpu_seconds", 0.0)) for r in records if not r.get("reused"))
    doc["cost"] = {
        "cpu_seconds": cpu,
        "cpu_seconds_runs": sum(float(r.get("cpu_seconds", 0.0)) for r in records),
        "wall_seconds": wall_seconds,
        "particle_steps": sum(float(r.get("particle_steps", 0.0)) for r in records),
        "runs": len(records),
        "runs_reused": sum(bool(r.get("reused")) for r in records),
        "load_average_1min": os.getloadavg()[0],
        "finished": time.strftime("%Y-%m-%d %H:%M:%S"),
    }
    return doc
