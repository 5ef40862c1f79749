"""Figures a reader can use: every figure object has labels with units, a legend naming every
line, no overlapping text and no layout warning; the files are valid PNGs (and a GIF)."""

import numpy as np
import pytest

from shearband import plots
from shearband.plots import figure_problems

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(autouse=True)
def _close_figures():
    """No figure of these tests stays open for later tests (py-pde's trackers draw on pyplot)."""
    yield
    plots._common.pyplot().close("all")


def assert_png(path):
    import matplotlib.image as mpimg

    assert path.read_bytes()[:8] == PNG_SIGNATURE
    img = mpimg.imread(path)
    assert img.ndim == 3
    assert img.shape[0] > 50
    assert img.shape[1] > 50
    assert np.ptp(img[..., :3]) > 0  # not blank


def assert_clean(fig):
    problems = figure_problems(fig)
    plots._common.pyplot().close(fig)
    assert not problems, "\n".join(problems)


def fields2d(n=3, shape=(16, 16)):
    x = np.linspace(-1, 1, shape[0])
    return [0.2 + 0.05 * k * np.cos(np.pi * x)[None, :] * np.ones(shape) for k in range(n)]


def labels_of(fig):
    return [(ax.get_xlabel(), ax.get_ylabel()) for ax in fig.axes if ax.get_label() != "<colorbar>"]


def test_fig1_is_clean_and_labels_its_rows_and_colour_bars():
    rng = np.random.default_rng(0)
    pos = [rng.uniform(0, 30, (200, 2)) for _ in range(3)]
    fig = plots.draw_fig1_density([0, 1, 2], pos, 30.0, fields2d(), fields2d(), tdgl_label="T")
    bars = [ax for ax in fig.axes if ax.get_label() == "<colorbar>"]
    assert [b.get_ylabel() for b in bars] == [r"$\nu$ (area fraction)"]  # one scale for nu
    rows = [ax.get_ylabel().split("\n")[0] for ax in fig.axes[:9:3]]
    assert rows == ["DEM particles", r"$\nu_{\rm DEM}$", r"$\nu$ T"]
    assert all(r"\xi" in ax.get_xlabel() for ax in fig.axes[6:9])  # the bottom row
    assert_clean(fig)


def _scales(fig):
    return [im.get_clim() for ax in fig.axes for im in ax.images]


def test_fig1_and_fig2_show_the_dem_and_tdgl_rows_of_a_field_on_one_colour_scale():
    """A seeded band of relative amplitude 0.3 in the DEM with its noise, and a TDGL band of
    0.01: on separate scales both look alike; on one scale the TDGL row is nearly flat."""
    rng = np.random.default_rng(1)
    x = np.linspace(-1, 1, 32, endpoint=False)
    band = np.cos(np.pi * x)[None, :] * np.ones((32, 32))
    dem = [0.3 * (1 + 0.3 * band) + 0.05 * rng.standard_normal((32, 32)) for _ in range(2)]
    tdgl = [0.3 * (1 + 0.01 * band) for _ in range(2)]
    fig = plots.draw_fig1_density([0, 1], None, 30.0, dem, tdgl)
    (lo, hi), *others = _scales(fig)
    assert len(others) == 3
    assert all(c == (lo, hi) for c in others)
    assert lo < 0.3 * 0.7
    assert hi > 0.3 * 1.3
    assert_clean(fig)
    u_dem = [0.5 * band + 0.1 * rng.standard_normal((32, 32)) for _ in range(2)]
    th_dem = [0.02 * (1 + 0.1 * band) for _ in range(2)]
    th_tdgl = [0.1 * (1 + 0.1 * band) for _ in range(2)]
    fig = plots.draw_fig2_fields([0, 1], {"u": u_dem, "theta": th_dem},
                                 {"u": [0.01 * band] * 2, "theta": th_tdgl})  # fmt: skip
    scales = _scales(fig)
    assert len(set(scales[:4])) == 1
    assert len(set(scales[4:])) == 1
    assert scales[0][0] == -scales[0][1]  # diverging about 0
    assert scales[4][0] < 0.02
    assert scales[4][1] > 0.1
    assert_clean(fig)


def test_fig2_has_a_tdgl_row_under_each_dem_field():
    f = fields2d(2)
    fig = plots.draw_fig2_fields([0, 1], {"u": f, "w": f, "theta": f}, {"u": f, "w": f, "theta": f})
    bars = [ax.get_ylabel() for ax in fig.axes if ax.get_label() == "<colorbar>"]
    assert bars == [r"$u$ [$U/2$]", r"$w$ [$U/2$]", r"$\theta$ [$U^2/4$]"]  # one per field
    rows = [ax.get_ylabel().split("\n")[0] for ax in fig.axes[:12:2]]
    assert rows[:2] == ["$u$ DEM", "$u$ TDGL"]
    assert rows[5] == r"$\theta$ TDGL"
    assert_clean(fig)
    with pytest.raises(ValueError, match="at least one"):
        plots.draw_fig2_fields([0], {"nu": f})


