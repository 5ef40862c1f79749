"""Tutorial 1: a sheared DEM run, coarse-grained into py-pde fields and the paper's profiles.

Run it with ``python docs/tutorials/dem_to_fields.py [OUTDIR]`` (default: a temporary
directory); it takes about a minute on two cores, most of it numba compilation on the
first run.  Units are the paper's: mass m, length d, time 2d/U.
"""

import sys
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from shearband import ContactLaw, ShearBox
from shearband.coarse import average_snapshots
from shearband.dem import Simulation
from shearband.io import open_trajectory


def main(out: Path) -> dict:
    # 1. A small sheared box (N = 1024 at the paper's nu0 = 0.18) with the paper's contact law.
    box = ShearBox(1024, area_fraction=0.18)
    contact = ContactLaw.from_u_units(500.0, 1.0)  # k_n = 500 m U^2/d^2, eta_n = 1 m U/d
    print(f"L = {box.box_length:.2f} d, eps = {box.eps:.4f}, e = {contact.restitution:.4f}")

    # 2. Run to tau = 0.2, keeping 5 frames (20 steps apart) at tau = 0.1 and 0.2.
    sim = Simulation(box, contact, seed=1)
    path = out / "run.h5"
    sim.run(
        until_tau=0.2,
        snapshot_taus=[0.1, 0.2],
        samples=5,
        sample_every=20,
        path=path,
        progress=False,
    )
    print("diagnostics:", {k: round(v, 6) for k, v in sim.diagnostics().items()})
    traj = open_trajectory(path)
    print(f"trajectory: {traj.n_frames} frames of {traj.n} disks")

    # 3. Coarse-grain each group of frames (Gaussian kernel of width d) and average them.
    averages = average_snapshots(path, grid=64, progress=False)
    last = averages[-1]
    nu = last.fields["nu"]
    print(f"tau = {last.tau}: mean nu = {nu.average:.4f} (nu0 = {box.area_fraction:.4f})")

    # 4. The paper's profiles: x-averaged, sample-averaged, (anti)symmetrised on 0 < zeta < 1.
    prof = last.profiles
    fig, axes = plt.subplots(1, 2, figsize=(8, 3))
    for ax, name in zip(axes, ("nu", "u")):
        mean, err = prof.mean[name], prof.stderr[name]
        z = mean.grid.axes_coords[0]
        ax.errorbar(z, mean.data, yerr=err.data, fmt=".", capsize=2)
        ax.set_xlabel("zeta")
        ax.set_ylabel(name)
    fig.tight_layout()
    fig.savefig(out / "profiles.png", dpi=80)
    plt.close(fig)
    return {"mean_nu": float(nu.average), "nu0": box.area_fraction, "frames": traj.n_frames}


if __name__ == "__main__":
    outdir = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp())
    outdir.mkdir(parents=True, exist_ok=True)
    print(main(outdir))
    print(f"outputs in {outdir}")
