"""``shearband spectrum``, ``shearband modes`` and ``shearband nonlinear``: measure the layering
spectrum of the DEM and its second harmonic.

``spectrum`` runs what it needs (steady runs for the fluctuation estimator, seeded replicas
for the seeded one, on the task farm) and analyses them; ``modes`` analyses existing
trajectories.  Both write ``{"records": [...]}`` JSON and print the dispersion table.  The
commands parse their options, build a :class:`~shearband.compare.spectroscopy.SpectrumSpec`
and call :func:`shearband.compare.spectroscopy.run_spectrum` (or
:func:`~shearband.compare.spectroscopy.measure_trajectories`); the workflow and its defaults
are documented there.  ``nonlinear`` runs seeded replicas the same way (or reads kept ones)
and measures the second-harmonic ratio (:mod:`~shearband.compare.nonlinear`).  Heavy imports
are inside the functions.
"""

from __future__ import annotations

import argparse
import logging
import sys
import time
from dataclasses import fields
from pathlib import Path
from typing import Any

from ..cli_types import add_command, comma_floats
from .measured_command import extend_coeffs

logger = logging.getLogger(__name__)


def _option(name: str) -> str:
    """The command-line option of a spec field (``box_length`` -> ``--box-length``)."""
    return "--" + name.replace("_", "-")


_SPECTRUM_TEXT = """measure the layering spectrum of the DEM against the theory's branches

Run steady DEM boxes (fluctuation estimator) and seeded replicas (seeded estimator), measure the
rates of the layering modes n = 1..M (k_n = 2 pi n / L) branch by branch, and put the theory
(both dissipation options) beside them. Rates in 1/(2d/U); docs/spectrum.md.
"""

_MODES_TEXT = """measure the layering spectrum of existing trajectories

Mode sums of recorded series (/observables/modes/layering) or frames of H5MD or LAMMPS
trajectories; one trajectory: fluctuation estimator (a steady run); three or more of the same
seeded start: seeded estimator.
"""

_NONLINEAR_TEXT = """measure the second-harmonic ratio H of seeded DEM layers against the theory's

Run seeded n = 1 density layers (amplitude a) as shearband spectrum --method seeded does, or
read kept ones (--from-runs), and measure the n = 2 response a_2 = H a_1^2 (number mode sums
per particle; H dimensionless), beside the amplitude expansion and the 1D layering
hydrodynamics (paper and Enskog dissipation). docs/nonlinear.md.
"""


