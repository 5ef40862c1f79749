"""``shearband rheology``: steady-shear rheology of the DEM over area fractions.

Heavy imports (numba, the theory) happen inside the command function.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from ..cli_types import add_command
from ..workload import MAX_RUNS, WorkloadError


def _parse_range(text: str) -> list[float]:
    """``LO:HI:N`` (N equally spaced values) or a comma-separated list.

    Raises
    ------
    ValueError
        Naming ``--area-fractions`` and the text.
    """
    try:
        if ":" in text:
            lo, hi, n = text.split(":")
            k = int(n)
            if k < 1:
                raise ValueError
            if k > MAX_RUNS:  # before the list is built
                raise WorkloadError(
                    f"--area-fractions {text} gives {k} area fractions, over the limit of "
                    f"{MAX_RUNS} runs"
                )
            if k == 1:
                return [float(lo)]
            a, b = float(lo), float(hi)
            return [round(a + (b - a) * i / (k - 1), 12) for i in range(k)]
        return [float(v) for v in text.split(",") if v.strip()]
    except WorkloadError:
        raise
    except ValueError:
        raise ValueError(
            f"--area-fractions must be LO:HI:N (N >= 1) or comma-separated numbers, got {text!r}"
        ) from None


def _ints(text: str) -> list[int]:
    try:
        return [int(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise ValueError(f"--seeds must be comma-separated integers, got {text!r}") from None


_RHEOLOGY_TEXT = """steady-shear rheology of the DEM (p, eta, N1, T, cooling vs nu) beside JR

