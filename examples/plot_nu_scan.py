"""
The slowest layering mode against the area fraction
===================================================

The DEM's slowest layering mode (the slow branch of the box mode :math:`n = 1`, seeded
estimator) at :math:`L = 60\\,d` for two restitutions, against the theory's rate of the same
mode with the printed and the Enskog dissipation and the theory's finite-box onsets.  The
decay rate :math:`-\\mathrm{Re}\\,\\lambda` is drawn on a log axis: it spans two decades, the
theory curves stay smooth, and a theory curve ends where its mode grows.  The scan's runs take
hours of CPU, so this example reads the measured rates from
``docs/data/spectrum_nu_scan_L60.json``, made point by point by::

    shearband spectrum --area-fraction NU --box-length 60 --method seeded --out scan/NU.json

(docs/spectrum.md lists every point's command); the theory curves are computed here.
"""

# %%
from pathlib import Path

import numpy as np

from shearband.compare.spectrum import theory_branches
from shearband.io import read_json
from shearband.params import ContactLaw
from shearband.plots.spectrum import draw_nu_scan

ROOT = Path.cwd().resolve()
while not (ROOT / "pyproject.toml").exists():  # the repository root, from wherever this runs
    ROOT = ROOT.parent
doc = read_json(ROOT / "docs" / "data" / "spectrum_nu_scan_L60.json", "nu-scan data")
L = doc["box_length"]
e_dem = ContactLaw().restitution  # the data's "0.905" is the paper's contact law's e
restitutions = {0.905: e_dem, 0.8: 0.8}
scan = [{**p, "restitution": restitutions[p["restitution"]]} for p in doc["points"]]

nus = np.linspace(0.06, 0.56, 41)
theory = {
    (e, d): (nus, np.array([theory_branches(v, e, L, 1, d)["slow"].real for v in nus]))
    for e in restitutions.values()
    for d in ("paper", "enskog")
}
onsets = {
    (restitutions[o["restitution"]], o["dissipation"]): o["finite_box_L60"] for o in doc["onsets"]
}
for p in scan:
    print(
        f"e = {p['restitution']:.3f}, nu_0 = {p['area_fraction']:.2f}: DEM "
        f"{p['rate_re']:.3e} +- {p['rate_re_err']:.1e}, Enskog {p['theory_enskog_re']:.3e}"
    )

# %%
fig = draw_nu_scan(scan, theory, onsets)
