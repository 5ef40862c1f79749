"""``shearband bench dem``: DEM throughput (particle-steps/s) and integrator accuracy.

Throughput: N = 8192 at the paper's two area fractions (L = 189 d, nu_0 = 0.18; L = 155 d,
nu_0 = 0.268) and N = 32768 at the same area fractions (L = 378 d, 310 d), dt = t_c/20, with
1 and 2 threads, after a warm-up (compilation, first reordering). The thread counts of a box
are measured in rounds on one simulation (:func:`paired_throughput`; seven rounds of 200 000
/ 7 steps at N = 8192 and a quarter of that at 32768, about half a second each; ``--quick``:
three rounds of a tenth of that), and within a round in slices (:data:`SLICES_PER_ROUND`)
that take turns, so that every rate of a round is measured over the same moments: ``ratio``
is the median over the rounds of the 2-thread rate over the 1-thread rate of the same round,
so a load that changes during the run hits both alike; the last line prints these ratios for
nu_0 = 0.18. Each round also runs two independent copies of the box at once, one per thread
(the serial kernel on each, :func:`replica_rounds`): ``2 jobs`` is the median over rounds of
their summed rate over the 1-thread rate, the most two threads of this machine gave two jobs
that share nothing at those moments, and ``eff`` the median of the 2-thread rate over theirs
(how much of that the two-thread kernel gets). Where the two-thread kernel runs, each round
also times it with its split between the threads fixed at N/2: ``bal`` is the median over
rounds of the balanced kernel's rate over that one's (what the balancing of
:mod:`shearband.dem.kernels.balance` gives at that moment), ``split`` the share of the disks
the balanced kernel's thread 0 owned at the end of a round (median; 0.5 is even).
``p-steps/s`` is the best round's wall rate, ``median`` the median round's. ``kernel`` says
which kernel ran: with 2 threads requested the engine runs the serial kernel below
:data:`shearband.dem.kernels.PARALLEL_MIN_PARTICLES` disks (``--raw``: always the two-thread
one, "parallel" in the table, to measure it; both give the same bits). Wall time and process
CPU time are both reported because the machine may be shared; ``cpu_particle_steps_per_s``
is the rate per CPU-second used (summed over threads, a thread spinning at a barrier
included), which only means one core's speed for one thread.
``--lammps``: LAMMPS on 2 MPI ranks on the same state and deck (:func:`lammps_throughput`)
and the ratio of our best rate at N = 8192, nu_0 = 0.18 to it.  ``--accuracy``:
measured restitution and contact duration against the exact spring-dashpot values for
dt = t_c/10 ... t_c/100 with the run time of each.  ``--observables``: the cost of recording
the observables (:mod:`shearband.dem.observables`) every 1000, 100 and 10 steps, as the
throughput of the whole run loop (``Simulation.run`` writing a trajectory) against the same
run without observables.  ``--profile``: where one thread's particle-step goes
(:func:`step_profile`).  ``--stress``: the same for the four series of a rheology run
(temperature, pressure tensor, its contact part, dissipation) at N = 8192 and N = 2048
(:func:`run_stress_bench`).

This module is longer than 600 lines because every file of ``shearband/bench`` is one
``shearband bench`` subcommand (``tests/test_cli.py``): the throughput, scaling, accuracy,
observables, stress and LAMMPS benchmarks and their report code are the one ``bench dem``
command.
"""

from __future__ import annotations

import argparse
import math
import os
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

from ..cli_types import add_command
from ..docstrings import fill_in_docstring


def register(bench_subparsers: Any) -> None:
    """Add ``shearband bench dem``."""
    p = add_command(bench_subparsers, "dem", "DEM particle-steps per second / accuracy")
    p.add_argument("--quick", action="store_true", help="short timing runs")
    p.add_argument("--json", action="store_true", help="print a JSON list of records")
    p.add_argument("--accuracy", action="store_true", help="restitution/contact time vs dt")
    p.add_argument(
        "--observables", action="store_true", help="cost of recording observables in a run"
    )
    p.add_argument(
        "--stress", action="store_true", help="cost of the stress observables (rheology rows)"
    )
    p.add_argument("--raw", action="store_true", help="2 threads always run the two-thread kernel")
    p.add_argument(
        "--scaling",
        action="store_true",
        help="N = 1e3 ... 1e6 at nu_0 = 0.18: rates on 1 and 2 threads, list builds, memory",
    )
    p.add_argument(
        "--lammps",
        action="store_true",
        help="also time LAMMPS on 2 MPI ranks on the same state (N = 8192, nu_0 = 0.18)",
    )
    p.add_argument(
        "--profile",
        action="store_true",
        help="one thread's CPU time a particle-step: the whole step, list build, drift, rest",
    )
    p.add_argument("--sizes", default="8192,32768", help="numbers of disks (default 8192,32768)")
    p.add_argument(
        "--area-fractions",
        default=None,
        help="area fractions of the throughput boxes (default: the paper's 0.18 and 0.268, "
        "the boxes of L = 189 d and 155 d at N = 8192)",
    )
    p.set_defaults(func=run_bench)


