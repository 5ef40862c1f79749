"""Tables and figure of the layering stability map from committed results JSON.

Reads the ``shearband stability-map`` output files given (default: every
``docs/data/stability_map_*.json``), prints the Markdown tables of docs/stability_map.md
(the measured slow rates with both seed sets, the theory and the base state beside them;
the fits of ``s(k) = -D_eff k^2 - B k^4``; the onsets) and, with ``--out``, draws the
``D_eff`` figure (:func:`shearband.plots.stability_map.d_eff_figure`).

    python docs/examples/stability_map.py --out docs/_static/stability_map.png

Rates in ``1/(2d/U)``; ``D_eff`` in ``d^2`` times the shear rate.  Nothing is fitted to
the theory.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from shearband.compare.stability_map import theory_d_eff_curves
from shearband.plots.stability_map import d_eff_figure

DATA = Path(__file__).resolve().parents[1] / "data"


def _f(x: float | None, fmt: str = ".3e") -> str:
    return "—" if x is None else format(x, fmt)


def records_table(records: list[dict]) -> str:
    head = (
        "| e | nu_0 | L | n | method | DEM Re ± err | set 1, set 2 | diff. (sigma) | "
        "target met | paper Re | enskog Re | T DEM / enskog | p DEM / enskog |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n"
    )
    rows = []
    for r in records:
        sets = ", ".join(f"{a:.3e} ± {b:.1e}" for a, b in zip(r["set_rates"], r["set_errs"]))
        rows.append(
            f"| {r['restitution']:.3f} | {r['area_fraction']:.4f} | {r['box_length']:g} | "
            f"{r['mode']} | {r['method']} | {_f(r['rate_re'])} ± {_f(r['rate_re_err'], '.1e')} | "
            f"{sets} | {_f(r['set_difference_sigma'], '.2f')} | "
            f"{'yes' if r['criterion_met'] else 'no'} | {_f(r['theory_paper_re'])} | "
            f"{_f(r['theory_enskog_re'])} | {_f(r['temperature'])} / "
            f"{_f(r['temperature_enskog'])} | {_f(r['pressure'])} / {_f(r['pressure_enskog'])} |"
        )
    return head + "\n".join(rows) + "\n"


def fits_table(fits: list[dict]) -> str:
    head = (
        "| e | nu_0 | points (L, n) | D_eff ± err | B ± err | chi2/dof | paper D_eff | "
        "enskog D_eff |\n|---|---|---|---|---|---|---|---|\n"
    )
    rows = []
    for f in fits:
        pts = " ".join(f"({p[0]:g}, {p[1]})" for p in f["points"])
        rows.append(
            f"| {f['restitution']:.3f} | {f['area_fraction']:.4f} | {pts} | "
            f"{_f(f.get('d_eff'))} ± {_f(f.get('d_eff_err'), '.1e')} | "
            f"{_f(f.get('b4'))} ± {_f(f.get('b4_err'), '.1e')} | {_f(f.get('chi2_dof'), '.2f')} | "
            f"{_f(f['theory_paper_d_eff'])} | {_f(f['theory_enskog_d_eff'])} |"
        )
    return head + "\n".join(rows) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("files", nargs="*", type=Path, help="map JSON files")
    ap.add_argument("--out", type=Path, help="D_eff figure (PNG)")
    args = ap.parse_args()
    files = args.files or sorted(DATA.glob("stability_map_*.json"))
    records, fits, onsets, cpu = [], [], [], 0.0
    for path in files:
        doc = json.loads(path.read_text())
        records += doc["records"]
        fits += doc["fits"]
        onsets += doc["onsets"]
        cpu += doc["run"]["cpu_seconds_total"]
    print(records_table(records))
    print(fits_table(fits))
    for o in onsets:
        print(
            f"e = {o['restitution']:.3f}: DEM onset {_f(o.get('onset'), '.4f')}"
            f"{' ± ' + _f(o.get('onset_err'), '.2g') if o.get('onset') is not None else ''}"
            f" ({o.get('bound') or 'crossing'}); theory (infinite box) paper "
            f"{_f(o['theory_paper_onset'], '.4f')}, enskog {_f(o['theory_enskog_onset'], '.4f')}"
        )
    print(f"\nCPU of the runs: {cpu:.0f} s ({cpu / 3600:.2f} CPU-hours), {len(files)} file(s)")
    if args.out:
        es = sorted({f["restitution"] for f in fits})
        d_eff_figure(args.out, fits, onsets, theory_d_eff_curves(es))


if __name__ == "__main__":
    main()
