"""``shearband spectrum`` and ``shearband modes``: measure the layering spectrum of the DEM.

``spectrum`` runs what it needs (steady runs for the fluctuation estimator, seeded replicas
for the seeded one, on the task farm) and analyses them; ``modes`` analyses existing
trajectories.  Both write ``{"records": [...]}`` JSON (:func:`shearband.compare.spectrum.
spectrum_records`) and print the dispersion table.  The measurement (:mod:`shearband.modes`)
is theory-free; these commands live in :mod:`shearband.compare` because they use the theory
too: to choose run lengths (the default run lengths
follow the theory's slowest ``n = 1`` rate, the smaller of both dissipation options, so that
the seeded ``n = 1`` slow rate reaches about 10 % or better) and to put its branches beside
the measured ones.  Heavy imports are inside the functions.

The module is longer than 600 lines because it still holds the spectroscopy workflow (the
run plan, the work checks, the runs and their analysis) beside the two commands; that
workflow is to become a library function that the commands and the spectrum stage call.
"""

from __future__ import annotations

import argparse
import logging
import math
import os
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

logger = logging.getLogger(__name__)

#: Sampling interval of the mode sums (``2d/U``).
SAMPLE_INTERVAL = 5.0
#: Seeded run length in slowest theory decay times ``1/|Re lambda_slow|``.
SEEDED_DECAY_TIMES = 3.0
#: Length of each of the two steady runs in slowest decay times.
STEADY_DECAY_TIMES = 15.0
#: Caps of the run lengths (``2d/U``), for boxes near the theory's onset.
MAX_SEEDED_T = 40000.0
MAX_STEADY_T = 200000.0


def _floats(text: str) -> list[float]:
    try:
        return [float(v) for v in text.split(",") if v.strip()]
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got {text!r}") from exc


def register(subparsers: Any) -> None:
    """Add the ``spectrum`` and ``modes`` commands."""
    p = subparsers.add_parser(
        "spectrum",
        help="measure the layering spectrum of the DEM against the theory's branches",
        description="Run steady DEM boxes (fluctuation estimator) and seeded replicas (seeded "
        "estimator), measure the rates of the layering modes n = 1..M (k_n = 2 pi n / L) "
        "branch by branch, and put the theory (both dissipation options) beside them. Rates "
        "in 1/(2d/U); docs/spectrum.md.",
    )
    p.add_argument("--area-fraction", type=float, required=True, help="nu_0 (N = nu_0 L^2 4/pi)")
    p.add_argument("--box-length", type=float, required=True, help="box side L in d")
    p.add_argument("--restitution", type=float, help="e (default: the paper's contact law)")
    p.add_argument("--modes", type=int, default=4, help="highest mode M (1..16, default 4)")
    p.add_argument("--replicas", type=int, default=8, help="seeded replicas per amplitude (8)")
    p.add_argument(
        "--method", choices=["fluctuation", "seeded", "both"], default="both", help="estimators"
    )
    p.add_argument(
        "--amplitudes", type=_floats, default=[0.3], help="seeded layer amplitudes a (0.3)"
    )
    p.add_argument(
        "--start",
        choices=["layer", "eigenvector"],
        default="layer",
        help="seeded start: plain density layer (default) or the theory's slow eigenvector "
        "(density, velocity and temperature profiles; Enskog dissipation)",
    )
    p.add_argument("--seed", type=int, default=0, help="seed of the first run")
    p.add_argument(
        "--seeded-time", type=float, help="seeded run length in 2d/U (default: 3/|rate|)"
    )
    p.add_argument("--steady-time", type=float, help="each steady run in 2d/U (default: 15/|rate|)")
    p.add_argument("--workers", type=int, help="local worker processes (default: cores)")
    p.add_argument("--dask", help="Dask scheduler address (runs on that cluster)")
    p.add_argument("--keep-runs", help="directory to keep the trajectories in (default: none)")
    p.add_argument("--out", required=True, metavar="OUT.json", help="output JSON file")
    p.add_argument("--json", action="store_true", help="print the JSON document to stdout")
    p.add_argument("--plot", help="dispersion figure (PNG)")
    p.add_argument("--force", action="store_true", help="replace existing outputs")
    p.add_argument("--no-progress", action="store_true")
    p.add_argument(
        "--plan",
        action="store_true",
        help="print the runs and their cost, and exit without running",
    )
    p.set_defaults(func=spectrum_command)

    q = subparsers.add_parser(
        "modes",
        help="measure the layering spectrum of existing trajectories",
        description="Mode sums of recorded series (/observables/modes/layering) or frames of "
        "H5MD or LAMMPS trajectories; one trajectory: fluctuation estimator (a steady run); "
        "three or more of the same seeded start: seeded estimator.",
    )
    q.add_argument("trajectories", nargs="+", help="trajectory files")
    q.add_argument("--out", required=True, metavar="OUT.json", help="output JSON file")
    q.add_argument("--json", action="store_true", help="print the JSON document to stdout")
    q.add_argument("--modes", type=int, default=4, help="highest mode (default 4)")
    q.add_argument("--method", choices=["auto", "fluctuation", "seeded"], default="auto")
    q.add_argument("--discard", type=float, default=0.0, help="steady: drop t < DISCARD (2d/U)")
    q.add_argument("--t-min", type=float, default=20.0, help="seeded: fit from t (2d/U)")
    q.add_argument("--restitution", type=float, help="e if the trajectory does not store it")
    q.add_argument("--plot", help="dispersion figure (PNG)")
    q.add_argument("--force", action="store_true", help="replace existing outputs")
    q.set_defaults(func=modes_command)


