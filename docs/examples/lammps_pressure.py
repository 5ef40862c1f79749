"""Steady sheared pressure tensor: shearband's DEM against LAMMPS, same scene, same start.

Runs N = 2048 disks at nu_0 = 0.18 (L = 94.5 d, e = 0.905, dt = t_c/20) from the same initial
state in both codes for t = 4970 (2d/U; 2e6 steps, a strain of 105), samples the pressure
tensor every 20 steps (shearband: the ``pressure_tensor`` observable; LAMMPS: the deck's
``pressure.txt``, kinetic part about shearband's streaming profile plus LAMMPS' pair virial,
:mod:`shearband.lammps.pressure`), drops the first 10 % (warm-up) and prints per seed the
means of p = (P_xx + P_yy)/2, P_xy and N1 = P_xx - P_yy (m (U/2)^2/d^2, compressive
positive), of the contact parts and of LAMMPS' own ``temp/deform`` pressure, one JSON line per
seed, then the means over seeds with their standard errors and the differences.

Needs the ``lammps`` extra (``pip install -e ".[lammps]"``); one seed takes about 40 s in
shearband and 200 s in LAMMPS on one core.

    python docs/examples/lammps_pressure.py --seeds 7 8 9 10 11 --out /tmp/lmpP [--workers 2]

The measured table is in docs/stress.md.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np

from shearband import ContactLaw, ShearBox
from shearband.dem import Simulation
from shearband.io import open_trajectory
from shearband.lammps import read_pressure, run_lammps, write_deck

N, NU, STEPS, EVERY, CUT = 2048, 0.18, 2_000_000, 20, 0.1
KEYS = ("p", "Pxy", "N1", "p_contact", "Pxy_contact", "p_temp_deform")


def _summary(t, pxx, pxy, pyy, cxx, cxy, cyy, dxx=None, dyy=None) -> dict:
    keep = t >= CUT * t[-1]
    out = {
        "p": 0.5 * (pxx + pyy),
        "Pxy": pxy,
        "N1": pxx - pyy,
        "p_contact": 0.5 * (cxx + cyy),
        "Pxy_contact": cxy,
    }
    if dxx is not None:
        out["p_temp_deform"] = 0.5 * (dxx + dyy)
    return {k: float(np.mean(v[keep])) for k, v in out.items()}


def compare(seed: int, out: Path) -> dict:
    """Run one seed in both codes; return the means of both."""
    box = ShearBox(N, area_fraction=NU)
    contact = ContactLaw()
    dt = contact.contact_time / 20
    sim = Simulation(box, contact, dt, seed=seed)
    f = sim.frame()
    d = out / f"seed{seed}"
    deck = write_deck(
        d / "lmp", box, contact, f.positions, f.velocities, dt=dt, n_steps=STEPS,
        pressure_every=EVERY, offset=f.offset,
    )  # fmt: skip
    sim.run(
        until_t=STEPS * dt,
        path=d / "ours.h5",
        progress=False,
        observables_every=EVERY,
        observables=["pressure_tensor", "pressure_tensor_contact"],
    )
    with open_trajectory(d / "ours.h5") as tr:
        p = tr.observable("pressure_tensor")
        c = tr.observable("pressure_tensor_contact").value
        ours = _summary(p.time, *(p.value[:, i, j] for i, j in ((0, 0), (0, 1), (1, 1))),
                        c[:, 0, 0], c[:, 0, 1], c[:, 1, 1])  # fmt: skip
    run_lammps(deck.input_path)
    pr = read_pressure(deck.pressure_path)
    theirs = _summary(pr["step"] * dt, pr["Pxx"], pr["Pxy"], pr["Pyy"], pr["Cxx"], pr["Cxy"],
                      pr["Cyy"], pr["Dxx"], pr["Dyy"])  # fmt: skip
    return {"seed": seed, "shearband": ours, "lammps": theirs}


def _task(seed: int, out: str) -> dict:
    return compare(seed, Path(out))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[7, 8, 9])
    ap.add_argument("--out", type=Path, default=Path("lammps-pressure"))
    ap.add_argument("--workers", type=int, default=1, help="seeds run in parallel")
    args = ap.parse_args()
    from shearband.sweep import map_tasks

    rows = map_tasks(
        _task,
        [(s, str(args.out.resolve())) for s in args.seeds],
        workers=args.workers,
        progress=False,
    )
    for r in rows:
        print(json.dumps(r), flush=True)
    if len(rows) < 2:
        return
    for key in KEYS[:5]:
        a = np.array([r["shearband"][key] for r in rows])
        b = np.array([r["lammps"][key] for r in rows])
        ea, eb = a.std(ddof=1) / math.sqrt(a.size), b.std(ddof=1) / math.sqrt(b.size)
        diff = a.mean() / b.mean() - 1
        err = math.hypot(ea / b.mean(), eb * a.mean() / b.mean() ** 2)
        print(
            f"{key:12s} shearband {a.mean():.5e} +- {ea:.1e}   LAMMPS {b.mean():.5e} +- {eb:.1e}"
            f"   ours/LAMMPS - 1 = {diff:+.2%} +- {err:.2%}"
        )
    td = np.array([r["lammps"]["p_temp_deform"] for r in rows])
    print(f"LAMMPS compute pressure with temp/deform: p = {td.mean():.4e} (kinetic part about a "
          "profile that is zero at ylo; see shearband.lammps.pressure)")  # fmt: skip


if __name__ == "__main__":
    main()
