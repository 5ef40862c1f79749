"""The DEM -> TDGL start amplitude: known synthetic layers give their amplitude back."""

from __future__ import annotations

import math

import numpy as np
import pde
import pytest

from shearband.compare import start_amplitude
from shearband.compare.start import start_amplitude_from_modes
from shearband.io import Frame
from shearband.tdgl import (
    TDGLCoefficients,
    default_grid,
    to_lab_frame,
    to_slow_grid,
)

EPS, NU0, C_NU = 0.04, 0.3, 0.2
L = 2 / EPS


def coefficients(kelvin="none", **kw):
    ev = {"nu": [C_NU, 0.0], "u": [0.1, 0.0], "w": [0.0, 0.0], "theta": [-0.04, 0.0]}
    return TDGLCoefficients(sigma_c=-0.4, D=0.1, beta_bar=-1.0, eps=EPS, nu0=NU0, q_c=math.pi,
                            eigenvector=ev, kelvin=kelvin, **kw)  # fmt: skip


def expected(a, phi, scale=1.0):
    """``A`` of ``nu = nu0 (1 + a cos(pi zeta + phi))``: ``a nu0 e^{i phi} / (2 s c_nu)``."""
    return a * NU0 * np.exp(1j * phi) / (2 * scale * C_NU)


def layer_frame(a=0.2, phi=0.7, rows=512, per_row=16, tau=0.0):
    """Particles of the layer ``1 + a cos(pi zeta + phi)``: ``rows`` heights by the inverse
    CDF at stratified quantiles (modes exact to O(1/rows^2)), each repeated at ``per_row``
    evenly spaced streamwise positions (no streamwise mode below ``per_row``)."""
    z = np.linspace(-1, 1, 20001)
    rho = 1 + a * np.cos(np.pi * z + phi)
    cdf = np.concatenate([[0], np.cumsum(0.5 * (rho[1:] + rho[:-1]) * np.diff(z))])
    cdf /= cdf[-1]
    zeta = np.interp((np.arange(rows) + 0.5) / rows, cdf, z)
    shift = np.mod(np.arange(rows) * (math.sqrt(5) - 1) / 2, 1.0)  # rows do not line up
    xi = -1 + 2 * np.mod((np.arange(per_row)[None, :] + shift[:, None]) / per_row, 1.0)
    zz = np.broadcast_to(zeta[:, None], xi.shape)
    pos = np.column_stack([(xi.ravel() + 1) * L / 2, (zz.ravel() + 1) * L / 2])
    return Frame(pos, None, box_length=L, tau=tau)


def test_start_amplitude_of_a_particle_layer_is_its_amplitude_with_the_eigenvector_scale():
    a, phi = 0.2, 0.7
    frame = layer_frame(a, phi)
    A = start_amplitude(frame, coefficients(), shape=(16, 32), xi_modes=0)
    assert A.grid == default_grid((16, 32))
    assert A.grid.axes == ["xi", "zeta"]
    np.testing.assert_allclose(A.data, expected(a, phi), rtol=1e-6)
    # every streamwise mode the grid resolves: the layer has none, so the same start
    full = start_amplitude(frame, coefficients(), shape=(16, 32))
    np.testing.assert_allclose(full.data, A.data, rtol=1e-10)
    # Eqs. (tdgl_nu)-(tdgl_th) as printed (s = eps^-1/2): the amplitude is eps^1/2 smaller
    lit = start_amplitude(frame, coefficients(), shape=(16, 32), xi_modes=0,
                          amplitude_scaling="literal")  # fmt: skip
    np.testing.assert_allclose(lit.data, math.sqrt(EPS) * A.data, rtol=1e-12)


def _dem_field(a_of_xi, phi, n=64):
    grid = pde.CartesianGrid([(0, L), (0, L)], [n, n], periodic=True)
    x, y = grid.cell_coords[..., 0], grid.cell_coords[..., 1]
    xi, zeta = EPS * (x - L / 2), EPS * (y - L / 2)
    return pde.ScalarField(grid, NU0 * (1 + a_of_xi(xi) * np.cos(np.pi * zeta + phi)))


def test_start_amplitude_of_a_density_field_carries_its_streamwise_envelope():
    def a_of_xi(xi):
        return 0.1 * (1 + 0.5 * np.cos(np.pi * xi))

    phi = -1.2
    A = start_amplitude(_dem_field(a_of_xi, phi), coefficients(), shape=(16, 32))
    xi = A.grid.axes_coords[0]
    np.testing.assert_allclose(A.data, expected(a_of_xi(xi), phi)[:, None] * np.ones(32),
                               rtol=1e-10)  # fmt: skip


