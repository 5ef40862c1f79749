"""``shearband stability-map``: the layering stability map ``sigma(k; nu_0, e)`` of the DEM.

Plans every (``e``, ``nu_0``, ``L``) point from the theory's slow rates (run lengths, the
cheaper estimator per mode, the seeded layer amplitude the insertion allows), measures them
resumably (:func:`shearband.modes.stability_map.measure_points`), fits the small-``k`` form
``s(k) = -D_eff k^2 - B k^4`` per (``nu_0``, ``e``)
(:func:`shearband.modes.dispersion_fit.fit_dispersion`) and writes the map JSON with the
theory beside every number (:mod:`shearband.compare.stability_map`).  Like
:mod:`shearband.modes.commands`, this command module is where the measurement and the
theory meet; heavy imports are inside the functions.
"""

from __future__ import annotations

import argparse
import logging
import math
import os
import time
from pathlib import Path
from typing import Any

logger = logging.getLogger(__name__)

#: Relative error of a fluctuation estimate times sqrt(decay times of both steady runs),
#: and of a seeded one (a = 0.3, all replicas pooled): from the runs of docs/spectrum.md
#: (n = 1 slow at nu_0 = 0.18 and 0.30: 1.37-1.47 and 0.22-0.38).
C_FLUCTUATION = 1.5
C_SEEDED = 0.4
#: Decay times of each steady run at least (plateau and blocks), of each seeded replica.
STEADY_MIN_DECAYS = 15.0
SEEDED_DECAYS = 3.0
#: Caps (2d/U) and replica bounds.
MAX_STEADY_T = 200_000.0
MAX_SEEDED_T = 40_000.0
MIN_REPLICAS, MAX_REPLICAS = 4, 32
#: The DEM's slow rates are planned as this fraction of the faster theory option's |rate|
#: (the DEM measured 0.4-0.7 times the printed rate at e = 0.905, nu_0 <= 0.45).
DEFAULT_RATE_SCALE = 0.5
#: Largest k (1/d) of the small-k fit (the theory's slow branch follows the two/three-term
#: form to the map's error target up to about there; tests/modes/test_stability_map_fit.py).
DEFAULT_FIT_K_MAX = 0.11
#: Single-core DEM speed (particle-steps per CPU-second) against nu_0, measured on the shared
#: machine of the development (L = 60; the contact count grows with density).
SPEED_NU = (0.30, 0.45, 0.60)
SPEED_PSTEPS = (3.4e8, 2.2e8, 1.4e8)
#: Sampling interval of the mode sums (2d/U), as ``shearband spectrum``.
SAMPLE_INTERVAL = 5.0


def _floats(text: str) -> list[float]:
    try:
        return [float(v) for v in text.split(",") if v.strip()]
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got {text!r}") from exc


def parse_range(text: str) -> list[float]:
    """``"0.40:0.60:5"`` (start:stop:count, both ends included) or ``"0.4,0.5"``."""
    if ":" in text:
        parts = text.split(":")
        if len(parts) != 3:
            raise argparse.ArgumentTypeError(f"expected START:STOP:COUNT, got {text!r}")
        try:
            a, b, n = float(parts[0]), float(parts[1]), int(parts[2])
        except ValueError as exc:
            raise argparse.ArgumentTypeError(f"expected START:STOP:COUNT, got {text!r}") from exc
        if n < 1:
            raise argparse.ArgumentTypeError(f"COUNT {n} is outside the valid range [1, inf)")
        return [a] if n == 1 else [a + (b - a) * i / (n - 1) for i in range(n)]
    return _floats(text)


