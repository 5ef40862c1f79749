"""``shearband coarse``: coarse-grain a trajectory into a py-pde storage file.

Heavy imports (numba, py-pde, h5py) happen inside the command function.
"""

from __future__ import annotations

import argparse
import logging
from pathlib import Path

from ..cli_types import add_command, comma_floats

logger = logging.getLogger(__name__)


_COARSE_TEXT = """coarse-grain a DEM trajectory into fields (py-pde FileStorage)

Gaussian coarse graining (paper Eqs. cgdn, cgvv, cgtm) of the K frames around each requested
tau, averaged over the samples; one FieldCollection per tau (storage time = tau). theta is Eq.
(cgtm), <|V|^2>/2: half the hydrodynamic temperature of Eqs. (hy4)/(chi).
"""


def register(subparsers) -> None:
    """Add the ``coarse`` command."""
    p = add_command(subparsers, "coarse", _COARSE_TEXT)
    p.add_argument("trajectory", type=Path, help="trajectory file (H5MD .h5)")
    p.add_argument(
        "--fields",
        default="nu,u,w,theta",
        help="comma-separated subset of nu,u,w,theta,theta_bias,sigma_xx,sigma_xy,sigma_yy "
        "(sigma: the pressure tensor, kinetic + Goldhirsch contact stress, compressive "
        "positive, m (U/2)^2/d^2, with the trajectory's contact law)",
    )
    p.add_argument(
        "--kinetic-reference",
        choices=("streaming", "local"),
        default="streaming",
        help="reference velocity of the kinetic stress: the linear streaming profile "
        "(default) or the local coarse-grained velocity (Goldhirsch)",
    )
    p.add_argument(
        "--taus",
        type=comma_floats,
        default=None,
        help="snapshot times tau = eps^2 t (default: the file's snapshot_taus)",
    )
    p.add_argument(
        "--samples",
        type=int,
        default=None,
        help="snapshots K averaged per tau (default: the file's samples, else 100)",
    )
    p.add_argument("--out", type=Path, required=True, help="output py-pde storage (.h5)")
    p.add_argument("--width", type=float, default=1.0, help="kernel width w in d (paper: 1)")
    p.add_argument("--cutoff", type=float, default=4.0, help="truncation half-width in w")
    p.add_argument(
        "--grid",
        type=int,
        default=128,
        help="cells per axis (>= 2; grids over a 2 GiB working set are refused)",
    )
    p.add_argument(
        "--normalisation",
        choices=("grid", "continuous"),
        default="grid",
        help="kernel normalisation (grid: exact mass on the grid)",
    )
    p.add_argument(
        "--profiles",
        type=Path,
        default=None,
        help="also write the paper's profiles (x-averaged, (anti)symmetrised on 0 < zeta < 1, "
        "sample mean and standard error per tau; Eqs. barnu-baruy) to this JSON file",
    )
    p.add_argument("--force", action="store_true", help="replace existing output files")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run_coarse)