# ---------------------------------------------------------------------------------- checks
def _check_spectrum_args(args: argparse.Namespace) -> None:
    from ..io import check_output

    nu, L = args.area_fraction, args.box_length
    if not (0 < nu < 0.7):
        raise ValueError(f"--area-fraction {nu!r} is outside the valid range (0, 0.7)")
    if not (10 <= L < math.inf):
        raise ValueError(f"--box-length {L!r} is outside the valid range [10, inf)")
    if not (1 <= args.modes <= 16):
        raise ValueError(f"--modes {args.modes} is outside the valid range [1, 16]")
    if args.replicas < 3:
        raise ValueError(f"--replicas {args.replicas} is outside the valid range [3, inf)")
    if not args.amplitudes:
        raise ValueError("--amplitudes needs at least one value")
    # the layer amplitudes only matter for seeded runs: a dense box (nu_0 > 0.4, where no
    # default a = 0.3 layer fits) can still be measured with --method fluctuation
    from ..dem.initial import MAX_INSERTION_FRACTION as peak_max

    # the realised area fraction of the box (N rounded), as the DEM's insertion checks it
    nu_box = max(2, round(nu * L * L * 4.0 / math.pi)) * math.pi / 4.0 / L**2
    for a in args.amplitudes if args.method != "fluctuation" else []:
        if not (0 < a < 1) or nu_box * (1 + a) > peak_max:
            raise ValueError(
                f"--amplitudes {a!r} is outside the valid range "
                f"(0, {min(0.99, peak_max / nu_box - 1):.4g}] (the insertion reaches a local "
                f"area fraction of {peak_max})"
            )
    if args.restitution is not None and not (0 < args.restitution < 1):
        raise ValueError(f"--restitution {args.restitution!r} is outside the valid range (0, 1)")
    for opt in ("seeded_time", "steady_time"):
        v = getattr(args, opt)
        if v is not None and not (100 < v < math.inf):
            raise ValueError(
                f"--{opt.replace('_', '-')} {v!r} is outside the valid range (100, inf)"
            )
    from ..dem.config import MAX_SEED

    # the runs take seeds SEED + 999 .. SEED + 100 (amplitudes + 1) + replicas (_specs)
    top = MAX_SEED - max(1001, 100 * (len(args.amplitudes) + 1) + args.replicas)
    if not 0 <= args.seed <= top:
        raise ValueError(f"--seed {args.seed} is outside the valid range [0, {top}]")
    if args.workers is not None and args.workers < 1:
        raise ValueError(f"--workers {args.workers} is outside the valid range [1, inf)")
    check_output(args.out, force=args.force, option="--out")
    if args.plot:
        check_output(args.plot, inputs=[args.out], force=args.force, option="--plot")
    if getattr(args, "keep_runs", None):
        keep = check_output(args.keep_runs, directory=True, option="--keep-runs")
        for name in run_file_names(args):
            check_output(keep / name, inputs=[args.out, args.plot], force=args.force,
                         option="--keep-runs")  # fmt: skip