def register(subparsers: Any) -> None:
    """Add the ``stability-map`` command."""
    p = subparsers.add_parser(
        "stability-map",
        help="measure the DEM's layering stability map sigma(k; nu_0, e) and D_eff",
        description="Per (e, nu_0, L): the slow-branch rates of the layering modes "
        "(n = 1..4 at L = 60, 1..2 at L = 120, 1 at L = 240), each from two independent "
        "seed sets with the cheaper estimator; then the fit s(k) = -D_eff k^2 - B k^4 per "
        "(nu_0, e), the onset where D_eff crosses zero and the smallest banding box, with "
        "the theory beside every number. Resumable: finished points and runs in --work "
        "are re-used. Rates in 1/(2d/U); docs/stability_map.md.",
    )
    p.add_argument("--restitutions", type=_floats, required=True, help="e values, e.g. 0.905,0.8")
    p.add_argument(
        "--area-fractions", type=parse_range, required=True,
        help="nu_0 values: START:STOP:COUNT or a comma list",
    )  # fmt: skip
    p.add_argument("--box-lengths", type=_floats, default=[60.0, 120.0], help="L values (d)")
    p.add_argument(
        "--extend-box", type=float, default=240.0,
        help="box added at a (nu_0, e) whose largest box's n = 1 rate is within two errors "
        "of zero (0: never)",
    )  # fmt: skip
    p.add_argument("--out", required=True, metavar="MAP.json", help="output JSON file")
    p.add_argument("--plot", help="D_eff figure (PNG)")
    p.add_argument("--work", help="work directory (default: OUT without .json + '.work')")
    p.add_argument("--workers", type=int, help="local worker processes (default: cores)")
    p.add_argument("--dask", help="Dask scheduler address (runs on that cluster)")
    p.add_argument("--plan", action="store_true", help="print the work and CPU estimate only")
    p.add_argument("--seed", type=int, default=0, help="first seed")
    p.add_argument(
        "--rate-scale", type=float, default=DEFAULT_RATE_SCALE,
        help="plan the DEM's rates as this fraction of the faster theory's",
    )  # fmt: skip
    p.add_argument("--fit-k-max", type=float, default=DEFAULT_FIT_K_MAX, help="fit k <= this (1/d)")
    p.add_argument("--max-steady-time", type=float, default=MAX_STEADY_T, help="cap (2d/U)")
    p.add_argument("--max-seeded-time", type=float, default=MAX_SEEDED_T, help="cap (2d/U)")
    p.add_argument(
        "--max-replicas", type=int, default=MAX_REPLICAS, help="cap of seeded replicas per set"
    )
    p.add_argument("--modes", type=int, help="highest mode at every L (default: by L)")
    p.add_argument("--force", action="store_true", help="replace existing outputs")
    p.add_argument("--no-progress", action="store_true")
    p.set_defaults(func=stability_map_command)


# ------------------------------------------------------------------------------- planning
def modes_for_box(box_length: float, highest: int | None = None) -> tuple[int, ...]:
    """Modes measured in a box: ``1..min(4, round(240/L))`` (4 at 60, 2 at 120, 1 at 240)."""
    top = highest if highest is not None else max(1, min(4, round(240.0 / box_length)))
    return tuple(range(1, top + 1))


def particle_steps_per_second(area_fraction: float) -> float:
    """Planned single-core DEM speed at ``nu_0`` (:data:`SPEED_PSTEPS`)."""
    import numpy as np

    return float(np.interp(area_fraction, SPEED_NU, SPEED_PSTEPS))


