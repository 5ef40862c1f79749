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


def hydro_block():
    dev = {"chi2_per_point": 5.0, "threshold": 1.6, "follows": False, "err": 0.4, "from": 0.75}
    return {
        "closures": ["paper"],
        "skipped": {"measured": "the scene names no theory.rheology file"},
        "amplitude_history": {
            "hydro (paper)": {
                "tau": [0, 1],
                "amplitude": [0.3, 0.1],
                "rate": -0.43,
                "rate_stderr": None,
                "rate_from": 0.75,
                "rate_to": 1,
                "rate_method": "hydrodynamics run (no noise)",
            }
        },
        "err_table": {"paper": {"nu": 0.0123, "u": 0.02, "w": 2.5, "theta": 0.9}},
        "err_table_other_mean": {"paper": {"nu": 0.013, "u": 0.1, "w": 3.0, "theta": 0.9}},
        "err_stderr": {"paper": {"nu": 0.0004, "u": 0.001, "w": 0.1, "theta": None}},
        "band_history": {
            "tau": [0.0, 1.0],
            "DEM": [0.3, 0.2],
            "DEM_stderr": [0.01, 0.02],
            "TDGL (theory)": [0.3, 0.15],
            "hydro (paper)": [0.3, 0.1],
        },
        "band_history_error": {"TDGL (theory)": dev, "hydro (paper)": {**dev, "err": 0.6}},
        "modes": {
            "tau": [0.0, 1.0],
            "modes": [1, 2],
            "DEM": {"1": [0.3, 0.2], "2": [0.02, 0.04]},
            "DEM_stderr": {"1": [0.01, 0.02], "2": [0.005, 0.006]},
            "hydro (paper)": {"1": [0.3, 0.1], "2": [0.0, 0.0071]},
        },
        "placement": {"verdict": "hydrodynamics", "sentence": "PLACED IN THE HYDRODYNAMICS."},
    }


def test_report_tables_have_the_hydro_column(tmp_path):
    """The hydrodynamics stands in the history table, the band history against tau, the
    deviation table, the modes (n = 1, 2), the Err table (with its error) and the findings."""
    rep = sample()
    rep["hydro"] = hydro_block()
    md, js = write_report(tmp_path, rep)
    text = md.read_text()
    lines = text.splitlines()
    history = next(i for i, s in enumerate(lines) if s == "## Band-mode amplitude history")
    assert any(s.startswith("| hydro (paper) | -0.43 |") for s in lines[history : history + 8])
    assert "| tau | DEM | TDGL (theory) | hydro (paper) |" in text
    assert "| 1 | 0.2 +- 0.02 | 0.15 | 0.1 |" in text
    assert "| hydro (paper) | 5 | 1.6 | no | 0.6 |" in text
    assert "| tau | DEM n=1 | DEM n=2 | hydro (paper) n=1 | hydro (paper) n=2 |" in text
    assert "| 1 | 0.2 +- 0.02 | 0.04 +- 0.006 | 0.1 | 0.0071 |" in text
    assert "| hydro (paper) (no fitted factors) | 0.0123 +- 0.0004 | 0.02 +- 0.001 |" in text
    assert "- **DEM, TDGL and hydrodynamics:** PLACED IN THE HYDRODYNAMICS." in text
    assert "Hydrodynamics (measured) not run: the scene names no theory.rheology file." in text
    assert json.loads(js.read_text())["hydro"]["err_stderr"]["paper"]["theta"] is None


def test_report_without_hydro_has_no_hydro_lines(tmp_path):
    md, _ = write_report(tmp_path, sample())
    assert "hydro" not in md.read_text()
