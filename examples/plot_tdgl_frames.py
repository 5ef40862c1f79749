"""
A TDGL run in the sheared and in the lab frame
==============================================

The hybrid TDGL is solved in Lees-Edwards (sheared) coordinates :math:`(\\xi', \\zeta)`,
:math:`\\xi' = \\xi - \\zeta\\,\\tau/\\epsilon`, in which the Kelvin-mode coefficients stay
well-posed and streamwise structure is carried along the shear; the stored field is the
sheared-frame one and :func:`shearband.tdgl.to_lab_frame` maps it to the lab frame.

Coefficients: the theory's (Jenkins-Richman, printed dissipation, weakly nonlinear
reduction) at the quick scene's :math:`\\nu_0 = 0.30`, :math:`N = 1024`, where the band mode
decays (:math:`\\sigma_c < 0`).  The start is a layer :math:`A = 0.3` with a streamwise
modulation of the same size: the lab frame shows the modulation tilted by the shear while the
whole amplitude decays.
"""

# %%
import matplotlib.pyplot as plt
import numpy as np
import pde

from shearband import ContactLaw, ShearBox
from shearband.tdgl import TDGLCoefficients, default_grid, run_tdgl, to_lab_frame
from shearband.theory import compute_coefficients

box = ShearBox(1024, area_fraction=0.30)
record = compute_coefficients(box.area_fraction, ContactLaw().restitution, box.eps)
coeffs = TDGLCoefficients.from_theory(record)
print(f"sigma_c = {coeffs.sigma_c:.3f}, D = {coeffs.D:.3f}, beta_bar = {coeffs.beta_bar:.3f}, "
      f"regime {coeffs.regime}")  # fmt: skip

grid = default_grid((32, 32))
xi, zeta = np.meshgrid(*grid.axes_coords, indexing="ij")
start = pde.ScalarField(grid, 0.3 * (1.0 + np.cos(np.pi * xi)) + 0j, dtype=complex)
taus = [0.0, 0.02, 0.04]
result = run_tdgl(coeffs, start, t_range=taus[-1], dt=1e-3, storage_interrupts=taus)

# %%
# Re A in the sheared frame (top) and in the lab frame (bottom).  One colour scale.
states = {round(t, 6): f for t, f in result.storage.items()}
fig, axes = plt.subplots(2, len(taus), figsize=(8.4, 5.4), layout="constrained",
                         sharex=True, sharey=True)  # fmt: skip
vmax = float(np.max(np.abs(start.data.real)))
for j, tau in enumerate(taus):
    sheared = states[round(tau, 6)]
    lab = to_lab_frame(sheared, tau, box.eps)
    for i, (name, field) in enumerate((("sheared frame", sheared), ("lab frame", lab))):
        im = axes[i, j].imshow(field.data.real.T, origin="lower", extent=(-1, 1, -1, 1),
                               cmap="RdBu_r", vmin=-vmax, vmax=vmax)  # fmt: skip
        axes[i, 0].set_ylabel(f"{name}\n" + r"$\zeta$")
    axes[0, j].set_title(rf"$\tau$ = {tau:g}")
    axes[1, j].set_xlabel(r"$\xi'$ (top), $\xi$ (bottom)")
fig.colorbar(im, ax=axes, label=r"Re $A$", shrink=0.8)

# %%
# The amplitude's decay against the theory's linear rate (the statistics table of the run).
table = result.statistics.table
tau, amp = np.asarray(table["tau"]), np.asarray(table["mean_abs"])
rate = np.polyfit(tau, np.log(amp), 1)[0]
print(f"decay rate of <|A|> {rate:.3f} per tau (sigma_c {coeffs.sigma_c:.3f}; the streamwise "
      "modulation decays faster, sheared to higher wavenumbers)")  # fmt: skip
