"""``shearband dem``: run the DEM engine from the command line (heavy imports inside)."""

from __future__ import annotations

import argparse
import logging
import sys
from typing import Any

from ..cli_types import add_command, comma_floats

logger = logging.getLogger(__name__)


#: ``--observables-every`` given without a value (steps); the same number as
#: :data:`shearband.dem.observables.DEFAULT_OBSERVABLES_EVERY` (a test checks), written
#: here because the observables module compiles kernels on import.
DEFAULT_OBSERVABLES_EVERY = 200


def _names(text: str) -> list[str]:
    names = [v.strip() for v in text.split(",") if v.strip()]
    if not names:
        raise argparse.ArgumentTypeError(f"expected comma-separated observable names, got {text!r}")
    return names


_DEM_TEXT = """run a sheared DEM simulation and write an H5MD trajectory

Frictionless spring-dashpot disks under Lees-Edwards shear (paper Sec. III A). Times in tau =
eps^2 t (eps = 2d/L), t in 2d/U; contact law in the paper's U units (k_n in m U^2/d^2, eta_n in
m U/d). The trajectory is written as .NAME.partial-RUNID.h5 beside --out and renamed onto --out
when the run ends.
"""


def register(subparsers: Any) -> None:
    """Add the ``dem`` command."""
    p = add_command(subparsers, "dem", _DEM_TEXT)
    size = p.add_mutually_exclusive_group()
    size.add_argument("--area-fraction", type=float, help="nu_0 = N pi / (4 L^2)")
    size.add_argument("--box-length", type=float, help="box side L in d")
    p.add_argument("--n", type=int, default=8192, help="number of disks (default 8192)")
    p.add_argument("--until-tau", type=float, help="final tau (default: last snapshot)")
    p.add_argument(
        "--snapshots",
        type=comma_floats,
        default=[],
        help="snapshot taus, e.g. 0,4.8 (default: one frame at --until-tau)",
    )
    p.add_argument("--samples", type=int, default=1, help="frames per snapshot time")
    p.add_argument("--sample-every", type=int, default=1, help="steps between samples")
    every = (
        "record the observables every STEPS steps (default 0: none; the flag alone: "
        f"every {DEFAULT_OBSERVABLES_EVERY} steps, 2-4 %% of the run)"
    )
    p.add_argument(
        "--observables-every",
        type=int,
        nargs="?",
        const=DEFAULT_OBSERVABLES_EVERY,
        default=0,
        metavar="STEPS",
        help=every,
    )
    p.add_argument(
        "--observables",
        type=_names,
        metavar="NAMES",
        help="comma-separated observables to record (default: every registered one but the "
        "costly modes/layering; shearband.dem.observables.default_observables)",
    )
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
    p.add_argument("--force", action="store_true", help="replace an existing --out/--checkpoint")
    p.add_argument("--json", action="store_true", help="print the diagnostics as JSON")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run_command)


