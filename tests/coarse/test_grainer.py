"""The coarse graining as a compute object: configured once, ``compute(frame)`` per frame."""

from __future__ import annotations

import math

import numpy as np
import pytest

from shearband.coarse import CoarseGrainer, GaussianKernel, reference_coarse_grain
from shearband.io import Frame


def _frame(seed: int, L: float = 12.0, offset: float = 3.7) -> Frame:
    rng = np.random.default_rng(seed)
    n = int(0.3 * L * L)
    pos = rng.uniform(0.0, L, (n, 2))
    vel = rng.normal(0.0, 0.5, (n, 2))
    return Frame(positions=pos, velocities=vel, box_length=L, offset=offset)


def test_a_reused_grainer_gives_each_frame_the_brute_force_fields():
    grainer = CoarseGrainer(GaussianKernel(1.0, 4.0), grid=24, fields="nu,u,w,theta")
    for seed in (1, 2):
        f = _frame(seed)
        got = grainer.compute(f).arrays
        ref = reference_coarse_grain(
            f.positions, f.velocities, box_length=f.box_length, offset=f.offset, shape=(24, 24)
        )
        for name in ("nu", "u", "w", "theta"):
            ok = np.isfinite(ref[name])
            np.testing.assert_allclose(got[name][ok], ref[name][ok], rtol=0, atol=1e-12)


def test_results_of_one_frame_survive_the_next_compute():
    grainer = CoarseGrainer(grid=16, fields="nu")
    first = grainer.compute(_frame(1)).fields
    kept = first["nu"].data.copy()
    second = grainer.compute(_frame(2)).fields
    np.testing.assert_array_equal(first["nu"].data, kept)
    assert not np.array_equal(second["nu"].data, kept)


def test_nu_integrates_to_the_disk_area_on_the_grainers_grid():
    f = _frame(3)
    g = CoarseGrainer(GaussianKernel(0.8), grid=(20, 30), fields="nu").compute(f)
    assert g.grid.shape == (20, 30)
    assert g.fields[0].label == "nu"
    assert g.fields["nu"].integral == pytest.approx(len(f.positions) * math.pi / 4, rel=1e-12)


def test_results_before_compute_are_refused():
    with pytest.raises(ValueError, match="call compute"):
        _ = CoarseGrainer().fields


def test_bad_configuration_is_refused_at_construction():
    with pytest.raises(ValueError, match="normalisation = 'box'"):
        CoarseGrainer(normalisation="box")
    with pytest.raises(ValueError, match="unknown field 'rho'"):
        CoarseGrainer(fields="nu,rho")
    with pytest.raises(TypeError, match="kernel must be a GaussianKernel"):
        CoarseGrainer(kernel=1.0)  # type: ignore[arg-type]


def test_replace_keeps_the_rest_of_the_configuration():
    a = CoarseGrainer(GaussianKernel(2.0), grid=40, fields="nu,theta", normalisation="continuous")
    b = a.replace(grid=32)
    assert (b.kernel, b.names, b.normalisation, b.grid_spec) == (
        a.kernel,
        a.names,
        a.normalisation,
        32,
    )
    with pytest.raises(TypeError, match="unknown arguments \\['width'\\]"):
        a.replace(width=1.0)
