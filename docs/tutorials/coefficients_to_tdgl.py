"""Tutorial 2: theory coefficients -> hybrid TDGL run with trackers and py-pde storage.

Run it with ``python docs/tutorials/coefficients_to_tdgl.py [OUTDIR]``.  The coefficients
come from the Jenkins-Richman equations (``shearband.theory``), here at the paper's
supercritical case (nu0 = 0.18, L = 189, e from the paper's contact law).  The stated model is
linearly stable there (sigma_c < 0, see docs/theory), so its weakly nonlinear coefficients are
formal and a seeded band decays; the run shows that plainly.
"""

import sys
import tempfile
from pathlib import Path

import numpy as np
import pde

from shearband import ContactLaw, ShearBox
from shearband.tdgl import (
    AmplitudeStatisticsTracker,
    HybridTDGL3,
    HybridTDGL5,
    TDGLCoefficients,
    default_grid,
)
from shearband.theory import compute_coefficients


def main(out: Path, tau_end: float = 2.0) -> dict:
    box = ShearBox(8192, box_length=189.0)
    e = ContactLaw().restitution
    record = compute_coefficients(box.area_fraction, e, box.eps, kelvin=False)
    coeffs = TDGLCoefficients.from_theory(record)
    print(
        f"sigma_c = {coeffs.sigma_c:.4g}, D = {coeffs.D:.4g}, beta_bar = {coeffs.beta_bar:.4g}"
        f", gamma_bar = {coeffs.gamma_bar:.4g}, regime = {coeffs.regime}"
    )

    # The regime picks the equation: the cubic one is only bounded for beta_bar < 0.
    eq = HybridTDGL3(coeffs) if coeffs.beta_bar < 0 else HybridTDGL5(coeffs)

    # A layered initial amplitude on the periodic (xi, zeta) box [-1, 1)^2 (1D here: no xi).
    grid = default_grid(64)
    state = pde.ScalarField(grid, 0.1 + 0j, dtype=complex)

    stats = AmplitudeStatisticsTracker(interrupts=0.1, projection_times=[0.0, tau_end])
    storage = pde.FileStorage(out / "tdgl.h5", write_mode="truncate")
    eq.solve(
        state, t_range=tau_end, dt=0.01, solver="etdrk4", tracker=[stats, storage.tracker(0.5)]
    )
    table = stats.table
    amp = np.asarray(table["mean_abs"])
    t = np.asarray(table["tau"])
    rate = np.polyfit(t, np.log(amp), 1)[0]
    print(f"measured decay rate of |A| {rate:.4g} against sigma_c {coeffs.sigma_c:.4g}")
    return {"rate": float(rate), "sigma_c": float(coeffs.sigma_c), "n_stored": len(storage)}


if __name__ == "__main__":
    outdir = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp())
    outdir.mkdir(parents=True, exist_ok=True)
    print(main(outdir))
