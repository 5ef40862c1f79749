"""``shearband coeffs --from-dem``: the TDGL coefficients measured in the DEM.

The ``coeffs`` command itself (the theory's coefficients) is registered by
:mod:`shearband.theory.commands`; the theory cannot read DEM measurements (it sits below the
comparison), so this module, registered after it, adds the options of the measured set to
that command and runs :func:`shearband.compare.measured_coefficients.measured_coefficients`
when ``--from-dem`` is given.  Without it the command is unchanged.
"""

from __future__ import annotations

import argparse
from typing import Any

__all__ = ["extend_coeffs", "measured_coeffs_command"]


def extend_coeffs(subparsers: Any) -> None:
    """Add ``--from-dem``, ``--for-box-length``, ``--critical-mode``, ``--rates``, ``--out``
    to the ``coeffs`` command.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The sub-commands, ``coeffs`` among them.
    """
    p = subparsers.choices.get("coeffs")
    if p is None:  # a parser without the theory's commands (the full CLI registers them first;
        return  # tests/compare/test_measured_coefficients.py runs --from-dem through it)
    g = p.add_argument_group(
        "measured in the DEM",
        "--from-dem SPECTRUM.json [NONLINEAR.json]: sigma_c and D from the spectrum's slow "
        "rates (shearband spectrum --out, two or more modes), beta_bar from the measured "
        "second harmonic (shearband nonlinear --out) when given, the rest from the theory "
        "with --dissipation; each entry printed with value, error and source "
        "(docs/nonlinear.md).",
    )
    g.add_argument(
        "--from-dem",
        nargs="+",
        metavar="FILE",
        default=None,
        help="SPECTRUM.json [NONLINEAR.json]",
    )
    g.add_argument(
        "--for-box-length",
        type=float,
        default=None,
        help="L in d of the box the measured set is for (default: the spectrum's)",
    )
    g.add_argument("--critical-mode", type=int, default=1, help="n_c (q_c = pi n_c)")
    g.add_argument(
        "--rates",
        choices=("combined", "seeded", "fluctuation"),
        default="combined",
        help="which estimators' rates per mode",
    )
    g.add_argument("--out", default=None, help="write the measured set (JSON) to this file")
    theory = p.get_default("func")

    def run(args: argparse.Namespace) -> int:
        if args.from_dem is None:
            return int(theory(args))
        return measured_coeffs_command(args)

    p.set_defaults(func=run)


def measured_coeffs_command(args: argparse.Namespace) -> int:
    """Execute ``shearband coeffs --from-dem``."""
    from ..io import check_output, dumps  # deferred: loads h5py
    from .measured_coefficients import measured_coefficients  # deferred: loads the theory

    files = list(args.from_dem)
    if len(files) > 2:
        raise ValueError(f"--from-dem takes SPECTRUM.json [NONLINEAR.json], got {len(files)} files")
    if args.out is not None:
        check_output(args.out, inputs=files, force=args.force, option="--out")
    m = measured_coefficients(
        files[0],
        files[1] if len(files) == 2 else None,
        box_length=args.for_box_length,
        mode=args.critical_mode,
        dissipation=args.dissipation,
        method=args.rates,
    )
    if args.out is not None:
        m.write(args.out)
    if args.json:
        print(dumps(m.to_dict(), indent=2))
        return 0
    print(f"TDGL coefficients measured in the DEM (the rest: theory, {args.dissipation}):")
    for name, e in m.entries.items():
        print(f"  {name:9s} = {e.value:.6g} +- {e.err:.2g}   [{e.source}]")
    return 0
