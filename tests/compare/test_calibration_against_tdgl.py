"""Calibration recovers the coefficients of data made by the tdgl package's own solver."""

import numpy as np
import pytest

from shearband.compare import calibrate_amplitude, envelope_to_modes


@pytest.mark.slow
def test_calibration_recovers_hybrid_tdgl3_coefficients_to_1_percent():
    import pde

    from shearband.tdgl import (
        AmplitudeStatisticsTracker,
        HybridTDGL3,
        TDGLCoefficients,
        default_grid,
    )

    truth = {"sigma_c": 1.5, "D": 0.06, "beta_bar": -4.0}
    eq = HybridTDGL3(TDGLCoefficients(eps=0.05, kelvin="none", **truth))
    grid = default_grid((16,))
    z = grid.axes_coords[0]
    env0 = 0.25 + 0.12 * np.exp(1j * np.pi * z) + 0.06 * np.exp(2j * np.pi * z)
    state = pde.ScalarField(grid, env0, dtype=complex)
    taus = np.linspace(0.0, 3.0, 16)
    stats = AmplitudeStatisticsTracker(interrupts=1.0, projection_times=list(taus))
    eq.solve(state, t_range=3.0, dt=1e-3, solver="etdrk4", tracker=[stats])
    proj = stats.projections
    assert np.allclose(proj["tau"], taus, atol=1e-9)
    data = envelope_to_modes(proj["abarbar"], carrier_mode=1, scale=0.4, modes=6, zeta0=float(z[0]))
    cal = calibrate_amplitude(
        taus,
        data,
        carrier_mode=1,
        scale=0.4,
        n_grid=16,
        initial={"sigma_c": 0.3, "D": 0.5, "beta_bar": -1.0},
    )
    for k, v in truth.items():
        assert cal.values[k] == pytest.approx(v, rel=1e-2)
