"""``shearband stability-map``: the layering stability map ``sigma(k; nu_0, e)`` of the DEM.

Parses the options and calls the library: the planner (:mod:`.plan`), the resumable
measurement (:func:`shearband.stability.measure.measure_points`), the results
(:mod:`.results`: records with the theory beside them, the fit ``s(k) = -D_eff k^2 - B k^4``
per (``nu_0``, ``e``), onsets) and the figure (:func:`shearband.plots.stability_map.
d_eff_figure`).  Heavy imports are inside the functions.
"""

from __future__ import annotations

import argparse
import logging
import os
import time
from pathlib import Path
from typing import Any

from ..cli_types import add_command, comma_floats
from .plan import (
    DEFAULT_FIT_K_MAX,
    DEFAULT_RATE_SCALE,
    MAX_REPLICAS,
    MAX_SEEDED_T,
    MAX_STEADY_T,
    MIN_REPLICAS,
    plan_map,
    plan_point,
    plan_table,
)
from .results import map_fits, map_onsets, map_records, needs_extension

logger = logging.getLogger(__name__)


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
    return comma_floats(text)


_STABILITY_MAP_TEXT = """measure the DEM's layering stability map sigma(k; nu_0, e) and D_eff

Per (e, nu_0, L): the slow-branch rates of the layering modes (n = 1..4 at L = 60, 1..2 at L =
120, 1 at L = 240), each from two independent seed sets with the cheaper estimator; then the fit
s(k) = -D_eff k^2 - B k^4 per (nu_0, e), the onset where D_eff crosses zero and the smallest
banding box, with the theory beside every number. Resumable: finished points and runs in --work
are re-used. Rates in 1/(2d/U); docs/stability_map.md.
"""


def register(subparsers: Any) -> None:
    """Add the ``stability-map`` command."""
    p = add_command(subparsers, "stability-map", _STABILITY_MAP_TEXT)
    p.add_argument(
        "--restitutions", type=comma_floats, required=True, help="e values, e.g. 0.905,0.8"
    )
    p.add_argument(
        "--area-fractions", type=parse_range, required=True,
        help="nu_0 values: START:STOP:COUNT or a comma list",
    )  # fmt: skip
    p.add_argument("--box-lengths", type=comma_floats, default=[60.0, 120.0], help="L values (d)")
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
def _check_args(args: argparse.Namespace) -> None:
    from ..io import check_output  # deferred: keeps the import of this module light

    if not args.restitutions:
        raise ValueError("--restitutions needs at least one value")
    for e in args.restitutions:
        if not (0 < e < 1):
            raise ValueError(f"--restitutions {e!r} is outside the valid range (0, 1)")
    from ..dem.dense_start import MAX_DENSE_FRACTION  # deferred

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
    from ..stability.measure import measure_points  # deferred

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
                )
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
    from ..io import write_json  # deferred: keeps the import of this module light

    _check_args(args)
    if args.plan:
        points = plan_map(args)
        print(plan_table(points))
        cpu = sum(p.plan["cpu_seconds_estimate"] for p in points)
        full = sum(p.plan["cpu_seconds_to_target"] for p in points)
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
            f"{short} points where the caps keep an error above its target (every target "
            f"with uncapped steady runs: {full / 3600:.0f} CPU-hours){tail}",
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
        from ..compare.stability_map import theory_d_eff_curves  # deferred
        from ..plots.stability_map import d_eff_figure  # deferred

        d_eff_figure(
            args.plot,
            out["fits"],
            out["onsets"],
            theory_d_eff_curves(sorted({f["restitution"] for f in out["fits"]})),
        )
    return 0
