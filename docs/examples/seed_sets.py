"""Independent seed sets of one point: do their seeded rates agree within their errors?

Reads the kept trajectories of several ``shearband spectrum --method seeded --keep-runs DIR``
runs of one point (one folder per independent set, different ``--seed``), fits every set with
:func:`shearband.modes.fit_seeded` (mode 1, as ``shearband spectrum`` does) and prints, as
JSON, the sets' slow rates with their own jackknife errors and with the per-replica scatter
pooled over the sets (:func:`shearband.modes.seed_sets.pooled_set_rates`), and the sets'
``chi2/dof`` with either error (rates in ``1/(2d/U)``)::

    python docs/examples/seed_sets.py runs_1000 runs_2000 ... [--slow-only] [--t-min 20]

With ``--out FILE`` it fits the sets both ways (the default model choice and the slow branch
alone) and writes the document of ``docs/data/seed_sets_*.json``: the point (from the
``set_S.json`` that ``shearband spectrum --out set_S.json`` wrote beside each ``runs_S``
folder), the commands and both fits.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from shearband.modes.ensemble import load_runs
from shearband.modes.seed_sets import pooled_set_rates
from shearband.modes.seeded import MODELS, fit_seeded

DESCRIPTION = (
    "Independent seed sets of the seeded n = 1 slow rate: chi^2/dof of the sets' rates about "
    "their weighted mean, with each set's own jackknife error and with the per-replica scatter "
    "pooled over the sets (shearband.modes.seed_sets.pooled_set_rates). For consistent errors "
    "chi^2/dof is 1 with standard deviation sqrt(2/dof)."
)


def fit_set(folder: Path, t_min: float, slow_only: bool):
    """The seeded fit of the mode-1 series of every ``seeded*.h5`` in ``folder``."""
    reps = load_runs(sorted(folder.glob("seeded*.h5")), modes=1)
    m = min(r.values.shape[0] for r in reps)
    data = np.stack([r.mode(1)[:m] for r in reps])
    models = MODELS[:1] if slow_only else MODELS
    t0 = float(reps[0].time[0])
    return fit_seeded(data, reps[0].interval, mode=1, t0=t0, t_min=t_min, models=models)


def compare(folders: list[Path], t_min: float, slow_only: bool) -> dict:
    """The sets' pooled comparison (``SeedSets.to_dict``) with the window and model choice."""
    results = [fit_set(f, t_min, slow_only) for f in folders]
    out = pooled_set_rates(results).to_dict()
    out.update(window=list(results[0].window), chosen_models=[r.chosen for r in results])
    return out


def _g6(x):
    """Six significant digits (floats, recursively)."""
    if isinstance(x, float):
        return float(f"{x:.6g}")
    if isinstance(x, list):
        return [_g6(v) for v in x]
    if isinstance(x, dict):
        return {k: _g6(v) for k, v in x.items()}
    return x


def document(folders: list[Path], t_min: float) -> dict:
    """The ``docs/data/seed_sets_*.json`` document of the sets (module docstring)."""
    seeds, runs = [], []
    for f in folders:
        seed = f.name.split("_", 1)[1]
        seeds.append(int(seed))
        runs.append(json.loads((f.parent / f"set_{seed}.json").read_text())["run"])
    r0 = runs[0]
    for key in ("n", "box_length", "amplitudes", "replicas", "start"):
        if any(r[key] != r0[key] for r in runs):
            raise ValueError(f"the sets differ in {key!r}: {[r[key] for r in runs]}")
    nu, box = r0["area_fraction"], r0["box_length"]
    names = " ".join(f.name for f in folders)
    cmd = (
        f"shearband spectrum --box-length {box:g} --method seeded --area-fraction {nu:.2f} "
        f"--amplitudes {r0['amplitudes'][0]:g} --replicas {r0['replicas']} --seed S "
        f"--keep-runs runs_S --out set_S.json   (S = {', '.join(map(str, seeds))})"
    )
    point = {
        "area_fraction": round(nu, 4), "box_length": box, "n": r0["n"],
        "restitution": round(r0["restitution"], 4), "amplitude": r0["amplitudes"][0],
        "start": r0["start"], "replicas_per_set": r0["replicas"], "sets": len(folders),
        "seeds": seeds,
        "cpu_seconds_runs_per_set": [round(r["cpu_seconds_runs"], 1) for r in runs],
        "cpu_seconds_main_per_set": [round(r["cpu_seconds_main"], 1) for r in runs],
    }  # fmt: skip
    dem = {
        "point": point,
        "commands": [cmd, f"python docs/examples/seed_sets.py {names} [--slow-only]"],
        "units": "1/(2d/U)",
        "model_choice": _g6(compare(folders, t_min, False)),
        "slow_only": _g6(compare(folders, t_min, True)),
    }
    return {"description": DESCRIPTION, "dem": dem}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("folders", nargs="+", type=Path, help="one --keep-runs folder per set")
    p.add_argument("--t-min", type=float, default=20.0, help="fit from t (2d/U; 20)")
    p.add_argument("--slow-only", action="store_true", help="fit the slow branch alone")
    p.add_argument("--out", type=Path, help="write the whole document (both fits) here")
    args = p.parse_args()
    if args.out:
        text = json.dumps(document(args.folders, args.t_min), indent=1)
        args.out.write_text(text + "\n")
        return
    print(json.dumps(compare(args.folders, args.t_min, args.slow_only), indent=1))


if __name__ == "__main__":
    main()
