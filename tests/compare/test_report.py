"""report.md / report.json: every key written, the findings stated."""

import json

import pytest

from shearband.compare import PAPER_ERRORS, PAPER_FACTORS, REPORT_KEYS, write_report


def sample():
    rep = dict.fromkeys(REPORT_KEYS)
    rep.update(
        scene="quick",
        version="0.1.0",
        regime="neither",
        coefficients={
            "theory": {
                "sigma_c": -1.0,
                "q_c": 3.14,
                "D": 0.1,
                "beta_bar": 2.0,
                "gamma_bar": None,
                "regime": "neither",
            }
        },
        theory_band_statement="does not grow a band (sigma_c < 0)",
        dem_band_statement="the seeded band decays",
        amplitude_history={
            "DEM": {"tau": [0, 1], "amplitude": [0.3, 0.2], "rate": -0.4, "rate_stderr": 0.01}
        },
        calibration={
            "values": {"sigma_c": -0.4, "D": 0.1},
            "stderr": {"sigma_c": 0.02},
            "fitted": ["sigma_c"],
            "rms": 0.01,
        },
        err_table={"theory": {"nu": 0.1, "u": float("nan")}},
        paper_err=PAPER_ERRORS,
        error_mean="ratio_of_means",
        scaling_factors={"theory": {"tau_star": 0.5, "a": {"nu": 1.0}}},
        paper_factors=PAPER_FACTORS,
        stage_seconds={"dem": {"seconds": 1.5, "cached": False}},
        figures=["figures/a.png"],
        notes=["a note"],
    )
    return rep


def test_report_files_hold_every_key_and_state_findings(tmp_path):
    md, js = write_report(tmp_path, sample())
    data = json.loads(js.read_text())
    assert set(REPORT_KEYS) <= set(data)
    assert data["err_table"]["theory"]["u"] is None  # NaN is null (the package's JSON policy)
    assert "NaN" not in js.read_text()
    text = md.read_text()
    for s in ("does not grow a band", "seeded band decays", "0.09", "0.24", "dem", "sigma_c"):
        assert s in text


def test_report_refuses_missing_keys(tmp_path):
    rep = sample()
    del rep["regime"]
    with pytest.raises(ValueError, match="regime"):
        write_report(tmp_path, rep)
