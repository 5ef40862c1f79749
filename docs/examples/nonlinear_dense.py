"""The second harmonic at a dense point: its power computed first, then (optionally) measured.

At the stability map's dense point (``nu_0 = 0.45``, ``e = 0.905``, ``L = 60``) the insertion
limit caps the seeded layer at :math:`a \\le 0.95 (0.52/\\nu_0 - 1)`.  From the map's kept
seeded runs (8 replicas of a density layer at that cap, ``t = 4000 2d/U``; one folder per seed
set, files ``seeded*.h5``) this computes, for the design ``--amplitude``, the predicted signal
(the amplitude expansion's :math:`H`, paper and Enskog dissipation, and the layering
hydrodynamics), the error of one replica (the :math:`n = 2` noise power of the kept runs
with the harmonic template, :mod:`shearband.modes.power`, times the measured/predicted ratio of
the per-replica error at ``nu_0 = 0.30``, where the noise power summed to its first zero
missed half the error), the replicas for 5 sigma and their CPU time (the kept runs' own
CPU seconds per particle and unit time).  It also fits the harmonic on the kept runs
themselves, and with ``--measured NONLINEAR.json`` (a ``shearband nonlinear --out`` file of
the design) it adds that measurement.  Times in ``2d/U``::

    python docs/examples/nonlinear_dense.py --runs map/runs_0 map/runs_1 --amplitude 0.147 \\
        --kept-amplitude 0.14759 --cpu-seconds 128.75 \\
        [--measured nonlinear_nu045.json --set-files set_*.json] \\
        --out docs/data/nonlinear_dense_nu045.json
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
    settled_hydro_ratio,
    theory_values,
)
from shearband.modes.power import noise_power, replicas_needed, template_error

E = 0.905
CLOSURES = ("paper", "enskog")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", nargs="+", type=Path, required=True, help="kept seeded-run folders")
    p.add_argument("--amplitude", type=float, required=True, help="the design's layer amplitude")
    p.add_argument(
        "--kept-amplitude", type=float, required=True, help="the kept runs' layer amplitude"
    )
    p.add_argument(
        "--cpu-seconds",
        type=float,
        required=True,
        help="CPU seconds of the kept runs (their .done.json files)",
    )
    p.add_argument("--power-json", type=Path, default=Path("docs/data/nonlinear_power.json"))
    p.add_argument("--measured", type=Path, help="a shearband nonlinear --out file of the design")
    p.add_argument(
        "--set-files",
        nargs="*",
        type=Path,
        default=[],
        help="the shearband nonlinear --out files of the measured sets (CPU time)",
    )
    p.add_argument("--out", type=Path)
    args = p.parse_args()
    data = load_mode_sums(args.runs)
    box, n = data["box_length"], data["n_particles"]
    nu = n * math.pi / 4.0 / box**2
    t, dt = data["t"], data["dt"]
    t_run = float(t[-1])
    th = {c: theory_values(nu, box, E, c) for c in CLOSURES}
    tr = {c: hydro_ratio(nu, box, E, c, t_run, args.amplitude) for c in CLOSURES}
    hv = {c: settled_hydro_ratio(tr[c], t_run, box) for c in CLOSURES}
    shape = harmonic_shape(t, tr["enskog"])
    h = harmonic_sets(data, shape, th["enskog"]["acoustic_time"])
    res2 = (data["m2"] - data["m2"].mean(axis=0)).real
    s2 = noise_power(res2, dt)
    err_kept = template_error(np.abs(h["template"]), dt, s2["power"])
    pw = json.loads(args.power_json.read_text())
    r030 = pw["records"][6]
    if r030["area_fraction"] != 0.3 or r030["amplitudes"] != [0.3]:
        raise ValueError("records.6 of the power file is not the nu_0 = 0.30, a = 0.3 harmonic")
    correction = r030["measured"]["sd_per_replica"] / r030["error_per_replica"]
    # the template u = w mean(a_1)^2 scales with a^2: the error of H with (a_kept / a)^2
    amp_kept = args.kept_amplitude
    err_design = err_kept * (amp_kept / args.amplitude) ** 2
    err_corrected = err_design * correction
    cpu_pt = args.cpu_seconds / (n * t_run * data["m1"].shape[0])
    cost_rep = cpu_pt * n * t_run
    out = {
        "description": (
            "Power of the second-harmonic measurement at a dense point (shearband."
            "modes.power), from the stability map's kept seeded runs, and the "
            "measurement where given. H dimensionless (a_2 = H a_1^2, number mode "
            "sums per particle)."
        ),
        "units": {
            "time": "2d/U",
            "harmonic_ratio": "1",
            "noise power": "(mode sum)^2 2d/U",
            "cpu": "CPU seconds",
        },
        "area_fraction": nu,
        "box_length": box,
        "n": n,
        "restitution": E,
        "insertion_limit": 0.95 * (0.52 / nu - 1.0),
        "kept_runs": {
            "replicas": int(data["m1"].shape[0]),
            "run_length": t_run,
            "layer_amplitude": amp_kept,
            "a1_start": float(np.abs(data["m1"][:, 0].mean())),
            "cpu_seconds": args.cpu_seconds,
        },
        "noise_n2": s2,
        "design_amplitude": args.amplitude,
        "signal": {c: th[c]["harmonic_ratio"] for c in CLOSURES},
        "hydro": hv,
        "error_per_replica_kept_amplitude": err_kept,
        "error_per_replica_kept_amplitude_corrected": err_kept * correction,
        "error_per_replica_predicted": err_design,
        "noise_correction": correction,
        "error_per_replica": err_corrected,
        "replicas_5sigma": {
            c: replicas_needed(th[c]["harmonic_ratio"], err_corrected) for c in CLOSURES
        },
        "cpu_seconds_per_replica": cost_rep,
        "kept_runs_measured": {
            k: h[k]
            for k in ("value", "err", "quadrature", "quadrature_err", "replicas", "sd_per_replica")
        },
    }
    out["kept_runs_measured"]["after_acoustic"] = h["after_acoustic"]
    out["kept_runs_measured"]["sd_per_replica_at_design"] = (
        h["sd_per_replica"] * (amp_kept / args.amplitude) ** 2
    )
    out["cpu_minutes_5sigma"] = {c: r * cost_rep / 60.0 for c, r in out["replicas_5sigma"].items()}
    if args.measured:
        rec = json.loads(args.measured.read_text())
        m = rec["records"][0]
        cpu = sum(json.loads(f.read_text())["run"]["cpu_seconds_runs"] for f in args.set_files)
        out["measured"] = {
            "records": rec["records"],
            "run": rec["run"],
            "from_paper_sigma": (th["paper"]["harmonic_ratio"] - m["value"]) / m["err"],
            "from_enskog_sigma": (th["enskog"]["harmonic_ratio"] - m["value"]) / m["err"],
            "replicas_5sigma_measured": replicas_needed(m["value"], m["sd_per_replica"]),
            "cpu_minutes_5sigma_measured": replicas_needed(m["value"], m["sd_per_replica"])
            * cost_rep
            / 60.0,
            "cpu_minutes_runs": cpu / 60.0,
            "set_files": [f.name for f in args.set_files],
        }
    text = json.dumps(out, indent=1)
    if args.out:
        args.out.write_text(text + "\n")
    else:
        print(text)


if __name__ == "__main__":
    main()
