"""``shearband rheology`` end to end, and the side-by-side theory of the scene reports."""

from __future__ import annotations

import json

import pytest

from shearband.cli import main
from shearband.io import write_json
from shearband.rheology import coefficients_side_by_side
from shearband.theory import Closures, MeasuredClosures

E = 0.905


def test_rheology_command_writes_the_document_and_the_figure_and_reuses_runs(tmp_path, capsys):
    out = tmp_path / "r.json"
    argv = ["rheology", "--restitution", "0.905", "--area-fractions", "0.2:0.4:3", "--n", "256",
            "--seeds", "0,1", "--warmup-strain", "0.5", "--measure-strain", "2", "--blocks", "2",
            "--observables-every", "20", "--workers", "1", "--fit-degree", "1",
            "--out", str(out), "--plot", str(tmp_path / "r.png"), "--no-progress"]  # fmt: skip
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert "JR-printed" in text
    assert "work/dissip." in text
    doc = json.loads(out.read_text())
    assert [p["area_fraction"] for p in doc["points"]] == [0.2, 0.3, 0.4]
    assert (tmp_path / "r.png").stat().st_size > 1000
    assert (tmp_path / "r.runs").is_dir()
    assert doc["parameters"]["seeds"] == [0, 1]
    assert doc["cost"]["runs_reused"] == 0
    assert main([*argv, "--force"]) == 0  # every run is reused from the work directory
    doc2 = json.loads(out.read_text())
    assert doc2["cost"]["runs_reused"] == 6
    assert doc2["points"][1]["dem"] == doc["points"][1]["dem"]
    mc = MeasuredClosures.from_rheology(out, degree=1)
    assert mc.nu_range == (0.2, 0.4)


def _unit_doc():
    t = Closures(E, "enskog")
    pts = [
        {"area_fraction": nu, "reduced": {
            "p": [float(t.pressure(nu)), 1e-3], "eta": [float(t.shear_viscosity(nu)), 1e-3],
            "chi_coefficient": [t.chi_theta_coefficient, 1e-3]}}
        for nu in (0.1, 0.2, 0.3, 0.4)
    ]  # fmt: skip
    return {"kind": "shearband rheology", "parameters": {"restitution": E}, "points": pts}


def test_side_by_side_columns_with_measured_closures_equal_to_enskog(tmp_path):
    write_json(tmp_path / "u.json", _unit_doc())
    r = coefficients_side_by_side(0.25, 120.0, E, tmp_path / "u.json", degree=0)
    assert set(r) >= {"paper", "enskog", "measured", "measured_closures"}
    for k in ("theta0", "sigma_c", "D", "beta_bar", "gamma_bar"):
        assert r["measured"][k] == pytest.approx(r["enskog"][k], rel=1e-9), k
    assert r["paper"]["theta0"] == pytest.approx(2 * r["enskog"]["theta0"], rel=1e-12)
    assert r["measured"]["dissipation"] == "measured"
    assert r["notes"] == []
    with pytest.raises(ValueError, match="differ by more than"):
        coefficients_side_by_side(0.25, 120.0, 0.8, tmp_path / "u.json")
    with pytest.raises(ValueError, match="outside the measured range"):
        coefficients_side_by_side(0.05, 120.0, E, tmp_path / "u.json")
