"""
The DEM's layering spectrum against the theory's branches
=========================================================

``shearband spectrum`` measures the decay rates and frequencies of the DEM's layering modes
:math:`n = 1..4` (:math:`k_n = 2\\pi n/L`) branch by branch, with no theory in the
measurement, and lays the theory's four branches beside them for both dissipation options.
The default run at :math:`\\nu_0 = 0.30`, :math:`L = 60\\,d` takes about 15 minutes of CPU, so
this example reads its records from ``docs/data/spectrum_e0905_nu030_L60.json``, made by::

    shearband spectrum --area-fraction 0.30 --box-length 60 --out s.json --plot s.png

The theory curves are computed here (:func:`shearband.compare.spectrum.theory_curves`).
"""

# %%
from pathlib import Path

from shearband.compare.spectrum import dispersion_table, theory_curves
from shearband.io import read_json
from shearband.plots.spectrum import draw_dispersion

ROOT = Path.cwd().resolve()
while not (ROOT / "pyproject.toml").exists():  # the repository root, from wherever this runs
    ROOT = ROOT.parent
doc = read_json(ROOT / "docs" / "data" / "spectrum_e0905_nu030_L60.json", "spectrum data")
nu0, e, L = doc["area_fraction"], doc["restitution"], doc["box_length"]
records = doc["records"]
print(dispersion_table(records))

# %%
# Left: decay rates on a log scale, right: the acoustic pair's frequencies.  Colours are the
# branches, filled circles the fluctuation estimates, squares the seeded ones; an open symbol
# is an estimate its method flagged (e.g. no plateau of the rate).  Solid lines: printed
# dissipation; dashed: Enskog.
k_max = 2 * 3.141592653589793 * 4.5 / L
fig = draw_dispersion(
    records,
    theory_curves(nu0, e, L, k_max),
    box_length=L,
    title=rf"$\nu_0$ = {nu0:.2f}, $L$ = {L:g} $d$, $e$ = {e:.3f}",
)