def plan_point(
    restitution: float,
    area_fraction: float,
    box_length: float,
    *,
    seed: int = 0,
    rate_scale: float = DEFAULT_RATE_SCALE,
    max_steady_time: float = MAX_STEADY_T,
    max_seeded_time: float = MAX_SEEDED_T,
    highest_mode: int | None = None,
    max_replicas: int = MAX_REPLICAS,
) -> Any:
    """The :class:`~shearband.modes.stability_map.MapPoint` of one box, planned (module
    docstring): for each mode the steady length that reaches the error target
    ``max(10 %, 3e-6)`` with the fluctuation estimator; for ``n = 1`` the seeded ensemble
    instead when it is cheaper and a layer fits under the insertion limit."""
    from ..compare.stability_map import rate_error_target, theory_slow_rates
    from ..dem.initial import MAX_INSERTION_FRACTION
    from ..params import ContactLaw, ShearBox
    from .stability_map import MapPoint

    L = float(box_length)
    n = max(2, int(round(area_fraction * L * L * 4.0 / math.pi)))
    box = ShearBox(n, box_length=L)
    law = ContactLaw.from_restitution(restitution)
    modes = modes_for_box(L, highest_mode)
    th = theory_slow_rates(box.nu0, law.restitution, L, modes)
    rate = {m: rate_scale * max(abs(th["paper"][m]), abs(th["enskog"][m]), 1e-9) for m in modes}
    target = {m: rate_error_target(rate[m]) for m in modes}

    def steady_need(m: int) -> float:
        # C^2 |r| / err^2 of both runs pooled -> per run, at least STEADY_MIN_DECAYS
        return max(0.5 * C_FLUCTUATION**2 * rate[m] / target[m] ** 2, STEADY_MIN_DECAYS / rate[m])

    def fluct_err(m: int, t_run: float) -> float:
        # outside the calibrated regime (runs shorter than their decay-time minimum) the
        # error grows faster than the square root: penalised by the missing fraction
        short = max(1.0, math.sqrt(STEADY_MIN_DECAYS / (rate[m] * t_run)))
        return short * C_FLUCTUATION * math.sqrt(rate[m] / (2 * t_run))

    def seeded_err(amp: float, reps: int, t_rep: float) -> float:
        short = max(1.0, SEEDED_DECAYS / (rate[1] * t_rep))
        return short * C_SEEDED * 0.3 / amp * math.sqrt(rate[1] / (reps * t_rep))

    # option F: every mode from the steady runs
    t_f = min(max(steady_need(m) for m in modes), max_steady_time)
    err_f, cost_f = fluct_err(1, t_f), 2 * t_f
    # option S: n = 1 from a seeded ensemble (if a layer fits), the others from steady runs
    amp = min(0.3, 0.95 * (MAX_INSERTION_FRACTION / box.nu0 - 1.0))
    rest = [steady_need(m) for m in modes if m != 1]
    t_s = min(max(rest), max_steady_time) if rest else 0.0
    use_seeded = False
    if amp >= 0.05:
        t_rep = min(SEEDED_DECAYS / rate[1], max_seeded_time)
        one = seeded_err(amp, 1, t_rep)
        reps = min(max(math.ceil((one / target[1]) ** 2), MIN_REPLICAS), max_replicas)
        err_s, cost_s = seeded_err(amp, reps, t_rep), 2 * t_s + reps * t_rep
        ok_f, ok_s = err_f <= target[1], err_s <= target[1]
        use_seeded = (cost_s < cost_f) if ok_f == ok_s and ok_f else (ok_s and not ok_f)
        if not ok_f and not ok_s:
            use_seeded = err_s < err_f
    methods = {m: "fluctuation" for m in modes}
    seeded_time, replicas = 0.0, 0
    if use_seeded:
        methods[1] = "seeded"
        seeded_time, replicas = t_rep, reps
    fl = [m for m in modes if methods[m] == "fluctuation"]
    t_run = (t_s if use_seeded else t_f) if fl else 0.0
    slowest = min(rate[m] for m in fl) if fl else rate[1]
    discard = min(1.0 / slowest, 0.2 * t_run) if fl else 0.0
    steady_time = t_run + discard if fl else 0.0
    predicted = {
        m: fluct_err(m, t_run)
        if methods[m] == "fluctuation"
        else seeded_err(amp, replicas, seeded_time)
        for m in modes
    }
    dt = law.default_time_step()
    every = max(1, int(round(SAMPLE_INTERVAL / dt)))
    start = "dense" if box.nu0 > MAX_INSERTION_FRACTION else "random"
    point = MapPoint(
        restitution=float(law.restitution),
        area_fraction=float(box.nu0),
        box_length=L,
        n=n,
        k_n=float(law.k_n),
        eta_n=float(law.eta_n),
        modes=modes,
        methods=methods,
        steady_time=float(steady_time),
        discard=float(discard),
        seeded_time=float(seeded_time),
        replicas=int(replicas),
        amplitude=float(amp) if methods[1] == "seeded" else 0.0,
        observables_every=every,
        seed=int(seed),
        start=start,
        target_err={m: float(target[m]) for m in modes},
    )
    cpu = point.cost() / dt / particle_steps_per_second(box.nu0)
    plan = {
        "planned_rate": {str(m): rate[m] for m in modes},
        "predicted_err": {str(m): predicted[m] for m in modes},
        "criterion_expected": {str(m): bool(predicted[m] <= target[m] * 1.0001) for m in modes},
        "cpu_seconds_estimate": cpu,
        "rate_scale": rate_scale,
    }
    return MapPoint(**{**point.__dict__, "plan": plan})


