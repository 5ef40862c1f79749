"""Power of the nonlinear measurements, computed first: signal, noise per replica, replicas.

For each point (``nu_0``, ``L = 60``, ``e = 0.905``) and each candidate design this prints, as
JSON, the predicted signal (the amplitude expansion of :mod:`shearband.theory.landau` with the
paper's and the Enskog dissipation, and the 1D layering hydrodynamics
:class:`shearband.theory.hydro1d.LayeringHydro1D` run from the DEM's start), the error of one
replica (:mod:`shearband.modes.power`: the DEM's noise power, measured on the kept seeded
runs, and the Fisher matrix of the design, calibrated by the measured per-replica scatter of
the slow rate of the seed-set data), the replicas for a 5-sigma result and their CPU time
(from the measured cost of the seeded runs).  Where runs of a design are given it measures
it (the second-harmonic ratio, :mod:`shearband.compare.nonlinear`).  Times in ``2d/U``,
rates in ``1/(2d/U)``::

    python docs/examples/nonlinear_power.py \\
        --runs 0.18 0.3 runs_1000 ... --runs 0.30 0.3 runs030_1000 ... \\
        --runs 0.18 0.6 runs_7000 runs_8000 \\
        --seed-sets docs/data/seed_sets_nu018_L60.json docs/data/seed_sets_nu030_L60.json \\
        --out docs/data/nonlinear_power.json

Each ``runs_S`` folder is a ``shearband spectrum --method seeded --keep-runs`` folder; its
``set_S.json`` beside it gives the CPU time of its runs.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np

from shearband.compare.nonlinear import (
    harmonic_sets,
    harmonic_shape,
    hydro_ratio,
    load_mode_sums,
    theory_values,
)
from shearband.modes.power import (
    cubic_amplitude,
    fisher_covariance,
    noise_power,
    replicas_needed,
    template_error,
)

E = 0.9054
CLOSURES = ("paper", "enskog")
N_SIGMA = 5.0
A_LOW, A_HIGH = 0.3, 0.9  # amplitudes of the rate designs (a < 1: the density stays > 0)


def rate_design_error(t, dt, s, beta_m, m0s, power, beta_free=True):
    """Per-replica (one start per amplitude) error of (s, beta_m) from the cubic model."""

    def model(th):
        s_, b_ = th[0], (th[1] if beta_free else 0.0)
        amps = th[2:] if beta_free else th[1:]
        return np.concatenate([cubic_amplitude(t, s_, b_, a) for a in amps])

    theta = [s, beta_m, *m0s] if beta_free else [s, *m0s]
    cov = fisher_covariance(model, theta, dt, power)
    return math.sqrt(cov[0, 0]), (math.sqrt(cov[1, 1]) if beta_free else None)


def set_rate_errors(data: dict, t_ac: float, window, s: float, m0: float) -> list[float]:
    """Each set's bare Fisher error of the slow rate from its own noise power (``/ sqrt(R)``)."""
    t, dt, labels = data["t"], data["dt"], data["sets"]
    win = (t >= window[0]) & (t <= window[1])
    out = []
    for i in sorted(set(labels.tolist())):
        m1 = data["m1"][labels == i]
        res = (m1 - m1.mean(axis=0)).real[:, t >= t_ac]
        power = noise_power(res, dt)["power"]
        e1, _ = rate_design_error(t[win] - window[0], dt, s, 0.0, [m0], power, False)
        out.append(e1 / math.sqrt(m1.shape[0]))
    return out


