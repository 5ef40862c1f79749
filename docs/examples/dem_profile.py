"""Where a particle-step of the serial DEM kernel goes: the whole step, the list build, the drift.

For each box (N disks at area fraction nu_0, the paper's contact law, dt = t_c/20, skin 0.1)
a simulation runs 4000 steps from its random start, then, in CPU time of this process (the
least of several timings, each repeat a fresh process state):

* the whole step: ``Simulation.advance`` over about 4e7 particle-steps;
* the list build: ``kernels.build_list`` on that state, times the list builds per step of a
  further stretch of the run;
* the drift: the kernel's dense drift loop (``kernels.steps._drift_range``) alone;
* the rest (the step minus these): the pair pass, the corrector, the sparse kicks and the
  bookkeeping of each step.

Writes the median over ``--repeats`` of each column, in ns of CPU per particle-step::

    python docs/examples/dem_profile.py --out docs/data/dem_profile.json

On a machine shared with other jobs the CPU times read high (shared caches).
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import time
from pathlib import Path
from typing import Any

from numba import njit

from shearband.dem import Simulation, kernels
from shearband.dem.kernels.steps import _drift_range
from shearband.params import ShearBox

BOXES = ((8192, 0.18), (8192, 0.268), (32768, 0.18), (1375, 0.30))


@njit(cache=True)
def _drift_many(x, y, vx, vy, dt, inv_L, m):
    """``m`` drifts of every disk, back and forth (``dt`` alternating in sign)."""
    state = (x, y, vx, vy)
    outside = 0
    for _ in range(m):
        outside += _drift_range(state, 0, x.size, dt, inv_L)
        dt = -dt
    return outside


def _least(f: Any, reps: int = 5) -> float:
    best = math.inf
    for _ in range(reps):
        t = time.process_time()
        f()
        best = min(best, time.process_time() - t)
    return best


def profile(n: int, area_fraction: float) -> dict[str, float]:
    """One box's CPU times per particle-step (ns) and its list statistics."""
    L = math.sqrt(n * math.pi / 4 / area_fraction)
    sim = Simulation(ShearBox(n, box_length=L), seed=0, threads=1)
    sim.advance(4000)
    steps = int(4e7 / n)
    step = _least(lambda: sim.advance(steps)) / steps
    b0, s0 = sim.diagnostics()["n_list_builds"], sim.step
    sim.advance(2 * steps)
    rate = (sim.diagnostics()["n_list_builds"] - b0) / (sim.step - s0)
    x, y, vx, vy = (a.copy() for a in (sim.x, sim.y, sim.vx, sim.vy))
    drift = _least(lambda: _drift_many(x, y, vx, vy, sim.dt, 1.0 / L, steps)) / steps
    lists = tuple(sim._lists())
    nb = max(20, int(2e6 / n))

    def build() -> None:
        state = (sim.x, sim.y, sim.vx, sim.vy)
        for _ in range(nb):
            kernels.build_list(state, sim.step, (L, sim.offset, 2.0, 1 + sim.skin), lists)

    per_build = _least(build) / nb
    ns = 1e9 / n
    out = {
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


def main() -> None:
    """Profile every box ``--repeats`` times; print and write the medians."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3, help="repeats per box (default 3)")
    ap.add_argument("--out", type=Path, default=None, help="JSON file to write")
    args = ap.parse_args()
    if args.repeats < 1:
        ap.error(f"--repeats {args.repeats} is outside the valid range [1, inf)")
    rows = []
    for n, nu in BOXES:
        reps = [profile(n, nu) for _ in range(args.repeats)]
        row = {k: statistics.median(r[k] for r in reps) for k in reps[0]}
        row["repeats"] = args.repeats
        rows.append(row)
        print(json.dumps({k: round(v, 4) for k, v in row.items()}))
    doc = {
        "command": "python docs/examples/dem_profile.py --out docs/data/dem_profile.json",
        "units": {
            "*_ns": "ns of CPU per particle-step",
            "build_ns_per_disk": "ns per disk and build",
        },
        "rows": rows,
    }
    if args.out is not None:
        args.out.write_text(json.dumps(doc, indent=1) + "\n")


if __name__ == "__main__":
    main()
