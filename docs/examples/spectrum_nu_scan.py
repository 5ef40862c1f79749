"""The nu-scan of the slowest layering rate: DEM (seeded) against the theory's box mode.

Reads the ``shearband spectrum --method seeded`` JSON files in ``DATA`` (``--data``,
a folder made by the commands of docs/spectrum.md section 4, one file per (nu_0, e) point;
the n = 1 slow seeded record of the amplitude ``--amplitude``, else of the smallest-error
amplitude, else the fluctuation
record, is the point), prints the
Markdown table of docs/spectrum.md §4 and draws ``docs/_static/spectrum_nu_scan.png``:
``Re`` of the ``n = 1`` slow rate against ``nu_0`` for each restitution, DEM points with
their jackknife errors, the theory's leading ``n = 1`` rate at ``L = 60`` for both
dissipation options, and the onsets (finite box: where that rate crosses zero; infinite
box: the long-wave onset, where ``Re sigma(q) / q^2`` at ``q -> 0`` changes sign).

    python docs/examples/spectrum_nu_scan.py --out docs/_static/spectrum_nu_scan.png

Rates in ``1/(2d/U)``; nothing is fitted to the DEM.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

from shearband.compare.spectrum import DISSIPATIONS, finite_box_onset
from shearband.theory import BaseState, layering_spectrum


def box_rate(nu: float, e: float, L: float, dissipation: str) -> float:
    """Leading ``n = 1`` layering rate ``Re lambda`` at ``L`` (``1/(2d/U)``)."""
    base = BaseState(nu, e, 2.0 / L, dissipation)
    return float(layering_spectrum(base, math.pi)[0].real) * base.eps**2


def longwave_onset(e: float, L: float, dissipation: str, q: float = 1e-3) -> float | None:
    """Area fraction where ``Re sigma(q)/q^2`` at ``q -> 0`` turns positive (infinite box)."""

    def f(nu: float) -> float:
        base = BaseState(nu, e, 2.0 / L, dissipation)
        return float(layering_spectrum(base, q)[0].real) / q**2

    grid = np.linspace(0.05, 0.65, 61)
    vals = [f(v) for v in grid]
    for a, b, fa, fb in zip(grid[:-1], grid[1:], vals[:-1], vals[1:], strict=True):
        if fa < 0 <= fb:
            return float(brentq(f, a, b, xtol=1e-6))
    return None


def load_points(data: Path, amplitude: float) -> list[dict]:
    """One point per file: the n = 1 slow seeded record (amplitude ``amplitude`` if present)."""
    points = []
    for path in sorted(data.glob("*.json")):
        doc = json.loads(path.read_text())
        slow = [r for r in doc["records"] if r["mode"] == 1 and r["branch"] == "slow"]
        recs = [r for r in slow if r["method"] == "seeded"] or slow
        if not recs:
            continue
        pick = [r for r in recs if abs(r.get("amplitude", -1) - amplitude) < 1e-9]
        rec = pick[0] if pick else min(recs, key=lambda r: r["rate_re_err"] / abs(r["rate_re"]))
        run = doc.get("run", {})
        points.append({"file": path.name, "rec": rec, "run": run})
    points.sort(key=lambda p: (-p["rec"]["restitution"], p["rec"]["area_fraction"]))
    return points


def table(points: list[dict], L: float) -> str:
    head = (
        "| e | nu_0 | N | method | a | R | T (2d/U) | DEM Re ± err | paper Re | enskog Re | "
        "rel. paper / enskog |\n|---|---|---|---|---|---|---|---|---|---|---|\n"
    )
    rows = []
    for p in points:
        r, run = p["rec"], p["run"]
        nu, e = r["area_fraction"], r["restitution"]
        th = [box_rate(nu, e, L, d) for d in DISSIPATIONS]
        rel = " / ".join(f"{(r['rate_re'] - t) / abs(t):+.0%}" for t in th)
        if r["method"] == "seeded":
            how = f"seeded | {r['amplitude']:g} | {run['replicas']} | {run['seeded_time']:.0f}"
        else:
            how = f"fluctuation | - | 2 steady | {run['steady_time'] - run['discard']:.0f} each"
        flags = f" ({', '.join(r['flags'])})" if r.get("flags") else ""
        rows.append(
            f"| {e:.3f} | {nu:.3f} | {run.get('n', '')} | {how}{flags} | "
            f"{r['rate_re']:.3e} ± {r['rate_re_err']:.1e} | {th[0]:.3e} | {th[1]:.3e} | {rel} |"
        )
    return head + "\n".join(rows) + "\n"


def onset_table(es: list[float], L: float) -> tuple[str, dict]:
    head = "| e | option | finite box L = 60 (n = 1) | infinite box (q -> 0) |\n|---|---|---|---|\n"
    rows, ons = [], {}
    for e in es:
        for d in DISSIPATIONS:
            fb = finite_box_onset(e, L, d)
            lw = longwave_onset(e, L, d)
            ons[(e, d)] = (fb, lw)
            fbs = "stable up to 0.68" if fb is None else f"{fb:.4f}"
            lws = "none" if lw is None else f"{lw:.4f}"
            rows.append(f"| {e:.3f} | {d} | {fbs} | {lws} |")
    return head + "\n".join(rows) + "\n", ons


def figure(path: Path, points: list[dict], es: list[float], ons: dict, L: float) -> None:
    """The figure of docs/spectrum.md (:func:`shearband.plots.spectrum.nu_scan_figure`)."""
    from shearband.plots.spectrum import nu_scan_figure

    nus = np.linspace(0.06, 0.56, 41)
    theory = {
        (e, d): (nus, np.array([box_rate(v, e, L, d) for v in nus]))
        for e in es
        for d in DISSIPATIONS
    }
    nu_scan_figure(path, [p["rec"] for p in points], theory, {k: v[0] for k, v in ons.items()})


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument(
        "--data", type=Path, required=True, help="folder of shearband spectrum JSON files"
    )
    p.add_argument("--amplitude", type=float, default=0.3)
    p.add_argument("--box-length", type=float, default=60.0)
    p.add_argument("--out", type=Path, help="figure (PNG)")
    args = p.parse_args()
    points = load_points(args.data, args.amplitude)
    es = sorted({round(p["rec"]["restitution"], 4) for p in points}, reverse=True)
    es = [next(p["rec"]["restitution"] for p in points if round(p["rec"]["restitution"], 4) == e)
          for e in es]  # fmt: skip
    print(table(points, args.box_length))
    text, ons = onset_table(es, args.box_length)
    print(text)
    if args.out:
        figure(args.out, points, es, ons, args.box_length)
        print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
