"""Shared fixtures of the DEM tests (small systems, serial kernel)."""

import pytest

from shearband import ShearBox
from shearband.dem import Simulation


@pytest.fixture
def small_sim():
    """512 disks at nu_0 = 0.3 under shear, serial kernel."""
    return Simulation(ShearBox(512, area_fraction=0.3), seed=7, threads=1, noise=0.2)
