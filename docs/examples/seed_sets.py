"""Independent seed sets of one point: do their seeded rates agree within their errors?

Reads the kept trajectories of several ``shearband spectrum --method seeded --keep-runs DIR``
runs of one point (one folder per independent set, different ``--seed``), fits every set with
:func:`shearband.modes.fit_seeded` (mode 1, as ``shearband spectrum`` does) and prints, as
JSON, the sets' slow rates with their own jackknife errors and with the per-replica scatter
pooled over the sets (:func:`shearband.modes.seed_sets.pooled_set_rates`), and the sets'
``chi2/dof`` with either error (rates in ``1/(2d/U)``)::

    python docs/examples/seed_sets.py runs_1000 runs_2000 ... [--slow-only] [--t-min 20]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from shearband.modes.ensemble import load_runs
from shearband.modes.seed_sets import pooled_set_rates
from shearband.modes.seeded import MODELS, fit_seeded


def fit_set(folder: Path, t_min: float, slow_only: bool):
    """The seeded fit of the mode-1 series of every ``seeded*.h5`` in ``folder``."""
    reps = load_runs(sorted(folder.glob("seeded*.h5")), modes=1)
    m = min(r.values.shape[0] for r in reps)
    data = np.stack([r.mode(1)[:m] for r in reps])
    models = MODELS[:1] if slow_only else MODELS
    t0 = float(reps[0].time[0])
    return fit_seeded(data, reps[0].interval, mode=1, t0=t0, t_min=t_min, models=models)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("folders", nargs="+", type=Path, help="one --keep-runs folder per set")
    p.add_argument("--t-min", type=float, default=20.0, help="fit from t (2d/U; 20)")
    p.add_argument("--slow-only", action="store_true", help="fit the slow branch alone")
    args = p.parse_args()
    results = [fit_set(f, args.t_min, args.slow_only) for f in args.folders]
    out = pooled_set_rates(results).to_dict()
    out.update(window=list(results[0].window), chosen_models=[r.chosen for r in results])
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