def run_file_names(args: argparse.Namespace) -> list[str]:
    """The trajectory files a spectroscopy writes into its run directory (``--keep-runs``)."""
    names = []
    if args.method in ("fluctuation", "both"):
        names += [f"steady{r}.h5" for r in range(2)]
    if args.method in ("seeded", "both"):
        names += [
            f"seeded_a{ia}_r{r}.h5" for ia in range(len(args.amplitudes))
            for r in range(args.replicas)
        ]  # fmt: skip
    return names


def _box_n(args: argparse.Namespace) -> int:
    """Disks of the box: ``N = nu_0 L^2 4 / pi`` rounded (at least 2)."""
    L = float(args.box_length)
    return max(2, int(round(args.area_fraction * L * L * 4.0 / math.pi)))


def _run_counts(args: argparse.Namespace) -> tuple[int, int]:
    """(steady runs, seeded runs) of the spectroscopy."""
    steady = 2 if args.method in ("fluctuation", "both") else 0
    seeded = args.replicas * len(args.amplitudes) if args.method in ("seeded", "both") else 0
    return steady, seeded


def check_spectrum_work(args: argparse.Namespace) -> dict[str, Any]:
    """Estimate the spectroscopy's work and refuse it past the limits of
    :mod:`shearband.workload`, before any run; return the estimate.

    Returns
    -------
    dict
        ``plan`` (:func:`plan_runs`), ``steady_runs``, ``seeded_runs``, ``runs``,
        ``steady_steps`` and ``seeded_steps`` (per run), ``particle_steps`` (all runs),
        ``cpu_seconds`` (at :data:`~shearband.workload.PARTICLE_STEPS_PER_CPU_SECOND`),
        ``workers``.

    Raises
    ------
    WorkloadError
        Naming the option, its value, the estimate and the limit.
    """
    from .. import workload as wl
    from ..farm import default_workers

    n = _box_n(args)
    subject = f"--box-length {args.box_length:g} at --area-fraction {args.area_fraction:g}"
    wl.check_memory(f"{subject} (N = {n} disks)", wl.dem_memory_bytes(n), "the DEM state")
    n_steady, n_seeded = _run_counts(args)
    wl.check_count(
        f"--replicas {args.replicas} x {len(args.amplitudes)} --amplitudes",
        n_steady + n_seeded,
        wl.MAX_RUNS,
        "runs",
    )
    plan = plan_runs(args)
    dt = plan["dt"]
    steady_steps = wl.dem_steps(until_t=plan["steady_time"], dt=dt)
    seeded_steps = wl.dem_steps(until_t=plan["seeded_time"], dt=dt)
    work = wl.particle_steps(n, n_steady * steady_steps + n_seeded * seeded_steps)
    wl.check_work(
        f"{n_steady} steady runs of {plan['steady_time']:.4g} (2d/U) (--steady-time) and "
        f"{n_seeded} seeded runs (--replicas {args.replicas}) of {plan['seeded_time']:.4g} "
        f"(2d/U) (--seeded-time) of N = {n} disks",
        work,
        wl.MAX_PARTICLE_STEPS,
        "particle-steps",
        wl.PARTICLE_STEPS_PER_CPU_SECOND,
    )
    return {
        "plan": plan,
        "steady_runs": n_steady,
        "seeded_runs": n_seeded,
        "runs": n_steady + n_seeded,
        "steady_steps": steady_steps,
        "seeded_steps": seeded_steps,
        "particle_steps": work,
        "cpu_seconds": work / wl.PARTICLE_STEPS_PER_CPU_SECOND,
        "workers": default_workers(max(1, n_steady + n_seeded), args.workers),
    }