def chi2_dof(rates, errs) -> float:
    """chi^2/dof of ``rates`` about their weighted mean."""
    r, e = np.asarray(rates), np.asarray(errs)
    w = 1.0 / e**2
    mean = (w * r).sum() / w.sum()
    return float((w * (r - mean) ** 2).sum() / (r.size - 1))


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", nargs="+", action="append", default=[], metavar="NU A FOLDER",
                   help="nu_0, layer amplitude and kept-run folders")  # fmt: skip
    p.add_argument("--seed-sets", nargs="+", type=Path, default=[],
                   help="seed-set JSON files (measured per-replica scatter)")  # fmt: skip
    p.add_argument("--out", type=Path, help="write the JSON here (default: stdout)")
    args = p.parse_args()
    runs: dict[tuple[float, float], list[Path]] = {}
    for item in args.runs:
        runs.setdefault((float(item[0]), float(item[1])), []).extend(Path(f) for f in item[2:])
    scatter = {}
    for f in args.seed_sets:
        doc = json.loads(f.read_text())["dem"]
        mc = doc["model_choice"]
        scatter[round(doc["point"]["area_fraction"], 2)] = {
            "rate": mc["rate"],
            "sd_per_replica": mc["set_errs_pooled"][0] * math.sqrt(mc["set_replicas"][0]),
            "set_rates": mc["set_rates"],
            "window": mc["window"],
            "file": str(f),
        }
    records, points = [], []
    for nu in sorted({k[0] for k in runs}):
        box, n = 60.0, int(round(nu * 60.0**2 * 4 / math.pi))
        th = {c: theory_values(nu, box, E, c) for c in CLOSURES}
        th120 = {c: theory_values(nu, 120.0, E, c) for c in CLOSURES}
        data = load_mode_sums(runs[(nu, A_LOW)])
        t, dt = data["t"], data["dt"]
        c_pt = data["cpu_per_particle_time"]
        sc = scatter[round(nu, 2)]
        s_dem = sc["rate"]
        t_run = float(t[-1])
        # --- noise powers of the DEM (residuals about the ensemble mean) ---
        t_ac = th["enskog"]["acoustic_time"]
        after = t >= t_ac
        res1 = (data["m1"] - data["m1"].mean(axis=0)).real[:, after]
        res2 = (data["m2"] - data["m2"].mean(axis=0)).real
        s1 = noise_power(res1, dt)
        s2 = noise_power(res2, dt)
        # --- calibration: the standard linear fit of the slow rate (measured scatter) ---
        w0, w1 = sc["window"]
        win = (t >= w0) & (t <= w1)
        f_en = th["enskog"]["slow_fraction"]
        m0 = f_en * A_LOW / 2.0 * math.exp(s_dem * w0)
        pred_s, _ = rate_design_error(t[win] - w0, dt, s_dem, 0.0, [m0], s1["power"], False)
        kappa = sc["sd_per_replica"] / pred_s
        set_fisher = set_rate_errors(data, t_ac, (w0, w1), s_dem, m0)
        # --- second harmonic: measured and predicted ---
        tr = {c: hydro_ratio(nu, box, E, c, t_run) for c in CLOSURES}
        shape = harmonic_shape(t, tr["enskog"])
        harm_sets = {}
        for amp in sorted(a for (nu_, a) in runs if nu_ == nu):
            d = data if amp == A_LOW else load_mode_sums(runs[(nu, amp)])
            harm_sets[amp] = (harmonic_sets(d, shape, t_ac), d)
        h_low = harm_sets[A_LOW][0]
        err_h = template_error(np.abs(h_low["template"]), dt, s2["power"])
        cost_rep = c_pt * n * t_run if c_pt else None
        point = {
            "area_fraction": nu, "box_length": box, "n": n, "restitution": E,
            "theory": {"L60": th, "L120": th120},
            "hydro_harmonic_ratio": {c: float(tr[c][1][-1]) for c in CLOSURES},
            "dem_slow_rate": s_dem,
            "dem_rate_sd_per_replica": sc["sd_per_replica"],
            "noise_n1": s1, "noise_n2": s2,
            "fisher_rate_sd_per_replica": pred_s,
            "calibration_kappa": kappa,
            "set_rates": sc["set_rates"],
            "set_fisher_rate_errs": set_fisher,
            "cpu_seconds_per_particle_time": c_pt,
            "cpu_seconds_per_replica": cost_rep,
            "run_length": t_run,
        }  # fmt: skip
        points.append(point)

        def rec(design, start, box_, amps, quantity, unit, signal, err1, cost1, nu=nu, **extra):
            out = {
                "design": design, "area_fraction": nu, "box_length": box_, "start": start,
                "amplitudes": list(amps), "quantity": quantity, "unit": unit,
                "signal_paper": signal["paper"], "signal_enskog": signal["enskog"],
                "error_per_replica": err1,
            }  # fmt: skip
            for c in CLOSURES:
                r = replicas_needed(signal[c], err1, N_SIGMA)
                out[f"replicas_5sigma_{c}"] = r * len(amps)
                out[f"cpu_minutes_5sigma_{c}"] = (
                    r * sum(cost1) / 60.0 if cost1 is not None else None
                )
            out.update(extra)
            records.append(out)

        for amp, (h, _) in harm_sets.items():
            scale = (A_LOW / amp) ** 2
            meas = {
                "value": h["value"], "err": h["err"], "quadrature": h["quadrature"],
                "quadrature_err": h["quadrature_err"], "replicas": h["replicas"],
                "sd_per_replica": h["sd_per_replica"], "sets": h.get("sets"),
                "after_acoustic": h["after_acoustic"],
                "sigma_from_zero": abs(h["value"]) / h["err"],
                "replicas_5sigma_measured_value": replicas_needed(
                    h["value"], h["sd_per_replica"], N_SIGMA),
            }  # fmt: skip
            rec("second harmonic", "layer", box, [amp], "harmonic_ratio H (a_2 = H a_1^2)", "1",
                {c: th[c]["harmonic_ratio"] for c in CLOSURES}, err_h * scale, [cost_rep],
                hydro={c: float(tr[c][1][-1]) for c in CLOSURES}, measured=meas,
                error_per_replica_note="from the a = 0.3 noise power, x (0.3/a)^2")  # fmt: skip
        if (nu, 0.6) not in runs:
            rec("second harmonic", "layer", box, [0.6], "harmonic_ratio H (a_2 = H a_1^2)",
                "1", {c: th[c]["harmonic_ratio"] for c in CLOSURES}, err_h * 0.25,
                [cost_rep])  # fmt: skip
        # --- rate designs: the cubic coefficient beta of dA/dt = s A + beta A^3 ---
        for design, start, box_, amps, w_start in (
            ("early-time rate shift", "layer", 60.0, [A_HIGH], "acoustic"),
            ("amplitude dependence", "layer", 60.0, [A_LOW, A_HIGH], "acoustic"),
            ("amplitude dependence", "layer", 120.0, [A_LOW, A_HIGH], "acoustic"),
            ("eigenvector start", "eigenvector", 60.0, [A_LOW, A_HIGH], "start"),
        ):
            thb = th if box_ == 60.0 else th120
            errs, costs = {}, None
            for c in CLOSURES:
                tc = thb[c]
                s_ = s_dem if box_ == 60.0 else s_dem * tc["s"] / th[c]["s"]
                t0 = tc["acoustic_time"] if w_start == "acoustic" else 25.0
                t_end = 3.0 / abs(s_)
                tt = np.arange(0.0, t_end - t0, dt)
                frac = tc["slow_fraction"] if start == "layer" else 1.0
                m0s = [frac * a / 2.0 * math.exp(s_ * t0) for a in amps]
                beta_m = tc["beta"] * nu**2  # in mode-sum units: dM/dt = s M + beta nu^2 M^3
                _, eb = rate_design_error(tt, dt, s_, beta_m, m0s, s1["power"])
                errs[c] = kappa * eb / nu**2
                n_ = n * (box_ / box) ** 2
                costs = [c_pt * n_ * t_end] * len(amps) if c_pt else None
            rec(design, start, box_, amps, "beta (dA/dt = s A + beta A^3, A of delta nu)",
                "1/(2d/U)", {c: thb[c]["beta"] for c in CLOSURES},
                float(max(errs.values())), costs,
                error_per_replica_by_closure=errs,
                window=f"{w_start} .. 3/|s|",
                note=("noise power of L = 60 (sigma^2 ~ 1/N, tau ~ 1/|s|: S unchanged), "
                      "rate scaled by the theory's ratio" if box_ == 120.0 else ""))  # fmt: skip
    # the single-set noise-model error, kappa * Fisher(S of the set), checked out of sample:
    # each point's sets with the other point's kappa
    for p_, q_ in ((points[i], points[1 - i]) for i in range(len(points)) if len(points) == 2):
        errs = [q_["calibration_kappa"] * e for e in p_["set_fisher_rate_errs"]]
        p_["single_set_check"] = {
            "kappa_from": q_["area_fraction"],
            "kappa": q_["calibration_kappa"],
            "chi2_dof": chi2_dof(p_["set_rates"], errs),
            "dof": len(errs) - 1,
        }
    out = {
        "description": (
            "Power of the nonlinear measurements (shearband.modes.power): predicted signal "
            "(amplitude expansion, paper and Enskog dissipation; layering hydrodynamics), "
            "error of one replica (the DEM's measured noise power and the design's Fisher "
            "matrix, calibrated by the measured per-replica scatter of the slow rate), "
            "replicas and CPU minutes for 5 sigma from zero; and the second-harmonic ratio "
            "measured on the kept seeded runs. Records with 'replicas_5sigma_*' count all "
            "amplitudes of a design."
        ),
        "units": {"time": "2d/U", "rate": "1/(2d/U)", "harmonic_ratio": "1 (mode sums per "
                  "particle)", "noise power": "(mode sum)^2 2d/U", "cpu": "CPU seconds"},
        "command": "python docs/examples/nonlinear_power.py --runs NU A FOLDER... "
                   "--seed-sets docs/data/seed_sets_*.json --out docs/data/nonlinear_power.json",
        "n_sigma": N_SIGMA,
        "points": points,
        "records": records,
        "measurements": [
            {
                "quantity": "harmonic_ratio", "area_fraction": r["area_fraction"],
                "box_length": r["box_length"], "amplitude": r["amplitudes"][0],
                "value": r["measured"]["value"], "err": r["measured"]["err"],
                "theory_paper": r["signal_paper"], "theory_enskog": r["signal_enskog"],
                "hydro_paper": r["hydro"]["paper"], "hydro_enskog": r["hydro"]["enskog"],
                "sigma_from_zero": r["measured"]["sigma_from_zero"],
            }
            for r in records
            if "measured" in r
        ],
    }  # fmt: skip
    text = json.dumps(out, indent=1, default=float)
    if args.out:
        args.out.write_text(text + "\n")
    else:
        print(text)


if __name__ == "__main__":
    main()
