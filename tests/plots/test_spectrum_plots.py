"""The spectrum figures show their data: legends outside the axes, labelled mode numbers, one
meaning per symbol, smooth theory curves; the files are 150-dpi PNGs."""

import numpy as np
import pytest

from shearband.compare.spectrum import spectrum_records, theory_curves
from shearband.modes.fluctuation import BranchEstimate
from shearband.params import ContactLaw
from shearband.plots import figure_problems
from shearband.plots._common import pyplot
from shearband.plots.spectrum import (
    amplitude_figure,
    dispersion_figure,
    draw_amplitude,
    draw_dispersion,
    draw_nu_scan,
    nu_scan_figure,
)

E = ContactLaw().restitution
BE = BranchEstimate.from_eigenvalue


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    pyplot().close("all")


def _png(path):
    import matplotlib.image as mpimg
    from PIL import Image

    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    assert len(data) > 5000
    assert mpimg.imread(path).ndim == 3
    dpi = Image.open(path).info.get("dpi")
    assert dpi is not None
    assert round(dpi[0]) >= 150


def _records(flag_fourth=True):
    return spectrum_records(
        [
            (1, BE("slow", -2e-4 + 0j, 1e-5, 0.0, "seeded")),
            (1, BE("acoustic", -5e-3 + 0.02j, 3e-4, 4e-4, "fluctuation")),
            (2, BE("slow", -1.4e-3 + 0j, 8e-5, 0.0, "fluctuation")),
            (2, BE("acoustic", -1e-2 + 0.043j, 3e-4, 3e-4, "fluctuation")),
            (2, BE("fourth", -2e-2 + 0j, 1e-3, 0.0, "fluctuation",
                               flags=("no_plateau",) if flag_fourth else ())),
        ],
        0.3, E, 60.0,
    )  # fmt: skip


def test_dispersion_figure_keeps_its_legend_off_the_data_and_labels_the_modes(tmp_path):
    recs = _records()
    fig = draw_dispersion(recs, theory_curves(0.3, E, 60.0, 2 * np.pi * 2.5 / 60), box_length=60)
    assert figure_problems(fig) == []
    assert fig.legends
    assert all(ax.get_legend() is None for ax in fig.axes)
    tops = [c for ax in fig.axes[:2] for c in ax.child_axes]
    assert len(tops) == 2
    for top in tops:
        labels = [t.get_text() for t in top.get_xticklabels()]
        assert labels == ["n = 1", "n = 2"]
        assert np.allclose(top.get_xticks(), 2 * np.pi * np.array([1, 2]) / 60)
    _png(dispersion_figure(tmp_path / "d.png", recs, theory_curves(0.3, E, 60.0, 0.5, 30)))


def test_open_symbols_in_the_dispersion_figure_mean_flagged_estimates_only():
    texts = lambda fig: [t.get_text() for t in fig.legends[0].get_texts()]  # noqa: E731
    flagged = draw_dispersion(_records(flag_fourth=True))
    assert "DEM, flagged estimate" in texts(flagged)
    open_markers = [
        line for ax in flagged.axes for line in ax.lines if line.get_markerfacecolor() == "none"
    ]
    assert len(open_markers) == 1  # the one flagged record, nothing else drawn open
    clean = draw_dispersion(_records(flag_fourth=False))
    assert "DEM, flagged estimate" not in texts(clean)
    handles = clean.legends[0].legend_handles
    assert all(h.get_markerfacecolor() != "none" for h in handles if h.get_marker() != "None")
    assert not [ln for ax in clean.axes for ln in ax.lines if ln.get_markerfacecolor() == "none"]


def test_the_nu_scan_draws_decay_rates_on_a_log_axis_without_kinks(tmp_path):
    nu = np.linspace(0.05, 0.6, 60)
    theory = {(E, "enskog"): (nu, -1e-3 * (0.51 - nu) / nu)}  # decays, then grows past 0.51
    scan = [
        dict(area_fraction=a, restitution=E, rate_re=r, rate_re_err=q)
        for a, r, q in ((0.1, -2.8e-3, 3e-4), (0.3, -2.1e-4, 1.4e-5), (0.5, -2.7e-5, 3.0e-5))
    ]
    fig = draw_nu_scan(scan, theory, {(E, "enskog"): 0.51})
    assert figure_problems(fig) == []
    ax = fig.axes[0]
    assert ax.get_yscale() == "log"  # not symlog: no kink at a linear threshold
    (curve,) = [ln for ln in ax.lines if ln.get_label().startswith("theory")]
    y = np.asarray(curve.get_ydata(), float)
    assert np.all(y[np.isfinite(y)] > 0)
    assert np.isnan(y[-1])
    logs = np.log(y[np.isfinite(y)])
    assert np.all(np.diff(logs) < 0)  # smooth and monotonic on the axis drawn
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert any("upper bound" in t for t in labels)  # the point compatible with 0
    _png(nu_scan_figure(tmp_path / "s.png", scan, theory, {(E, "enskog"): 0.51}))


def test_the_amplitude_figure_is_clean_and_written(tmp_path):
    pts = [dict(amplitude=a, rate_re=-2e-4 - 1e-5 * a, rate_re_err=1e-5) for a in (0.1, 0.3, 0.5)]
    pred = {"paper": (np.array([0.1, 0.5]), np.array([-2e-4, -2.1e-4]))}
    assert figure_problems(draw_amplitude(pts, pred, title="nu_0 = 0.18")) == []
    _png(amplitude_figure(tmp_path / "a.png", pts, pred))


def _rheology_doc():
    nus = [0.1, 0.2, 0.3, 0.4]
    red = lambda v: [v, 0.02 * v]  # noqa: E731
    pts = [
        dict(area_fraction=nu, reduced=dict(T=red(0.5 / nu), p=red(1 + nu), eta=red(0.3 + nu),
                                            chi_coefficient=red(0.1), N1=red(0.05)))
        for nu in nus
    ]  # fmt: skip
    fits = {
        "viscosity": dict(nu=nus, ratio=[1.0, 1.03, 1.05, 1.04], error=[0.01] * 4,
                          coefficients=[0.98, 0.2]),
    }  # fmt: skip
    params = dict(restitution=0.905, n=2048, seeds=[0, 1], warmup_strain=10, measure_strain=60)
    return dict(points=pts, parameters=params, closures=dict(fits=fits))


def test_the_rheology_figure_keeps_every_legend_off_its_panel(tmp_path):
    from shearband.plots.rheology import draw_rheology, plot_rheology

    assert figure_problems(draw_rheology(_rheology_doc())) == []
    _png(plot_rheology(_rheology_doc(), tmp_path / "r.png"))


def test_the_rheology_ratios_are_drawn_against_enskog_with_the_printed_range_named(tmp_path):
    from shearband.plots.rheology import draw_rheology_ratios, rheology_ratios_figure

    keys = ("temperature", "pressure", "viscosity", "cooling")
    pts = []
    for nu, r in ((0.1, -0.6), (0.3, 0.5), (0.5, -1.5)):
        p = {"area_fraction": nu}
        for k in keys:
            v = "cooling_rate" if k == "cooling" else k
            p.update({v: 1e-3, f"{v}_err": 1e-5, f"{k}_rel_enskog": r, f"{k}_rel_paper": -50 + r})
        pts.append(p)
    fig = draw_rheology_ratios(pts)
    assert figure_problems(fig) == []
    assert fig.axes[0].get_title().endswith("vs printed dissipation: -52 to -50 %")
    assert fig.axes[0].get_xscale() == "linear"
    _png(rheology_ratios_figure(tmp_path / "q.png", pts))