def _new_simulation(args: argparse.Namespace) -> Any:
    from ..params import ContactLaw, ShearBox
    from .simulation import Simulation

    if args.etan is not None and args.kn is None:
        contact = ContactLaw.from_u_units(eta_n=args.etan)
    elif args.kn is not None:
        contact = ContactLaw.from_u_units(args.kn, 1.0 if args.etan is None else args.etan)
    elif args.restitution is not None:
        contact = ContactLaw.from_restitution(args.restitution)
    else:
        contact = ContactLaw()
    box = ShearBox(args.n, box_length=args.box_length, area_fraction=args.area_fraction)
    return Simulation(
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


def _check_new_run(args: argparse.Namespace) -> None:
    """Refuse a bad command line before any work (names the option)."""
    from ..io import OutputError, check_output, same_file

    if args.area_fraction is None and args.box_length is None:
        raise ValueError("give --area-fraction or --box-length")
    if args.out is None:
        raise ValueError("--out is required (or --resume CHECKPOINT)")
    if args.until_tau is None and not args.snapshots:
        raise ValueError("give --until-tau or --snapshots")
    if args.observables is not None and not args.observables_every:
        raise ValueError("--observables needs --observables-every STEPS (> 0)")
    if args.observables:
        from .observables import make_observables

        make_observables(args.observables)  # an unknown name: error naming the known ones
    if args.observables_every < 0:
        raise ValueError(
            f"--observables-every {args.observables_every} is outside the valid range [0, inf)"
        )
    if args.checkpoint is not None and same_file(args.out, args.checkpoint):
        raise OutputError(
            f"--checkpoint {args.checkpoint} is the same file as --out {args.out}; "
            "give two different names"
        )
    check_output(args.out, force=args.force, option="--out")
    if args.checkpoint is not None:
        check_output(args.checkpoint, inputs=[args.out], force=args.force, option="--checkpoint")


def run_command(args: argparse.Namespace) -> int:
    """Execute ``shearband dem``."""
    from ..io import NoSpaceError
    from .engine import DEMBlowUpError
    from .runner import where_is_the_output
    from .simulation import Simulation

    progress = not args.no_progress
    sim = None
    try:
        if args.resume:
            given = [o for o, v in (("--out", args.out), ("--checkpoint", args.checkpoint)) if v]
            if given:
                raise ValueError(
                    f"{' and '.join(given)} cannot be given with --resume: a resumed run writes "
                    "the files its checkpoint names"
                )
            sim = Simulation.resume(args.resume, progress=progress, threads=args.threads)
        else:
            _check_new_run(args)
            sim = _new_simulation(args)
            sim.run(
                until_tau=args.until_tau,
                snapshot_taus=args.snapshots or [args.until_tau],
                samples=args.samples,
                sample_every=args.sample_every,
                path=args.out,
                progress=progress,
                checkpoint_path=args.checkpoint,
                checkpoint_every_s=args.checkpoint_every,
                observables_every=args.observables_every,
                observables=args.observables,
            )
    except DEMBlowUpError as exc:
        where = "" if sim is None else where_is_the_output(sim)
        raise ValueError(f"{exc} {where[:1].upper()}{where[1:]}".rstrip()) from exc
    except NoSpaceError as exc:
        where = "" if sim is None else where_is_the_output(sim)
        final = sim.plan.path if sim is not None and sim.plan is not None else None
        detail = "; ".join(p for p in (exc.detail, where) if p)
        raise NoSpaceError(final or exc.path, detail) from exc
    except KeyboardInterrupt:
        if sim is not None and sim.plan is not None:
            print(f"shearband dem: {where_is_the_output(sim)}", file=sys.stderr)
        raise
    if args.json:
        from ..io import dumps

        print(dumps(sim.diagnostics(), indent=None))
    else:
        print(summary(sim))
    return 0


def summary(sim: Any) -> str:
    """A few readable lines on a finished (or restored) run: system, state, files."""
    d = sim.diagnostics()
    c, box = sim.contact, sim.box
    lines = [
        f"DEM: N = {box.n}, L = {box.box_length:.6g} d, nu0 = {box.area_fraction:.4g}, "
        f"e = {c.restitution:.4f}, dt = {sim.dt:.4g} 2d/U (t_c/{c.contact_time / sim.dt:.3g})",
        f"  reached step {d['step']}, t = {d['time']:.6g} 2d/U, tau = {d['tau']:.6g}",
        f"  temperature <|V|^2>/2 = {d['temperature']:.4e} U^2/4, contacts {d['n_contacts']}, "
        f"max overlap {d['max_overlap']:.3g} d, momentum ({d['momentum_x']:.2e}, "
        f"{d['momentum_y']:.2e}) m U/2",
    ]
    plan, prog = sim.plan, sim.progress
    if plan is not None and prog is not None:
        if plan.path is not None:
            groups = len(set(plan.frame_groups))
            obs = ", ".join(f"{k} ({v} rows)" for k, v in sorted(prog.observable_rows.items()))
            lines.append(
                f"  trajectory {plan.path}: {prog.frames_written} frame(s) in {groups} "
                f"group(s)" + (f"; observables {obs}" if obs else "")
            )
        if plan.checkpoint_path is not None:
            lines.append(f"  checkpoint {plan.checkpoint_path}")
    return "\n".join(lines)
