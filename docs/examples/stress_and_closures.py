"""Stress, rheology and measured closures in one short script (docs/stress.md).

1. A sheared DEM run records the pressure tensor and the dissipated power; in steady state
   the shear work balances the dissipation.
2. The coarse-grained stress fields of its last frame integrate to the same tensor.
3. A (tiny) rheology scan measures p, eta and the cooling at three area fractions; the
   theory then runs on the DEM's own closures, beside the printed and the Enskog ones.

    python docs/examples/stress_and_closures.py [OUTDIR]

Runs in about half a minute on one core (small systems: the numbers are noisy, the
defaults of ``shearband rheology`` are what to use for results).
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import numpy as np

from shearband import ShearBox
from shearband.coarse import coarse_grain_arrays
from shearband.dem import Simulation
from shearband.io import open_trajectory
from shearband.rheology import assemble, coefficients_side_by_side, plan_scan, run_scan
from shearband.theory import MeasuredClosures, compute_coefficients


def main(out: Path, n: int = 512, strain: float = 30.0) -> dict:
    """Run the three steps in ``out``; return the numbers the text quotes."""
    out.mkdir(parents=True, exist_ok=True)
    # 1. the pressure tensor and the dissipation as time series of a DEM run
    sim = Simulation(ShearBox(n, area_fraction=0.3), seed=1, noise=0.1)
    eps = sim.box.eps  # shear rate U/L in 1/(2d/U)
    end = round(strain / eps / sim.dt / 50) * 50 * sim.dt  # a recording step
    path = sim.run(
        until_t=end,
        snapshot_ts=[end],
        path=out / "run.h5",
        observables_every=50,
        progress=False,
    )
    with open_trajectory(path) as tr:
        p = tr.observable("pressure_tensor")  # (T, 2, 2), m (U/2)^2 / d^2
        gamma = tr.observable("dissipation").value  # whole box, m (U/2)^2 / (2d/U)
        steady = eps * p.time > 10.0  # cut a warm-up of 10 strain units
        work = -p.value[steady, 0, 1].mean() * eps * sim.box.box_length**2
        balance = work / gamma[steady].mean()
        frame = tr.frame(-1)
    # 2. coarse-grained stress fields of the last frame (kinetic + Goldhirsch contact stress)
    _, fields = coarse_grain_arrays(
        frame, fields="sigma_xx,sigma_xy,sigma_yy", grid=64, contact=sim.contact
    )
    h2 = (sim.box.box_length / 64) ** 2
    cg_pxy = fields["sigma_xy"].sum() * h2 / sim.box.box_length**2
    assert p.step[-1] == frame.step
    dem_pxy = p.value[-1, 0, 1]  # the same step: equal to round-off
    # 3. a tiny rheology scan and the theory on the measured closures
    points = plan_scan(0.905, [0.2, 0.3, 0.4], n=256, seeds=[0, 1], warmup_strain=3.0,
                       measure_strain=10.0, blocks=3)  # fmt: skip
    doc = assemble(run_scan(points, out / "runs", workers=1, progress=False), fit_degree=1)
    from shearband.io import write_json

    write_json(out / "rheology.json", doc)
    closures = MeasuredClosures.from_rheology(out / "rheology.json", degree=1)
    rec = compute_coefficients(0.3, closures.restitution, 2 / 150, closures=closures)
    side = coefficients_side_by_side(0.3, 150.0, 0.905, closures)
    return {
        "work_over_dissipation": float(balance),
        "cg_pxy": float(cg_pxy),
        "dem_pxy": float(dem_pxy),
        "theta0": {k: side[k]["theta0"] for k in ("paper", "enskog", "measured")},
        "sigma_c_measured": rec.sigma_c,
        "tdgl_record": rec.to_tdgl_dict(),
        "fits": {k: v["coefficients"] for k, v in doc["closures"]["fits"].items()},
        "T_check": [t["relative_difference"] for t in doc["closures"]["temperature_check"]],
    }


if __name__ == "__main__":
    where = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp())
    res = main(where)
    print(f"shear work / dissipation = {res['work_over_dissipation']:.3f}")
    print(f"P_xy: DEM {res['dem_pxy']:.6e}, grid integral of the CG field {res['cg_pxy']:.6e}")
    print("theta_0 (paper, Enskog, measured):", {k: f"{v:.4g}" for k, v in res["theta0"].items()})
    print("closure fits (ratio to Table I / Enskog):", res["fits"])
    print("measured-closure T_0 / T_DEM - 1:", np.round(res["T_check"], 4))
