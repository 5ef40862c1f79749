"""Slow validation: the paper's sheared steady state against independent DEM codes.

docs/findings.md (section 2) records steady temperatures from LAMMPS and an independent numba
code for the paper's setup (N = 8192, k_n = 500, eta_n = 1): <|V|^2>/2 = 3.92e-4 U^2 at
L = 189 and 2.7e-4 U^2 at L = 155.  Our diagnostics temperature is <|V|^2>/2 in (U/2)^2, i.e.
4x that.
"""

import numpy as np
import pytest

from shearband import ShearBox
from shearband.dem import Simulation


@pytest.mark.slow
@pytest.mark.parametrize(
    ("L", "reference_u2", "rel"), [(189.0, 3.92e-4, 0.03), (155.0, 2.7e-4, 0.05)]
)
def test_steady_temperature_matches_independent_codes(L, reference_u2, rel):
    sim = Simulation(ShearBox(8192, box_length=L), seed=1)
    sim.advance(300_000)  # t ~ 750 = ~8 strain units: the temperature has relaxed
    temps = []
    for _ in range(30):
        sim.advance(10_000)
        temps.append(sim.diagnostics()["temperature"])
    t_u2 = np.mean(temps) / 4.0
    assert abs(t_u2 / reference_u2 - 1) < rel