def plan_lines(work: dict[str, Any]) -> list[str]:
    """What ``shearband spectrum --plan`` prints: the runs, their steps and cost."""
    from ..workload import PARTICLE_STEPS_PER_CPU_SECOND, format_seconds

    plan = work["plan"]
    box = plan["box"]
    lines = [
        f"spectrum plan: N = {box.n} disks, L = {box.L:g} d, nu_0 = {box.nu0:.4g}, "
        f"e = {plan['law'].restitution:.4g}, dt = {plan['dt']:.4g} (2d/U)"
    ]
    if work["steady_runs"]:
        lines.append(
            f"  {work['steady_runs']} steady runs of {plan['steady_time']:.4g} (2d/U) = "
            f"{work['steady_steps']:.3g} steps each (the first {plan['discard']:.4g} discarded)"
        )
    if work["seeded_runs"]:
        lines.append(
            f"  {work['seeded_runs']} seeded runs of {plan['seeded_time']:.4g} (2d/U) = "
            f"{work['seeded_steps']:.3g} steps each"
        )
    cpu = work["cpu_seconds"]
    lines.append(
        f"{work['runs']} runs, {work['particle_steps']:.3g} particle-steps, about "
        f"{format_seconds(cpu)} of CPU at {PARTICLE_STEPS_PER_CPU_SECOND:.2g} particle-steps "
        f"per CPU-s ({format_seconds(cpu / work['workers'])} on {work['workers']} idle "
        "worker(s)); nothing run"
    )
    return lines


# ---------------------------------------------------------------------------------- spectrum
def plan_runs(args: argparse.Namespace) -> dict[str, Any]:
    """The runs of ``shearband spectrum`` (lengths from the theory's slowest rate)."""
    from ..params import ContactLaw, ShearBox
    from .spectrum import slowest_rate

    L = float(args.box_length)
    n = max(2, int(round(args.area_fraction * L * L * 4.0 / math.pi)))
    box = ShearBox(n, box_length=L)
    law = ContactLaw.from_restitution(args.restitution) if args.restitution else ContactLaw()
    gamma = slowest_rate(box.nu0, law.restitution, L)
    t_seed = args.seeded_time or min(SEEDED_DECAY_TIMES / gamma, MAX_SEEDED_T)
    t_steady = args.steady_time or min(STEADY_DECAY_TIMES / gamma, MAX_STEADY_T)
    discard = min(1.0 / gamma, 0.2 * t_steady)
    dt = law.default_time_step()
    every = max(1, int(round(SAMPLE_INTERVAL / dt)))
    return {
        "n": n,
        "box": box,
        "law": law,
        "slowest_theory_rate": gamma,
        "seeded_time": float(t_seed),
        "steady_time": float(t_steady + discard),
        "discard": float(discard),
        "observables_every": every,
        "interval": every * dt,
        "dt": dt,
    }


