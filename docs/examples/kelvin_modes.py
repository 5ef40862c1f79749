"""Kelvin modes of the DEM against the theory's exact Kelvin dynamics and the TDGL operators.

A linear-response (fluctuation) test, no seeding: in a steady sheared DEM run the mode sums
``b(t) = (number, m V_x, m V_y, m |V|^2/2)`` of a sheared label (``m = 1, 2``) are followed
from a start ``t0`` along the label's advected lab wavevector

.. math::

    \\mathbf k(t_0 + s) = \\left(\\frac{2\\pi m}{L},\\;
    \\frac{2\\pi n'}{L} - \\frac{2\\pi m}{L}\\,\\gamma(t_0 + s)\\right),
    \\qquad \\gamma(t) = \\varepsilon t ,

(:func:`shearband.dem.kernels.modes.kelvin_mode_sums`, ``gamma`` the strain accumulated
since step 0).  The starts are the records whose lab ``k_y`` at ``t0`` is within
``window * 2 pi / L`` of ``2 pi n / L`` (``n' = n + round(m gamma0)``), so every start has the
same wavevector, ``(2 pi m / L, 2 pi n / L)`` up to the window.  Linear fluctuating
hydrodynamics (white noise) gives, for ``s > 0``,

.. math::

    C(s) = \\langle b(t_0 + s)\\, b(t_0)^H \\rangle = T\\, G(s)\\, T^{-1}\\, C(0),

``G`` the theory's 4x4 Kelvin propagator (:func:`shearband.theory.kelvin_evolution`) and ``T``
the map from the theory's fields ``(dnu, du, dw, dtheta)`` to the sums (docs/spectrum.md
section 1: ``b = (dnu/nu0, du, dw, (theta dnu/nu0 + dtheta)/2)``, ``theta = <|V|^2>`` of the
DEM).  The density element ``C_nn(s)/C_nn(0)`` is compared with that prediction (dissipation
``paper`` and ``enskog``) and with the TDGL's scalar propagator ``exp(int sigma ds)`` of the
label for the ``quadratic`` operator (``sigma_c - D (q - q_c)^2`` at the lab ``q(tau)``) and
the ``exact`` one (the theory's Kelvin amplitude ``A_K`` in the energy norm, least-stable
start, :func:`shearband.theory.kelvin.kelvin_log_amplitude`, which the exact operator
tabulates).  Errors: the scatter of independent blocks of starts (consecutive in ``t0``).

Two steps (the run takes about 3 min of one core at N = 1000):

    python docs/examples/kelvin_modes.py run --out /tmp/kelvin_run.npz
    python docs/examples/kelvin_modes.py analyse --data /tmp/kelvin_run.npz \\
        --figure docs/_static/kelvin_modes.png

Units: ``t`` in ``2d/U``, ``tau = eps^2 t``, lengths in ``d``.  Nothing is fitted.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np

#: Target labels (m, n): the lab wavevector at the start is (2 pi m / L, 2 pi n / L).
LABELS = [(m, n) for m in (1, 2) for n in (-1, 0, 1, 2)]


def run(args: argparse.Namespace) -> None:
    """Steady sheared DEM run; Kelvin sums of every label a start could need, per record."""
    from shearband.dem import Simulation
    from shearband.dem.kernels.modes import kelvin_mode_sums
    from shearband.params import ContactLaw, ShearBox

    L = math.sqrt(args.n * math.pi / (4.0 * args.nu0))
    box = ShearBox(args.n, box_length=L)
    law = ContactLaw.from_restitution(args.restitution)
    sim = Simulation(box, law, seed=args.seed, threads=1)
    eps = 2.0 / L
    w0, c0 = time.perf_counter(), time.process_time()
    sim.advance(int(round(args.equilibrate / sim.dt)))
    every = max(1, int(round(args.record_every / sim.dt)))
    nrec = int(args.production / (every * sim.dt))
    ms = sorted({m for m, _ in LABELS})
    nmin = min(n for _, n in LABELS)
    nmax = max(n for _, n in LABELS)
    rec_t = np.empty(nrec)
    rec_theta = np.empty(nrec)
    ent_rec, ent_m, ent_n, ent_b = [], [], [], []
    for r in range(nrec):
        sim.advance(every)
        fr = sim.frame()
        gamma = sim.t * eps
        rec_t[r] = sim.t
        v = fr.velocities.copy()
        v[:, 0] -= eps * (fr.positions[:, 1] - 0.5 * L)
        rec_theta[r] = float(np.mean(np.sum(v * v, axis=1)))  # theory theta = <|V|^2>
        labs = []
        for m in ms:
            lo = math.floor(nmin + m * (gamma - args.max_strain) - 1)
            hi = math.ceil(nmax + m * gamma + 1)
            labs += [(m, k) for k in range(max(lo, nmin - 1), hi + 1)]
        lab = np.array(labs, dtype=np.int64)
        b = kelvin_mode_sums(fr.positions, fr.velocities, L, lab, gamma)
        ent_rec.append(np.full(len(labs), r))
        ent_m.append(lab[:, 0])
        ent_n.append(lab[:, 1])
        ent_b.append(b)
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    meta = {
        "n": args.n,
        "nu0": args.nu0,
        "restitution": args.restitution,
        "box_length": L,
        "dt": sim.dt,
        "seed": args.seed,
        "equilibrate": args.equilibrate,
        "record_every_steps": every,
        "max_strain": args.max_strain,
        "wall_seconds": wall,
        "cpu_seconds": cpu,
    }
    np.savez_compressed(
        args.out,
        rec_t=rec_t,
        rec_theta=rec_theta,
        rec=np.concatenate(ent_rec),
        m=np.concatenate(ent_m),
        nl=np.concatenate(ent_n),
        b=np.concatenate(ent_b),
        meta=json.dumps(meta),
    )
    print(json.dumps(meta))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run", help="DEM run writing the Kelvin sums (npz)")
    r.add_argument("--out", required=True)
    r.add_argument("--n", type=int, default=1000)
    r.add_argument("--nu0", type=float, default=0.30)
    r.add_argument("--restitution", type=float, default=0.905)
    r.add_argument("--seed", type=int, default=1)
    r.add_argument("--equilibrate", type=float, default=1500.0, help="t before recording")
    r.add_argument("--production", type=float, default=50000.0, help="recorded t")
    r.add_argument("--record-every", type=float, default=1.0, help="t between records")
    r.add_argument("--max-strain", type=float, default=3.0, help="longest lag (strain)")
    a = sub.add_parser("analyse", help="correlations, table and figure")
    a.add_argument("--data", required=True)
    a.add_argument("--figure", default=None)
    a.add_argument("--blocks", type=int, default=10)
    a.add_argument("--window", type=float, default=0.1)
    a.add_argument("--json", default=None)
    args = ap.parse_args()
    if args.cmd == "run":
        run(args)
    else:
        analyse(args)


if __name__ == "__main__":
    main()