def _use_kernel(sim: Any, threads: int, raw: bool, balance: bool = True) -> str:
    """Make ``sim`` step with ``threads`` (``raw``: the two-thread kernel for any ``threads > 1``).

    ``balance=False`` runs the two-thread kernel with its split fixed at N/2 (no balancing,
    :mod:`shearband.dem.kernels.balance`).  Returns the kernel that runs, ``"serial"`` or
    ``"parallel"``.
    """
    import functools

    from ..dem import kernels as dem_kernels

    sim.config = sim.config.replace(threads=threads)
    if "_kernel" in sim.__dict__:
        del sim._kernel
    if (raw or not balance) and threads > 1:
        team = functools.partial(dem_kernels.advance_team, balance=balance)

        def kernel() -> Any:
            return team

        sim._kernel = kernel
    parallel = threads > 1 and (raw or dem_kernels.effective_threads(threads, sim.n) > 1)
    return "parallel" if parallel else "serial"


@fill_in_docstring
def throughput(
    box_length: float,
    threads: int,
    steps: int,
    n: int = 8192,
    max_seconds: float = 30.0,
    raw: bool = False,
) -> dict[str, Any]:
    """Measure one throughput record (see module docstring).

    Runs ``steps`` steps in chunks of 500, stopping early once ``max_seconds`` of wall time
    have passed (a loaded machine can stall the multi-threaded kernel); ``steps`` in the
    record is the number actually timed.

    Parameters
    ----------
    box_length : float
        {ARG_BOX_LENGTH}
    threads, steps, n : int
        Threads, steps to time, disks.
    max_seconds : float
        Wall-time limit (s).
    raw : bool
        Run the two-thread kernel for any ``threads > 1`` (not the engine's choice by size).

    Returns
    -------
    dict
        A record of :func:`paired_throughput`.
    """
    return paired_throughput(box_length, (threads,), steps, n, 1, max_seconds, raw)[0]


