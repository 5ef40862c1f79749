r"""The layering stability map: slow rates :math:`\sigma(k)` per box, resumable.

A *point* of the map is one box (restitution :math:`e`, area fraction :math:`\nu_0`, side
:math:`L`) and the layering modes :math:`n` measured in it.  Each point is measured twice,
from two independent *seed sets* (disjoint seeds), each with the estimator chosen for each
mode by the planner (``"fluctuation"``: two steady runs,
:func:`shearband.modes.fluctuation_spectrum`; ``"seeded"``: :math:`R` replicas of a density
layer, :func:`shearband.modes.fit_seeded`, mode 1 only), analysed by the spectrum workflow
(:func:`shearband.compare.measured_spectrum.analyse`).  The rate of a mode is the inverse-variance
mean of both sets with the per-replica scatter pooled over them (:func:`combine_sets`); their
difference in combined standard errors is kept beside it (the error-consistency check).

Work directory (``WORK/<point key>/``): every DEM run writes its trajectory (mode sums,
temperature and pressure tensor; no frames) and, when it has finished, a small JSON beside
it (written atomically); the analysed point is ``point.json`` (atomic).  A killed map
re-uses every finished point and every finished run of an unfinished point, so that it
continues where it stopped.  A point whose ``spec`` changed is measured again.

Starts: the package's random insertion below
:data:`shearband.dem.initial.MAX_INSERTION_FRACTION`, the melted-lattice start
(:func:`shearband.dem.dense_start.dense_state`) above it.  The order parameter
:math:`|\psi_6|` of the last state of every steady run is stored (a melted start must stay fluid).

Nothing here knows a theory: run lengths, modes and methods come from the caller's
:class:`MapPoint` (``shearband stability-map`` plans them from the theory's rates).
Units: rates in :math:`1/(2d/U)`, times in :math:`2d/U`, :math:`k` in :math:`1/d`,
temperatures :math:`\langle |V|^2 \rangle/2` in :math:`U^2/4`, pressures
:math:`(P_{xx} + P_{yy})/2` in :math:`m (U/2)^2/d^2`.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..modes.dispersion_fit import error_criterion
from ..modes.series import SERIES_NAME

logger = logging.getLogger(__name__)

__all__ = [
    "MapPoint",
    "analyse_point",
    "combine_sets",
    "error_criterion",
    "measure_points",
    "point_runs",
    "run_map_run",
]

#: Observables every map run records.
MAP_OBSERVABLES: tuple[str, ...] = (SERIES_NAME, "temperature", "pressure_tensor")
#: Seeds of set ``s`` start at ``seed + SET_STRIDE * s`` (disjoint for < 10^4 runs).
SET_STRIDE = 10_000


@dataclass(frozen=True)
class MapPoint:
    r"""One box of the map and how to measure it (paper units).

    Attributes
    ----------
    restitution, area_fraction, box_length : float
        :math:`e`, the realised :math:`\nu_0 = N \pi / (4 L^2)` and :math:`L` (in :math:`d`).
    n : int
        Number of disks.
    k_n, eta_n : float
        Contact law.
    modes : tuple of int
        Modes measured.
    methods : dict
        Mode -> ``"fluctuation"`` or ``"seeded"`` (seeded only for mode 1).
    steady_time : float
        Length of each steady run (:math:`2d/U`, the discarded start included); 0: none.
    discard : float
        Start of the steady runs dropped (:math:`2d/U`).
    seeded_time : float
        Length of each seeded replica (:math:`2d/U`); 0: none.
    replicas : int
        Seeded replicas per set.
    amplitude : float
        Seeded layer amplitude :math:`a` (of :math:`\delta\nu`).
    observables_every : int
        Steps between samples.
    seed : int
        First seed (set ``s`` uses :math:`\text{seed} + 10000 s + \ldots`).
    sets : int
        Independent seed sets (2).
    start : str
        ``"random"`` or ``"dense"`` (melted lattice) for the steady runs.
    target_err : dict
        Mode -> error target (:math:`1/(2d/U)`), stored with the results.
    plan : dict
        Free-form planning notes (predicted errors, costs), stored with the results.
    """

    restitution: float
    area_fraction: float
    box_length: float
    n: int
    k_n: float
    eta_n: float
    modes: tuple[int, ...]
    methods: dict[int, str]
    steady_time: float
    discard: float
    seeded_time: float
    replicas: int
    amplitude: float
    observables_every: int
    seed: int = 0
    sets: int = 2
    start: str = "random"
    target_err: dict[int, float] = field(default_factory=dict)
    plan: dict[str, Any] = field(default_factory=dict)

    @property
    def key(self) -> str:
        """Directory name of the point: ``e0.9054_nu0.4500_L60``."""
        return f"e{self.restitution:.4f}_nu{self.area_fraction:.4f}_L{self.box_length:g}"

    def spec(self) -> dict[str, Any]:
        """What fixes the measurement (compared on resume); JSON values."""
        d = asdict(self)
        d.pop("plan")
        d["modes"] = list(self.modes)
        d["methods"] = {str(k): v for k, v in self.methods.items()}
        d["target_err"] = {str(k): v for k, v in self.target_err.items()}
        return d

    def cost(self) -> float:
        r"""Particle-time of all runs, both sets (:math:`N \times 2d/U`)."""
        steady = 2 * self.steady_time if self.steady_time > 0 else 0.0
        seeded = self.replicas * self.seeded_time if self.seeded_time > 0 else 0.0
        return self.sets * self.n * (steady + seeded)


def point_runs(point: MapPoint, workdir: str | Path) -> list[dict[str, Any]]:
    """The run specs (dicts for :func:`run_map_run`) of a point, both seed sets.

    Parameters
    ----------
    point : MapPoint
        The planned point.
    workdir : str or pathlib.Path
        Work directory of the map (the runs go to ``workdir/<point key>/``).

    Returns
    -------
    list of dict
        One spec per DEM run: the steady pairs and the seeded replicas of every seed set.
    """
    pdir = Path(workdir) / point.key
    common = dict(
        n=point.n, box_length=point.box_length, k_n=point.k_n, eta_n=point.eta_n,
        observables_every=point.observables_every,
    )  # fmt: skip
    runs = []

    def add(s: int, kind: str, r: int, until_t: float, seed: int, start: str, **extra: Any):
        path = str(pdir / f"set{s}_{kind}{r}.h5")
        spec = dict(common, until_t=until_t, seed=seed, path=path, kind=kind, set=s)
        runs.append(dict(spec, start=start, profile=None, **extra))

    for s in range(point.sets):
        base = point.seed + SET_STRIDE * s
        if point.steady_time > 0:
            for r in range(2):
                add(s, "steady", r, point.steady_time, base + 1000 + r, point.start)
        if point.seeded_time > 0:
            for r in range(point.replicas):
                add(
                    s, "seeded", r, point.seeded_time, base + 100 + r, "profile",
                    amplitude=point.amplitude,
                )  # fmt: skip
    return runs


def _done_path(path: str | Path) -> Path:
    return Path(str(path) + ".done.json")


def _simulation(spec: dict[str, Any]) -> Any:
    from ..dem import Simulation  # deferred: keeps the import of this module light
    from ..dem.dense_start import dense_state  # deferred: keeps the import of this module light
    from ..dem.initial import LayerProfile, profile_state  # deferred
    from ..params import ContactLaw, ShearBox  # deferred: keeps the import of this module light

    box = ShearBox(int(spec["n"]), box_length=float(spec["box_length"]))
    law = ContactLaw(k_n=spec["k_n"], eta_n=spec["eta_n"])
    start = spec.get("start", "random")
    if start == "random":
        return Simulation(box, law, seed=int(spec["seed"]), threads=1)
    if start == "dense":
        pos, vel = dense_state(box.n, box.box_length, int(spec["seed"]))
    elif start == "profile":
        prof = LayerProfile.from_dict(spec["profile"])
        pos, vel = profile_state(box.n, box.box_length, int(spec["seed"]), prof)
    else:
        raise ValueError(f"start = {start!r} is not one of 'random', 'dense', 'profile'")
    return Simulation.from_state(box, pos, vel, law, threads=1)


def run_map_run(spec: dict[str, Any]) -> dict[str, Any]:
    r"""Run one map run to its end (the task of :func:`measure_points`), or re-use it.

    A finished run (its ``.done.json`` present) is not run again.  Returns ``path``,
    ``cpu_seconds``, ``wall_seconds``, ``steps``, ``psi6_end`` (:math:`\lvert \psi_6\rvert` of the
    last state), ``reused``.
    """
    from ..dem.dense_start import hexatic_order  # deferred: keeps the import of this module light
    from ..io import read_json, write_json  # deferred: keeps the import of this module light

    done = _done_path(spec["path"])
    if done.exists() and Path(spec["path"]).exists():
        out = dict(read_json(done, "map run record"))
        out["reused"] = True
        return out
    w0, c0 = time.perf_counter(), time.process_time()
    sim = _simulation(spec)
    path = Path(spec["path"])
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.exists():
        path.unlink()  # a run killed before it finished: start it again
    for stale in path.parent.glob(f".{path.stem}.partial-*{path.suffix}"):
        stale.unlink()  # the partial file a killed run left behind
    sim.run(
        until_t=float(spec["until_t"]),
        path=path,
        progress=False,
        observables_every=int(spec["observables_every"]),
        observables=list(MAP_OBSERVABLES),
    )
    out = {
        "path": str(path),
        "kind": spec["kind"],
        "set": int(spec["set"]),
        "seed": int(spec["seed"]),
        "start": spec.get("start", "random"),
        "steps": int(sim.step),
        "cpu_seconds": time.process_time() - c0,
        "wall_seconds": time.perf_counter() - w0,
        "psi6_end": hexatic_order(sim.frame().positions, float(spec["box_length"])),
    }
    write_json(done, out)
    out["reused"] = False
    return out


def _steady_observables(paths: Sequence[str], discard: float) -> dict[str, float | None]:
    """Mean temperature and pressure after ``discard``, with the spread of the runs."""
    from ..io import open_trajectory  # deferred: keeps the import of this module light

    temps, press = [], []
    for p in paths:
        with open_trajectory(p) as tr:
            t = tr.observable("temperature")
            m = t.time >= t.time[0] + discard
            temps.append(float(np.mean(t.value[m])))
            pt = tr.observable("pressure_tensor")
            mp = pt.time >= pt.time[0] + discard
            v = np.asarray(pt.value[mp])
            press.append(float(np.mean(0.5 * (v[:, 0, 0] + v[:, 1, 1]))))
    if not temps:
        return {"temperature": None, "temperature_err": None, "pressure": None,
                "pressure_err": None}  # fmt: skip
    k = len(temps)
    se = lambda a: float(np.std(a, ddof=1) / math.sqrt(k)) if k > 1 else None  # noqa: E731
    return {
        "temperature": float(np.mean(temps)),
        "temperature_err": se(temps),
        "pressure": float(np.mean(press)),
        "pressure_err": se(press),
    }


def combine_sets(
    rates: Sequence[float], errs: Sequence[float], replicas: Sequence[int] | None = None
) -> dict[str, Any]:
    r"""Mean of independent seed sets with the per-replica scatter pooled, and their agreement.

    One set's error is an estimate with few degrees of freedom (a jackknife over :math:`R`
    replicas has :math:`R - 1`): a set whose replicas happen to agree gets an error several
    times too small and dominates an inverse-variance mean.  The scatter per replica belongs
    to the point, not to the set, so it is pooled over the sets
    (:func:`shearband.modes.seed_sets.pooled_errors`) and the sets are combined and compared
    with the pooled errors :math:`\sigma_i`.

    Parameters
    ----------
    rates : sequence of float
        The estimates :math:`r_i` (rates in :math:`1/(2d/U)`).
    errs : sequence of float
        Their own standard errors :math:`e_i > 0`, in the unit of ``rates``.
    replicas : sequence of int, optional
        Replicas per set (:math:`R_i \ge 2`, seeded sets); without it the sets are taken to
        have the same design and :math:`\sigma_i = \sqrt{\overline{e_i^2}}`.

    Returns
    -------
    dict
        ``rate`` (:math:`\bar r = \sum_i w_i r_i / \sum_i w_i`, :math:`w_i = \sigma_i^{-2}`),
        ``err`` (:math:`1/\sqrt{\sum_i w_i}`), ``chi2`` (:math:`\sum_i w_i (r_i - \bar r)^2`),
        ``set_errs_pooled`` (the :math:`\sigma_i`), ``chi2_own`` (the same :math:`\chi^2`
        with the own errors :math:`e_i`) and, for two sets, ``difference_sigma``
        (:math:`|r_1 - r_2| / \sqrt{\sigma_1^2 + \sigma_2^2}`) and ``difference_sigma_own``
        (with the :math:`e_i`).

    Raises
    ------
    ValueError
        If the sequences are empty, of different lengths, an error is not positive, or a
        replica count is below 2.
    """
    from ..modes.seed_sets import pooled_errors  # deferred: keeps the import of this module light

    r = np.asarray(rates, dtype=float)
    e = np.asarray(errs, dtype=float)
    if r.size == 0 or r.shape != e.shape or not (e > 0).all():
        raise ValueError("rates and errs must be non-empty, of one length, errs > 0")
    p = pooled_errors(e, replicas)

    def mean_chi2(sig: np.ndarray) -> tuple[float, float, float]:
        w = 1.0 / sig**2
        mean = float((w * r).sum() / w.sum())
        return mean, float(1.0 / math.sqrt(w.sum())), float((w * (r - mean) ** 2).sum())

    mean, err, chi2 = mean_chi2(p)
    out: dict[str, Any] = {"rate": mean, "err": err, "chi2": chi2,
                           "set_errs_pooled": [float(x) for x in p],
                           "chi2_own": mean_chi2(e)[2]}  # fmt: skip
    if r.size == 2:
        out["difference_sigma"] = float(abs(r[0] - r[1]) / math.hypot(p[0], p[1]))
        out["difference_sigma_own"] = float(abs(r[0] - r[1]) / math.hypot(e[0], e[1]))
    return out


def analyse_point(
    point: MapPoint, runs: Sequence[dict[str, Any]], seeded_temperature: float | None = None
) -> dict[str, Any]:
    r"""Slow-branch rates of every mode of a point from its finished runs (module docstring).

    The point document holds ``spec``, ``key``, ``records`` (one per mode: ``mode``,
    ``k``, ``branch`` ``"slow"``, ``method``, ``rate_re``, ``rate_re_err``, ``set_rates``,
    ``set_errs`` (each set's own printed error; seeded: the jackknife floored at the Fisher
    error, :func:`shearband.modes.fit_seeded`), ``set_errs_jackknife`` (the jackknife alone;
    the fluctuation estimator's own error), ``set_errs_pooled`` and ``set_difference_sigma``
    (:func:`combine_sets`: the per-replica scatter pooled over the sets),
    ``set_difference_sigma_own``, ``target_err`` (planned), ``criterion_met``
    (the combined error within :func:`error_criterion` of the measured rate), ``flags``),
    ``all_estimates`` (every branch of every set), the measured ``temperature`` and
    ``pressure``, ``psi6_end`` (largest over the steady runs) and ``cpu_seconds``.

    Parameters
    ----------
    point : MapPoint
        The planned point (modes, methods, seed sets).
    runs : sequence of dict
        The records of its finished runs (:func:`run_map_run`: ``set``, ``kind``, ``path``, ...).
    seeded_temperature : float, optional
        Temperature :math:`\theta` of the seeded runs' initial layer (the pilot run's), in
        :math:`U^2/4`; stored in the document as ``seeded_base_temperature``.
    """
    from ..compare.measured_spectrum import analyse  # deferred: loads the theory
    from ..modes.ensemble import load_runs  # deferred: keeps the import of this module light

    per_set: dict[int, dict[int, Any]] = {}
    all_est = []
    refused: list[str] = []
    for s in range(point.sets):
        mine = [r for r in runs if r["set"] == s]
        steady_paths = [r["path"] for r in mine if r["kind"] == "steady"]
        seeded_paths = [r["path"] for r in mine if r["kind"] == "seeded"]
        steady = load_runs(steady_paths, modes=max(point.modes)) if steady_paths else []
        seeded = {point.amplitude: load_runs(seeded_paths, modes=1)} if seeded_paths else {}
        picked: dict[int, Any] = {}
        try:
            res = analyse(steady, seeded, modes=max(point.modes), discard=point.discard)
        except ValueError as exc:  # too little data for an estimator: recorded, not fatal
            logger.warning("point %s, set %d: %s", point.key, s, exc)
            refused.append(f"set {s}: {exc}")
            res = {"estimates": []}
        for mode, est, amp in res["estimates"]:
            method = "seeded" if amp is not None else "fluctuation"
            all_est.append({
                "set": s, "mode": int(mode), "method": method, "branch": est.name,
                "rate_re": float(est.rate.value), "rate_re_err": float(est.rate.err),
                "rate_im": float(abs(est.frequency.value)), "rate_im_err": float(est.frequency.err),
                "flags": list(est.flags),
                **{f"rate_re_err_{k}": float(a) for k, a, _ in est.error_parts},
            })  # fmt: skip
            if est.name == "slow" and point.methods.get(int(mode)) == method:
                picked[int(mode)] = est
        per_set[s] = picked
    records = []
    for n in point.modes:
        ests = [per_set[s].get(n) for s in range(point.sets)]
        rec: dict[str, Any] = {
            "restitution": point.restitution,
            "area_fraction": point.area_fraction,
            "box_length": point.box_length,
            "mode": int(n),
            "k": 2.0 * math.pi * n / point.box_length,
            "branch": "slow",
            "method": point.methods[n],
            "target_err": point.target_err.get(n),
        }
        ok = [e for e in ests if e is not None and e.rate.err > 0]
        if not ok:
            rec.update(rate_re=None, rate_re_err=None, set_rates=[], set_errs=[],
                       set_errs_pooled=[], set_errs_jackknife=[], set_difference_sigma=None,
                       set_difference_sigma_own=None, criterion_met=False,
                       flags=["no_slow_branch"])  # fmt: skip
            records.append(rec)
            continue
        reps = [e.rate.n_replicas for e in ok]
        seeded_reps = None if point.methods[n] != "seeded" or None in reps else reps
        comb = combine_sets([e.rate.value for e in ok], [e.rate.err for e in ok], seeded_reps)
        flags = sorted({f for e in ok for f in e.flags})
        if len(ok) < point.sets:
            flags.append("missing_set")
        rec.update(
            rate_re=comb["rate"],
            rate_re_err=comb["err"],
            set_rates=[float(e.rate.value) for e in ok],
            set_errs=[float(e.rate.err) for e in ok],
            set_errs_jackknife=[
                float(dict((k, a) for k, a, _ in e.error_parts).get("jackknife", e.rate.err))
                for e in ok
            ],
            set_errs_pooled=comb["set_errs_pooled"],
            set_difference_sigma=comb.get("difference_sigma"),
            set_difference_sigma_own=comb.get("difference_sigma_own"),
            criterion_met=bool(comb["err"] <= error_criterion(comb["rate"])),
            flags=flags,
        )
        records.append(rec)
    steady_paths = [r["path"] for r in runs if r["kind"] == "steady"]
    obs = _steady_observables(steady_paths, point.discard)
    psi = [
        float(r["psi6_end"])
        for r in runs
        if r["kind"] == "steady" and r.get("psi6_end") is not None
    ]
    for rec in records:
        rec["temperature"] = obs["temperature"]
        rec["pressure"] = obs["pressure"]
    return {
        "key": point.key,
        "spec": point.spec(),
        "plan": point.plan,
        "records": records,
        "all_estimates": all_est,
        "refused": refused,
        **obs,
        "seeded_base_temperature": seeded_temperature,
        "psi6_end_max": max(psi) if psi else None,
        "cpu_seconds": float(sum(r["cpu_seconds"] for r in runs)),
        "wall_seconds_runs": float(sum(r["wall_seconds"] for r in runs)),
        "runs": len(runs),
    }


def _pilot_temperature(point: MapPoint, pdir: Path) -> float:
    """The DEM's own steady temperature for seeded starts (cached in the point's dir)."""
    from ..io import read_json, write_json  # deferred: keeps the import of this module light
    from ..modes.ensemble import steady_temperature  # deferred

    path = pdir / "pilot.json"
    if path.exists():
        return float(read_json(path, "pilot record")["temperature"])
    c0 = time.process_time()
    temp = steady_temperature(point.n, point.box_length, point.k_n, point.eta_n,
                              seed=point.seed + 999)  # fmt: skip
    write_json(path, {"temperature": temp, "cpu_seconds": time.process_time() - c0})
    return temp


def measure_points(
    points: Sequence[MapPoint],
    workdir: str | Path,
    *,
    workers: int | None = None,
    dask: Any = None,
    progress: bool = True,
    report: Any = None,
) -> list[dict[str, Any]]:
    """Measure (or re-use) every point.

    Finished points (``WORK/<key>/point.json`` with the same ``spec``) are read back; the
    runs of every other point go to :func:`shearband.sweep.map_tasks` (longest first), point
    by point, each re-using its own finished runs; a point's document is stored as soon as
    its runs have finished.  ``report(doc)`` is called for every point
    as it is stored (e.g. to print its cost).

    Parameters
    ----------
    points : sequence of MapPoint
        The planned points.
    workdir : str or pathlib.Path
        Work directory (``WORK/<key>/`` per point, created if missing).
    workers : int, optional
        Local worker processes (default: all cores).
    dask : str or distributed.Client, optional
        Run the DEM runs on that Dask cluster instead.
    progress : bool
        A progress bar over the runs.
    report : callable, optional
        Called with every point document as it is stored.

    Returns
    -------
    list of dict
        The point documents (:func:`analyse_point`), in the order of ``points``.
    """
    from ..dem.initial import LayerProfile  # deferred: keeps the import of this module light
    from ..farm import map_tasks  # deferred: keeps the import of this module light
    from ..io import read_json, write_json  # deferred: keeps the import of this module light

    work = Path(workdir)
    work.mkdir(parents=True, exist_ok=True)
    docs: dict[str, dict[str, Any]] = {}
    todo: list[MapPoint] = []
    for p in points:
        f = work / p.key / "point.json"
        if f.exists():
            doc = read_json(f, "map point")
            if doc.get("spec") == p.spec():
                doc["reused"] = True
                docs[p.key] = doc
                if report is not None:
                    report(doc)
                continue
            logger.info("point %s: spec changed, measuring it again", p.key)
        todo.append(p)
    from tqdm.auto import tqdm  # deferred: keeps the import of this module light

    bar = tqdm(total=len(todo), desc="map points", unit="point", disable=not progress)
    try:
        for p in todo:
            pdir = work / p.key
            pdir.mkdir(parents=True, exist_ok=True)
            specs = point_runs(p, work)
            temp = None
            if any(s["kind"] == "seeded" for s in specs):
                temp = _pilot_temperature(p, pdir)
                prof = LayerProfile(1, p.amplitude, 0.0, 0.0, 0.0, temp).to_dict()
                for s in specs:
                    if s["kind"] == "seeded":
                        s["profile"] = prof
            runs = map_tasks(
                "shearband.stability.measure:run_map_run",
                [(s,) for s in specs],
                workers=workers,
                dask=dask,
                progress=progress,
                desc=f"runs of {p.key}",
                unit="run",
                costs=[s["until_t"] * s["n"] for s in specs],
            )
            doc = analyse_point(p, runs, temp)
            write_json(pdir / "point.json", doc)
            doc["reused"] = False
            docs[p.key] = doc
            bar.update()
            if report is not None:
                report(doc)
    finally:
        bar.close()
    return [docs[p.key] for p in points]
