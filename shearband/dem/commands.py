"""``shearband dem``: run the DEM engine from the command line (heavy imports inside)."""

from __future__ import annotations

import argparse
import json
import logging

logger = logging.getLogger(__name__)


def _floats(text: str) -> list[float]:
    try:
        return [float(v) for v in text.split(",") if v.strip()]
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got {text!r}") from exc


def register(subparsers) -> None:
    """Add the ``dem`` command."""
    p = subparsers.add_parser(
        "dem",
        help="run a sheared DEM simulation and write an H5MD trajectory",
        description="Frictionless spring-dashpot disks under Lees-Edwards shear (paper "
        "Sec. III A). Times in tau = eps^2 t (eps = 2d/L), t in 2d/U; contact law in the "
        "paper's U units (k_n in m U^2/d^2, eta_n in m U/d).",
    )
    size = p.add_mutually_exclusive_group()
    size.add_argument("--area-fraction", type=float, help="nu_0 = N pi / (4 L^2)")
    size.add_argument("--box-length", type=float, help="box side L in d")
    p.add_argument("--n", type=int, default=8192, help="number of disks (default 8192)")
    p.add_argument("--until-tau", type=float, help="final tau (default: last snapshot)")
    p.add_argument("--snapshots", type=_floats, default=[], help="snapshot taus, e.g. 0,4.8")
    p.add_argument("--samples", type=int, default=1, help="frames per snapshot time")
    p.add_argument("--sample-every", type=int, default=1, help="steps between samples")
    law = p.add_mutually_exclusive_group()
    law.add_argument("--restitution", type=float, help="restitution e (k_n stays the paper's)")
    law.add_argument("--kn", type=float, help="spring constant in m U^2/d^2 (default 500)")
    p.add_argument("--etan", type=float, help="dashpot in m U/d (default 1.0; with --kn)")
    p.add_argument("--dt", type=float, help="time step in 2d/U (default t_c/20)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--initial", choices=["random", "seeded"], default="random")
    p.add_argument("--seed-amplitude", type=float, default=0.0, help="a of nu0(1+a cos)")
    p.add_argument("--seed-mode", type=int, default=1, help="m of the seeded profile")
    p.add_argument("--noise", type=float, default=0.05, help="initial velocity noise (U/2)")
    p.add_argument("--threads", type=int, help="threads (default 1; see shearband bench dem)")
    p.add_argument("--out", help="trajectory file (.h5)")
    p.add_argument("--checkpoint", help="checkpoint file (.npz)")
    p.add_argument("--checkpoint-every", type=float, default=600.0, help="seconds (600)")
    p.add_argument("--resume", metavar="CHECKPOINT", help="continue a killed run")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run_command)


def run_command(args: argparse.Namespace) -> int:
    """Execute ``shearband dem``."""
    from ..params import ContactLaw, ShearBox
    from .simulation import Simulation

    progress = not args.no_progress
    if args.resume:
        sim = Simulation.resume(args.resume, progress=progress, threads=args.threads)
    else:
        if args.area_fraction is None and args.box_length is None:
            raise ValueError("give --area-fraction or --box-length")
        if args.out is None:
            raise ValueError("--out is required (or --resume CHECKPOINT)")
        if args.etan is not None and args.kn is None:
            contact = ContactLaw.from_u_units(eta_n=args.etan)
        elif args.kn is not None:
            contact = ContactLaw.from_u_units(args.kn, 1.0 if args.etan is None else args.etan)
        elif args.restitution is not None:
            contact = ContactLaw.from_restitution(args.restitution)
        else:
            contact = ContactLaw()
        box = ShearBox(args.n, box_length=args.box_length, area_fraction=args.area_fraction)
        sim = Simulation(
            box,
            contact,
            dt=args.dt,
            seed=args.seed,
            initial=args.initial,
            seed_amplitude=args.seed_amplitude,
            seed_mode=args.seed_mode,
            noise=args.noise,
            threads=args.threads,
        )
        sim.run(
            until_tau=args.until_tau,
            snapshot_taus=args.snapshots,
            samples=args.samples,
            sample_every=args.sample_every,
            path=args.out,
            progress=progress,
            checkpoint_path=args.checkpoint,
            checkpoint_every_s=args.checkpoint_every,
        )
    print(json.dumps(sim.diagnostics()))
    return 0
