"""
Coarse-grained fields of a DEM snapshot
=======================================

A small sheared DEM box (:math:`N = 512` disks at :math:`\\nu_0 = 0.30`, the paper's contact
law, restitution :math:`e \\simeq 0.905`) starts from a seeded density layer and runs a short
time; its snapshot is coarse-grained with the Gaussian kernel of width :math:`d` onto a py-pde
grid (Eqs. (cgdn)-(cgtm) of the paper): the area fraction :math:`\\nu`, the velocity
:math:`(u, w)` in :math:`U/2` and the temperature :math:`\\theta = \\langle|V|^2\\rangle/2` in
:math:`U^2/4`, against the slow coordinates :math:`(\\xi, \\zeta) = \\epsilon (x, y) - 1`.

The run takes a few seconds once numba has compiled the kernels (the first run compiles them
and caches them on disk).
"""

# %%
import tempfile
from pathlib import Path

from shearband import ContactLaw, ShearBox
from shearband.coarse import average_snapshots
from shearband.dem import Simulation
from shearband.io import open_trajectory
from shearband.plots import draw_fig1_density, draw_fig2_fields

box = ShearBox(512, area_fraction=0.30)
law = ContactLaw.from_u_units(500.0, 1.0)  # k_n = 500 m U^2/d^2, eta_n = 1 m U/d
print(f"L = {box.box_length:.2f} d, eps = {box.eps:.4f}, e = {law.restitution:.4f}")

out = Path(tempfile.mkdtemp())
sim = Simulation(box, law, seed=3, initial="seeded", seed_amplitude=0.4)
taus = [0.0, 0.05]
sim.run(
    until_tau=taus[-1],
    snapshot_taus=taus,
    samples=3,
    sample_every=20,
    path=out / "run.h5",
    progress=False,
)
traj = open_trajectory(out / "run.h5")
print(f"{traj.n_frames} frames of {traj.n} disks")

# %%
# Three frames 20 steps apart around each time, coarse-grained on a 32 x 32 grid and
# averaged (a sample mean, as the paper's profiles are).
averages = average_snapshots(out / "run.h5", grid=32, progress=False)
for a in averages:
    print(f"tau = {a.tau:g}: mean nu = {a.fields['nu'].average:.4f}, frames {a.frames}")

# %%
# The particles and the coarse-grained area fraction (the seeded layer, sheared); one colour
# scale for the row.
first = [traj.frame(a.frames[0], velocities=False).positions for a in averages]
fig = draw_fig1_density(taus, first, box.box_length, [a.fields["nu"] for a in averages])

# %%
# The velocity and temperature fields of the same snapshots: the streamwise velocity is the
# linear shear profile, the transverse velocity and the temperature carry the layer.
fig = draw_fig2_fields(taus, {k: [a.fields[k] for a in averages] for k in ("u", "w", "theta")})
