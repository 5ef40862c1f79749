"""
Kelvin modes: the DEM against the exact Kelvin dynamics and the TDGL
====================================================================

Streamwise-modulated density modes of a steady sheared DEM run (:math:`N = 1000`,
:math:`\\nu_0 = 0.30`, :math:`e = 0.905`), followed along their sheared wavevectors
:math:`\\mathbf k(t) = (2\\pi m/L,\\; 2\\pi n/L - 2\\pi m \\gamma(t)/L)`: the density
correlation :math:`C_{nn}(s)/C_{nn}(0)` against the strain :math:`s` since the start, with
the DEM's standard error (10 blocks of starts) as a band.  Beside it: the theory's exact
:math:`4\\times4` Kelvin propagator (Enskog and printed dissipation) and the TDGL's scalar
propagators of the label (quadratic and exact operator).  Nothing is fitted.

The DEM run takes about 2 CPU-minutes, so this example reads the analysed correlations from
``docs/data/kelvin_curves_nu030.json`` (rounded to four significant digits), made by::

    python docs/examples/kelvin_modes.py run --out run1.npz
    python docs/examples/kelvin_modes.py analyse --data run1.npz --json k1.json

(``docs/data/kelvin_modes_nu030.json`` holds the deviation tables of the same analysis.)
"""

# %%
from pathlib import Path

import numpy as np

from shearband.io import read_json
from shearband.plots.kelvin import draw_kelvin_modes

ROOT = Path.cwd().resolve()
while not (ROOT / "pyproject.toml").exists():  # the repository root, from wherever this runs
    ROOT = ROOT.parent
doc = read_json(ROOT / "docs" / "data" / "kelvin_curves_nu030.json", "Kelvin-mode curves")
strain = np.asarray(doc["strain"])
labels = doc["labels"]
for lab in labels:
    dem = np.asarray(lab["dem"])
    k = int(np.argmax(dem))
    print(
        f"(m, n) = ({lab['m']}, {lab['n']:2d}): DEM peak {dem[k]:.2f} at strain "
        f"{strain[k]:.2f}, theory (Enskog) peak {max(lab['models']['theory enskog']):.2f}"
    )

# %%
# Four of the eight labels: two that grow transiently along the shear and two that decay
# first.  The exact Kelvin dynamics with the Enskog dissipation follows the DEM within a few
# of its errors; the printed dissipation's sound is too fast, and neither TDGL operator can
# oscillate.
fig = draw_kelvin_modes(strain, labels)
