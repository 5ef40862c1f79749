"""
The quick scene: a seeded band decays, DEM against TDGL and theory
===================================================================

``shearband run`` (the ``quick`` scene: :math:`N = 1024` disks at :math:`\\nu_0 = 0.30`, a
density layer of relative amplitude 0.3, four DEM replicas) follows the band's signed
amplitude in the DEM and in the hybrid TDGL, with the theory's coefficients and with the
coefficients calibrated against the DEM.  The run takes minutes, so this example reads the
numbers of its ``report.json`` as stored in ``tests/regression/quick_report_reference.json``
(made by ``shearband run``, which writes ``~/shearband-runs/quick/report.json``).

The DEM's rate lies between the theory's :math:`\\sigma_c` with the printed dissipation and
with the Enskog dissipation; the calibrated TDGL follows the DEM by construction.
"""

# %%
from pathlib import Path

import numpy as np

from shearband.io import read_json
from shearband.plots import draw_amplitude_history

ROOT = Path.cwd().resolve()
while not (ROOT / "pyproject.toml").exists():  # the repository root, from wherever this runs
    ROOT = ROOT.parent
flat = read_json(ROOT / "tests" / "regression" / "quick_report_reference.json", "quick report")


def series(name: str, key: str) -> np.ndarray:
    """The list ``amplitude_history/NAME/KEY/0, 1, ...`` of the flattened report."""
    prefix = f"amplitude_history/{name}/{key}/"
    items = sorted((int(k[len(prefix) :]), v) for k, v in flat.items() if k.startswith(prefix))
    return np.array([v for _, v in items], dtype=float)


names = ["DEM", "TDGL (theory)", "TDGL (calibrated)"]
data = {
    name: (series(name, "tau"), series(name, "projection" if name == "DEM" else "amplitude"))
    for name in names
}
rates = {name: flat[f"amplitude_history/{name}/rate"] for name in names}
sigma_c = {opt: flat[f"answer/verdicts/{opt}/sigma_c"] for opt in ("paper", "enskog")}
print(flat["answer/summary"])

# %%
# The band amplitude on a log scale: symbols the DEM (mean of four replicas), lines the
# TDGL runs, dotted the theory's rates from the fit's start.
fig = draw_amplitude_history(
    data, rates, sigma_c=sigma_c, ylabel=r"band amplitude $2\,\mathrm{Re}[c_1 e^{-i\phi_0}]$"
)
