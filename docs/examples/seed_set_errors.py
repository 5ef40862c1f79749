"""The printed error of one seeded set, checked: independent DEM seed sets and a known truth.

A seeded rate's printed error is :math:`\\max(\\sigma_\\text{jk}, c\\, \\sigma_F)` (the jackknife
over the replicas floored at ``c = FISHER_FACTOR`` times the fit's noise-model error,
:mod:`shearband.modes.seeded`).  This script refits the kept seed sets of two points (one
``--keep-runs`` folder per set, as ``docs/examples/seed_sets.py`` reads them) and writes, per
point, each set's rate with its jackknife, Fisher and printed errors, the ratio
:math:`\\kappa` (rms of :math:`\\sigma_\\text{jk} / \\sigma_F`) and the sets'
:math:`\\chi^2/\\text{dof}` about their weighted mean with either error (and its p-value:
the chance of a larger :math:`\\chi^2` for consistent errors), also with :math:`c` taken
from the other point alone; and the coverage of the known slow rate by the printed errors
of 64 sets of 8 replicas of the
noisy layering hydrodynamics (rates in ``1/(2d/U)``, hydrodynamics in ``1/tau``)::

    python docs/examples/seed_set_errors.py --point 0.18 nu018/runs_* --point 0.30 nu030/runs_* \\
        --out docs/data/seed_set_errors.json
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np
from scipy import stats

from shearband.modes.ensemble import load_runs
from shearband.modes.seeded import FISHER_FACTOR, fit_seeded

HYDRO = {"sets": 64, "replicas": 8, "seed": 12, "noise": 1e-6, "amplitude": 0.05}


def _parts(res) -> tuple[float, float, float, float]:
    b = res.branches["slow"]
    p = {k: a for k, a, _ in b.error_parts}
    return b.rate.value, p["jackknife"], p["fisher"], b.rate.err


def _chi2(r: np.ndarray, e: np.ndarray) -> dict:
    w = 1.0 / e**2
    mean = float((w * r).sum() / w.sum())
    chi2 = float((w * (r - mean) ** 2).sum())
    dof = r.size - 1
    return {
        "chi2_dof": chi2 / dof,
        "dof": dof,
        "p_value": float(stats.chi2.sf(chi2, dof)),
        "mean": mean,
        "err": float(1.0 / math.sqrt(w.sum())),
    }


def dem_point(folders: list[Path]) -> dict:
    """Every set of one point: rates, error parts, kappa and chi^2 (module docstring)."""
    rows = []
    for f in folders:
        reps = load_runs(sorted(f.glob("seeded*.h5")), modes=1)
        m = min(r.values.shape[0] for r in reps)
        data = np.stack([r.mode(1)[:m] for r in reps])
        res = fit_seeded(data, reps[0].interval, mode=1, t0=float(reps[0].time[0]), t_min=20.0)
        rows.append((*_parts(res), res.chosen, res.n_replicas))
    r, jk, fi, pr = (np.array([x[i] for x in rows]) for i in range(4))
    return {
        "sets": [f.name for f in folders],
        "set_replicas": [x[5] for x in rows],
        "chosen_models": [x[4] for x in rows],
        "set_rates": r.tolist(),
        "set_errs_jackknife": jk.tolist(),
        "set_errs_fisher": fi.tolist(),
        "set_errs_printed": pr.tolist(),
        "kappa": float(np.sqrt(np.mean((jk / fi) ** 2))),
        "jackknife": _chi2(r, jk),
        "printed": _chi2(r, pr),
    }


def hydro_coverage() -> dict:
    """Coverage of the known slow rate by the printed errors of noisy hydrodynamic sets."""
    from shearband.modes.branches import name_branches
    from shearband.modes.series import symmetric_basis
    from shearband.theory import BaseState, layering_spectrum
    from shearband.theory.hydro1d import LayeringHydro1D, run_noisy_layering, zeta_grid

    base = BaseState(0.18, 0.9054, 2.0 / 60.0, "paper")
    truth = float(name_branches(layering_spectrum(base, math.pi))["slow"].real)
    eq = LayeringHydro1D(base, noise=HYDRO["noise"], rng=np.random.default_rng(HYDRO["seed"]))
    grid = zeta_grid(8)
    start = eq.mode_state(grid, np.array([1.0, 0, 0, 0]), 1, base.nu0 * HYDRO["amplitude"] / 2)
    n, k = HYDRO["replicas"], HYDRO["sets"]
    _, data = run_noisy_layering(eq, start, 3.0 / abs(truth), 0.01, realisations=n * k)
    modes = symmetric_basis((data * np.exp(-1j * math.pi * grid.axes_coords[0])).mean(-1))
    rows = [_parts(fit_seeded(modes[n * i : n * (i + 1)], 0.01, t_min=0.03)) for i in range(k)]
    r, jk, fi, pr = (np.array([x[i] for x in rows]) for i in range(4))

    def cover(e: np.ndarray) -> dict:
        pull = np.abs(r - truth) / e
        return {
            "within_1": float(np.mean(pull < 1)),
            "within_2": float(np.mean(pull < 2)),
            "mean_pull2": float(np.mean(pull**2)),
        }

    return {
        "system": (
            f"LayeringHydro1D(BaseState(0.18, 0.9054, 2/60, 'paper'), noise="
            f"{HYDRO['noise']:g}), 8 grid points, density layer a = {HYDRO['amplitude']}, "
            f"{k} sets of {n} replicas (rng seed {HYDRO['seed']}), fit_seeded(t_min=0.03 "
            "tau) with model choice"
        ),
        "units": "1/tau",
        "truth": truth,
        "kappa": float(np.sqrt(np.mean((jk / fi) ** 2))),
        "sd_of_set_rates": float(np.std(r, ddof=1)),
        "rms_err_jackknife": float(np.sqrt(np.mean(jk**2))),
        "rms_err_printed": float(np.sqrt(np.mean(pr**2))),
        "coverage_jackknife": cover(jk),
        "coverage_printed": cover(pr),
        "expected": {"within_1": 0.6827, "within_2": 0.9545, "mean_pull2": 1.0},
    }


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument(
        "--point",
        nargs="+",
        action="append",
        required=True,
        metavar="NU FOLDER",
        help="nu_0 and its kept-run folders (one per seed set)",
    )
    p.add_argument("--out", type=Path, help="write the JSON here (default: stdout)")
    args = p.parse_args()
    points = {
        f"nu{round(100 * float(x[0])):03d}": dem_point([Path(f) for f in x[1:]]) for x in args.point
    }  # keys nu018, nu030
    for key, pt in points.items():  # c from the other point(s) alone
        others = [q for k, q in points.items() if k != key]
        if not others:
            continue
        ratios = np.concatenate(
            [np.array(q["set_errs_jackknife"]) / q["set_errs_fisher"] for q in others]
        )
        c = float(np.sqrt(np.mean(ratios**2)))
        e = np.fmax(pt["set_errs_jackknife"], c * np.array(pt["set_errs_fisher"]))
        pt["c_from_other_points"] = {"c": c, **_chi2(np.array(pt["set_rates"]), e)}
    all_ratios = np.concatenate(
        [np.array(q["set_errs_jackknife"]) / q["set_errs_fisher"] for q in points.values()]
    )
    doc = {
        "description": (
            "The printed error of one seeded set, max(jackknife, c x Fisher) "
            "(shearband.modes.seeded), checked: independent DEM seed sets of the "
            "n = 1 slow rate (L = 60, e = 0.9054, a = 0.3, 8 replicas per set) and "
            "the coverage of a known rate (noisy layering hydrodynamics). p_value: "
            "the chance of a larger chi^2 for consistent errors."
        ),
        "command": (
            "python docs/examples/seed_set_errors.py --point 0.18 nu018/runs_* "
            "--point 0.30 nu030/runs_* --out docs/data/seed_set_errors.json"
        ),
        "units": "1/(2d/U) (hydro: 1/tau)",
        "fisher_factor": FISHER_FACTOR,
        "kappa_all_dem_sets": float(np.sqrt(np.mean(all_ratios**2))),
        "dem": points,
        "hydro1d": hydro_coverage(),
    }
    text = json.dumps(doc, indent=1)
    if args.out:
        args.out.write_text(text + "\n")
    else:
        print(text)


if __name__ == "__main__":
    main()
