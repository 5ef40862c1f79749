"""``shearband bench coarse``: wall time of the coarse graining against a numpy reference.

System: the paper's supercritical case, N = 8192 disks in L = 189 (nu_0 = 0.18), uniform
random positions, velocities = shear profile + Maxwellian noise, a nonzero Lees-Edwards
offset.  For 128^2 and 256^2 grids and for ``nu`` alone and all four fields, the numba
kernel is timed (best of ``--repeat`` after a warm-up call that compiles) and so is the
brute-force all-particles-all-cells numpy reference
(:func:`shearband.coarse.reference_coarse_grain`).  The reference is linear in the number of
deposited particles, so it is timed on a chunk of ``--reference-particles`` particles and
extrapolated to N (the output says so with ``reference_extrapolated_from``).  Agreement of
kernel and reference (to 1e-12) is tested in tests/coarse, not here.
"""

from __future__ import annotations

import argparse
import os
import time

from ..cli_types import add_command


def register(bench_subparsers) -> None:
    """Add ``shearband bench coarse``."""
    p = add_command(
        bench_subparsers,
        "coarse",
        "coarse-graining wall time (N = 8192; 128^2, 256^2) vs numpy reference",
    )
    p.add_argument("--json", action="store_true", help="print JSON records")
    p.add_argument("--repeat", type=int, default=20, help="timed repetitions (best is reported)")
    p.add_argument("--n", type=int, default=8192, help="number of disks")
    p.add_argument("--area-fraction", type=float, default=0.18, help="nu_0")
    p.add_argument("--grids", default="128,256", help="comma-separated cells per axis")
    p.add_argument(
        "--reference-particles",
        type=int,
        default=128,
        help="particles the reference deposits (time extrapolated to N); 0 skips it",
    )
    p.add_argument("--threads", type=int, default=None, help="numba threads (default: all)")
    p.set_defaults(func=run_bench)


def _timings(fn, repeat: int) -> tuple[float, float]:
    """Best and median wall time of ``repeat`` calls after a warm-up (compiling) call."""
    import statistics

    fn()
    times = []
    for _ in range(max(repeat, 1)):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times), statistics.median(times)


def run_bench(args: argparse.Namespace) -> int:
    """Execute the benchmark; returns the exit status."""
    import numba
    import numpy as np

    from ..coarse import coarse_grain, reference_coarse_grain
    from ..params import ShearBox
    from . import int_list

    if args.threads is not None:
        numba.set_num_threads(args.threads)
    box = ShearBox(args.n, area_fraction=args.area_fraction)
    L = box.box_length
    rng = np.random.default_rng(2024)
    pos = rng.uniform(0.0, L, (args.n, 2))
    vel = rng.normal(0.0, 0.05, (args.n, 2))
    vel[:, 0] += box.eps * (pos[:, 1] - L / 2)
    offset = 0.37 * L
    chunk = min(args.reference_particles, args.n)
    records = []
    for cells in int_list(args.grids, "--grids", 2):
        for fields in ("nu", "nu,u,w,theta"):
            v = None if fields == "nu" else vel

            def run(cells=cells, fields=fields, v=v):
                return coarse_grain(pos, v, box_length=L, offset=offset, fields=fields, grid=cells)

            seconds, median = _timings(run, args.repeat)
            rec = {
                "grid": cells,
                "fields": fields,
                "seconds": seconds,
                "median_seconds": median,
                "n": args.n,
                "box_length": L,
                "threads": numba.get_num_threads(),
            }
            if chunk > 0:
                t0 = time.perf_counter()
                reference_coarse_grain(
                    pos,
                    v,
                    box_length=L,
                    offset=offset,
                    fields=fields,
                    shape=(cells, cells),
                    particles=slice(0, chunk),
                )
                rec["reference_seconds"] = (time.perf_counter() - t0) * args.n / chunk
                rec["reference_extrapolated_from"] = chunk
            else:
                rec["reference_seconds"] = None
            records.append(rec)
    load = os.getloadavg()
    if args.json:
        from ..io import dumps

        print(dumps({"records": records, "load_average": list(load)}, indent=1))
        return 0
    print(
        f"coarse graining, N = {args.n}, L = {L:.4g}, threads = {numba.get_num_threads()}, "
        f"load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}"
    )
    print(f"{'grid':>6} {'fields':>14} {'seconds':>10} {'median':>10} {'reference_seconds':>18}")
    for r in records:
        ref = r["reference_seconds"]
        ref_s = "-" if ref is None else f"{ref:.3g}"
        print(
            f"{r['grid']:>5}^2 {r['fields']:>14} {r['seconds']:>10.4f} "
            f"{r['median_seconds']:>10.4f} {ref_s:>18}"
        )
    print("seconds: best of --repeat calls after compilation; median alongside")
    if chunk > 0:
        print(
            f"reference: brute-force numpy, all particles x all cells x 3 Lees-Edwards "
            f"images; timed on {chunk} particles and extrapolated linearly to {args.n}"
        )
    return 0
