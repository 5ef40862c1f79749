"""``shearband tdgl``: run the hybrid TDGL equation and store A(xi, zeta, tau).

Every value is checked before anything is written (one-line errors naming the option, its
value and the valid range); the output is refused if it exists (unless ``--force``) or is
the coefficient file; it is written under a temporary name and renamed only when the run
finished.  A run the stability guard stops exits 1 and leaves an existing ``--out`` file as
it was; its clean states are kept in the partial file the message names.
"""

from __future__ import annotations

import logging
import math
from typing import Any

_logger = logging.getLogger(__name__)


def _parse_grid(text: str) -> tuple[int, ...]:
    from .run import check_grid_size

    try:
        shape = tuple(int(p) for p in text.lower().split("x"))
    except ValueError:
        raise ValueError(f"--grid {text!r} must look like 128x128 (2D) or 256 (1D)") from None
    return check_grid_size(shape, name="--grid")


def _positive(option: str, value: float | None, *, allow_none: bool = False) -> float | None:
    if value is None and allow_none:
        return None
    if value is None or not (math.isfinite(value) and value > 0):
        raise ValueError(f"{option} {value!r} is outside the valid range (0, inf)")
    return value


def _check_args(args: Any) -> None:
    """Range checks of the numeric options (before any work)."""
    _positive("--until", args.until)
    _positive("--dt", args.dt)
    _positive("--length", args.length)
    _positive("--amplitude", args.amplitude)
    _positive("--tolerance", args.tolerance)
    _positive("--guard-bound", args.guard_bound)
    _positive("--interval", args.interval, allow_none=True)
    _positive("--guard-interval", args.guard_interval, allow_none=True)
    if args.seed < 0:
        raise ValueError(f"--seed {args.seed} is outside the valid range [0, inf)")
    for t in args.projection_times or ():
        if not (math.isfinite(t) and 0 <= t <= args.until):
            raise ValueError(
                f"--projection-times {t!r} is outside the valid range [0, --until {args.until:g}]"
            )
    from .run import check_dt_resolves

    check_dt_resolves(args.dt, 0.0, args.until, args.projection_times or (), "--dt")


def choose_order(
    coeffs: Any, order: int | None, *, allow_unbounded: bool = False, what: str = "--coeffs file"
) -> int:
    """The equation ``shearband tdgl`` solves: ``--order``, else the record's regime's.

    Refusals name the command-line flags (``--order``, ``--allow-unbounded``), not the
    Python arguments of the library's messages.

    Parameters
    ----------
    coeffs : TDGLCoefficients
        The coefficient record (its regime gives the default order).
    order : {3, 5} or None
        The ``--order`` option: 3 (cubic) or 5 (quintic); None: the record's regime's.
    allow_unbounded : bool
        The ``--allow-unbounded`` option: run an equation whose amplitude is not bounded.
    what : str
        How the messages name the record.

    Returns
    -------
    int
        The order, 3 or 5.

    Raises
    ------
    ValueError
        If the record's regime calls for no bounded equation, or the chosen one is unbounded
        without ``allow_unbounded`` (one line naming the flags).
    """
    from .coefficients import UnboundedEquationError

    if order is None:
        try:
            order = int(coeffs.default_order())
        except UnboundedEquationError as exc:
            raise ValueError(
                f"{what}: {exc.reason}; give --order 3 or --order 5 with "
                "--allow-unbounded to run one anyway"
            ) from None
        _logger.info("--order %d: the equation the record's regime calls for", order)
    try:
        coeffs.check_bounded(order, allow_unbounded=allow_unbounded)
    except UnboundedEquationError as exc:
        other = 5 if order == 3 else 3
        try:
            coeffs.check_bounded(other)
            alt = f"use --order {other} (bounded for these coefficients) or "
        except ValueError:
            alt = ""
        raise ValueError(
            f"--order {order}: {exc.reason}; {alt}pass --allow-unbounded to run anyway"
        ) from None
    except ValueError as exc:  # e.g. the quintic without gamma_bar
        raise ValueError(f"--order {order}: {exc}") from None
    return order