def _specs(args: argparse.Namespace, plan: dict[str, Any], rundir: Path, temp: float) -> list:
    from ..dem.initial import LayerProfile
    from ..modes.ensemble import RunSpec
    from .spectrum import eigenvector_profile

    box, law = plan["box"], plan["law"]
    common = dict(
        n=box.n, box_length=box.L, k_n=law.k_n, eta_n=law.eta_n,
        observables_every=plan["observables_every"],
    )  # fmt: skip
    specs = []
    if args.method in ("fluctuation", "both"):
        for r in range(2):
            specs.append(
                RunSpec(
                    **common,
                    until_t=plan["steady_time"],
                    path=str(rundir / f"steady{r}.h5"),
                    seed=args.seed + 1000 + r,
                    kind="steady",
                    group="steady",
                )  # fmt: skip
            )
    if args.method in ("seeded", "both"):
        for ia, a in enumerate(args.amplitudes):
            if args.start == "eigenvector":
                prof = eigenvector_profile(
                    box.nu0, law.restitution, box.L, 1, "slow", "enskog", a, temp
                )
            else:
                prof = LayerProfile(1, a, 0.0, 0.0, 0.0, temp)
            for r in range(args.replicas):
                specs.append(
                    RunSpec(
                        **common,
                        until_t=plan["seeded_time"],
                        path=str(rundir / f"seeded_a{ia}_r{r}.h5"),
                        seed=args.seed + 100 * (ia + 1) + r,
                        profile=prof.to_dict(),
                        kind="seeded",
                        group=f"{a:g}",
                    )  # fmt: skip
                )
    return specs


def analyse(
    steady: list[Any],
    seeded: dict[float, list[Any]],
    *,
    modes: int,
    discard: float,
    t_min: float = 20.0,
) -> dict[str, Any]:
    """Fluctuation estimates of modes 1..M and seeded estimates of mode 1 per amplitude.

    ``steady``: :class:`~.series.ModeSeries` of steady runs; ``seeded``: amplitude -> replica
    series.  Returns ``estimates`` (list of (mode, BranchEstimate, amplitude or None)),
    ``fluctuation`` (mode -> FluctuationResult) and ``seeded`` (amplitude -> SeededResult).
    """
    import numpy as np

    from ..modes.fluctuation import fluctuation_spectrum
    from ..modes.seeded import fit_seeded

    estimates: list[tuple[int, Any, float | None]] = []
    fluct = {}
    if steady:
        interval = steady[0].interval
        for n in range(1, modes + 1):
            runs = [s.after(s.time[0] + discard).mode(n) for s in steady]
            res = fluctuation_spectrum(runs, interval, mode=n)
            fluct[n] = res
            for b in res.branches.values():
                estimates.append((n, b, None))
    fits = {}
    for a, reps in seeded.items():
        m = min(r.values.shape[0] for r in reps)
        data = np.stack([r.mode(1)[:m] for r in reps])
        sres = fit_seeded(data, reps[0].interval, mode=1, t0=float(reps[0].time[0]), t_min=t_min)
        fits[a] = sres
        for b in sres.branches.values():
            estimates.append((1, b, a))
    return {"estimates": estimates, "fluctuation": fluct, "seeded": fits}


def _records(
    estimates: list[tuple[int, Any, float | None]], nu0: float, e: float, L: float
) -> list[dict[str, Any]]:
    from .spectrum import spectrum_records

    out = []
    for mode, est, amp in estimates:
        rec = spectrum_records([(mode, est)], nu0, e, L)[0]
        if amp is not None:
            rec["amplitude"] = float(amp)
        out.append(rec)
    order = {"fluctuation": 0, "seeded": 1}
    branch_order = {"slow": 0, "acoustic": 1, "fourth": 2}
    out.sort(
        key=lambda r: (
            r["mode"], order.get(r["method"], 9), r.get("amplitude", 0.0),
            branch_order.get(r["branch"], 9),
        )
    )  # fmt: skip
    return out


