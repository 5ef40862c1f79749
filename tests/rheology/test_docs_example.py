"""The runnable example of docs/stress.md runs and its numbers hold together."""

import importlib.util
from pathlib import Path

import pytest

EXAMPLE = Path(__file__).resolve().parents[2] / "docs" / "examples" / "stress_and_closures.py"


def test_stress_and_closures_example(tmp_path):
    spec = importlib.util.spec_from_file_location("stress_and_closures", EXAMPLE)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    out = mod.main(tmp_path, n=256, strain=20.0)
    assert out["cg_pxy"] == pytest.approx(out["dem_pxy"], rel=1e-12)  # same frame
    assert out["work_over_dissipation"] == pytest.approx(1.0, abs=0.15)
    th = out["theta0"]
    assert th["paper"] == pytest.approx(2 * th["enskog"], rel=1e-12)
    assert out["tdgl_record"]["dissipation"] == "measured"
    assert set(out["fits"]) == {"pressure", "viscosity", "cooling"}