def test_profiles_name_every_dem_time_and_tdgl_line_with_units():
    z = np.linspace(0.05, 0.95, 10)
    dem = {
        k: {t: (z, np.cos(z * t), 0.01 * np.ones_like(z)) for t in (4.8, 11.2)}
        for k in ("nu", "u", "w", "theta")
    }
    model = {k: {t: (z, np.cos(z * t) + 0.01) for t in (4.8, 11.2)} for k in dem}
    fig = plots.draw_profiles(dem, model, {"nu": 0.1}, title="drift none", model_label="TDGL")
    legend = {t.get_text() for t in fig.legends[0].get_texts()}
    assert legend == {
        r"DEM $\tau$ = 4.8",
        r"DEM $\tau$ = 11.2",
        r"TDGL $\tau$ = 4.8",
        r"TDGL $\tau$ = 11.2",
    }
    assert [y for _, y in labels_of(fig)][1:] == [
        r"$u$ [$U/2$]",
        r"$w$ [$U/2$]",
        r"$\theta$ [$U^2/4$]",
    ]
    assert_clean(fig)


def test_errors_figure_is_clean():
    errs = {"theory": {"nu": 0.1, "u": 0.2, "w": float("nan"), "theta": 0.5}}
    assert_clean(plots.draw_errors(errs, {"nu": 0.09, "u": 0.07}))


def test_amplitude_history_names_the_theory_rates_of_both_dissipations():
    t = np.linspace(0, 5, 20)
    series = {"DEM": (t, 0.3 * np.exp(-0.5 * t)), "TDGL": (t, 0.3 * np.exp(-0.4 * t))}
    fig = plots.draw_amplitude_history(
        series,
        {"DEM": -0.5},
        errors={"DEM": 0.01 * np.ones_like(t)},
        fits={"DEM": (0.5, 0.23, -0.5)},
        sigma_c={"paper": -0.43, "enskog": -0.19},
        noise_floor=0.01,
    )
    texts = {t.get_text() for t in fig.legends[0].get_texts()}
    assert r"theory $\sigma_c$ = -0.43 (paper)" in texts
    assert "DEM fit" in texts
    assert "noise level" in texts
    assert_clean(fig)


def test_spectrum_zooms_on_the_band_modes_and_marks_them():
    q = np.linspace(0.05, 8 * np.pi, 240)
    s = np.stack([-0.05 * q**2 + 0j, -2 * q**2 + 1j * q, -2 * q**2 - 1j * q], axis=1)
    fig = plots.draw_spectrum(
        q, s, q_c=np.pi, sigma_c=-0.05 * np.pi**2, allowed=np.pi * np.arange(1, 9),
        other={"enskog": -0.02 * q**2}, measured=(np.pi, -0.3, 0.03),
    )  # fmt: skip
    ax = fig.axes[0]
    lo, hi = ax.get_ylim()
    assert lo > -5
    assert hi >= 0
    assert ax.get_xlim()[1] < 3 * np.pi
    texts = {t.get_text() for t in fig.legends[0].get_texts()}
    assert r"box modes $q = \pi m$" in texts
    assert "DEM band rate -0.3" in texts
    assert_clean(fig)


def test_figure_problems_sees_a_missing_label_and_an_unnamed_line():
    fig, axes = plots._common.new_figure(1, 1)
    axes[0, 0].plot([0, 1], [0, 1], label="a line")
    problems = figure_problems(fig)
    assert any("no x label" in p for p in problems)
    assert any("'a line' not in a legend" in p for p in problems)


def test_the_figure_files_are_pngs(tmp_path):
    rng = np.random.default_rng(0)
    pos = [rng.uniform(0, 30, (200, 2)) for _ in range(2)]
    assert_png(plots.fig1_density(tmp_path / "f1.png", [0, 1], pos, 30.0, fields2d(2), dpi=40))
    f = fields2d(2)
    assert_png(plots.fig2_fields(tmp_path / "f2.png", [0, 1], {"u": f}, dpi=40))
    t = np.linspace(0, 5, 20)
    series = {"DEM": (t, 0.3 * np.exp(-0.5 * t))}
    assert_png(plots.amplitude_history_figure(tmp_path / "a.png", series, dpi=40))


def test_fig1_accepts_py_pde_fields():
    import pde  # a dependency of the package, never optional

    grid = pde.CartesianGrid([[0, 30], [0, 30]], 16, periodic=True)
    fs = [
        pde.ScalarField.random_uniform(grid, 0.1, 0.3, rng=np.random.default_rng(i))
        for i in range(2)
    ]
    assert_clean(plots.draw_fig1_density([0, 1], None, 30.0, fs))


