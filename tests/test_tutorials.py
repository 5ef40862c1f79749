"""The documentation's tutorials are runnable scripts: each one runs and gives sane output."""

import importlib.util
from pathlib import Path

import pytest

TUTORIALS = Path(__file__).resolve().parents[1] / "docs" / "tutorials"


def load(name):
    spec = importlib.util.spec_from_file_location(name, TUTORIALS / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_dem_to_fields_tutorial_conserves_the_area_fraction(tmp_path):
    out = load("dem_to_fields").main(tmp_path)
    # the grid integral of the coarse-grained nu is N pi / 4 exactly (grid normalisation)
    assert out["mean_nu"] == pytest.approx(out["nu0"], rel=1e-9)
    assert out["frames"] == 10
    assert (tmp_path / "profiles.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_coefficients_to_tdgl_tutorial_decays_at_the_linear_rate(tmp_path):
    out = load("coefficients_to_tdgl").main(tmp_path, tau_end=2.0)
    # a uniform small amplitude evolves as dA/dtau = (sigma_c + beta |A|^2 + ...) A
    assert out["sigma_c"] < 0
    assert out["rate"] == pytest.approx(out["sigma_c"], abs=0.01)
    assert out["n_stored"] >= 4