def plan_map(args: argparse.Namespace, box_lengths: list[float] | None = None) -> list[Any]:
    """Every point of the map's first stage (the given boxes), in (e, nu_0, L) order."""
    points = []
    i = 0
    for e in args.restitutions:
        for nu in args.area_fractions:
            for L in box_lengths or args.box_lengths:
                points.append(
                    plan_point(
                        e,
                        nu,
                        L,
                        seed=args.seed + 100_000 * i,
                        rate_scale=args.rate_scale,
                        max_steady_time=args.max_steady_time,
                        max_seeded_time=args.max_seeded_time,
                        highest_mode=args.modes,
                        max_replicas=args.max_replicas,
                    )  # fmt: skip
                )
                i += 1
    return points


def plan_table(points: list[Any]) -> str:
    """Markdown table of the planned work (``--plan``)."""
    head = (
        "| e | nu_0 | L | N | start | modes: method | steady (2d/U) x 2 | seeded R x T | "
        "pred. err / target (n = 1) | CPU est. (h) |\n|---|---|---|---|---|---|---|---|---|---|\n"
    )
    rows = []
    for p in points:
        meth = ", ".join(f"{m}: {p.methods[m][:5]}" for m in p.modes)
        pe, tg = p.plan["predicted_err"]["1"], p.target_err[1]
        rows.append(
            f"| {p.restitution:.3f} | {p.area_fraction:.4f} | {p.box_length:g} | {p.n} | "
            f"{p.start} | {meth} | {p.steady_time:.4g} | "
            f"{p.replicas} x {p.seeded_time:.4g} | {pe:.2e} / {tg:.2e} | "
            f"{p.plan['cpu_seconds_estimate'] / 3600:.2f} |"
        )
    return head + "\n".join(rows) + "\n"


