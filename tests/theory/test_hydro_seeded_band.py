"""The 1D hydrodynamics from the DEM's seeded band: the start, mass, and its slow decay rate."""

import math

import numpy as np
import pytest

from shearband.params import ShearBox
from shearband.theory.base_state import BaseState
from shearband.theory.hydro1d import (
    LayeringHydro1D,
    mode_amplitude,
    run_layering,
    seeded_band_state,
    zeta_grid,
)
from shearband.theory.linear import layering_spectrum

#: The quick scene's system: N = 1024 at nu_0 = 0.30, e of k_n = 500, eta_n = 1.
NU0, E = 0.3, 0.9053844735147347
EPS = ShearBox(1024, area_fraction=NU0).eps


def test_seeded_state_is_the_dem_seed_profile_on_the_base_state():
    base = BaseState(NU0, E, EPS, "paper")
    grid = zeta_grid(16)
    st = seeded_band_state(LayeringHydro1D(base), grid, 0.3, 2, theta=0.005)
    zeta = grid.axes_coords[0]
    np.testing.assert_allclose(st.data[0], NU0 * (1 + 0.3 * np.cos(2 * math.pi * zeta)))
    assert np.all(st.data[1:3] == 0)
    assert np.all(st.data[3] == 0.005)
    assert abs(mode_amplitude(st, 2)) == pytest.approx(0.5 * 0.3 * NU0)
    with pytest.raises(ValueError, match="amplitude"):
        seeded_band_state(LayeringHydro1D(base), grid, 1.2, 1)
    with pytest.raises(ValueError, match="theta"):
        seeded_band_state(LayeringHydro1D(base), grid, 0.3, 1, theta=0.0)


@pytest.mark.parametrize("dissipation", ["paper", "enskog"])
def test_seeded_band_decays_at_the_linear_slow_rate_of_its_closures(dissipation):
    """From a small seeded band (a = 0.1, the DEM's cold start temperature), once the acoustic
    pair (rate about -4 per tau) has died out, the band decays at the theory's linear slow rate
    of the same closures within 1 % (measured: 0.03 %); mass is conserved to round-off."""
    base = BaseState(NU0, E, EPS, dissipation)
    start = seeded_band_state(LayeringHydro1D(base), zeta_grid(16), 0.1, 1, theta=0.005)
    tau, states = run_layering(
        base, start, 2.5, rtol=1e-6, atol=1e-10, times=np.linspace(0.0, 2.5, 26)
    )
    amp = np.array([2 * abs(mode_amplitude(s, 1)) / NU0 for s in states])
    late = tau >= 1.2
    slope = np.polyfit(tau[late], np.log(amp[late]), 1)[0]
    lam = layering_spectrum(base, np.array([math.pi]))[0]
    slow = float(lam[np.argmax(lam.real)].real)
    assert slow < 0
    assert slope == pytest.approx(slow, rel=0.01)
    for s in states:
        assert float(np.mean(s.data[0])) == pytest.approx(NU0, abs=1e-12)
