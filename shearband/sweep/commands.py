"""``shearband sweep SCENE --vary key=start:stop:step --seeds K``."""

from __future__ import annotations

import argparse

from ..cli_types import add_command


def _schema_sections() -> dict[str, tuple[str, ...]]:
    from shearband.scenes.schema import SCHEMA

    return {sec.name: sec.names for sec in SCHEMA}


def _cmd_sweep(args: argparse.Namespace) -> int:
    from ..io import check_output
    from .runner import plot_sweep, run_sweep
    from .variants import check_variants, expand_variants, parse_vary, resolve_key

    if args.workers is not None and args.workers < 1:
        raise ValueError(f"--workers {args.workers} is outside the valid range [1, inf)")
    sections = _schema_sections()
    vary = []
    for spec in args.vary or []:
        key, values = parse_vary(spec)
        vary.append((resolve_key(key, sections), values))
    variants = expand_variants(vary, args.seeds)
    check_variants(args.scene, variants)  # an unknown scene or a bad value: before any run
    plot = f"{args.out}/sweep.png" if vary and args.plot else None
    if plot is not None:
        check_output(plot, force=args.force, option="--out")
    print(f"sweep of {len(variants)} variants of scene {args.scene!r} -> {args.out}")
    rows = run_sweep(
        args.scene,
        variants,
        args.out,
        workers=args.workers,
        dask=args.dask,
        progress=not args.no_progress,
        force=args.force,
    )
    for r in rows:
        print(
            f"  {r['label']:40s} {r['status']:7s} {r['seconds']:8.1f} s"
            + (f"  {r['error']}" if r["error"] else "")
        )
    if plot is not None:
        p = plot_sweep(rows, vary[0][0], args.plot.split(","), plot)
        print(f"plot: {p}")
    return 0 if all(r["status"] == "ok" for r in rows) else 1


_SWEEP_TEXT = """run scene variants in parallel and collect their reports

Run independent variants of a scene (Cartesian product of --vary values and --seeds) on a local
process pool or a Dask cluster; writes sweep.json, sweep.csv and an optional plot in --out.
"""


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``shearband sweep``."""
    p = add_command(subparsers, "sweep", _SWEEP_TEXT)
    p.add_argument("scene", help="packaged scene name or scene file")
    p.add_argument(
        "--vary",
        action="append",
        metavar="KEY=START:STOP:STEP",
        help="scene key to vary (dotted or bare), stop included; or KEY=v1,v2,... (repeatable)",
    )
    p.add_argument("--seeds", type=int, default=1, help="seeds per variant (default 1)")
    p.add_argument("--out", default="shearband-sweep", help="sweep directory")
    p.add_argument("--workers", type=int, default=None, help="local worker processes")
    p.add_argument("--dask", default=None, metavar="ADDRESS", help="Dask scheduler address")
    p.add_argument(
        "--plot",
        default="",
        metavar="KEYS",
        help="comma-separated report keys to plot against the first varied key",
    )
    force_help = "replace the tables (sweep.json, sweep.csv, sweep.png) of an earlier sweep"
    p.add_argument("--force", action="store_true", help=force_help)
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_sweep)
