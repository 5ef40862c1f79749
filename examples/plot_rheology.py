"""
The DEM's steady rheology against the area fraction
===================================================

``shearband rheology`` runs steady simple shear at twelve area fractions
:math:`\\nu = 0.05 \\ldots 0.60` (three seeds each, :math:`N = 2048`) and measures the
temperature, the pressure tensor, the shear viscosity and the cooling rate.  Each is laid
beside the Jenkins-Richman steady state at the same :math:`\\nu` and shear rate, with the
printed dissipation of Eq. (chi) and with the Enskog value (twice the printed one).  The scan
takes about 7 CPU-minutes, so this example reads its table from
``docs/data/rheology_e0905.json``, made by::

    shearband rheology --restitution 0.905 --area-fractions 0.05:0.60:12 --out r.json

With the Enskog dissipation the DEM is within a few per cent of the theory in every
quantity; with the printed one its temperature and pressure are half the theory's.
"""

# %%
from pathlib import Path

import numpy as np

from shearband.io import read_json
from shearband.plots.rheology import draw_rheology_ratios

ROOT = Path.cwd().resolve()
while not (ROOT / "pyproject.toml").exists():  # the repository root, from wherever this runs
    ROOT = ROOT.parent
doc = read_json(ROOT / "docs" / "data" / "rheology_e0905.json", "rheology data")
points = doc["points"]
for key in ("temperature", "pressure", "viscosity", "cooling"):
    rel = np.array([p[f"{key}_rel_enskog"] for p in points])
    print(f"{key:12s} DEM/JR(Enskog) - 1: {rel.min():+.1f} % .. {rel.max():+.1f} %")

# %%
# Relative differences to the Enskog-consistent theory (symbols, the DEM's standard error as
# bars); each panel's title gives the range against the printed dissipation.
fig = draw_rheology_ratios(points)
