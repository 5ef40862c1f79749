"""The `shearband coeffs` command."""

import json

from shearband.cli import main


def test_coeffs_json_gives_the_documented_keys(capsys):
    assert main(["coeffs", "--area-fraction", "0.18", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    for key in (
        "sigma_c",
        "q_c",
        "D",
        "beta_bar",
        "gamma_bar",
        "regime",
        "tau_table",
        "D1_table",
        "D2_table",
        "eigenvector",
        "linearly_stable",
    ):
        assert key in d
    assert d["restitution"] == 0.9053844735147347 or abs(d["restitution"] - 0.90538) < 1e-4


def test_coeffs_text_output_flags_linear_stability(capsys):
    assert main(["coeffs", "--area-fraction", "0.26", "--box-length", "155"]) == 0
    out = capsys.readouterr().out
    assert "LINEARLY STABLE" in out
    assert "beta_bar" in out
    assert "regime" in out


def test_coeffs_scan_writes_png(tmp_path, capsys):
    png = tmp_path / "scan.png"
    assert main(["coeffs", "--scan", "0.2:0.4:3", "--output", str(png)]) == 0
    assert png.stat().st_size > 1000
    assert "plot written" in capsys.readouterr().out


def test_coeffs_bad_area_fraction_is_an_error(capsys):
    assert main(["coeffs", "--area-fraction", "0.8"]) == 1
    assert "nu0" in capsys.readouterr().err


def test_coeffs_bad_restitution_is_an_error(capsys):
    assert main(["coeffs", "--restitution", "1.5"]) == 1
    assert "restitution" in capsys.readouterr().err