def agreement(records: list[dict[str, Any]]) -> dict[str, Any] | None:
    """Fluctuation vs seeded ``n = 1`` slow rate: difference in combined standard errors."""
    fl = [
        r
        for r in records
        if r["mode"] == 1 and r["branch"] == "slow" and r["method"] == "fluctuation"
    ]
    sd = [
        r for r in records if r["mode"] == 1 and r["branch"] == "slow" and r["method"] == "seeded"
    ]
    if not fl or not sd:
        return None
    a, b = fl[0], sd[0]
    err = math.hypot(a["rate_re_err"], b["rate_re_err"])
    return {
        "fluctuation": a["rate_re"],
        "fluctuation_err": a["rate_re_err"],
        "seeded": b["rate_re"],
        "seeded_err": b["rate_re_err"],
        "difference_in_sigma": abs(a["rate_re"] - b["rate_re"]) / err if err > 0 else math.inf,
        "seeded_relative_error": b["rate_re_err"] / abs(b["rate_re"]) if b["rate_re"] else math.inf,
    }


def run_spectrum(args: argparse.Namespace) -> dict[str, Any]:
    """Plan, run and analyse a spectroscopy (the body of ``shearband spectrum``).

    ``args`` carries the command's options (``area_fraction``, ``box_length``,
    ``restitution``, ``modes``, ``replicas``, ``method``, ``amplitudes``, ``start``, ``seed``,
    ``seeded_time``, ``steady_time``, ``workers``, ``dask``, ``keep_runs``, ``no_progress``).
    Returns the JSON document (``records``, ``agreement_n1_slow``, ``run``).
    """
    from ..modes.ensemble import load_runs, run_ensemble, steady_temperature

    w0, c0 = time.perf_counter(), time.process_time()
    plan = plan_runs(args)
    box, law = plan["box"], plan["law"]
    progress = not args.no_progress
    with tempfile.TemporaryDirectory(prefix="shearband-spectrum-") as tmp:
        rundir = Path(args.keep_runs) if args.keep_runs else Path(tmp)
        rundir.mkdir(parents=True, exist_ok=True)
        temp = steady_temperature(box.n, box.L, law.k_n, law.eta_n, seed=args.seed + 999)
        specs = _specs(args, plan, rundir, temp)
        runs = run_ensemble(specs, workers=args.workers, dask=args.dask, progress=progress)
        steady = load_runs([s.path for s in specs if s.kind == "steady"], modes=args.modes)
        seeded: dict[float, list[Any]] = {}
        for a in args.amplitudes:
            paths = [s.path for s in specs if s.kind == "seeded" and s.group == f"{a:g}"]
            if paths:
                seeded[a] = load_runs(paths, modes=1)
        result = analyse(steady, seeded, modes=args.modes, discard=plan["discard"])
    records = _records(result["estimates"], box.nu0, law.restitution, box.L)
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    cpu_runs = sum(r["cpu_seconds"] for r in runs)
    return {
        "records": records,
        "agreement_n1_slow": agreement(records),
        "run": {
            "n": box.n,
            "area_fraction": box.nu0,
            "box_length": box.L,
            "restitution": law.restitution,
            "base_temperature": temp,
            "slowest_theory_rate": plan["slowest_theory_rate"],
            "seeded_time": plan["seeded_time"] if args.method != "fluctuation" else None,
            "steady_time": plan["steady_time"] if args.method != "seeded" else None,
            "discard": plan["discard"],
            "sample_interval": plan["interval"],
            "replicas": args.replicas,
            "amplitudes": list(args.amplitudes),
            "start": args.start,
            "wall_seconds": wall,
            "cpu_seconds_runs": cpu_runs,
            "cpu_seconds_main": cpu,
            "load_average_1min": os.getloadavg()[0],
            "units": "rates in 1/(2d/U), k in 1/d",
        },
    }


def summary_lines(out: dict[str, Any]) -> list[str]:
    """The agreement and timing lines printed after the table."""
    lines = []
    ag = out.get("agreement_n1_slow")
    if ag is not None:
        lines.append(
            f"n = 1 slow: fluctuation {ag['fluctuation']:.3e} ± {ag['fluctuation_err']:.1e}, "
            f"seeded {ag['seeded']:.3e} ± {ag['seeded_err']:.1e} "
            f"({ag['seeded_relative_error']:.1%}); difference {ag['difference_in_sigma']:.2f} sigma"
        )
    run = out["run"]
    lines.append(
        f"wall {run['wall_seconds']:.0f} s, CPU of the runs {run['cpu_seconds_runs']:.0f} s"
    )
    return lines


