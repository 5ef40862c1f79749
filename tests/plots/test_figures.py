"""Figure functions write valid PNGs from synthetic arrays and py-pde fields."""

import numpy as np
import pytest

from shearband.plots import (
    amplitude_history_figure,
    errors_figure,
    fig1_density,
    fig2_fields,
    profiles_figure,
    spectrum_figure,
)

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def assert_png(path):
    import matplotlib.image as mpimg

    assert path.read_bytes()[:8] == PNG_SIGNATURE
    img = mpimg.imread(path)
    assert img.ndim == 3 and img.shape[0] > 50 and img.shape[1] > 50
    assert np.ptp(img[..., :3]) > 0  # not blank


def fields2d(n=3, shape=(16, 16)):
    x = np.linspace(-1, 1, shape[0])
    return [0.2 + 0.05 * k * np.cos(np.pi * x)[None, :] * np.ones(shape) for k in range(n)]


def test_fig1_with_particles_and_tdgl(tmp_path):
    rng = np.random.default_rng(0)
    pos = [rng.uniform(0, 30, (200, 2)) for _ in range(3)]
    p = fig1_density(tmp_path / "f1.png", [0, 1, 2], pos, 30.0, fields2d(), fields2d(), dpi=40)
    assert_png(p)


def test_fig1_accepts_py_pde_fields(tmp_path):
    import pde  # a dependency of the package, never optional

    grid = pde.CartesianGrid([[0, 30], [0, 30]], 16, periodic=True)
    fs = [
        pde.ScalarField.random_uniform(grid, 0.1, 0.3, rng=np.random.default_rng(i))
        for i in range(2)
    ]
    assert_png(fig1_density(tmp_path / "f1.png", [0, 1], None, 30.0, fs, dpi=40))


def test_fig2_fields(tmp_path):
    f = fields2d(2)
    assert_png(fig2_fields(tmp_path / "f2.png", [0, 1], {"u": f, "w": f, "theta": f}, dpi=40))
    with pytest.raises(ValueError, match="at least one"):
        fig2_fields(tmp_path / "x.png", [0], {"nu": f})


def test_profiles_and_errors(tmp_path):
    z = np.linspace(0.05, 0.95, 10)
    dem = {
        k: {t: (z, np.cos(z * t), 0.01 * np.ones_like(z)) for t in (4.8, 11.2)}
        for k in ("nu", "u", "w", "theta")
    }
    model = {k: {t: (z, np.cos(z * t) + 0.01) for t in (4.8, 11.2)} for k in dem}
    assert_png(profiles_figure(tmp_path / "p.png", dem, model, {"nu": 0.1}, title="t", dpi=40))
    errs = {"theory": {"nu": 0.1, "u": 0.2, "w": float("nan"), "theta": 0.5}}
    assert_png(errors_figure(tmp_path / "e.png", errs, {"nu": 0.09, "u": 0.07}, dpi=40))


def test_diagnostics(tmp_path):
    t = np.linspace(0, 5, 20)
    series = {"DEM": (t, 0.3 * np.exp(-0.5 * t)), "TDGL": (t, 0.3 * np.exp(-0.4 * t))}
    p = amplitude_history_figure(
        tmp_path / "a.png", series, {"DEM": -0.5}, sigma_c=-0.4, noise_floor=0.01, dpi=40
    )
    assert_png(p)
    q = np.linspace(0.1, 10, 50)
    s = np.stack([-(q**2) + 1j, -2 * q**2], axis=1)
    assert_png(
        spectrum_figure(
            tmp_path / "s.png",
            q,
            s,
            q_c=0.1,
            sigma_c=-0.01,
            allowed=np.pi * np.arange(1, 4),
            dpi=40,
        )
    )
