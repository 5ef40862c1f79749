"""Shared fixtures for the TDGL tests (small grids; numba only where it is tested)."""

import numpy as np
import pde
import pytest

from shearband.tdgl import TDGLCoefficients, default_grid


@pytest.fixture
def coeffs():
    """Time-dependent coefficients with every term present (scaled units)."""
    return TDGLCoefficients(
        sigma_c=1.0,
        D=0.05,
        beta_bar=-1.0,
        gamma_bar=-2.0,
        eps=0.1,
        D1="0.05 + 0.1*exp(-tau)",
        D2={"tau": [0.0, 0.3, 1.0], "values": [0.04, 0.02, 0.01]},
        kelvin="none",
    )


def smooth_state(grid, amp=0.3, seed=0):
    """A smooth complex amplitude of a few Fourier modes."""
    rng = np.random.default_rng(seed)
    if grid.num_axes == 1:
        z = grid.cell_coords[..., 0]
        a = amp * np.exp(1j * np.pi * z) * (1 + 0.3 * np.cos(2 * np.pi * z + 0.4))
    else:
        x, z = grid.cell_coords[..., 0], grid.cell_coords[..., 1]
        a = amp * np.exp(1j * np.pi * z) * (1 + 0.3 * np.cos(np.pi * x + rng.uniform()))
        a = a + 0.1 * amp * np.exp(1j * np.pi * (x + 2 * z))
    return pde.ScalarField(grid, a, dtype=complex)


@pytest.fixture
def state2d():
    return smooth_state(default_grid((16, 16)))


@pytest.fixture
def smooth():
    """The :func:`smooth_state` factory."""
    return smooth_state