@fill_in_docstring
def paired_throughput(
    box_length: float,
    thread_counts: tuple[int, ...],
    steps: int,
    n: int = 8192,
    rounds: int = 3,
    max_seconds: float = 30.0,
    raw: bool = False,
    replicas: bool = False,
) -> list[dict[str, Any]]:
    """Throughput of one box for each thread count, measured in alternating rounds.

    One simulation (N = ``n`` disks, side ``box_length``) is warmed up, then advanced
    ``rounds`` times by ``steps // rounds`` steps with each thread count (a thread count's
    share of a round stops early after ``max_seconds / rounds`` of wall time).  A round is
    cut into :data:`SLICES_PER_ROUND` slices: every timed variant (each thread count, the
    fixed split and the two jobs below) runs one slice in turn (chunks of 500 steps), in an
    order reversed from slice to slice, so that a change of the machine's load hits all of
    them alike (the two threads of a virtual machine are two whole cores in one tenth of a
    second and share one in the next).
    Per count: the best round's wall rate (``particle_steps_per_s``), the median
    (``particle_steps_per_s_median``) and the CPU rate; ``ratio`` is the median over rounds
    of the per-round ratio to the first count (a paired comparison).

    With ``replicas`` each round also runs two independent copies of the box at once, one
    on each of two threads (the serial kernel on each; :func:`replica_rounds`): the rate the
    machine gives two jobs that share nothing, the ceiling of any two-thread kernel there.
    The 2-thread record then carries ``replica_ratio`` (median over rounds of that rate over
    the 1-thread rate) and ``efficiency`` (median over rounds of the 2-thread rate over it).
    Where two threads run the two-thread kernel, each round also runs it with its split
    fixed at N/2 (:mod:`shearband.dem.kernels.balance`), next to the balanced run: the
    2-thread record carries ``balance_gain``, the median over rounds of the balanced rate
    over the fixed one, and ``split_fraction``, the median over rounds of the balanced
    kernel's split (the share of the disks thread 0 owned at the round's end).

    Parameters
    ----------
    box_length : float
        {ARG_BOX_LENGTH}
    thread_counts : tuple of int
        The thread counts compared; the first is the reference of ``ratio``.
    steps, n, rounds : int
        Steps per count (all rounds), disks, rounds.
    max_seconds : float
        Wall-time limit per count (s).
    raw : bool
        Run the two-thread kernel for any thread count > 1 (not the engine's choice by size).
    replicas : bool
        Also time two independent copies on two threads (needs 1 and 2 in
        ``thread_counts``).

    Returns
    -------
    list of dict
        One record per thread count.
    """
    import statistics

    from ..dem import Simulation
    from ..dem import kernels as dem_kernels
    from ..params import ShearBox

    sim = Simulation(ShearBox(n, box_length=box_length), seed=0, threads=1)
    kinds = {}
    for threads in thread_counts:  # warm-up: compile / load the cache, first reorder
        kinds[threads] = _use_kernel(sim, threads, raw)
        sim.advance(100)
    twin = None
    if replicas and 1 in thread_counts and 2 in thread_counts:
        twin = Simulation.from_config(sim.config.replace(seed=1, threads=1))
        twin.advance(100)
    per_round = max(1, steps // rounds)
    per_slice = max(1, -(-per_round // SLICES_PER_ROUND))
    limit = max_seconds / rounds
    # the two-thread kernel with its split fixed at N/2, timed beside the balanced one
    fixed = 2 in thread_counts and kinds[2] == "parallel"
    variants = [(t, True) for t in thread_counts] + ([(2, False)] if fixed else [])
    tasks: list[Any] = variants + (["jobs"] if twin is not None else [])
    fixed_wall: list[float] = []
    splits: list[float] = []
    pair_wall: list[float] = []
    pair_secs: list[float] = []
    wall: dict[int, list[float]] = {t: [] for t in thread_counts}
    cpu: dict[int, list[float]] = {t: [] for t in thread_counts}
    done_steps = {t: 0 for t in thread_counts}
    builds = {t: 0 for t in thread_counts}
    jobs_pool = ThreadPoolExecutor(max_workers=1) if twin is not None else None
    try:
        for k in range(rounds):
            # a round: each task runs per_slice steps in turn, in alternating order (A B C,
            # C B A, ...), until each has run per_round steps or used its time
            r_steps = dict.fromkeys(tasks, 0)
            r_wall = dict.fromkeys(tasks, 0.0)
            r_cpu = dict.fromkeys(tasks, 0.0)
            r_builds = dict.fromkeys(tasks, 0)
            split = 0.5
            pair_steps = 0.0  # particle-steps of the two jobs
            s = 0
            while True:
                active = [v for v in tasks if r_steps[v] < per_round and r_wall[v] < limit]
                if not active:
                    break
                for v in active if (k + s) % 2 == 0 else active[::-1]:
                    m = min(per_slice, per_round - r_steps[v])
                    threads, balance = (1, True) if v == "jobs" else v
                    _use_kernel(sim, threads, raw, balance)
                    w0, c0 = time.perf_counter(), time.process_time()
                    if v == "jobs":
                        rate = replica_rounds((sim, twin), m, limit, jobs_pool)
                        pair_steps += rate * (time.perf_counter() - w0)
                    else:
                        b0 = sim.diagnostics()["n_list_builds"]
                        for c in range(0, m, 500):
                            sim.advance(min(500, m - c))
                        r_builds[v] += int(sim.diagnostics()["n_list_builds"] - b0)
                    r_wall[v] += time.perf_counter() - w0
                    r_cpu[v] += time.process_time() - c0
                    r_steps[v] += m
                    if fixed and v == (2, True):
                        split = sim._meta[dem_kernels.META_SPLIT] / n
                s += 1
            for v in variants:
                threads, balance = v
                if not balance:
                    fixed_wall.append(n * r_steps[v] / r_wall[v])
                    continue
                if fixed and threads == 2:
                    splits.append(split)
                wall[threads].append(n * r_steps[v] / r_wall[v])
                cpu[threads].append(n * r_steps[v] / max(r_cpu[v], 1e-9))
                done_steps[threads] += r_steps[v]
                builds[threads] += r_builds[v]
            if twin is not None:
                pair_wall.append(pair_steps / r_wall["jobs"])
                pair_secs.append(r_wall["jobs"])
    finally:
        if jobs_pool is not None:
            jobs_pool.shutdown()
    first = thread_counts[0]
    records = []
    for threads in thread_counts:
        ratios = [a / b for a, b in zip(wall[threads], wall[first])]
        records.append(
            {
                "area_fraction": sim.box.area_fraction,
                "box_length": box_length,
                "n": n,
                "threads": threads,
                "dt": sim.dt,
                "steps": done_steps[threads],
                "particle_steps_per_s": max(wall[threads]),
                "particle_steps_per_s_median": statistics.median(wall[threads]),
                "cpu_particle_steps_per_s": max(cpu[threads]),
                "list_builds": builds[threads],
                "list_builds_per_1000_steps": 1000.0
                * builds[threads]
                / max(1, done_steps[threads]),
                "kernel": kinds[threads],
                "ratio": statistics.median(ratios),
                "rounds": rounds,
                "state_bytes": sim.memory_bytes(),
                "load_average_1min": os.getloadavg()[0],
            }
        )
        if pair_wall and threads == 2:
            records[-1]["replica_particle_steps_per_s"] = max(pair_wall)
            records[-1]["replica_ratio"] = statistics.median(
                [a / b for a, b in zip(pair_wall, wall[1])]
            )
            records[-1]["efficiency"] = statistics.median(
                [a / b for a, b in zip(wall[2], pair_wall)]
            )
            records[-1]["replica_round_seconds"] = statistics.median(pair_secs)
        if fixed_wall and threads == 2:
            records[-1]["fixed_split_particle_steps_per_s"] = max(fixed_wall)
            records[-1]["balance_gain"] = statistics.median(
                [a / b for a, b in zip(wall[2], fixed_wall)]
            )
            records[-1]["split_fraction"] = statistics.median(splits)
    return records


def replica_rounds(
    sims: tuple[Any, Any], steps: int, max_seconds: float, pool: Any = None
) -> float:
    """Wall rate (particle-steps/s) of two simulations advanced at once, one per thread.

    Both advance ``steps`` steps in chunks of 500 (the second on a worker thread: the serial
    kernel releases the GIL), each stopping after ``max_seconds``; the rate counts
    the steps of both over the wall time until both are done.

    Parameters
    ----------
    sims : (Simulation, Simulation)
        Two independent simulations, each stepping with one thread.
    steps : int
        Steps for each.
    max_seconds : float
        Wall-time limit of each (s).
    pool : concurrent.futures.ThreadPoolExecutor, optional
        Runs the second simulation on its worker thread (kept between calls, as the
        two-thread kernel keeps its worker); default: a worker started for the call.

    Returns
    -------
    float
    """
    done = [0, 0]

    def run(k: int) -> None:
        t0 = time.perf_counter()
        while done[k] < steps and time.perf_counter() - t0 < max_seconds:
            m = min(500, steps - done[k])
            sims[k].advance(m)
            done[k] += m

    own = pool is None
    if own:
        pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="shearband-bench-replica")
    try:
        w0 = time.perf_counter()
        future = pool.submit(run, 1)
        run(0)
        future.result()
        w = time.perf_counter() - w0
    finally:
        if own:
            pool.shutdown()
    return sims[0].n * (done[0] + done[1]) / w


@fill_in_docstring
def lammps_throughput(
    box_length: float, n: int = 8192, steps: int = 4000, ranks: int = 2
) -> dict[str, Any]:
    """LAMMPS' particle-steps/s on ``ranks`` MPI ranks for the deck of our warmed-up state.

    The deck is :func:`shearband.lammps.write_deck`'s without output (no dump, no pressure,
    one thermo line), run with ``mpiexec -n RANKS lmp`` of the active environment (the
    ``lammps`` extra).  The start-up (reading the data file, the first neighbour list) is
    taken out by timing a 0-step deck of the same state and subtracting.

    Parameters
    ----------
    box_length : float
        {ARG_BOX_LENGTH}
    n, steps, ranks : int
        Disks, timed steps and MPI ranks.

    Returns
    -------
    dict
        ``code``, ``n``, ``box_length``, ``steps``, ``particle_steps_per_s``, ``startup_s``, ...
    """
    import shutil
    import subprocess
    import sys

    from ..dem import Simulation
    from ..lammps import write_deck
    from ..params import ShearBox

    bindir = Path(sys.prefix) / "bin"
    mpiexec = shutil.which("mpiexec", path=str(bindir)) or shutil.which("mpiexec")
    lmp = shutil.which("lmp", path=str(bindir)) or shutil.which("lmp")
    if mpiexec is None or lmp is None:
        raise RuntimeError("LAMMPS timing needs mpiexec and lmp (pip install -e '.[lammps]')")
    sim = Simulation(ShearBox(n, box_length=box_length), seed=0, threads=1)
    sim.advance(200)
    f = sim.frame()
    assert f.velocities is not None  # a DEM frame always carries velocities
    seconds = {}
    with tempfile.TemporaryDirectory() as d:
        for k in (0, steps):
            deck = write_deck(
                Path(d) / f"steps{k}", sim.box, sim.contact, f.positions, f.velocities,
                dt=sim.dt, n_steps=k, offset=f.offset, thermo_every=max(k, 1),
            )  # fmt: skip
            cmd = [mpiexec, "-n", str(ranks), lmp, "-in", deck.input_path.name]
            cmd += ["-log", "none", "-screen", "none", "-nocite"]
            w0 = time.perf_counter()
            subprocess.run(cmd, cwd=deck.input_path.parent, check=True, timeout=3600)
            seconds[k] = time.perf_counter() - w0
    run = max(seconds[steps] - seconds[0], 1e-9)
    return {
        "code": f"LAMMPS, {ranks} MPI ranks",
        "n": n,
        "box_length": box_length,
        "steps": steps,
        "particle_steps_per_s": n * steps / run,
        "startup_s": seconds[0],
        "load_average_1min": os.getloadavg()[0],
    }


@fill_in_docstring
def observables_cost(
    box_length: float, every: int, steps: int, n: int = 8192, repeat: int = 3
) -> dict[str, Any]:
    """Throughput of ``Simulation.run`` with observables every ``every`` steps (0: none).

    One warmed-up simulation per call; ``repeat`` runs of ``steps`` steps each, the best
    (least disturbed by other load) is reported with the CPU time it took.

    Parameters
    ----------
    box_length : float
        {ARG_BOX_LENGTH}
    every, steps, n, repeat : int
        Steps between observable rows (0: none), steps a run, disks, runs.

    Returns
    -------
    dict
        ``particle_steps_per_s`` (wall), ``cpu_particle_steps_per_s`` and the arguments.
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
#: Slices of a paired round: each thread count, the fixed split and the two jobs run one
#: slice of the round's steps in turn, so all of them see the machine at the same moments
#: (its two-thread capacity changes from one tenth of a second to the next).
SLICES_PER_ROUND: int = 7
#: Two independent jobs at less than this times one job: the machine did not give two cores.
TWO_CORES_MIN: float = 1.5
#: ... judged only from rounds of two jobs at least this long (s): in shorter ones starting
#: the second thread and the calls' fixed costs weigh.
TWO_CORES_MIN_SECONDS: float = 0.05
#: The default throughput boxes' area fractions: the paper's 0.18 and its "0.26" (L = 155 d
#: at N = 8192).
PAPER_AREA_FRACTIONS: tuple[float, ...] = (0.18, 8192 * math.pi / 4 / 155.0**2)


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
    ("median", "particle_steps_per_s_median", "10.3e"),
    ("kernel", "kernel", "9s"),
    ("ratio", "ratio", "6.2f"),
    ("2 jobs", "replica_ratio", "6.2f"),
    ("eff", "efficiency", "5.2f"),
    ("bal", "balance_gain", "5.2f"),
    ("split", "split_fraction", "5.2f"),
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
        print(" ".join(_cell(r.get(key), fmt) for _, key, fmt in columns))


def _cell(value: Any, fmt: str) -> str:
    """``value`` in ``fmt``, or a dash of the column's width if it was not measured."""
    if value is None:
        return f"{'-':>{fmt.split('.')[0].rstrip('dfes')}}"
    return f"{value:{fmt}}"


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
    if getattr(args, "scaling", False):
        return run_scaling_bench(args)
    if getattr(args, "profile", False):
        return run_profile_bench(args)
    if args.accuracy:
        from ..dem.collision import accuracy_table

        _print(accuracy_table(), _ACCURACY_COLUMNS, args.json)
        if not args.json:
            print("loss err: mean oblique-collision energy loss against dt = t_c/400")
        return 0
    from ..dem.config import max_threads
    from ..params import MAX_PACKING_FRACTION
    from . import float_list, int_list

    sizes = int_list(args.sizes, "--sizes", 2)
    fractions = PAPER_AREA_FRACTIONS
    if getattr(args, "area_fractions", None) is not None:
        fractions = float_list(args.area_fractions, "--area-fractions", 0.0, MAX_PACKING_FRACTION)
    # rounds of about half a second at the default (a tenth with --quick): the latency
    # between the two cores of a virtual machine changes on a scale of seconds (the host
    # moves its virtual CPUs), and a 2-thread step pays it at every barrier
    steps = 2000 if args.quick else 200000
    counts = tuple(t for t in (1, 2) if t <= max_threads())
    records = []
    for n in sizes:
        for nu in fractions:
            L = math.sqrt(n * math.pi / 4 / nu)
            records.extend(
                paired_throughput(
                    L,
                    counts,
                    steps if n <= 8192 else max(steps // 4, 1500),
                    n=n,
                    rounds=3 if args.quick else 7,
                    max_seconds=10.0 if args.quick else 60.0,
                    raw=args.raw,
                    replicas=len(counts) == 2,
                )
            )
    lammps = None
    if getattr(args, "lammps", False):
        L = math.sqrt(8192 * math.pi / 4 / 0.18)
        lammps = lammps_throughput(L, 8192, steps=1000 if args.quick else 8000)
        ours = [r for r in records if r["n"] == 8192 and abs(r["area_fraction"] - 0.18) < 1e-9]
        if ours:
            best = max(r["particle_steps_per_s"] for r in ours)
            lammps["ours_best_over_lammps"] = best / lammps["particle_steps_per_s"]
    if args.json:
        _print(records + ([lammps] if lammps else []), _THROUGHPUT_COLUMNS, True)
        return 0
    _print(records, _THROUGHPUT_COLUMNS, False)
    print(_ratio_summary(records, 0.18 if 0.18 in fractions else fractions[0]))
    if lammps is not None:
        line = (
            f"{lammps['code']}, N = 8192, nu_0 = 0.18, same state, no output: "
            f"{lammps['particle_steps_per_s']:.3e} particle-steps/s"
        )
        if "ours_best_over_lammps" in lammps:
            line += f"; best of 1 and 2 threads / LAMMPS = {lammps['ours_best_over_lammps']:.2f}"
        print(line)
    return 0


def _ratio_summary(records: list[dict[str, Any]], area_fraction: float = 0.18) -> str:
    """One line: the paired 2-thread / 1-thread ratios of the boxes at ``area_fraction``."""
    rows = [
        r for r in records if r["threads"] == 2 and abs(r["area_fraction"] - area_fraction) < 1e-9
    ]
    parts = [f"N = {r['n']} {r['ratio']:.2f}" for r in rows]
    if not parts:
        return "2 threads / 1 thread: not measured (one thread available)"
    line = (
        f"2 threads / 1 thread at nu_0 = {area_fraction:g} (median of the paired rounds): "
        + ", ".join(parts)
    )
    jobs = [f"N = {r['n']} {r['replica_ratio']:.2f}" for r in rows if "replica_ratio" in r]
    if jobs:
        line += "; two independent jobs / one: " + ", ".join(jobs)
    short = [
        str(r["n"])
        for r in rows
        if r.get("replica_ratio", TWO_CORES_MIN) < TWO_CORES_MIN
        and r.get("replica_round_seconds", 0.0) >= TWO_CORES_MIN_SECONDS
    ]
    if short:
        line += (
            f" (below {TWO_CORES_MIN:g} at N = {', '.join(short)}: the two threads were not two "
            "whole cores in this run, and no two-thread kernel can beat two jobs that share "
            "nothing)"
        )
    gains = [f"N = {r['n']} {r['balance_gain']:.2f}" for r in rows if "balance_gain" in r]
    if gains:
        line += "; balanced split / split fixed at N/2: " + ", ".join(gains)
    pays = parallel_pays_from(records)
    if pays is not None:
        line += f"; two threads paid at every benchmarked N >= {pays}"
    return line


def parallel_pays_from(records: list[dict[str, Any]]) -> int | None:
    """Smallest benchmarked N from which every 2-thread ratio of the two-thread kernel is >= 1.

    Only records whose 2-thread row ran the two-thread kernel ("parallel") count (``--raw``,
    or sizes from :data:`shearband.dem.kernels.PARALLEL_MIN_PARTICLES` on), at every area
    fraction.  None if
    no such record exists or the ratio is below 1 at the largest size: the value to set
    ``PARALLEL_MIN_PARTICLES`` to, as measured on this machine.
    """
    rows = [r for r in records if r["threads"] == 2 and r["kernel"] == "parallel"]
    best: int | None = None
    for n in sorted({int(r["n"]) for r in rows}, reverse=True):
        if all(r["ratio"] >= 1.0 for r in rows if r["n"] >= n):
            best = n
        else:
            break
    return best


# -- the stress observables (pressure tensor, dissipation): shearband rheology's rows ------
_STRESS_COLUMNS = [
    ("N", "n", "6d"),
    ("nu0", "area_fraction", "6.3f"),
    ("recorded", "recorded", "12s"),
    ("us/step", "cpu_us_per_step", "8.2f"),
    ("us/row", "cpu_us_per_row", "8.1f"),
    ("1000", "cost_1000", "7.3f"),
    ("500", "cost_500", "7.3f"),
    ("200", "cost_200", "7.3f"),
    ("100", "cost_100", "7.3f"),
    ("50", "cost_50", "7.3f"),
    ("load", "load_average_1min", "5.2f"),
]


def _min_time(func, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        c0 = time.process_time()
        func()
        best = min(best, time.process_time() - c0)
    return best


def stress_cost(n: int, area_fraction: float, rows: int = 1000, repeat: int = 5) -> list:
    """CPU cost per step and per recorded row, for ``temperature`` and the rheology's four.

    Measured in pieces, each the least disturbed (smallest CPU time) of ``repeat``, because
    on a shared machine the difference of two whole runs is lost in the noise: the CPU per
    step inside one compiled call (``advance(20 rows)``); per row, what the run loop adds:
    the end of a compiled call (``advance(1)`` minus a step) and each observable's
    ``compute`` (after a step, so that the stress sums are evaluated afresh, once for the three
    stress series).  The cost of recording every :math:`K` steps is then
    :math:`t_{row} / (K\\, t_{step})`.  The HDF5 rows are buffered and written at
    checkpoints (not included).

    Parameters
    ----------
    n : int
        Disks.
    area_fraction : float
        :math:`\\nu_0`.
    rows, repeat : int
        Rows recorded per measurement, measurements (the least CPU time is kept).

    Returns
    -------
    list of dict
        Per set of observables: ``cpu_us_per_step``, ``cpu_us_per_call_end``,
        ``cpu_us_per_row`` (microseconds) and ``cost_K``, the relative cost at every ``K``.
    """
    import numpy as np

    from ..dem import Simulation
    from ..dem.observables import make_observables, registered_observables
    from ..params import ShearBox
    from ..rheology.runs import STRESS_OBSERVABLES

    sim = Simulation(ShearBox(n, area_fraction=area_fraction), seed=0, threads=1, noise=0.05)
    sim.advance(2000)
    long = 20 * rows
    step = _min_time(lambda: sim.advance(long), repeat) / long

    def ones():
        for _ in range(rows):
            sim.advance(1)

    call = _min_time(ones, repeat) / rows - step
    out = []
    labels = {1: "temperature", len(STRESS_OBSERVABLES): "T+stress(4)"}
    for names in (("temperature",), STRESS_OBSERVABLES, tuple(registered_observables())):
        obs = make_observables(names)
        buf: list = []

        def recorded(obs=obs, buf=buf):
            for _ in range(rows):
                sim.advance(1)
                for ob in obs:
                    buf.append(np.asarray(ob.compute(sim)))

        per_row = _min_time(recorded, repeat) / rows - step
        rec = {
            "n": n,
            "area_fraction": area_fraction,
            "recorded": labels.get(len(names), f"all({len(names)})"),
            "cpu_us_per_step": 1e6 * step,
            "cpu_us_per_call_end": 1e6 * call,
            "cpu_us_per_row": 1e6 * per_row,
            "load_average_1min": os.getloadavg()[0],
        }
        for every in (1000, 500, 200, 100, 50):
            rec[f"cost_{every}"] = per_row / (every * step)
        out.append(rec)
    return out


def run_stress_bench(args: argparse.Namespace) -> int:
    """``shearband bench dem --stress``: the cost of recording the stress observables.

    Rows for the paper's box (N = 8192, nu_0 = 0.18) and the rheology's (N = 2048,
    nu = 0.3): ``temperature`` alone, and the four series a rheology run records
    (:data:`shearband.rheology.runs.STRESS_OBSERVABLES`); the columns 1000 ... 50 are the
    fraction of a run's CPU time spent recording every that many steps (50: the rheology
    default), from the per-step and per-row costs of :func:`stress_cost`.
    """
    rows = []
    for n, nu in ((8192, 0.18), (2048, 0.3)):
        rows.extend(stress_cost(n, nu, rows=200 if args.quick else 1000))
    _print(rows, _STRESS_COLUMNS, args.json)
    if not args.json:
        print(
            "us/row: CPU the run loop adds per recorded row (end of a compiled call + the "
            "observables); 1000..50: its fraction of the run when recording every that many "
            "steps; T+stress(4): temperature, pressure_tensor, pressure_tensor_contact, "
            "dissipation"
        )
    return 0


# -- the scaling table: N = 1e3 ... 1e6 -----------------------------------------------------
_SCALING_COLUMNS = [
    ("N", "n", "8d"),
    ("L", "box_length", "7.0f"),
    ("steps", "steps", "7d"),
    ("1 thr", "rate_1", "10.3e"),
    ("cpu 1 thr", "cpu_rate_1", "10.3e"),
    ("2 thr", "rate_2", "10.3e"),
    ("2/1", "ratio", "6.2f"),
    ("kernel 2", "kernel_2", "9s"),
    ("builds/1000", "list_builds_per_1000_steps", "11.2f"),
    ("B/disk", "state_bytes_per_disk", "7.0f"),
    ("RSS MB", "peak_rss_mb", "8.0f"),
    ("load", "load_average_1min", "5.2f"),
]


def run_scaling_bench(args: argparse.Namespace) -> int:
    """``shearband bench dem --scaling``: N = 1e3, 1e4, 1e5, 1e6 disks at nu_0 = 0.18.

    Per size one simulation, 1 and 2 threads in alternating rounds (:func:`paired_throughput`,
    about 5e8 particle-steps per thread count in five rounds, at least 100 steps); the wall
    rates (best
    round), the 1-thread CPU rate, the paired ratio, the kernel 2 threads ran (the engine's
    choice by size), list builds per 1000 steps, the engine's arrays in bytes per disk and
    the process's peak resident memory (sizes ascending, so the peak is the size's).
    """
    import resource

    from ..dem.config import max_threads

    counts = tuple(t for t in (1, 2) if t <= max_threads())
    rows = []
    budget = 2e7 if args.quick else 5e8
    for n in (1000, 10000, 100000, 1000000):
        L = math.sqrt(n * math.pi / 4 / 0.18)
        recs = paired_throughput(
            L, counts, int(max(100, budget / n)), n=n, rounds=2 if args.quick else 5,
            max_seconds=120.0,
        )  # fmt: skip
        one = recs[0]
        two = recs[-1]
        rows.append(
            {
                "n": n,
                "box_length": L,
                "steps": one["steps"],
                "rate_1": one["particle_steps_per_s"],
                "cpu_rate_1": one["cpu_particle_steps_per_s"],
                "rate_2": two["particle_steps_per_s"],
                "ratio": two["ratio"],
                "kernel_2": two["kernel"],
                "list_builds_per_1000_steps": one["list_builds_per_1000_steps"],
                "state_bytes_per_disk": one["state_bytes"] / n,
                "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
                "load_average_1min": os.getloadavg()[0],
            }
        )
    _print(rows, _SCALING_COLUMNS, args.json)
    return 0


#: The boxes of ``--profile``: (N, nu_0); the last is the spectrum's default box.
PROFILE_BOXES: tuple[tuple[int, float], ...] = (
    (8192, 0.18),
    (8192, 0.268),
    (32768, 0.18),
    (1375, 0.30),
)


def _least_cpu(f: Any, reps: int = 5) -> float:
    """The least CPU time (s) of ``reps`` calls of ``f``."""
    best = math.inf
    for _ in range(reps):
        t = time.process_time()
        f()
        best = min(best, time.process_time() - t)
    return best


@fill_in_docstring
def step_profile(n: int, area_fraction: float, budget: float = 4e7) -> dict[str, Any]:
    """Where a particle-step of the serial kernel goes, in ns of CPU (one box).

    A simulation (the paper's contact law, dt = t_c/20, the default skin) runs 4000 steps from its
    random start; then the least of five CPU timings of: the whole step
    (``Simulation.advance`` over ``budget`` particle-steps), one list build
    (``kernels.build_list`` on that state; times the builds per step of a further stretch
    of the run), the dense drift loop alone (``kernels.steps.drift_back_and_forth``).  ``rest_ns``
    is the step minus these: the pair pass, the corrector, the sparse kicks, bookkeeping.

    Parameters
    ----------
    n : int
        Disks.
    area_fraction : float
        {ARG_AREA_FRACTION}
    budget : float
        Particle-steps of each timing.

    Returns
    -------
    dict
        ``step_ns``, ``build_ns``, ``build_ns_per_disk``, ``builds_per_1000_steps``,
        ``drift_ns``, ``rest_ns``, ``pairs_per_disk``, ``particle_steps_per_s``.
    """
    from ..dem import Simulation, kernels
    from ..dem.kernels.steps import drift_back_and_forth as drift_many
    from ..params import ShearBox

    L = math.sqrt(n * math.pi / 4 / area_fraction)
    sim = Simulation(ShearBox(n, box_length=L), seed=0, threads=1)
    sim.advance(4000)
    steps = max(100, int(budget / n))
    step = _least_cpu(lambda: sim.advance(steps)) / steps
    b0, s0 = sim.diagnostics()["n_list_builds"], sim.step
    sim.advance(2 * steps)
    rate = (sim.diagnostics()["n_list_builds"] - b0) / (sim.step - s0)
    x, y, vx, vy = (a.copy() for a in (sim.x, sim.y, sim.vx, sim.vy))
    drift_many(x, y, vx, vy, sim.dt, 2)  # compile
    drift = _least_cpu(lambda: drift_many(x, y, vx, vy, sim.dt, steps)) / steps
    lists = tuple(sim._lists())
    nb = max(20, int(budget / 20 / n))

    def build() -> None:
        state = (sim.x, sim.y, sim.vx, sim.vy)
        for _ in range(nb):
            kernels.build_list(state, sim.step, (L, sim.offset, 2.0, 1 + sim.skin), lists)

    per_build = _least_cpu(build) / nb
    ns = 1e9 / n
    out: dict[str, Any] = {
        "n": n,
        "area_fraction": area_fraction,
        "box_length": L,
        "step_ns": step * ns,
        "build_ns": per_build * rate * ns,
        "build_ns_per_disk": per_build * ns,
        "builds_per_1000_steps": 1000.0 * rate,
        "drift_ns": drift * ns,
        "pairs_per_disk": float(sim._meta[kernels.META_NPAIRS]) / n,
    }
    out["rest_ns"] = out["step_ns"] - out["build_ns"] - out["drift_ns"]
    out["particle_steps_per_s"] = 1e9 / out["step_ns"]
    return out


_PROFILE_COLUMNS = [
    ("N", "n", "6d"),
    ("nu0", "area_fraction", "6.3f"),
    ("step ns", "step_ns", "8.2f"),
    ("build ns", "build_ns", "9.2f"),
    ("ns/disk/build", "build_ns_per_disk", "14.1f"),
    ("builds/1000", "builds_per_1000_steps", "12.1f"),
    ("drift ns", "drift_ns", "9.2f"),
    ("rest ns", "rest_ns", "8.2f"),
    ("pairs/disk", "pairs_per_disk", "11.3f"),
]


def run_profile_bench(args: argparse.Namespace) -> int:
    """``shearband bench dem --profile``: :func:`step_profile` of :data:`PROFILE_BOXES`.

    Five repeats a box (one with ``--quick``, with a tenth of the particle-steps), the
    median of each column.
    """
    import statistics

    repeats = 1 if args.quick else 5
    budget = 4e6 if args.quick else 4e7
    rows = []
    for n, nu in PROFILE_BOXES:
        reps = [step_profile(n, nu, budget) for _ in range(repeats)]
        row = {k: statistics.median(r[k] for r in reps) for k in reps[0]}
        row["repeats"] = repeats
        rows.append(row)
    _print(rows, _PROFILE_COLUMNS, args.json)
    return 0