def run_coarse(args: argparse.Namespace) -> int:
    """Execute ``shearband coarse``; returns the exit status."""
    import numpy as np

    from ..io import atomic_output, check_free_space, check_output, open_trajectory, write_json
    from ..io.fields import UNIT_SYSTEM, FieldMetadata, open_field_storage
    from .averaging import average_trajectory
    from .fields import check_grid_budget, parse_fields
    from .grainer import CoarseGrainer
    from .kernel import GaussianKernel

    names = parse_fields(args.fields)
    kernel = GaussianKernel(args.width, args.cutoff)
    if args.taus is not None and not args.taus:
        raise ValueError("--taus is empty")
    if args.grid < 2:
        raise ValueError(f"--grid {args.grid} is outside the valid range [2, inf) (cells per axis)")
    check_grid_budget((args.grid, args.grid), n_fields=len(names), name="--grid")
    out = check_output(args.out, inputs=[args.trajectory], force=args.force, option="--out")
    if args.profiles is not None:
        check_output(
            args.profiles, inputs=[args.trajectory, out], force=args.force, option="--profiles"
        )
    traj = open_trajectory(args.trajectory)
    try:
        L = traj.box_length
        alias = kernel.aliasing_error(L / args.grid)
        if alias > 1e-3:
            logger.warning(
                "grid %d in L = %g (h = %.3g d) under-resolves the kernel (w = %g d): "
                "sampled weights vary by up to %.2g relative; use --grid %d or more for < 1e-6",
                args.grid,
                L,
                L / args.grid,
                kernel.width,
                alias,
                int(np.ceil(L / (kernel.width * 0.7))),
            )
        grainer = CoarseGrainer(
            kernel,
            args.grid,
            names,
            normalisation=args.normalisation,
            kinetic_reference=args.kinetic_reference,
        )
        results = average_trajectory(
            grainer,
            traj,
            args.taus,
            args.samples,
            profiles=args.profiles is not None,
            progress=not args.no_progress,
        )
        params = dict(traj.parameters)
    finally:
        traj.close()
    info = {
        "source": str(args.trajectory),
        "fields": list(names),
        "taus": [r.tau for r in results],
        "mean_frame_taus": [r.mean_frame_tau for r in results],
        "samples": [len(r.frames) for r in results],
        "frame_ranges": [[r.frames[0], r.frames[-1]] for r in results],
        "kernel": {
            "width": kernel.width,
            "cutoff": kernel.cutoff,
            "radius": kernel.radius,
            "truncation_error": kernel.truncation_error,
            "normalisation": args.normalisation,
            "aliasing_error": alias,
        },
        "grid": [int(args.grid), int(args.grid)],
        "box_length": L,
        "parameters": params,
        "theta_convention": "Eq. (cgtm): <|V|^2>/2; hydrodynamic theta = 2 x this",
        "stress_convention": "sigma_ab: pressure tensor P (kinetic + contact), compressive "
        "positive, m (U/2)^2/d^2; kinetic part relative to the "
        + (
            "linear streaming profile"
            if args.kinetic_reference == "streaming"
            else "local coarse-grained velocity"
        ),
    }
    metadata = FieldMetadata.for_field(
        results[0].fields,
        source=f"shearband coarse {args.trajectory}",
        coordinates="x, y in d on the periodic box [0, L)^2",
    )
    # both outputs are complete or neither replaces an existing file: the storage is
    # renamed onto --out only after the profiles file was written
    check_free_space(out, sum(r.fields.data.nbytes + 256 for r in results), "the fields")
    with atomic_output(out) as tmp:
        storage = open_field_storage(tmp, metadata, info)
        storage.start_writing(results[0].fields)
        for r in results:
            storage.append(r.fields, time=r.tau)
        storage.end_writing()
        storage.close()
        if args.profiles is not None:
            write_json(
                args.profiles,
                {
                    "description": "x-averaged, sample-averaged profiles; nu, theta "
                    "symmetrised (Eqs. barnu, barth), u, w antisymmetrised (Eqs. barux, "
                    "baruy) about the box centre on 0 < zeta < 1, zeta = eps (y - L/2); "
                    "stderr = std(ddof=1)/sqrt(K) over the K snapshots",
                    **{k: info[k] for k in ("source", "kernel", "theta_convention")},
                    "units": UNIT_SYSTEM,
                    "profiles": [
                        {
                            "tau": r.tau,
                            "mean_frame_tau": r.mean_frame_tau,
                            "samples": r.profiles.n_samples,
                            "zeta": r.profiles.mean[0].grid.axes_coords[0].tolist(),
                            "mean": {f.label: f.data.tolist() for f in r.profiles.mean},
                            "stderr": {f.label: f.data.tolist() for f in r.profiles.stderr},
                        }
                        for r in results
                        if r.profiles is not None
                    ],
                },
            )
    print(
        f"wrote {out}: {len(results)} FieldCollection(s) [{', '.join(names)}] on "
        f"{args.grid}^2, samples {info['samples']}"
        + (f"; profiles in {args.profiles}" if args.profiles is not None else "")
    )
    return 0