Steady uniform Lees-Edwards shear of the DEM at each area fraction (several seeds, resumable
runs in --workdir, a warm-up strain cut, jackknife errors over blocks): pressure, shear
viscosity, normal-stress difference, temperature and cooling rate beside the Jenkins-Richman
steady state with the printed and the Enskog dissipation, and the measured-closure fits
(MeasuredClosures.from_rheology). Paper units (m, d, 2d/U); stress compressive positive.
"""


def register(subparsers: Any) -> None:
    """Add the ``rheology`` command."""
    from .scan import DEFAULTS

    d = DEFAULTS
    p = add_command(subparsers, "rheology", _RHEOLOGY_TEXT)
    p.add_argument("--restitution", type=float, required=True, help="restitution e in (0, 1)")
    p.add_argument(
        "--area-fractions",
        required=True,
        metavar="LO:HI:N",
        help="area fractions: LO:HI:N equally spaced, or a comma-separated list",
    )
    p.add_argument("--n", type=int, default=d["n"], help=f"disks per run (default {d['n']})")
    p.add_argument(
        "--seeds",
        default=",".join(str(v) for v in d["seeds"]),
        help="seeds, comma-separated (default " + ",".join(str(s) for s in d["seeds"]) + ")",
    )
    p.add_argument(
        "--warmup-strain",
        type=float,
        default=d["warmup_strain"],
        help=f"strain cut at the start (default {d['warmup_strain']:g})",
    )
    p.add_argument(
        "--measure-strain",
        type=float,
        default=d["measure_strain"],
        help=f"strain measured per seed (default {d['measure_strain']:g})",
    )
    p.add_argument(
        "--blocks", type=int, default=d["blocks"], help=f"blocks per seed (default {d['blocks']})"
    )
    p.add_argument(
        "--observables-every",
        type=int,
        default=d["observables_every"],
        metavar="STEPS",
        help=f"steps between stress samples (default {d['observables_every']})",
    )
    p.add_argument(
        "--fit-degree",
        default="auto",
        help="degree 0-4 of the closure fits, or auto (default: per function the lowest "
        "degree with chi^2 p-value >= 0.05)",
    )
    p.add_argument("--workers", type=int, help="local worker processes (default: CPU count)")
    p.add_argument("--dask", metavar="ADDRESS", help="run on a Dask scheduler instead")
    p.add_argument("--workdir", type=Path, help="run files (default: OUT.runs beside --out)")
    p.add_argument("--out", type=Path, required=True, metavar="OUT.json", help="rheology JSON file")
    p.add_argument("--json", action="store_true", help="print the JSON document to stdout")
    p.add_argument("--plot", type=Path, metavar="OUT.png", help="figure of the scan")
    p.add_argument("--force", action="store_true", help="replace existing --out / --plot")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument(
        "--plan",
        action="store_true",
        help="print the runs and their cost, and exit without running",
    )
    p.set_defaults(func=run_command)


def run_command(args: argparse.Namespace) -> int:
    """Execute ``shearband rheology``; returns the exit status."""
    import time

    from ..farm import default_workers, require_distributed
    from ..io import check_output, write_json
    from .scan import assemble, plan_scan, run_scan, scan_cost

    nus = _parse_range(args.area_fractions)
    seeds = _ints(args.seeds)
    out = check_output(args.out, force=args.force, option="--out")
    if out.suffix != ".json":
        raise ValueError(f"--out {args.out} must end in .json")
    plot = None
    if args.plot is not None:
        plot = check_output(args.plot, inputs=[out], force=args.force, option="--plot")
        if plot.suffix != ".png":
            raise ValueError(f"--plot {args.plot} must end in .png")
    degree: int | str = args.fit_degree
    if degree != "auto":
        try:
            degree = int(degree)
        except ValueError:
            raise ValueError(f"--fit-degree {args.fit_degree!r} is not 0-4 or auto") from None
        if not 0 <= degree <= 4:
            raise ValueError(f"--fit-degree {degree} is outside the valid range [0, 4]")
    for name in ("warmup_strain", "measure_strain"):
        if not getattr(args, name) >= (0 if name == "warmup_strain" else 1e-12):
            opt = "--" + name.replace("_", "-")
            raise ValueError(f"{opt} {getattr(args, name)} is outside the valid range")
    if args.workers is not None and args.workers < 1:
        raise ValueError(f"--workers {args.workers} is outside the valid range [1, inf)")
    if args.dask:
        require_distributed()
    _check_size(args, nus, seeds)
    points = plan_scan(
        args.restitution,
        nus,
        n=args.n,
        seeds=seeds,
        warmup_strain=args.warmup_strain,
        measure_strain=args.measure_strain,
        observables_every=args.observables_every,
        blocks=args.blocks,
    )
    if isinstance(degree, int) and degree > len(nus) - 1:
        raise ValueError(f"--fit-degree {degree} needs at least {degree + 1} area fractions")
    workdir = args.workdir if args.workdir is not None else out.with_suffix(".runs")
    if workdir.exists() and not workdir.is_dir():
        raise ValueError(f"--workdir {workdir} exists and is not a directory")
    cost = scan_cost(points)
    _check_cost(args, cost["particle_steps"])
    workers = default_workers(len(points), args.workers)
    print(
        f"rheology: {len(points)} runs ({len(nus)} area fractions x "
        f"{len(seeds)} seeds), N = {args.n}, {cost['particle_steps']:.3g} particle-steps, "
        f"about {cost['predicted_cpu_seconds']:.0f} CPU-s "
        f"({cost['predicted_cpu_seconds'] / workers:.0f} s on {workers} idle workers); "
        f"runs in {workdir}",
        flush=True,
    )
    if args.plan:
        print("rheology --plan: nothing run")
        return 0
    w0 = time.perf_counter()
    records = run_scan(
        points, workdir, workers=args.workers, dask=args.dask, progress=not args.no_progress
    )
    doc = assemble(records, fit_degree=degree, wall_seconds=time.perf_counter() - w0)
    write_json(out, doc)
    if plot is not None:
        from ..plots.rheology import plot_rheology

        plot_rheology(doc, plot)
    if args.json:
        from ..io import dumps

        print(dumps(doc))
        return 0
    print(summary(doc))
    print(f"wrote {out}" + (f" and {plot}" if plot else ""))
    return 0


def _check_size(args: argparse.Namespace, nus: list[float], seeds: list[int]) -> None:
    """Refuse, before the scan is laid out, more than :data:`~shearband.workload.MAX_RUNS`
    runs or disks past the machine's memory.
    """
    from .. import workload as wl

    wl.check_count(
        f"--area-fractions {args.area_fractions} x --seeds {args.seeds}",
        len(nus) * len(seeds),
        wl.MAX_RUNS,
        "runs",
    )
    wl.check_memory(f"--n {args.n}", wl.dem_memory_bytes(args.n), "the DEM state")


def _check_cost(args: argparse.Namespace, particle_steps: float) -> None:
    """Refuse a scan past :data:`~shearband.workload.MAX_PARTICLE_STEPS`."""
    from .. import workload as wl

    wl.check_work(
        f"--n {args.n} x (--warmup-strain {args.warmup_strain:g} + --measure-strain "
        f"{args.measure_strain:g}) over {args.area_fractions} x --seeds {args.seeds}",
        particle_steps,
        wl.MAX_PARTICLE_STEPS,
        "particle-steps",
        wl.PARTICLE_STEPS_PER_CPU_SECOND,
    )


def summary(doc: dict[str, Any]) -> str:
    """The table of a rheology document: DEM vs JR-printed vs JR-Enskog per area fraction."""
    lines = [
        "  nu   quantity         DEM            JR-printed (rel)     JR-Enskog (rel)",
    ]
    for p in doc["points"]:
        for k in ("T", "p", "eta", "N1", "cooling_rate"):
            v, e = p["dem"][k]
            a, b = p["jr_paper"][k][0], p["jr_enskog"][k][0]
            rp = p["relative_difference"]["jr_paper"][k]
            re = p["relative_difference"]["jr_enskog"][k]
            fa = "" if rp is None else f"({rp[0]:+.1%})"
            fb = "" if re is None else f"({re[0]:+.1%})"
            lines.append(
                f"{p['area_fraction']:5.3f} {k:13s} {v:10.4e}+-{e:8.2e} {a:10.4e} {fa:9s} "
                f"{b:10.4e} {fb:9s}"
            )
        eb = p["dem"]["energy_balance"]
        lines.append(f"{'':5s} {'work/dissip.':13s} {eb[0]:.4f}+-{eb[1]:.4f}")
        if not p.get("uniform", True):
            h = p["homogeneity"]
            lines.append(
                f"{'':5s} WARNING: not uniform (layering {h['layering']:.3g}, profile "
                f"{h['profile']:.3g}): the steady shear state is banded or clustered here"
            )
    cl = doc.get("closures", {})
    if "fits" in cl:
        for name, f in cl["fits"].items():
            coef = ", ".join(f"{c:+.4g}" for c in f["coefficients"])
            lines.append(
                f"fit {name:9s} ratio = poly[{coef}](nu), chi2/dof = {f['chi2']:.2f}/{f['dof']}"
                f" (p = {f['p_value']:.2g})"
            )
        for t in cl.get("temperature_check", []):
            lines.append(
                f"measured closures: nu {t['area_fraction']:.3f} T_0/T_DEM - 1 = "
                f"{t['relative_difference']:+.2%} (DEM error {t['dem_error']:.2%})"
            )
    elif "error" in cl:
        lines.append(f"closure fits: {cl['error']}")
    c = doc.get("cost", {})
    lines.append(
        f"cost: {c.get('cpu_seconds', 0):.0f} CPU-s and {c.get('wall_seconds') or 0:.0f} wall-s "
        f"this call ({c.get('runs_reused', 0)} of {c.get('runs', 0)} runs reused); the runs "
        f"took {c.get('cpu_seconds_runs', 0):.0f} CPU-s, {c.get('particle_steps', 0):.3g} "
        "particle-steps"
    )
    return "\n".join(lines)
