"""Conservation laws and the sheared base state."""

import numpy as np

from shearband import ShearBox
from shearband.dem import Simulation


def test_periodic_box_without_shear_conserves_momentum_to_1e12():
    sim = Simulation(
        ShearBox(512, area_fraction=0.4), seed=3, threads=1, noise=0.5, shear_velocity=0.0
    )
    vx, vy = sim.velocities_now()
    scale = np.abs(vx).sum() + np.abs(vy).sum()
    p0 = np.array([vx.sum(), vy.sum()])
    e0 = sim.diagnostics()["kinetic_energy"]
    contacts = 0
    for _ in range(10):
        sim.advance(1000)
        contacts += sim.diagnostics()["n_contacts"]
    vx, vy = sim.velocities_now()
    p1 = np.array([vx.sum(), vy.sum()])
    assert np.all(np.abs(p1 - p0) / scale < 1e-12)
    # many collisions really happened: most of the kinetic energy was dissipated
    assert contacts > 50
    assert sim.diagnostics()["kinetic_energy"] < 0.5 * e0


def test_mean_velocity_profile_under_shear_stays_linear():
    # 700 disks, nu_0 = 0.34, eps = 0.05: ~75 t (7 strain units, thousands of collisions,
    # ~30 boundary crossings per disk) then a time average over 25 t
    L = 40.0
    sim = Simulation(ShearBox(700, box_length=L), seed=5, threads=1, noise=0.1)
    sim.advance(20000)
    nbin = 10
    acc = np.zeros(nbin)
    cnt = np.zeros(nbin)
    for _ in range(100):
        sim.advance(100)
        vx, _ = sim.velocities_now()
        b = np.minimum((sim.y / L * nbin).astype(int), nbin - 1)
        acc += np.bincount(b, vx, nbin)
        cnt += np.bincount(b, minlength=nbin)
    yc = (np.arange(nbin) + 0.5) * L / nbin
    u = acc / cnt
    slope, icpt = np.polyfit(yc, u, 1)
    resid = u - (slope * yc + icpt)
    r2 = 1 - resid.var() / u.var()
    assert r2 >= 0.999
    # the Lees-Edwards images fix the velocity difference across the box to U = 2
    assert abs(slope * L / 2.0 - 1) < 0.05
