"""The Kelvin-mode figure: four panels, the DEM's error band, the legend outside the data."""

import numpy as np
import pytest

from shearband.plots import figure_problems
from shearband.plots._common import pyplot
from shearband.plots.kelvin import draw_kelvin_modes, kelvin_modes_figure


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    pyplot().close("all")


def _labels():
    s = np.linspace(0, 3, 61)
    out = []
    for m in (1, 2):
        for n in (-1, 0, 1, 2):
            dem = np.exp(-s / (1 + n + m)) * np.cos(2 * s) * (1 + 0.5 * s * np.exp(-s))
            models = {name: dem * f for name, f in (("theory enskog", 1.01), ("theory paper", 0.8),
                      ("TDGL quadratic enskog", 0.6), ("TDGL exact enskog", 0.9),
                      ("TDGL exact paper", 0.7))}  # fmt: skip
            out.append(dict(m=m, n=n, dem=dem + 0j, err_re=0.02 + 0 * s, models=models))
    return s, out


def test_the_kelvin_figure_shows_four_labels_with_the_dem_error_band_and_a_clean_legend():
    s, labels = _labels()
    fig = draw_kelvin_modes(s, labels)
    assert figure_problems(fig) == []
    panels = [ax for ax in fig.axes if ax.get_visible()]
    assert [ax.get_title() for ax in panels] == [
        f"label $(m, n)$ = {lab}" for lab in ("(1, 0)", "(1, 1)", "(2, -1)", "(2, 1)")
    ]
    for ax in panels:  # the band spans the DEM's error at every lag
        (band,) = ax.collections
        verts = band.get_paths()[0].vertices
        assert np.ptp(verts[:, 1]) > 0
        assert len(verts) >= 2 * len(s)
    names = [t.get_text() for t in fig.legends[0].get_texts()]
    assert names[0] == "DEM $\\pm$ 1 standard error"
    assert len(names) == 6
    assert all(ax.get_legend() is None for ax in fig.axes)


def test_the_kelvin_figure_refuses_labels_it_does_not_have(tmp_path):
    s, labels = _labels()
    with pytest.raises(ValueError, match="show"):
        draw_kelvin_modes(s, labels, show=[(3, 3)])
    path = kelvin_modes_figure(tmp_path / "k.png", s, labels, show=[(1, 1)])
    assert path.read_bytes()[:4] == b"\x89PNG"
