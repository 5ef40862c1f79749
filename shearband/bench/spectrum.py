"""``shearband bench spectrum``: what a ``shearband spectrum`` run costs, from short samples.

The runs of the spectroscopy (:func:`shearband.compare.spectroscopy.plan_runs`,
:func:`~shearband.compare.spectroscopy.run_specs`: the same box, contact law, starts and
mode-sum recording) are sampled instead of run: after the pilot run (timed, it is part of
the serial cost) one steady and one seeded run advance ``--warmup-t`` (untimed: the kernels
load, the random start cools), then ``--sample-t`` through the run loop that records the
mode sums (:meth:`shearband.dem.Simulation.run`) and the same time again through plain
stepping.  All times are CPU times of this process (``time.process_time``), so the numbers
hold on a loaded machine as long as the load does not slow the cores themselves (shared
caches: a loaded machine reads high).

It prints, per kind of run, the particle-steps per CPU-second with and without the
recording, and from those the CPU of every run of the spectroscopy (its steps times the
sampled cost per step of its kind), their sum, and the wall time on ``--workers`` idle
cores: the pilot's CPU plus the makespan of the runs started as the farm starts them
(:func:`shearband.farm.makespan`); the analysis at the end (a few CPU-seconds) is not in it.
A spectroscopy that ran records the same estimate from its measured CPU times (the run
block's ``idle_wall_seconds``).  A seeded run's cost falls as its layer relaxes, so its
sample at the start reads high.  The recording share is the difference of two short CPU
timings: a few percent of noise on a busy machine (a longer ``--sample-t`` narrows it).
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path
from typing import Any

from ..cli_types import add_command

__all__ = ["register", "run_bench", "spectrum_cost"]


def register(bench_subparsers: Any) -> None:
    """Add ``shearband bench spectrum``."""
    p = add_command(
        bench_subparsers,
        "spectrum",
        """CPU and idle-core wall time of a `shearband spectrum` run, from short samples

        Samples one steady and one seeded run of the spectroscopy (the pilot run, the
        starts, the mode-sum recording of `shearband spectrum` with the same options) and
        predicts the CPU of every run and the wall time on idle cores (CPU times only).""",
    )
    p.add_argument("--area-fraction", type=float, default=0.30, help="nu_0 (default: 0.30)")
    p.add_argument("--box-length", type=float, default=60.0, help="box side L in d (default: 60)")
    p.add_argument("--restitution", type=float, default=None, help="e (default: the paper's)")
    p.add_argument("--replicas", type=int, default=8, help="seeded replicas (default: 8)")
    p.add_argument(
        "--workers", type=int, default=None, help="workers of the farm (default: the cores)"
    )
    p.add_argument(
        "--warmup-t", type=float, default=200.0, help="untimed start of each sample in 2d/U"
    )
    p.add_argument(
        "--sample-t", type=float, default=1000.0, help="timed length of each sample in 2d/U"
    )
    p.add_argument("--json", action="store_true", help="print the JSON record")
    p.set_defaults(func=run_bench)


def _cpu_per_step(sim: Any, steps: int, every: int, path: Path, record: bool) -> float:
    """CPU seconds per step of ``steps`` steps of ``sim``, with or without the recording."""
    from ..modes.series import SERIES_NAME  # deferred: loads h5py

    c0 = time.process_time()
    if record:
        sim.run(
            until_t=(sim.step + steps) * sim.dt,
            path=path,
            progress=False,
            observables_every=every,
            observables=[SERIES_NAME],
        )
    else:
        sim.advance(steps)
    return (time.process_time() - c0) / steps


def spectrum_cost(
    area_fraction: float,
    box_length: float,
    *,
    restitution: float | None = None,
    replicas: int = 8,
    workers: int | None = None,
    warmup_t: float = 200.0,
    sample_t: float = 1000.0,
) -> dict[str, Any]:
    """Sample the runs of ``shearband spectrum`` and predict its CPU and idle-core wall time.

    Parameters
    ----------
    area_fraction, box_length, restitution, replicas
        As ``SpectrumSpec`` (``nu_0``; ``L`` in ``d``; ``e``; seeded replicas); the other
        options are the spectroscopy's defaults.
    workers : int, optional
        Worker processes of the farm (default: the cores, at most the runs).
    warmup_t, sample_t : float
        Untimed start and timed length of each sample (:math:`2d/U`, both > 0).

    Returns
    -------
    dict
        ``n``, ``runs`` (per kind: ``kind``, ``count``, ``steps`` per run,
        ``particle_steps_per_cpu_s`` with the recording and ``..._plain`` without,
        ``recording_share``), ``pilot_cpu_seconds``, ``cpu_seconds_runs`` (predicted),
        ``workers``, ``idle_wall_seconds`` (predicted: pilot + makespan), ``particle_steps``.

    Raises
    ------
    ValueError
        For a spec outside its valid ranges, or non-positive sample times.
    """
    from ..compare.spectroscopy import SpectrumSpec, plan_runs, run_specs  # deferred: theory
    from ..farm import default_workers, makespan, start_order  # deferred: loads tqdm on use
    from ..modes.ensemble import (  # deferred: loads h5py (and numba, in its functions)
        ensemble_costs,
        start_run,
        steady_temperature,
    )

    for name, v in (("warmup_t", warmup_t), ("sample_t", sample_t)):
        if not v > 0:
            raise ValueError(f"{name} {v!r} is outside the valid range (0, inf)")
    spec = SpectrumSpec(
        area_fraction=area_fraction, box_length=box_length, restitution=restitution,
        replicas=replicas, workers=workers, progress=False,
    )  # fmt: skip
    spec.check()
    plan = plan_runs(spec)
    box, law = plan.box, plan.law
    c0 = time.process_time()
    temp = steady_temperature(box.n, box.box_length, law.k_n, law.eta_n, seed=spec.seed + 999)
    pilot = time.process_time() - c0
    kinds: list[dict[str, Any]] = []
    with tempfile.TemporaryDirectory(prefix="shearband-bench-spectrum-") as tmp:
        specs = run_specs(spec, plan, Path(tmp), temp)
        per_step: dict[str, float] = {}
        for kind in ("steady", "seeded"):
            mine = [s for s in specs if s.kind == kind]
            sim = start_run(mine[0].to_dict())
            sim.advance(plan.steps(warmup_t))
            steps = max(plan.observables_every, plan.steps(sample_t))
            path = Path(tmp) / f"{kind}.h5"
            # one untimed sample first: the run loop's imports are a worker's, not a run's
            _cpu_per_step(sim, plan.observables_every, plan.observables_every, path, True)
            rec = _cpu_per_step(sim, steps, plan.observables_every, path, True)
            plain = _cpu_per_step(sim, steps, plan.observables_every, path, False)
            per_step[kind] = rec
            kinds.append(
                {
                    "kind": kind,
                    "count": len(mine),
                    "steps": plan.steps(mine[0].until_t),
                    "particle_steps_per_cpu_s": box.n / rec,
                    "particle_steps_per_cpu_s_plain": box.n / plain,
                    "recording_share": rec / plain - 1.0,
                }
            )
    cpu = [plan.steps(s.until_t) * per_step[s.kind] for s in specs]
    n_workers = default_workers(len(specs), workers)
    wall = pilot + makespan(cpu, n_workers, start_order(len(specs), ensemble_costs(specs)))
    return {
        "n": box.n,
        "area_fraction": box.area_fraction,
        "box_length": box.box_length,
        "runs": kinds,
        "particle_steps": float(sum(box.n * plan.steps(s.until_t) for s in specs)),
        "pilot_cpu_seconds": pilot,
        "cpu_seconds_runs": float(sum(cpu)),
        "workers": n_workers,
        "idle_wall_seconds": wall,
        "units": "seconds of CPU (process time); particle-steps per CPU-second",
    }


def run_bench(args: argparse.Namespace) -> int:
    """Execute ``shearband bench spectrum``; returns the exit status."""
    from ..io import dumps  # deferred: loads h5py

    out = spectrum_cost(
        args.area_fraction, args.box_length, restitution=args.restitution,
        replicas=args.replicas, workers=args.workers, warmup_t=args.warmup_t,
        sample_t=args.sample_t,
    )  # fmt: skip
    if args.json:
        print(dumps(out))
        return 0
    print(
        f"spectrum cost: N = {out['n']} disks, L = {out['box_length']:g} d, "
        f"nu_0 = {out['area_fraction']:.4g} (CPU times, {os.cpu_count()} core(s) here)"
    )
    print("| kind | runs | steps each | particle-steps/CPU-s | plain stepping | recording |")
    print("|---|---|---|---|---|---|")
    for k in out["runs"]:
        print(
            f"| {k['kind']} | {k['count']} | {k['steps']:.3g} | "
            f"{k['particle_steps_per_cpu_s']:.3g} | {k['particle_steps_per_cpu_s_plain']:.3g} | "
            f"{k['recording_share']:+.1%} |"
        )
    print(
        f"{out['particle_steps']:.3g} particle-steps: about {out['cpu_seconds_runs']:.0f} CPU-s "
        f"of runs, pilot {out['pilot_cpu_seconds']:.1f} CPU-s; about "
        f"{out['idle_wall_seconds']:.0f} s of wall on {out['workers']} idle worker(s) "
        "(without the analysis)"
    )
    return 0
