"""Steady sheared temperature: shearband's DEM against LAMMPS, same scene, same start.

Runs N = 2048 disks at nu_0 = 0.18 (L = 94.5 d, e = 0.905) from the same initial state in
both codes for t = 4970 (2d/U, about tau = 2.2; 2e6 steps at t_c/20), dumps 100 frames and
prints <|V|^2>/2 (U^2, streaming frame, mean removed) averaged over frames 10-100, one line
of JSON per seed.  Needs the ``lammps`` extra (``pip install -e ".[lammps]"``); one seed
takes about 20 s in shearband and 160 s in LAMMPS at t_c/20 on one core.

    python docs/examples/lammps_temperature.py --seeds 7 8 9 --divisor 20 --out /tmp/lmpT

Measured 2026-12-13 (seeds 7-13, t_c/20), mean +- standard error over seeds:
LAMMPS 1.5424e-3 +- 0.0031e-3; shearband 0.2 1.5477e-3 +- 0.0044e-3 (+0.35 % +- 0.35 %);
shearband 0.1, before the dashpot corrector, 1.5195e-3 +- 0.0048e-3 (-1.5 %); docs/lammps.md.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from shearband import ContactLaw, ShearBox
from shearband.dem import Simulation
from shearband.io import open_trajectory
from shearband.lammps import read_dump, run_lammps, write_deck


def temperature(box: ShearBox, pos: np.ndarray, vel: np.ndarray) -> float:
    """<|V|^2>/2 in U^2 (velocities are in U/2) about the linear profile, mean removed."""
    v = vel.copy()
    v[:, 0] -= box.eps * (pos[:, 1] - box.box_length / 2)
    v -= v.mean(axis=0)
    return 0.5 * float((v**2).sum(axis=1).mean()) / 4.0


def compare(seed: int, divisor: int, out: Path, n: int = 2048, frames: int = 100) -> dict:
    """Run one seed in both codes; return both mean temperatures."""
    box = ShearBox(n, area_fraction=0.18)
    contact = ContactLaw()
    dt = contact.contact_time / divisor
    every = int(round(2_000_000 * (contact.contact_time / 20) / dt / frames))
    sim = Simulation(box, contact, dt, seed=seed)
    st = sim.frame()
    d = out / f"seed{seed}_tc{divisor}"
    deck = write_deck(
        d / "lmp",
        box,
        contact,
        st.positions,
        st.velocities,
        dt=dt,
        n_steps=every * frames,
        dump_every=every,
        offset=st.offset,
    )
    ts = [k * every * dt for k in range(frames + 1)]
    sim.run(until_t=ts[-1], snapshot_ts=ts, path=d / "ours.h5", progress=False)
    tr = open_trajectory(d / "ours.h5")
    ours = [temperature(box, tr[k].positions, tr[k].velocities) for k in range(tr.n_frames)]
    run_lammps(deck.input_path)
    theirs = [
        temperature(box, f.positions, f.velocities)
        for f in read_dump(deck.dump_path, deck.tilt_lead)
    ]
    return {
        "seed": seed,
        "divisor": divisor,
        "shearband": float(np.mean(ours[10:])),
        "lammps": float(np.mean(theirs[10:])),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[7, 8, 9])
    ap.add_argument("--divisor", type=int, default=20, help="dt = t_c / divisor")
    ap.add_argument("--out", type=Path, default=Path("lammps-temperature"))
    args = ap.parse_args()
    rows = []
    for seed in args.seeds:
        rows.append(compare(seed, args.divisor, args.out))
        print(json.dumps(rows[-1]), flush=True)
    if len(rows) > 1:
        for key in ("shearband", "lammps"):
            v = np.array([r[key] for r in rows])
            print(f"{key}: {v.mean():.5e} +- {v.std(ddof=1) / np.sqrt(v.size):.1e}")


if __name__ == "__main__":
    main()
