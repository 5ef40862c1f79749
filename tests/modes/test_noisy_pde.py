"""Validation (b): the fluctuation estimator recovers the eigenvalues of the noisy layering PDE.

``LayeringHydro1D`` with additive (mean-free) noise, integrated by ``run_noisy_layering``
(exact propagation between noise kicks), at nu_0 = 0.18, L = 60, on 8 points; the mode
vectors of the fields (nu, u, w, theta modes, symmetric basis) are a linear transform of the
DEM's mode sums, so the generator has the PDE's eigenvalues ``layering_spectrum(base, pi n)``
(units of tau here).
"""

import math

import numpy as np
import pytest

from shearband.modes.branches import name_branches
from shearband.modes.fluctuation import fluctuation_spectrum
from shearband.modes.series import symmetric_basis
from shearband.theory import BaseState, layering_spectrum
from shearband.theory.hydro1d import LayeringHydro1D, run_noisy_layering, zeta_grid

BASE = BaseState(0.18, 0.9054, 2.0 / 60.0, "paper")


def _z_scores(seed, tau_end, realisations, modes=(1,)):
    eq = LayeringHydro1D(BASE, noise=1e-6, rng=np.random.default_rng(seed))
    grid = zeta_grid(8)
    _, data = run_noisy_layering(eq, eq.base_state(grid), tau_end, 0.02, realisations=realisations)
    zeta = grid.axes_coords[0]
    out = {}
    for n in modes:
        a = (data * np.exp(-1j * math.pi * n * zeta)).mean(-1)
        res = fluctuation_spectrum([b[200:] for b in symmetric_basis(a)], 0.02)
        theory = name_branches(layering_spectrum(BASE, math.pi * n))
        for name, b in res.branches.items():
            out[(n, name, "re")] = (b.rate.value - theory[name].real) / b.rate.err
            if b.frequency.err > 0:
                out[(n, name, "im")] = (b.frequency.value - theory[name].imag) / b.frequency.err
    return out


def test_noise_is_mean_free_and_leaves_the_density_alone():
    eq = LayeringHydro1D(BASE, noise=[1e-4, 2e-4, 3e-4], rng=np.random.default_rng(0))
    kick = eq.noise_kick((4, 5, 8), 0.1)
    assert np.all(kick[0] == 0)
    np.testing.assert_allclose(kick.mean(-1), 0, atol=1e-15)
    alt = (-1.0) ** np.arange(8)
    np.testing.assert_allclose((kick * alt).mean(-1), 0, atol=1e-15)  # no Nyquist noise
    assert eq.is_sde
    assert not LayeringHydro1D(BASE).is_sde


def test_noise_refuses_negative_variances():
    with pytest.raises(ValueError, match="noise"):
        LayeringHydro1D(BASE, noise=-1.0)


def test_noiseless_run_decays_with_the_eigenvalue():
    eq = LayeringHydro1D(BASE)
    grid = zeta_grid(8)
    from shearband.theory.linear import layering_matrix

    ev, vr = np.linalg.eig(layering_matrix(BASE, math.pi))
    j = int(np.argmax(ev.real))
    st = eq.mode_state(grid, vr[:, j] / vr[0, j], 1, 1e-6)
    _, data = run_noisy_layering(eq, st, 0.2, 0.02)
    c = (data[0, :, 0] * np.exp(-1j * math.pi * grid.axes_coords[0])).mean(-1)
    np.testing.assert_allclose(np.log(c[1:] / c[:-1]).real / 0.02, ev[j].real, rtol=1e-4)


def test_fluctuation_estimator_recovers_the_noisy_pdes_eigenvalues():
    z = _z_scores(seed=1, tau_end=15.0, realisations=32)
    assert {k[1] for k in z} == {"slow", "acoustic", "fourth"}
    assert max(abs(v) for v in z.values()) < 3.0


@pytest.mark.slow
def test_noisy_pde_coverage_over_independent_realisations():
    zs = []
    for seed in range(10):
        zs.extend(_z_scores(seed=seed, tau_end=25.0, realisations=64, modes=(1, 2)).values())
    zs = np.array(zs)
    assert np.mean(np.abs(zs) < 2) >= 0.85
    assert np.mean(np.abs(zs) < 3) >= 0.97