def register(subparsers: Any) -> None:
    """Add the ``spectrum``, ``modes`` and ``nonlinear`` commands, and ``--from-dem`` to
    ``coeffs`` (:mod:`shearband.compare.measured_command`).
    """
    extend_coeffs(subparsers)
    p = add_command(subparsers, "spectrum", _SPECTRUM_TEXT)
    p.add_argument("--area-fraction", type=float, required=True, help="nu_0 (N = nu_0 L^2 4/pi)")
    p.add_argument("--box-length", type=float, required=True, help="box side L in d")
    p.add_argument("--restitution", type=float, help="e (default: the paper's contact law)")
    p.add_argument("--modes", type=int, default=4, help="highest mode M (1..16, default 4)")
    p.add_argument("--replicas", type=int, default=8, help="seeded replicas per amplitude (8)")
    p.add_argument(
        "--method", choices=["fluctuation", "seeded", "both"], default="both", help="estimators"
    )
    p.add_argument(
        "--amplitudes", type=comma_floats, default=[0.3], help="seeded layer amplitudes a (0.3)"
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

    q = add_command(subparsers, "modes", _MODES_TEXT)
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

    r = add_command(subparsers, "nonlinear", _NONLINEAR_TEXT)
    r.add_argument("--area-fraction", type=float, required=True, help="nu_0 (N = nu_0 L^2 4/pi)")
    r.add_argument("--box-length", type=float, required=True, help="box side L in d")
    r.add_argument("--out", required=True, metavar="OUT.json", help="output JSON file")
    r.add_argument("--amplitude", type=float, default=0.6, help="seeded layer amplitude a")
    r.add_argument("--replicas", type=int, default=8, help="seeded replicas")
    r.add_argument("--seed", type=int, default=0, help="seed of the first run")
    r.add_argument(
        "--restitution",
        type=float,
        help="e (default: the runs' stored one with --from-runs, else the paper's contact law)",
    )
    r.add_argument(
        "--seeded-time", type=float, help="seeded run length in 2d/U (default: 3/|rate|)"
    )
    r.add_argument("--workers", type=int, help="local worker processes (default: cores)")
    r.add_argument("--keep-runs", help="directory to keep the trajectories in (default: none)")
    r.add_argument(
        "--from-runs",
        nargs="+",
        metavar="DIR",
        help="analyse the seeded*.h5 runs of these folders (one seed set each); run nothing",
    )
    r.add_argument("--json", action="store_true", help="print the JSON document to stdout")
    r.add_argument("--force", action="store_true", help="replace existing outputs")
    r.add_argument("--no-progress", action="store_true")
    r.set_defaults(func=nonlinear_command)


# ---------------------------------------------------------------------------------- spectrum
def spectrum_spec(args: argparse.Namespace) -> Any:
    """The :class:`~shearband.compare.spectroscopy.SpectrumSpec` of ``shearband spectrum``'s
    options.
    """
    from .spectroscopy import SpectrumSpec  # deferred: loads the theory

    # the options are named after the spec's fields (--box-length: box_length)
    names = [f.name for f in fields(SpectrumSpec) if f.name != "progress"]
    given: dict[str, Any] = {name: getattr(args, name) for name in names}
    given["amplitudes"] = tuple(args.amplitudes)
    return SpectrumSpec(**given, progress=not args.no_progress)


def _check_outputs(args: argparse.Namespace, spec: Any) -> None:
    from ..io import check_output  # deferred: loads h5py

    check_output(args.out, force=args.force, option="--out")
    if args.plot:
        check_output(args.plot, inputs=[args.out], force=args.force, option="--plot")
    if args.keep_runs:
        keep = check_output(args.keep_runs, directory=True, option="--keep-runs")
        for name in spec.run_file_names():
            check_output(keep / name, inputs=[args.out, args.plot], force=args.force,
                         option="--keep-runs")  # fmt: skip


def check_spectrum_work(spec: Any) -> dict[str, Any]:
    """Estimate the spectroscopy's work and refuse it past the limits of
    :mod:`shearband.workload`, before any run; return the estimate.

    Returns
    -------
    dict
        ``plan`` (:class:`~shearband.compare.spectroscopy.SpectrumPlan`), ``steady_runs``,
        ``seeded_runs``, ``runs``, ``steady_steps`` and ``seeded_steps`` (per run),
        ``particle_steps`` (all runs), ``cpu_seconds`` (at
        :data:`~shearband.workload.PARTICLE_STEPS_PER_CPU_SECOND`), ``workers``,
        ``idle_seconds`` (the wall time on ``workers`` idle cores at that rate: the makespan
        of the runs started most costly first, :func:`shearband.farm.makespan`).

    Raises
    ------
    WorkloadError
        Naming the option, its value, the estimate and the limit.
    """
    from .. import workload as wl  # deferred: keeps the parser light
    from ..farm import default_workers, makespan, start_order  # deferred: keeps the parser light
    from .spectroscopy import plan_runs  # deferred: loads the theory

    n = spec.box().n
    subject = f"--box-length {spec.box_length:g} at --area-fraction {spec.area_fraction:g}"
    wl.check_memory(f"{subject} (N = {n} disks)", wl.dem_memory_bytes(n), "the DEM state")
    n_steady, n_seeded = spec.run_counts()
    wl.check_count(
        f"--replicas {spec.replicas} x {len(spec.amplitudes)} --amplitudes",
        n_steady + n_seeded,
        wl.MAX_RUNS,
        "runs",
    )
    plan = plan_runs(spec)
    steady_steps = plan.steps(plan.steady_time)
    seeded_steps = plan.steps(plan.seeded_time)
    work = wl.particle_steps(n, n_steady * steady_steps + n_seeded * seeded_steps)
    wl.check_work(
        f"{n_steady} steady runs of {plan.steady_time:.4g} (2d/U) (--steady-time) and "
        f"{n_seeded} seeded runs (--replicas {spec.replicas}) of {plan.seeded_time:.4g} "
        f"(2d/U) (--seeded-time) of N = {n} disks",
        work,
        wl.MAX_PARTICLE_STEPS,
        "particle-steps",
        wl.PARTICLE_STEPS_PER_CPU_SECOND,
    )
    workers = default_workers(max(1, n_steady + n_seeded), spec.workers)
    # the farm starts the runs most costly first, each on the first free worker
    cpu = [n * steady_steps / wl.PARTICLE_STEPS_PER_CPU_SECOND] * n_steady + [
        n * seeded_steps / wl.PARTICLE_STEPS_PER_CPU_SECOND
    ] * n_seeded
    return {
        "plan": plan,
        "steady_runs": n_steady,
        "seeded_runs": n_seeded,
        "runs": n_steady + n_seeded,
        "steady_steps": steady_steps,
        "seeded_steps": seeded_steps,
        "particle_steps": work,
        "cpu_seconds": work / wl.PARTICLE_STEPS_PER_CPU_SECOND,
        "workers": workers,
        "idle_seconds": makespan(cpu, workers, start_order(len(cpu), cpu)),
    }


def plan_lines(work: dict[str, Any]) -> list[str]:
    """What ``shearband spectrum --plan`` prints: the runs, their steps and cost."""
    from ..workload import PARTICLE_STEPS_PER_CPU_SECOND, format_seconds  # deferred: light

    plan = work["plan"]
    box = plan.box
    lines = [
        f"spectrum plan: N = {box.n} disks, L = {box.box_length:g} d, "
        f"nu_0 = {box.area_fraction:.4g}, e = {plan.law.restitution:.4g}, dt = {plan.dt:.4g} (2d/U)"
    ]
    if work["steady_runs"]:
        lines.append(
            f"  {work['steady_runs']} steady runs of {plan.steady_time:.4g} (2d/U) = "
            f"{work['steady_steps']:.3g} steps each (the first {plan.discard:.4g} discarded)"
        )
    if work["seeded_runs"]:
        lines.append(
            f"  {work['seeded_runs']} seeded runs of {plan.seeded_time:.4g} (2d/U) = "
            f"{work['seeded_steps']:.3g} steps each"
        )
    cpu = work["cpu_seconds"]
    lines.append(
        f"{work['runs']} runs, {work['particle_steps']:.3g} particle-steps, about "
        f"{format_seconds(cpu)} of CPU at {PARTICLE_STEPS_PER_CPU_SECOND:.2g} particle-steps "
        f"per CPU-s ({format_seconds(work['idle_seconds'])} on {work['workers']} idle "
        "worker(s)); nothing run"
    )
    return lines


def spectrum_command(args: argparse.Namespace) -> int:
    """Execute ``shearband spectrum``."""
    from ..io import dumps, write_json  # deferred: loads h5py
    from .measured_spectrum import summary_lines  # deferred: loads the theory
    from .spectroscopy import run_spectrum  # deferred: loads the theory
    from .spectrum import dispersion_plot, dispersion_table  # deferred: loads matplotlib

    spec = spectrum_spec(args)
    spec.check(_option)
    _check_outputs(args, spec)
    work = check_spectrum_work(spec)
    if getattr(args, "plan", False):
        print("\n".join(plan_lines(work)))
        return 0
    out = run_spectrum(spec).to_dict()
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
def modes_command(args: argparse.Namespace) -> int:
    """Execute ``shearband modes``."""
    from ..io import check_output, dumps, write_json  # deferred: loads h5py
    from .measured_spectrum import (  # deferred: loads the theory
        check_trajectories,
        check_trajectory_options,
        choose_method,
        measure_trajectories,
    )
    from .spectrum import dispersion_plot, dispersion_table  # deferred: loads matplotlib

    paths = [Path(p) for p in args.trajectories]
    check_trajectories(paths)
    check_trajectory_options(args.modes, args.discard, _option)
    check_output(args.out, inputs=paths, force=args.force, option="--out")
    if args.plot:
        check_output(args.plot, inputs=[*paths, Path(args.out)], force=args.force, option="--plot")
    method = choose_method(len(paths), args.method, _option)
    m = measure_trajectories(
        paths, modes=args.modes, method=method, discard=args.discard, t_min=args.t_min,
        restitution=args.restitution, name=_option,
    )  # fmt: skip
    doc = {"records": m.records, "trajectories": [str(p) for p in paths]}
    write_json(args.out, doc)
    if args.json:
        print(dumps(doc))
    else:
        sys.stdout.write(dispersion_table(m.records))
    if args.plot:
        dispersion_plot(args.plot, m.records, m.area_fraction, m.restitution, m.box_length,
                        args.modes)  # fmt: skip
    return 0


# ---------------------------------------------------------------------------------- nonlinear
def nonlinear_command(args: argparse.Namespace) -> int:
    """Execute ``shearband nonlinear``."""
    from ..io import check_output, dumps, write_json  # deferred: loads h5py

    # deferred: loads h5py and the theory
    from .nonlinear import UNITS, NonlinearSpec, measure_nonlinear, run_nonlinear

    spec = NonlinearSpec(
        area_fraction=args.area_fraction, box_length=args.box_length, amplitude=args.amplitude,
        replicas=args.replicas, seed=args.seed, restitution=args.restitution,
        seeded_time=args.seeded_time, workers=args.workers, keep_runs=args.keep_runs,
        progress=not args.no_progress,
    )  # fmt: skip
    if args.from_runs:
        if args.keep_runs:
            raise ValueError("--keep-runs and --from-runs exclude each other (nothing is run)")
        folders = [Path(f) for f in args.from_runs]
        for f in folders:
            if not f.is_dir():
                raise ValueError(f"--from-runs {str(f)!r} is not a directory")
        inputs = [p for f in folders for p in sorted(f.glob("seeded*.h5"))]
        check_output(args.out, inputs=inputs, force=args.force, option="--out")
        c0 = time.process_time()
        rec = measure_nonlinear(
            folders, args.area_fraction, args.box_length, args.restitution, args.amplitude,
            name=_option,
        )  # fmt: skip
        doc: dict[str, Any] = {
            "records": [rec],
            "units": dict(UNITS),
            "run": {
                "options": {"area_fraction": args.area_fraction, "box_length": args.box_length,
                            "amplitude": args.amplitude, "restitution": args.restitution},
                "from_runs": [str(f) for f in folders],
                "cpu_seconds_main": time.process_time() - c0,
            },
        }  # fmt: skip
    else:
        spec.check(_option)
        check_output(args.out, force=args.force, option="--out")
        if args.keep_runs:
            keep = check_output(args.keep_runs, directory=True, option="--keep-runs")
            for name in spec.spectrum_spec().run_file_names():
                check_output(keep / name, inputs=[args.out], force=args.force,
                             option="--keep-runs")  # fmt: skip
        check_spectrum_work(spec.spectrum_spec())
        doc = run_nonlinear(spec, _option)
    write_json(args.out, doc)
    if args.json:
        print(dumps(doc))
    else:
        r = doc["records"][0]
        print(
            f"H = {r['value']:.4g} +- {r['err']:.2g} ({r['sigma_from_zero']:.1f} sigma from 0, "
            f"{r['replicas']} replicas); theory {r['theory_paper']:.4g} (paper), "
            f"{r['theory_enskog']:.4g} (Enskog); hydro {r['hydro_paper']:.4g} (paper), "
            f"{r['hydro_enskog']:.4g} (Enskog); wrote {args.out}"
        )
    return 0
