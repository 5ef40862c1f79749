"""``shearband coeffs``: hybrid-TDGL coefficients from the Jenkins-Richman equations.

The command parses its options and calls
:func:`shearband.theory.amplitude.compute_coefficients` (one area fraction) or
:func:`shearband.theory.scan.scan_coefficients` and
:func:`~shearband.theory.scan.regime_boundaries` (``--scan``).
"""

from __future__ import annotations

import logging
import math
from typing import Any

from ..cli_types import add_command

logger = logging.getLogger(__name__)

#: Smallest harmonic truncation: the quintic coefficient needs harmonics up to 3.
MIN_N_HARM = 3


def _parse_scan(text: str) -> tuple[float, float, int]:
    parts = text.split(":")
    if len(parts) not in (2, 3):
        raise ValueError(f"--scan = {text!r} must be LO:HI or LO:HI:N")
    try:
        lo, hi = float(parts[0]), float(parts[1])
        n = int(parts[2]) if len(parts) == 3 else 56
    except ValueError:
        raise ValueError(
            f"--scan = {text!r} must be LO:HI or LO:HI:N with numbers LO, HI and an integer N"
        ) from None
    if not (0 < lo < hi < 0.7):
        raise ValueError(f"--scan = {text!r}: need 0 < LO < HI < 0.7")
    if n < 3:
        raise ValueError(f"--scan = {text!r}: N = {n} is outside the valid range [3, inf)")
    return lo, hi, n


_COEFFS_TEXT = """linear stability and amplitude-equation coefficients of the layering mode

Compute sigma_c, q_c, D, beta_bar, gamma_bar, D1(tau), D2(tau) and the critical eigenvector from
the Jenkins-Richman equations of the paper (scaled units: tau = eps^2 t, zeta = eps y in [-1,
1)). Definitions: docs/theory.md.
"""


def register(subparsers: Any) -> None:
    """Add the ``coeffs`` command."""
    p = add_command(subparsers, "coeffs", _COEFFS_TEXT)
    p.add_argument("--area-fraction", type=float, default=0.18, help="nu_0 in (0, 0.7)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--restitution", type=float, default=None, help="e in (0, 1)")
    g.add_argument(
        "--contact-law",
        nargs=2,
        type=float,
        metavar=("K_N", "ETA_N"),
        default=None,
        help="spring-dashpot constants in m U^2/d^2 and m U/d (default 500 1.0: e = 0.9054)",
    )
    p.add_argument("--eps", type=float, default=None, help="shear rate 2d/L (default: from L)")
    p.add_argument("--box-length", type=float, default=189.0, help="L in d (default 189)")
    p.add_argument("--dissipation", choices=("paper", "enskog"), default="paper")
    p.add_argument(
        "--closures",
        metavar="RHEOLOGY.json",
        help="the DEM's measured closures (shearband rheology --json) instead of Table I; "
        "e defaults to the file's (docs/stress.md)",
    )
    p.add_argument(
        "--q-choice",
        choices=("discrete", "continuous"),
        default="discrete",
        help="q_c on the box's q = pi n (default) or the interior maximum over real q",
    )
    p.add_argument(
        "--n-harm",
        type=int,
        default=3,
        help=f"harmonic truncation (>= {MIN_N_HARM}: the quintic coefficient needs it)",
    )
    p.add_argument("--json", action="store_true", help="print the record as JSON")
    p.add_argument(
        "--scan",
        default=None,
        metavar="LO:HI[:N]",
        help="scan nu_0 and write a plot of sigma_c, beta_bar, gamma_bar (PNG)",
    )
    p.add_argument("--output", default="coeffs_scan.png", help="plot file for --scan")
    p.add_argument("--force", action="store_true", help="replace an existing --output file")
    p.set_defaults(func=run_coeffs)


def _restitution(args: Any) -> float:
    from ..params import ContactLaw

    if args.restitution is not None:
        return float(args.restitution)
    if args.contact_law is not None:
        return ContactLaw.from_u_units(*args.contact_law).restitution
    return ContactLaw.from_u_units().restitution


def _eps(args: Any) -> float:
    from ..params import check_range

    if args.eps is not None:
        return check_range("eps", args.eps, 0.0, None, low_open=True)
    L = check_range("box_length", args.box_length, 0.0, None, low_open=True)
    return 2.0 / L


def run_coeffs(args: Any) -> int:
    """Entry point of ``shearband coeffs``."""
    from ..io import dumps
    from .amplitude import compute_coefficients

    if args.n_harm < MIN_N_HARM:
        raise ValueError(f"--n-harm {args.n_harm} is outside the valid range [{MIN_N_HARM}, inf)")
    e = _restitution(args)
    eps = _eps(args)
    closures = None
    if args.closures is not None:
        if args.scan is not None:
            raise ValueError("--closures cannot be given with --scan")
        from .measured_closures import MeasuredClosures

        closures = MeasuredClosures.from_rheology(args.closures)
        if args.restitution is None and args.contact_law is None:
            e = closures.restitution
    if args.scan is not None:
        return _run_scan(args, e, eps)
    rec = compute_coefficients(
        args.area_fraction,
        e,
        eps,
        dissipation=args.dissipation,
        q_choice=args.q_choice,
        n_harm=args.n_harm,
        closures=closures,
    )
    if args.json:
        print(dumps(rec.to_dict(), indent=2))
        return 0
    print(format_record(rec))
    return 0