def spectrum_command(args: argparse.Namespace) -> int:
    """Execute ``shearband spectrum``."""
    from ..io import dumps, write_json
    from .spectrum import dispersion_plot, dispersion_table

    _check_spectrum_args(args)
    work = check_spectrum_work(args)
    if getattr(args, "plan", False):
        print("\n".join(plan_lines(work)))
        return 0
    out = run_spectrum(args)
    write_json(args.out, out)
    if args.json:
        print(dumps(out))
    else:
        print(dispersion_table(out["records"]))
        print("\n".join(summary_lines(out)) + f"; wrote {args.out}")
    if args.plot:
        run = out["run"]
        dispersion_plot(args.plot, out["records"], run["area_fraction"], run["restitution"],
                run["box_length"], args.modes)  # fmt: skip
    return 0


# ---------------------------------------------------------------------------------- modes
def _refuse_repeated(paths: list[Path]) -> None:
    """Refuse a trajectory given twice (by name, link or inode): its runs are not independent."""
    from ..io import same_file

    for i, p in enumerate(paths):
        for q in paths[:i]:
            if same_file(p, q):
                raise ValueError(
                    f"trajectory {p} is given twice (also as {q}); every trajectory must be a "
                    "different run"
                )


def modes_command(args: argparse.Namespace) -> int:
    """Execute ``shearband modes``."""
    from ..io import check_output, dumps, write_json
    from ..modes.series import read_mode_series
    from .spectrum import dispersion_plot, dispersion_table

    paths = [Path(p) for p in args.trajectories]
    for p in paths:
        if not p.exists():
            raise FileNotFoundError(2, "No such file or directory", str(p))
    _refuse_repeated(paths)
    if not (1 <= args.modes <= 16):
        raise ValueError(f"--modes {args.modes} is outside the valid range [1, 16]")
    if args.discard < 0:
        raise ValueError(f"--discard {args.discard!r} is outside the valid range [0, inf)")
    check_output(args.out, inputs=paths, force=args.force, option="--out")
    if args.plot:
        check_output(args.plot, inputs=[*paths, Path(args.out)], force=args.force, option="--plot")
    method = args.method
    if method == "auto":
        method = "seeded" if len(paths) >= 3 else "fluctuation"
    if method == "seeded" and len(paths) < 3:
        raise ValueError(f"--method seeded needs at least 3 trajectories, got {len(paths)}")
    series = [read_mode_series(p, modes=args.modes) for p in paths]
    s0 = series[0]
    params = s0.parameters
    e = args.restitution if args.restitution is not None else params.get("restitution")
    if e is None:
        raise ValueError(f"{paths[0]} stores no restitution: give --restitution")
    nu0, L = s0.area_fraction, s0.box_length
    if method == "fluctuation":
        result = analyse(series, {}, modes=args.modes, discard=args.discard)
    else:
        result = analyse([], {0.0: series}, modes=1, discard=0.0, t_min=args.t_min)
    estimates: list[tuple[int, Any, float | None]] = [
        (m, b, None) for m, b, _ in result["estimates"]
    ]
    records = _records(estimates, nu0, float(e), L)
    if not records:
        raise ValueError(
            f"no mode could be measured from {', '.join(map(str, paths))} (--method {method}): "
            "the series are too short or constant"
        )
    doc = {"records": records, "trajectories": [str(p) for p in paths]}
    write_json(args.out, doc)
    if args.json:
        print(dumps(doc))
    else:
        sys.stdout.write(dispersion_table(records))
    if args.plot:
        dispersion_plot(args.plot, records, nu0, float(e), L, args.modes)
    return 0