def test_the_movie_is_an_animated_gif(tmp_path):
    from PIL import Image

    rng = np.random.default_rng(0)
    pos = [rng.uniform(0, 20, (100, 2)) for _ in range(3)]
    z = np.linspace(-1, 1, 16, endpoint=False)
    tdgl = (np.array([0.0, 1.0, 2.0]), z, 0.3 + 0.05 * np.cos(np.pi * z)[None, :] * np.ones((3, 1)))
    path = plots.density_movie(tmp_path / "m.gif", [0.0, 1.0, 2.0], pos, 20.0, 0.3, tdgl, dpi=30)
    with Image.open(path) as im:
        assert im.format == "GIF"
        assert im.n_frames == 3
    with pytest.raises(ValueError, match=r"gif or an .mp4"):
        plots.density_movie(tmp_path / "m.avi", [0.0], pos[:1], 20.0, 0.3)


def test_figure_problems_sees_overlaps_and_layout_warnings():
    from shearband.plots._common import new_figure

    fig, ax = new_figure(1, 1, layout=None)
    ax[0, 0].plot([0, 1], [0, 1])
    ax[0, 0].set(xlabel="x", ylabel="y", title="A long axes title")
    fig.suptitle("A suptitle", y=0.9)
    assert any("overlaps" in p for p in figure_problems(fig))
    fig, axes = new_figure(1, 2, figsize=(1, 1))
    for a in axes[0]:
        a.plot([0, 1], [0, 1])
        a.set(xlabel="x label", ylabel="a long y label", title="title")
    assert any("constrained_layout not applied" in p for p in figure_problems(fig))


def test_the_spectrum_lists_no_branch_that_only_grazes_the_margin():
    """A fast branch whose maximum lies below everything the window shows (it would appear
    only in the margin under the slow branch, behind the legend) is not listed."""
    q = np.linspace(0.05, 8 * np.pi, 240)
    slow = -0.1 * q**2 + 0j  # down to about -6.7 at the window's right end
    graze = -7.0 + 0.3 * np.exp(-((q - 1.5) ** 2)) + 0j  # at best -6.7: only the margin
    fast = -2 * q**2 + 1j * q  # a pair, in range near q = 0
    s = np.stack([slow, fast, np.conj(fast), graze], axis=1)
    fig = plots.draw_spectrum(q, s, q_c=np.pi, sigma_c=-0.1 * np.pi**2, label="theory",
                              allowed=np.pi * np.arange(1, 9))  # fmt: skip
    texts = [t.get_text() for t in fig.legends[0].get_texts()]
    branches = [t for t in texts if t.startswith("theory:")]
    assert branches == ["theory: least stable branch", "theory: branch 2 (complex pair)"]
    assert_clean(fig)


def test_profiles_say_why_the_dem_theta_lies_below_the_theory():
    z = np.linspace(0.05, 0.95, 10)
    dem = {k: {1.0: (z, 0.01 + 0 * z, 0.001 + 0 * z)} for k in ("nu", "theta")}
    note = "Eq. (cgtm) <|V|^2>/2 of a narrow kernel: biased low; theory theta_0/2 = 0.08"
    fig = plots.draw_profiles(dem, title="DEM vs TDGL", notes={"theta": note})
    first, *rest = fig._suptitle.get_text().splitlines()
    assert first == "DEM vs TDGL"
    assert " ".join(rest) == rf"$\theta$: {note}"
    assert_clean(fig)


def test_the_scene_note_on_theta_states_the_measured_gap_to_the_theory():
    from shearband.scenes.stages.plots import theta_note
    from shearband.theory import BaseState

    base = BaseState(0.3, 0.9, 0.02)
    t0, cg = base.theta0, base.theta0_cg
    note = theta_note([np.full(5, t0 / 20), np.full(5, t0 / 10)], theta0=t0, theta0_cg=cg)
    assert "Eq. (cgtm)" in note
    assert "biases it low" in note
    assert "docs/coarse.md" in note
    assert f"DEM mean {0.075 * t0:.3g}" in note
    assert "6.7 times below" in note  # (t0 / 2) / (0.075 t0): the Eq. (cgtm) convention
    assert f"= {t0 / 2:.3g} (" in note
    assert theta_note([], 0.3, 0.15) is None
    assert theta_note([np.ones(3)], float("nan"), float("nan")) is None


def test_figure_problems_sees_a_title_running_off_the_figure_and_long_notes_wrap():
    z = np.linspace(0.05, 0.95, 10)
    dem = {k: {1.0: (z, 0.01 + 0 * z, 0.001 + 0 * z)} for k in ("nu", "theta")}
    long = "a long note " * 40 + r"with $\langle|V|^2\rangle/2$ kept whole"
    fig = plots.draw_profiles(dem, title="t")
    fig.suptitle(long)
    assert any("outside the figure" in p for p in figure_problems(fig))
    plots._common.pyplot().close(fig)
    fig = plots.draw_profiles(dem, title="t", notes={"theta": long})
    lines = fig._suptitle.get_text().splitlines()
    assert len(lines) > 2
    assert lines[-1].endswith(r"with $\langle|V|^2\rangle/2$ kept whole")
    assert_clean(fig)