def run_tdgl_command(args: Any) -> int:
    """Implementation of ``shearband tdgl``."""
    from ..io import check_output
    from .coefficients import TDGLCoefficients
    from .grid import default_grid
    from .run import check_solver, initial_state, run_tdgl

    # everything the command line says is checked before the coefficient file is read
    _check_args(args)
    shape = _parse_grid(args.grid)
    check_solver(args.solver, option="--solver")
    out = check_output(args.out, inputs=[args.coeffs], force=args.force, option="--out")
    grid = default_grid(shape, length=args.length)
    state = initial_state(grid, args.init, args.amplitude, args.seed)
    amax = float(abs(state.data).max())
    if amax > args.guard_bound:
        raise ValueError(
            f"--amplitude {args.amplitude:g} gives a start state with max|A| = {amax:.3g}, "
            f"above --guard-bound {args.guard_bound:g}; lower --amplitude or raise --guard-bound"
        )
    coeffs = TDGLCoefficients.from_json(args.coeffs, what="--coeffs file")
    if args.kelvin is not None and args.kelvin != coeffs.kelvin:
        try:
            coeffs = coeffs.replace(kelvin=args.kelvin)
        except ValueError as exc:
            raise ValueError(f"--kelvin {args.kelvin}: {exc}") from None
    if args.kelvin == "exact" and args.solver != "etdrk4":
        raise ValueError("--kelvin exact runs with --solver etdrk4 only (no real-space form)")
    order = choose_order(
        coeffs, args.order, allow_unbounded=args.allow_unbounded, what=f"--coeffs {args.coeffs}"
    )
    interval = args.interval if args.interval is not None else args.until / 100
    if grid.num_axes == 2:
        equation = f"Eq. (hybrid_GL{order}_red)"
    else:
        equation = "Eq. (red_TDGL3_layer)" if order == 3 else "Eq. (GL5_red)"
    info = {
        "coefficients": coeffs.to_dict(),
        "order": order,
        "solver": args.solver,
        "dt": args.dt,
        "grid": list(grid.shape),
        "length": args.length,
        "init": args.init,
        "amplitude": args.amplitude,
        "seed": args.seed,
        "equation": equation,
        "kelvin": coeffs.kelvin,
        "source": f"shearband tdgl --coeffs {args.coeffs}",
    }
    if coeffs.kelvin != "none" and grid.num_axes == 2:
        from .frames import FRAME_INFO

        info.update(FRAME_INFO, eps=coeffs.eps)
    opts = {}
    if args.solver == "etdrk4":
        opts = {"symbols": args.symbols, "adaptive": args.adaptive, "tolerance": args.tolerance}
    result = run_tdgl(
        coeffs,
        state,
        t_range=args.until,
        dt=args.dt,
        order=order,
        allow_unbounded=args.allow_unbounded,
        solver=args.solver,
        solver_options=opts,
        statistics_interval=interval,
        projection_times=args.projection_times,
        storage_interrupts=interval,
        guard_interval=args.guard_interval or interval,
        guard_bound=args.guard_bound,
        out=out,
        info=info,
        progress=args.progress,
    )
    tab = result.table
    if result.stopped:
        raise ValueError(
            f"{result.stopped}; {out} was not written, the clean states up to tau = "
            f"{tab['tau'][-1]:.4g} are kept in {result.partial_path}"
        )
    print(
        f"wrote {out} ({equation}): {len(result.storage)} states, "
        f"{len(tab['tau'])} statistics rows, "
        f"final max|A| = {tab['max_abs'][-1]:.4g} at tau = {tab['tau'][-1]:.4g}"
    )
    return 0


def register(subparsers: Any) -> None:
    """Add the ``tdgl`` command."""
    p = subparsers.add_parser(
        "tdgl", help="solve the hybrid TDGL equation (scaled units tau, xi, zeta)"
    )
    p.add_argument("--coeffs", required=True, help="coefficient record (JSON)")
    p.add_argument("--grid", default="128x128", help="n_xi x n_zeta, or n_zeta for 1D")
    p.add_argument("--length", type=float, default=2.0, help="box length (scaled units)")
    p.add_argument("--until", type=float, default=20.0, help="final tau (> 0)")
    p.add_argument("--dt", type=float, default=0.01, help="time step (initial if adaptive)")
    p.add_argument(
        "--order",
        type=int,
        default=None,
        choices=(3, 5),
        help="3 (cubic) or 5 (quintic); default the equation the record's regime calls for "
        "(supercritical: 3, subcritical: 5)",
    )
    p.add_argument("--solver", default="etdrk4", help="etdrk4 or any py-pde solver name")
    p.add_argument("--symbols", default="spectral", choices=("spectral", "finite-difference"))
    p.add_argument("--adaptive", action="store_true", help="adaptive etdrk4 steps")
    p.add_argument("--tolerance", type=float, default=1e-6, help="adaptive tolerance (> 0)")
    p.add_argument("--interval", type=float, default=None, help="storage interval (tau, > 0)")
    p.add_argument("--guard-interval", type=float, default=None, help="guard check interval")
    p.add_argument(
        "--guard-bound", type=float, default=1e3, help="largest admissible max|A| (default 1000)"
    )
    p.add_argument(
        "--projection-times",
        type=float,
        nargs="*",
        default=None,
        help="taus in [0, --until] at which the zeta-projection (Eq. (Abarbar)) is stored",
    )
    p.add_argument(
        "--kelvin",
        default=None,
        choices=("quadratic", "exact", "none"),
        help="linear operator: the Lees-Edwards quadratic form (default of a theory record "
        "or a record without D1/D2), the exact Kelvin amplitude per Fourier label, or the "
        "paper's lab-frame form with the record's own D1/D2 (default of such a record); "
        "with a Lees-Edwards operator the stored field is in sheared coordinates "
        "(shearband.tdgl.frames.to_lab_frame)",
    )
    p.add_argument("--init", default="noise", choices=("noise", "uniform"))
    p.add_argument("--amplitude", type=float, default=0.01, help="initial rms amplitude")
    p.add_argument("--seed", type=int, default=0, help="random seed (>= 0)")
    p.add_argument(
        "--allow-unbounded",
        action="store_true",
        help="run even if the equation has no bounded solution",
    )
    p.add_argument(
        "--no-progress",
        dest="progress",
        action="store_false",
        help="no progress bar (py-pde's progress tracker)",
    )
    p.add_argument("--out", required=True, help="output HDF5 file (py-pde FileStorage)")
    p.add_argument("--force", action="store_true", help="replace an existing --out file")
    p.set_defaults(func=run_tdgl_command)
