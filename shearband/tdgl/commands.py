"""``shearband tdgl``: run the hybrid TDGL equation and store A(xi, zeta, tau)."""

from __future__ import annotations

import logging
import os
import tempfile

_logger = logging.getLogger(__name__)


def _parse_grid(text: str) -> tuple[int, ...]:
    try:
        shape = tuple(int(p) for p in text.lower().split("x"))
    except ValueError:
        raise ValueError(f"--grid {text!r} must look like 128x128 (2D) or 256 (1D)") from None
    if len(shape) not in (1, 2) or min(shape) < 2:
        raise ValueError(f"--grid {text!r}: need 1 or 2 sizes >= 2")
    return shape


def initial_state(grid, kind: str = "noise", amplitude: float = 0.01, seed: int = 0):
    """Initial amplitude: ``noise`` (smooth complex noise, wavenumbers |k| <= 4 pi) or
    ``uniform`` (constant ``amplitude``)."""
    import numpy as np
    import pde

    if not amplitude > 0:
        raise ValueError(f"--amplitude {amplitude!r} is outside the valid range (0, inf)")
    if kind == "uniform":
        return pde.ScalarField(grid, amplitude, dtype=complex)
    if kind != "noise":
        raise ValueError(f"--init {kind!r} must be 'noise' or 'uniform'")
    rng = np.random.default_rng(seed)
    noise = rng.normal(size=grid.shape) + 1j * rng.normal(size=grid.shape)
    spec = np.fft.fftn(noise)
    ks = np.meshgrid(
        *[
            2 * np.pi * np.fft.fftfreq(n, d=h)
            for n, h in zip(grid.shape, grid.discretization, strict=True)
        ],
        indexing="ij",
    )
    k2 = sum(k**2 for k in ks)
    spec[k2 > (4 * np.pi) ** 2] = 0.0
    a = np.fft.ifftn(spec)
    a *= amplitude / np.sqrt(np.mean(np.abs(a) ** 2))
    return pde.ScalarField(grid, a, dtype=complex)


def run_tdgl(args) -> int:
    """Implementation of ``shearband tdgl``."""
    import pde

    from . import (
        AmplitudeStatisticsTracker,
        GuardTracker,
        HybridTDGL3,
        HybridTDGL5,
        TDGLCoefficients,
        TDGLInstabilityError,
        default_grid,
    )

    coeffs = TDGLCoefficients.from_json(args.coeffs)
    if args.order not in (3, 5):
        raise ValueError(f"--order {args.order!r} must be 3 or 5")
    if not args.until > 0:
        raise ValueError(f"--until {args.until!r} is outside the valid range (0, inf)")
    if not args.dt > 0:
        raise ValueError(f"--dt {args.dt!r} is outside the valid range (0, inf)")
    cls = HybridTDGL3 if args.order == 3 else HybridTDGL5
    eq = cls(coeffs, allow_unbounded=args.allow_unbounded)
    grid = default_grid(_parse_grid(args.grid), length=args.length)
    state = initial_state(grid, args.init, args.amplitude, args.seed)
    interval = args.interval if args.interval else args.until / 100
    info = {
        "coefficients": coeffs.to_dict(),
        "order": args.order,
        "solver": args.solver,
        "dt": args.dt,
        "grid": list(grid.shape),
        "length": args.length,
        "init": args.init,
        "amplitude": args.amplitude,
        "seed": args.seed,
        "equation": f"Eq. (hybrid_GL{args.order}_red)"
        if grid.num_axes == 2
        else ("Eq. (red_TDGL3_layer)" if args.order == 3 else "Eq. (GL5_red)"),
        "units": "tau = eps^2 t, (xi, zeta) = eps (x, y), zeta in [-L/2, L/2)",
    }
    out = os.fspath(args.out)
    fd, tmp = tempfile.mkstemp(suffix=".h5", dir=os.path.dirname(os.path.abspath(out)) or ".")
    os.close(fd)
    try:
        storage = pde.FileStorage(tmp, info=info, write_mode="truncate")
        stats = AmplitudeStatisticsTracker(interval, projection_times=args.projection_times)
        guard = GuardTracker(
            args.guard_interval or interval,
            eq=eq,
            solver=args.solver if args.solver != "etdrk4" else None,
            dt=args.dt,
        )
        trackers = [guard, guard.storage_tracker(storage, interval), stats]
        if args.progress:
            trackers.append("progress")
        kw = {}
        if args.solver == "etdrk4":
            kw = {"symbols": args.symbols, "adaptive": args.adaptive, "tolerance": args.tolerance}
        failure = None
        try:
            eq.solve(
                state, t_range=args.until, dt=args.dt, solver=args.solver, tracker=trackers, **kw
            )
        except TDGLInstabilityError as exc:
            failure = str(exc)
        stats.to_hdf5(tmp, "tdgl_statistics")
        os.replace(tmp, out)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    tab = stats.table
    print(
        f"wrote {out}: {len(tab['tau'])} statistics rows, final max|A| = "
        f"{tab['max_abs'][-1]:.4g} at tau = {tab['tau'][-1]:.4g}"
    )
    if failure:
        print(f"shearband tdgl: error: {failure} (the file keeps the clean states)")
        return 1
    return 0


def register(subparsers) -> None:
    """Add the ``tdgl`` command."""
    p = subparsers.add_parser(
        "tdgl", help="solve the hybrid TDGL equation (scaled units tau, xi, zeta)"
    )
    p.add_argument("--coeffs", required=True, help="coefficient record (JSON)")
    p.add_argument("--grid", default="128x128", help="n_xi x n_zeta, or n_zeta for 1D")
    p.add_argument("--length", type=float, default=2.0, help="box length (scaled units)")
    p.add_argument("--until", type=float, default=20.0, help="final tau")
    p.add_argument("--dt", type=float, default=0.01, help="time step (initial if adaptive)")
    p.add_argument("--order", type=int, default=3, choices=(3, 5), help="cubic or quintic")
    p.add_argument("--solver", default="etdrk4", help="etdrk4 or any py-pde solver name")
    p.add_argument("--symbols", default="spectral", choices=("spectral", "finite-difference"))
    p.add_argument("--adaptive", action="store_true", help="adaptive etdrk4 steps")
    p.add_argument("--tolerance", type=float, default=1e-6, help="adaptive tolerance")
    p.add_argument("--interval", type=float, default=None, help="storage interval (tau)")
    p.add_argument("--guard-interval", type=float, default=None, help="guard check interval")
    p.add_argument(
        "--projection-times",
        type=float,
        nargs="*",
        default=None,
        help="taus at which the zeta-projection (Eq. (Abarbar)) is stored",
    )
    p.add_argument("--init", default="noise", choices=("noise", "uniform"))
    p.add_argument("--amplitude", type=float, default=0.01, help="initial rms amplitude")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument(
        "--allow-unbounded",
        action="store_true",
        help="run even if the equation has no bounded solution",
    )
    p.add_argument("--no-progress", dest="progress", action="store_false")
    p.add_argument("--out", required=True, help="output HDF5 file (py-pde FileStorage)")
    p.set_defaults(func=run_tdgl)