# ------------------------------------------------------------------------------- results
def map_records(docs: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The map's records: measured slow rates with the theory and the base state beside."""
    from ..compare.stability_map import base_state, theory_slow_rates

    out = []
    for doc in docs:
        recs = doc["records"]
        if not recs:
            continue
        r0 = recs[0]
        nu, e, L = r0["area_fraction"], r0["restitution"], r0["box_length"]
        th = theory_slow_rates(nu, e, L, [r["mode"] for r in recs])
        bs = base_state(nu, e, L)
        for r in recs:
            rec = dict(r)
            rec["theory_paper_re"] = th["paper"][r["mode"]]
            rec["theory_enskog_re"] = th["enskog"][r["mode"]]
            rec["temperature_err"] = doc.get("temperature_err")
            rec["pressure_err"] = doc.get("pressure_err")
            rec.update(bs)
            rec["start"] = doc["spec"]["start"]
            rec["psi6_end_max"] = doc.get("psi6_end_max")
            rec["point_cpu_seconds"] = doc["cpu_seconds"]
            out.append(rec)
    return out


def map_fits(
    records: list[dict[str, Any]], k_max: float, theory_points: bool = True
) -> list[dict[str, Any]]:
    """One fit per (``nu_0``, ``e``): the DEM's ``D_eff``, ``B`` with the theory's beside."""
    from ..compare.stability_map import DISSIPATIONS, theory_map_fit, theory_small_k
    from .dispersion_fit import banding_box, fit_dispersion

    groups: dict[tuple[float, float], list[dict[str, Any]]] = {}
    for r in records:
        key = (round(r["restitution"], 6), round(r["area_fraction"], 3))
        groups.setdefault(key, []).append(r)
    fits = []
    for (e, _), recs in sorted(groups.items()):
        nu = float(sum(r["area_fraction"] for r in recs) / len(recs))
        use = [
            r for r in recs
            if r["rate_re"] is not None and r["k"] <= k_max * (1 + 1e-9) and r["rate_re_err"] > 0
        ]  # fmt: skip
        fit: dict[str, Any] = {
            "restitution": e, "area_fraction": nu, "k_max": k_max,
            "points": [[r["box_length"], r["mode"]] for r in use],
            "units": "s(k) = rate / eps (eps = 2d/L): d_eff in d^2, b4 in d^4 (x shear rate)",
        }  # fmt: skip
        for d in DISSIPATIONS:
            exact = theory_small_k(nu, e, d)
            fit[f"theory_{d}_d_eff"] = exact["d_eff"]
            fit[f"theory_{d}_b4"] = exact["b4"]
            fit[f"theory_{d}_l_min"] = exact["l_min"]
        ks = {r["k"] for r in use}
        if len(use) < 2 or len(ks) < 2:
            fit.update(d_eff=None, d_eff_err=None, b4=None, b4_err=None, chi2_dof=None,
                       reason=f"{len(use)} rates at {len(ks)} distinct k <= k_max")  # fmt: skip
            fits.append(fit)
            continue
        eps = [2.0 / r["box_length"] for r in use]
        res = fit_dispersion(
            [r["k"] for r in use],
            [r["rate_re"] / ep for r, ep in zip(use, eps, strict=True)],
            [r["rate_re_err"] / ep for r, ep in zip(use, eps, strict=True)],
        )
        fit.update(res.to_dict())
        box = banding_box(res)
        fit["l_min"] = box.l_min if box else None
        fit["l_min_err"] = box.l_min_err if box else None
        if theory_points:
            pts = [(r["box_length"], r["mode"]) for r in use]
            for d in DISSIPATIONS:
                tf = theory_map_fit(nu, e, d, pts, k_max=k_max)
                fit[f"theory_{d}_map_d_eff"] = tf.d_eff
                fit[f"theory_{d}_map_d_eff_err"] = tf.d_eff_err
        fits.append(fit)
    return fits


def map_onsets(fits: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per ``e``: where the DEM's ``D_eff`` crosses zero (or the bound), the theory's onset."""
    from ..compare.stability_map import DISSIPATIONS, longwave_onset
    from .dispersion_fit import zero_crossing

    out = []
    for e in sorted({f["restitution"] for f in fits}, reverse=True):
        mine = [f for f in fits if f["restitution"] == e and f.get("d_eff") is not None]
        rec: dict[str, Any] = {"restitution": e}
        for d in DISSIPATIONS:
            rec[f"theory_{d}_onset"] = longwave_onset(e, d)
        if mine:
            c = zero_crossing(
                [f["area_fraction"] for f in mine], [f["d_eff"] for f in mine],
                [f["d_eff_err"] for f in mine],
            )  # fmt: skip
            rec.update(onset=c.x0, onset_err=c.x0_err, bracket=c.bracket,
                       significant=c.significant, bound=c.bound)  # fmt: skip
            boxes = [f for f in mine if f.get("l_min") is not None]
            rec["smallest_banding_box"] = (
                min(boxes, key=lambda f: f["l_min"])["l_min"] if boxes else None
            )
        else:
            rec.update(onset=None, onset_err=None, bracket=None, significant=False,
                       bound="no fitted point", smallest_banding_box=None)  # fmt: skip
        out.append(rec)
    return out


def needs_extension(records: list[dict[str, Any]], z: float = 2.0) -> list[tuple[float, float]]:
    """(e, nu_0) whose largest box's ``n = 1`` rate lies within ``z`` errors of zero."""
    best: dict[tuple[float, float], dict[str, Any]] = {}
    for r in records:
        if r["mode"] != 1 or r["rate_re"] is None:
            continue
        key = (r["restitution"], round(r["area_fraction"], 3))
        if key not in best or r["box_length"] > best[key]["box_length"]:
            best[key] = r
    return [k for k, r in best.items() if abs(r["rate_re"]) <= z * r["rate_re_err"]]


# ------------------------------------------------------------------------------- command
def _check_args(args: argparse.Namespace) -> None:
    from ..io import check_output

    if not args.restitutions:
        raise ValueError("--restitutions needs at least one value")
    for e in args.restitutions:
        if not (0 < e < 1):
            raise ValueError(f"--restitutions {e!r} is outside the valid range (0, 1)")
    from ..dem.dense_start import MAX_DENSE_FRACTION

    if not args.area_fractions:
        raise ValueError("--area-fractions needs at least one value")
    for nu in args.area_fractions:
        if not (0 < nu <= MAX_DENSE_FRACTION):
            raise ValueError(
                f"--area-fractions {nu!r} is outside the valid range (0, {MAX_DENSE_FRACTION}]"
            )
    for L in args.box_lengths:
        if not (L >= 10):
            raise ValueError(f"--box-lengths {L!r} is outside the valid range [10, inf)")
    if args.extend_box and not (args.extend_box >= 10):
        raise ValueError(f"--extend-box {args.extend_box!r} is outside the valid range [10, inf)")
    if not (0 < args.rate_scale <= 10):
        raise ValueError(f"--rate-scale {args.rate_scale!r} is outside the valid range (0, 10]")
    if not (args.fit_k_max > 0):
        raise ValueError(f"--fit-k-max {args.fit_k_max!r} is outside the valid range (0, inf)")
    for opt in ("max_steady_time", "max_seeded_time"):
        v = getattr(args, opt)
        if not (v > 100):
            raise ValueError(
                f"--{opt.replace('_', '-')} {v!r} is outside the valid range (100, inf)"
            )
    if not (MIN_REPLICAS <= args.max_replicas <= 256):
        raise ValueError(
            f"--max-replicas {args.max_replicas} is outside the valid range [{MIN_REPLICAS}, 256]"
        )
    if args.modes is not None and not (1 <= args.modes <= 16):
        raise ValueError(f"--modes {args.modes} is outside the valid range [1, 16]")
    if args.seed < 0:
        raise ValueError(f"--seed {args.seed} is outside the valid range [0, inf)")
    if args.workers is not None and args.workers < 1:
        raise ValueError(f"--workers {args.workers} is outside the valid range [1, inf)")
    if not args.plan:
        check_output(args.out, force=args.force, option="--out")
        if args.plot:
            check_output(args.plot, inputs=[args.out], force=args.force, option="--plot")


def _work_dir(args: argparse.Namespace) -> Path:
    if args.work:
        return Path(args.work)
    out = Path(args.out)
    return out.with_name(out.stem + ".work")


def run_map(args: argparse.Namespace) -> dict[str, Any]:
    """Plan, measure (resumably), extend and fit the map; returns the JSON document."""
    from .stability_map import measure_points

    w0 = time.perf_counter()
    work = _work_dir(args)
    progress = not args.no_progress
    total = {"cpu": 0.0, "reused": 0}

    def report(doc: dict[str, Any]) -> None:
        total["cpu"] += doc["cpu_seconds"]
        total["reused"] += bool(doc.get("reused"))
        what = "re-used" if doc.get("reused") else "measured"
        print(f"point {doc['key']}: {what}, CPU {doc['cpu_seconds']:.0f} s", flush=True)

    points = plan_map(args)
    docs = measure_points(points, work, workers=args.workers, dask=args.dask,
                          progress=progress, report=report)  # fmt: skip
    records = map_records(docs)
    extra: list[Any] = []
    if args.extend_box and args.extend_box not in args.box_lengths:
        for e, nu in needs_extension(records):
            extra.append(
                plan_point(
                    e,
                    nu,
                    args.extend_box,
                    seed=args.seed + 900_000 + len(extra),
                    rate_scale=args.rate_scale,
                    max_steady_time=args.max_steady_time,
                    max_seeded_time=args.max_seeded_time,
                    highest_mode=1,
                    max_replicas=args.max_replicas,
                )  # fmt: skip
            )
        if extra:
            docs += measure_points(extra, work, workers=args.workers, dask=args.dask,
                                   progress=progress, report=report)  # fmt: skip
            records = map_records(docs)
    fits = map_fits(records, args.fit_k_max)
    onsets = map_onsets(fits)
    diffs = [
        r["set_difference_sigma"] for r in records if r.get("set_difference_sigma") is not None
    ]
    return {
        "records": records,
        "fits": fits,
        "onsets": onsets,
        "seed_set_consistency": {
            "n": len(diffs),
            "mean_square_difference_sigma": (sum(d * d for d in diffs) / len(diffs))
            if diffs
            else None,
            "fraction_within_2_sigma": (sum(d <= 2 for d in diffs) / len(diffs)) if diffs else None,
        },
        "run": {
            "points": len(docs),
            "extended_points": len(extra),
            "work": str(work),
            "cpu_seconds_total": float(sum(d["cpu_seconds"] for d in docs)),
            "wall_seconds": time.perf_counter() - w0,
            "load_average_1min": os.getloadavg()[0],
            "fit_k_max": args.fit_k_max,
            "rate_scale": args.rate_scale,
            "units": "rates in 1/(2d/U), k in 1/d, temperature <|V|^2>/2 in U^2/4, pressure "
            "(P_xx+P_yy)/2 in m (U/2)^2/d^2; fits: s = rate/eps, d_eff in d^2, b4 in d^4",
        },
    }


def stability_map_command(args: argparse.Namespace) -> int:
    """Execute ``shearband stability-map``."""
    from ..io import write_json

    _check_args(args)
    if args.plan:
        points = plan_map(args)
        print(plan_table(points))
        cpu = sum(p.plan["cpu_seconds_estimate"] for p in points)
        short = sum(not all(p.plan["criterion_expected"].values()) for p in points)
        tail = (
            f"; plus L = {args.extend_box:g} (n = 1) where the largest box's n = 1 rate is "
            "within two errors of zero (not estimated)"
            if args.extend_box
            else ""
        )
        print(
            f"{len(points)} points, estimated {cpu / 3600:.2f} CPU-hours "
            f"({cpu / 3600 / max(1, os.cpu_count() or 1):.2f} h wall on {os.cpu_count()} cores); "
            f"{short} points where the caps keep an error above its target{tail}",
            flush=True,
        )
        return 0
    out = run_map(args)
    write_json(args.out, out)
    print(
        f"{out['run']['points']} points, CPU {out['run']['cpu_seconds_total']:.0f} s in total; "
        f"wrote {args.out}"
    )
    if args.plot:
        from ..compare.stability_map import theory_d_eff_curves
        from ..plots.stability_map import d_eff_figure

        d_eff_figure(
            args.plot,
            out["fits"],
            out["onsets"],
            theory_d_eff_curves(sorted({f["restitution"] for f in out["fits"]})),
        )
    return 0