def test_start_amplitude_from_modes_puts_the_layer_amplitude_on_every_row():
    """The x-averaged modes of ``nu = nu0 (1 + a cos(pi zeta + phi))`` (``c_1 = a e^{i phi} /
    2``) start the TDGL at ``a nu0 e^{i phi} / (2 s c_nu)`` on every xi row: the xi-uniform
    start of the particles of that layer."""
    a, phi = 0.2, 0.7
    modes = np.zeros(5, complex)
    modes[0], modes[1] = 1.0, 0.5 * a * np.exp(1j * phi)
    A = start_amplitude_from_modes(modes, coefficients(), shape=(16, 32))
    assert A.grid == default_grid((16, 32))
    assert A.label == "A"
    np.testing.assert_allclose(A.data, expected(a, phi), rtol=1e-12)
    frame = start_amplitude(layer_frame(a, phi), coefficients(), shape=(16, 32), xi_modes=0)
    np.testing.assert_allclose(A.data, frame.data, rtol=1e-6)
    lit = start_amplitude_from_modes(modes, coefficients(), shape=(16, 32),
                                     amplitude_scaling="literal")  # fmt: skip
    np.testing.assert_allclose(lit.data, math.sqrt(EPS) * A.data, rtol=1e-12)


def test_with_a_lees_edwards_operator_the_start_is_the_lab_envelope_in_sheared_coordinates():
    frame = layer_frame(0.2, 0.7, tau=0.3)
    field = _dem_field(lambda xi: 0.1 * (1 + 0.5 * np.cos(np.pi * xi)), 0.2)
    lab = start_amplitude(field, coefficients(), shape=(16, 32))
    sheared = start_amplitude(field, coefficients("quadratic"), shape=(16, 32), tau=0.3)
    assert not np.allclose(sheared.data, lab.data)  # the streamwise envelope is shifted
    np.testing.assert_allclose(to_lab_frame(sheared, 0.3, EPS).data, lab.data, atol=1e-12)
    # a frame brings its own tau
    A = start_amplitude(frame, coefficients("quadratic"), shape=(16, 32), xi_modes=0)
    np.testing.assert_allclose(A.data, expected(0.2, 0.7), rtol=1e-6)
    with pytest.raises(ValueError, match="tau"):
        start_amplitude(field, coefficients("quadratic"), shape=(16, 32))


def test_the_naive_slow_grid_density_is_not_the_start_amplitude():
    """``to_slow_grid(nu - nu0)`` keeps the area fraction (labelled xi, zeta): it oscillates
    with the carrier and is 1/(2 c_nu) off the amplitude."""
    field = _dem_field(lambda xi: 0.1 + 0 * xi, 0.0)
    naive = to_slow_grid(field - NU0, EPS, shape=(16, 32))
    assert naive.grid.axes == ["xi", "zeta"]
    A = start_amplitude(field, coefficients(), shape=(16, 32))
    assert np.ptp(naive.data) == pytest.approx(2 * 0.1 * NU0, rel=1e-2)  # the carrier
    np.testing.assert_allclose(np.abs(A.data), 0.1 * NU0 / (2 * C_NU), rtol=1e-10)


def test_start_amplitude_refuses_what_it_cannot_demodulate():
    frame = layer_frame()
    with pytest.raises(ValueError, match="2/eps"):
        start_amplitude(frame, coefficients().replace(eps=0.05), shape=(8, 8))
    bare = TDGLCoefficients(sigma_c=-0.4, D=0.1, beta_bar=-1.0, eps=EPS, kelvin="none")
    with pytest.raises(ValueError, match="eigenvector, nu0, q_c"):
        start_amplitude(frame, bare)
    with pytest.raises(ValueError, match="xi_modes"):
        start_amplitude(frame, coefficients(), shape=(8, 8), xi_modes=4)
    with pytest.raises(TypeError, match=r"Frame or a pde.ScalarField"):
        start_amplitude(np.zeros((8, 8)), coefficients())


@pytest.mark.parametrize(("n_old", "n_new"), [(64, 32), (12, 40), (33, 16)])
def test_resampling_gives_the_values_at_the_new_cell_centres(n_old, n_new):
    """A band-limited field resampled between cell-centred grids of different spacing."""
    from shearband.tdgl import resample

    def f(x, y):
        return np.cos(np.pi * x + 0.3) + 0.5 * np.sin(2 * np.pi * y - 1.0)

    old = default_grid((n_old, n_old))
    field = pde.ScalarField(old, f(old.cell_coords[..., 0], old.cell_coords[..., 1]))
    new = resample(field, (n_new, n_new))
    x, y = new.grid.cell_coords[..., 0], new.grid.cell_coords[..., 1]
    np.testing.assert_allclose(new.data, f(x, y), atol=1e-12)
    assert new.grid.axes == ["xi", "zeta"]


def test_the_slow_grids_name_their_axes_xi_and_zeta():
    assert default_grid((8, 8)).axes == ["xi", "zeta"]
    assert default_grid(8).axes == ["zeta"]
    dem = pde.CartesianGrid([(0, L), (0, L)], [8, 8], periodic=True)
    slow = to_slow_grid(pde.ScalarField(dem, 1.0), EPS)
    assert slow.grid.axes == ["xi", "zeta"]
    assert slow.grid == default_grid((8, 8))
    assert dem.axes == ["x", "y"]  # the DEM grid keeps py-pde's names
