"""``shearband bench dem``: DEM throughput (particle-steps/s) and integrator accuracy.

Throughput: N = 8192 at the paper's two boxes (L = 189 d, nu_0 = 0.18; L = 155 d,
nu_0 = 0.268), dt = t_c/20, with 1 and 2 threads, after a warm-up (compilation, first
reordering).  Wall time and process CPU time are both reported because the machine may be
shared; ``cpu_particle_steps_per_s`` is the rate per CPU-second used (summed over threads).
On a loaded machine the 2-thread kernel stalls (each step has two parallel regions);
``OMP_WAIT_POLICY=passive`` softens that.  ``--accuracy``:
measured restitution and contact duration against the exact spring-dashpot values for
dt = t_c/10 ... t_c/100 with the run time of each.  ``--observables``: the cost of recording
the observables (:mod:`shearband.dem.observables`) every 1000, 100 and 10 steps, as the
throughput of the whole run loop (``Simulation.run`` writing a trajectory) against the same
run without observables.  ``--stress``: the same for the four series of a rheology run
(temperature, pressure tensor, its contact part, dissipation) at N = 8192 and N = 2048
(:func:`run_stress_bench`).
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path
from typing import Any


def register(bench_subparsers: Any) -> None:
    """Add ``shearband bench dem``."""
    p = bench_subparsers.add_parser("dem", help="DEM particle-steps per second / accuracy")
    p.add_argument("--quick", action="store_true", help="short timing runs")
    p.add_argument("--json", action="store_true", help="print a JSON list of records")
    p.add_argument("--accuracy", action="store_true", help="restitution/contact time vs dt")
    p.add_argument(
        "--observables", action="store_true", help="cost of recording observables in a run"
    )
    p.add_argument(
        "--stress", action="store_true", help="cost of the stress observables (rheology rows)"
    )
    p.set_defaults(func=run_bench)


def throughput(
    box_length: float, threads: int, steps: int, n: int = 8192, max_seconds: float = 30.0
) -> dict[str, Any]:
    """Measure one throughput record (see module docstring).

    Runs ``steps`` steps in chunks of 500, stopping early once ``max_seconds`` of wall time
    have passed (a loaded machine can stall the multi-threaded kernel); ``steps`` in the
    record is the number actually timed.
    """
    from ..dem import Simulation
    from ..params import ShearBox

    sim = Simulation(ShearBox(n, box_length=box_length), seed=0, threads=threads)
    sim.advance(200)  # warm-up: compile / load the cache, first reorder
    b0 = sim.diagnostics()["n_list_builds"]
    done = 0
    w0, c0 = time.perf_counter(), time.process_time()
    while done < steps and time.perf_counter() - w0 < max_seconds:
        k = min(500, steps - done)
        sim.advance(k)
        done += k
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    return {
        "area_fraction": sim.box.nu0,
        "box_length": box_length,
        "n": n,
        "threads": threads,
        "dt": sim.dt,
        "steps": done,
        "particle_steps_per_s": n * done / wall,
        "cpu_particle_steps_per_s": n * done / cpu,
        "list_builds": sim.diagnostics()["n_list_builds"] - b0,
        "load_average_1min": os.getloadavg()[0],
    }


def observables_cost(
    box_length: float, every: int, steps: int, n: int = 8192, repeat: int = 3
) -> dict[str, Any]:
    """Throughput of ``Simulation.run`` with observables every ``every`` steps (0: none).

    One warmed-up simulation per call; ``repeat`` runs of ``steps`` steps each, the best
    (least disturbed by other load) is reported with the CPU time it took.
    """
    from ..dem import Simulation
    from ..params import ShearBox

    sim = Simulation(ShearBox(n, box_length=box_length), seed=0, threads=1)
    sim.advance(200)
    best = None
    with tempfile.TemporaryDirectory() as d:
        for k in range(repeat):
            path = Path(d) / f"obs{k}.h5"
            c0 = time.process_time()
            w0 = time.perf_counter()
            sim.run(
                until_t=(sim.step + steps) * sim.dt,
                path=path,
                progress=False,
                observables_every=every,
            )
            wall, cpu = time.perf_counter() - w0, time.process_time() - c0
            if best is None or cpu < best[1]:
                best = (wall, cpu)
    assert best is not None
    return {
        "box_length": box_length,
        "n": n,
        "observables_every": every,
        "steps": steps,
        "particle_steps_per_s": n * steps / best[0],
        "cpu_particle_steps_per_s": n * steps / best[1],
        "load_average_1min": os.getloadavg()[0],
    }


#: Columns of the printed tables: (header, record key, format).
_ACCURACY_COLUMNS = [
    ("dt/t_c", "dt_over_tc", "8.3f"),
    ("e", "restitution", "10.6f"),
    ("e err", "restitution_rel_error", "10.2e"),
    ("t_c meas", "contact_time", "10.6f"),
    ("t_c err", "contact_time_rel_error", "10.2e"),
    ("loss err", "oblique_loss_rel_error", "10.2e"),
    ("(no corr)", "oblique_loss_rel_error_no_corrector", "10.2e"),
    ("s", "seconds", "7.3f"),
]
_THROUGHPUT_COLUMNS = [
    ("L", "box_length", "6.0f"),
    ("nu0", "area_fraction", "6.3f"),
    ("N", "n", "6d"),
    ("thr", "threads", "4d"),
    ("dt", "dt", "9.3e"),
    ("steps", "steps", "6d"),
    ("p-steps/s", "particle_steps_per_s", "10.3e"),
    ("per cpu-s", "cpu_particle_steps_per_s", "10.3e"),
    ("builds", "list_builds", "6d"),
    ("load", "load_average_1min", "5.2f"),
]
_OBSERVABLES_COLUMNS = [
    ("every", "observables_every", "6d"),
    ("steps", "steps", "6d"),
    ("p-steps/s", "particle_steps_per_s", "10.3e"),
    ("per cpu-s", "cpu_particle_steps_per_s", "10.3e"),
    ("rel", "relative_to_none", "6.3f"),
    ("load", "load_average_1min", "5.2f"),
]


def _print(rows: list[dict[str, Any]], columns: list[tuple[str, str, str]], json_out: bool) -> None:
    """Print ``rows`` as JSON or as a table of ``columns``."""
    from ..io import dumps

    if json_out:
        print(dumps(rows, indent=1))
        return
    print(" ".join(f"{head:>{fmt.split('.')[0].rstrip('dfe')}}" for head, _, fmt in columns))
    for r in rows:
        print(" ".join(f"{r[key]:{fmt}}" for _, key, fmt in columns))


def run_bench(args: argparse.Namespace) -> int:
    """Run the benchmark and print a table or JSON."""
    if args.observables:
        steps = 2000 if args.quick else 20000
        rows = [observables_cost(189.0, every, steps) for every in (0, 1000, 100, 10)]
        for r in rows:
            r["relative_to_none"] = (
                r["cpu_particle_steps_per_s"] / rows[0]["cpu_particle_steps_per_s"]
            )
        _print(rows, _OBSERVABLES_COLUMNS, args.json)
        if not args.json:
            print("every 0: no observables; rel: CPU throughput relative to it (L = 189, N = 8192)")
        return 0
    if getattr(args, "stress", False):
        return run_stress_bench(args)
    if args.accuracy:
        from ..dem.collision import accuracy_table

        _print(accuracy_table(), _ACCURACY_COLUMNS, args.json)
        if not args.json:
            print("loss err: mean oblique-collision energy loss against dt = t_c/400")
        return 0
    from ..dem.config import max_threads

    steps = 2000 if args.quick else 20000
    records = [
        throughput(L, threads, steps, max_seconds=5.0 if args.quick else 30.0)
        for L in (189.0, 155.0)
        for threads in (1, 2)
        if threads <= max_threads()
    ]
    _print(records, _THROUGHPUT_COLUMNS, args.json)
    return 0


# -- the stress observables (pressure tensor, dissipation): shearband rheology's rows ------
_STRESS_COLUMNS = [
    ("N", "n", "6d"),
    ("nu0", "area_fraction", "6.3f"),
    ("every", "observables_every", "6d"),
    ("recorded", "recorded", "12s"),
    ("per cpu-s", "cpu_particle_steps_per_s", "10.3e"),
    ("us/row", "cpu_us_per_row", "8.1f"),
    ("cost", "cost_fraction", "7.3f"),
    ("load", "load_average_1min", "5.2f"),
]


def stress_cost(n: int, area_fraction: float, every: int, names, steps: int, repeat: int = 3):
    """CPU throughput of ``Simulation.run`` recording ``names`` every ``every`` steps.

    Best (least disturbed) of ``repeat`` runs of ``steps`` steps on one warmed-up, sheared
    simulation; ``names = ()`` with ``every = 0`` is the reference without observables.
    """
    from ..dem import Simulation
    from ..params import ShearBox

    sim = Simulation(ShearBox(n, area_fraction=area_fraction), seed=0, threads=1, noise=0.05)
    sim.advance(2000)
    best = None
    with tempfile.TemporaryDirectory() as d:
        for k in range(repeat):
            c0 = time.process_time()
            sim.run(
                until_t=(sim.step + steps) * sim.dt,
                path=Path(d) / f"s{k}.h5",
                progress=False,
                observables_every=every,
                observables=list(names),
            )
            cpu = time.process_time() - c0
            best = cpu if best is None else min(best, cpu)
    assert best is not None
    return {
        "n": n,
        "area_fraction": area_fraction,
        "observables_every": every,
        "recorded": "+".join(names) if names else "none",
        "steps": steps,
        "cpu_seconds": best,
        "cpu_particle_steps_per_s": n * steps / best,
        "load_average_1min": os.getloadavg()[0],
    }


def run_stress_bench(args: argparse.Namespace) -> int:
    """``shearband bench dem --stress``: the cost of recording the stress observables.

    Rows for the paper's box (N = 8192, nu_0 = 0.18) and the rheology's (N = 2048,
    nu = 0.3): no observables, ``temperature`` alone, and the four series a rheology run
    records (:data:`shearband.rheology.runs.STRESS_OBSERVABLES`), every 1000, 200 and 50
    steps (50: the rheology default).  ``cost``: extra CPU time over the run without
    observables, as a fraction of that run; ``us/row``: the extra CPU per recorded row.
    """
    from ..rheology.runs import STRESS_OBSERVABLES

    steps = 4000 if args.quick else 20000
    rows = []
    for n, nu in ((8192, 0.18), (2048, 0.3)):
        ref = stress_cost(n, nu, 0, (), steps)
        ref["cost_fraction"] = 0.0
        ref["cpu_us_per_row"] = 0.0
        rows.append(ref)
        for every in (1000, 200, 50):
            for names in (("temperature",), STRESS_OBSERVABLES):
                r = stress_cost(n, nu, every, names, steps)
                extra = r["cpu_seconds"] - ref["cpu_seconds"]
                r["cost_fraction"] = extra / ref["cpu_seconds"]
                r["cpu_us_per_row"] = 1e6 * extra / (steps / every)
                rows.append(r)
    for r in rows:
        r["recorded"] = {"none": "none", "temperature": "temperature"}.get(
            r["recorded"], "T+stress(4)"
        )
    _print(rows, _STRESS_COLUMNS, args.json)
    if not args.json:
        print(
            "cost: extra CPU over the run without observables (fraction of it); "
            "T+stress(4): temperature, pressure_tensor, pressure_tensor_contact, dissipation"
        )
    return 0