def format_record(rec: Any) -> str:
    """Human-readable summary of an :class:`~.amplitude.AmplitudeCoefficients`."""
    lines = [
        f"nu0 = {rec.nu0:.6g}, e = {rec.restitution:.6g}, eps = {rec.eps:.6g} "
        f"(L = {2 / rec.eps:.6g} d), dissipation = {rec.dissipation}",
        f"theta0 = {rec.theta0:.6g} (U^2/4; <|V|^2>), <|V|^2>/2 = {rec.theta0 / 8:.6g} U^2",
        f"q_c = {rec.q_c:.6g} ({rec.q_choice}"
        + (f", n = {rec.mode_number}" if rec.mode_number else "")
        + ")",
        f"sigma_c = {rec.sigma_c:.6g}  (scaled by eps^2; Im = {rec.sigma_c_imag:.3g}; "
        f"dsigma/dq at q_c = {rec.sigma_prime:.3g})",
    ]
    if rec.q_c_continuous is None:
        lines.append("continuous maximum: none in the interior (sup of Re sigma at q -> 0)")
    else:
        lines.append(
            f"continuous maximum: q = {rec.q_c_continuous:.6g}, "
            f"sigma = {rec.sigma_c_continuous:.6g}"
        )
    if rec.sigma_c < 0:
        lines.append(
            "LINEARLY STABLE: no growing layering mode; beta_bar, gamma_bar below are the "
            "formal Landau constants of the least stable mode"
        )
    lines += [
        f"D = {rec.D:.6g}",
        f"beta_bar = {rec.beta_bar:.6g}   (beta = eps beta_bar = {rec.beta:.6g})",
        f"gamma_bar = {rec.gamma_bar:.6g}",
        f"regime = {rec.regime}",
        "tau      D1(tau)       D2(tau)",
    ]
    for t, d1, d2 in zip(rec.tau_table, rec.D1_table, rec.D2_table, strict=True):
        lines.append(f"{t:<8.4g} {d1:<13.5g} {d2:<13.5g}")
    ev = rec.eigenvector_unit
    lines.append(
        "eigenvector phi = (nu_q, i u_q, i w_q, theta_q), nu_q = 1: "
        + ", ".join(f"{k}_q = {v.real:.6g}{v.imag:+.2g}j" for k, v in ev.items())
    )
    lines.append(f"record eigenvector = eps^(1/2) phi (eps^(1/2) = {math.sqrt(rec.eps):.6g})")
    return "\n".join(lines)


def _run_scan(args: Any, e: float, eps: float) -> int:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from ..io import check_output, dumps, save_figure  # deferred: loads h5py
    from .scan import PAPER_THRESHOLDS, SCAN_KEYS, regime_boundaries, scan_coefficients

    lo, hi, n = _parse_scan(args.scan)
    out = check_output(args.output, force=args.force, option="--output").resolve()
    nus = np.linspace(lo, hi, n)
    scan = scan_coefficients(nus, e, eps, args.dissipation)
    colors = {"supercritical": "tab:blue", "subcritical": "tab:orange", "neither": "0.85"}
    fig, axes = plt.subplots(3, 1, sharex=True, figsize=(7, 8))
    for ax, key in zip(axes, SCAN_KEYS, strict=True):
        for i in range(n):
            left = nus[i] - 0.5 * (nus[1] - nus[0])
            ax.axvspan(
                left, left + (nus[1] - nus[0]), color=colors[scan["regime"][i]], alpha=0.25, lw=0
            )
        ax.plot(nus, scan[key], "k.-", ms=3)
        ax.axhline(0, color="k", lw=0.5)
        for t in PAPER_THRESHOLDS:
            ax.axvline(t, color="r", ls="--", lw=1)
        ax.set_ylabel(key)
        ax.set_yscale("symlog", linthresh=1e-3)
    axes[0].set_title(
        f"e = {e:.4f}, eps = {eps:.4g}, dissipation = {args.dissipation}; "
        "shading: blue super-, orange subcritical, grey neither; red: paper 0.245 / 0.275",
        fontsize=8,
    )
    axes[-1].set_xlabel("nu_0")
    fig.tight_layout()
    save_figure(fig, out, dpi=120)
    if args.json:
        record = {"scan": scan, "boundaries": regime_boundaries(scan), "plot": out}
        print(dumps(record, indent=None))
    else:
        for x, key, how in regime_boundaries(scan):
            print(f"{key} changes sign ({how}) at nu0 ~ {x:.4f}")
        print(f"plot written to {out}")
    return 0
