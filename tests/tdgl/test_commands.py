"""The ``shearband tdgl`` command."""

import json

import h5py
import numpy as np
import pde

from shearband.cli import main
from shearband.tdgl import TDGLCoefficients

_COEFFS = {
    "sigma_c": 12.0,
    "D": 1.0,
    "beta_bar": -12.0,
    "gamma_bar": -5.0,
    "eps": 0.01,
    "tau_table": [0, 0.5],
    "D1_table": [1.0, 0.2],
    "D2_table": [0.3, 0.0],
    "eigenvector": {"nu": [1, 0], "u": [0, 1], "w": [0, 0.5], "theta": [0.2, 0]},
}


def test_tdgl_command_writes_storage_with_coefficients_and_statistics(tmp_path, capsys):
    cpath = tmp_path / "c.json"
    cpath.write_text(json.dumps(_COEFFS))
    out = tmp_path / "a.h5"
    rc = main(
        [
            "tdgl",
            "--coeffs",
            str(cpath),
            "--grid",
            "16x16",
            "--until",
            "1",
            "--order",
            "5",
            "--dt",
            "0.02",
            "--interval",
            "0.25",
            "--projection-times",
            "0.5",
            "--no-progress",
            "--out",
            str(out),
        ]
    )
    assert rc == 0
    st = pde.FileStorage(out, write_mode="readonly")
    assert len(st) == 5 and np.iscomplexobj(st[-1].data)
    assert TDGLCoefficients.from_dict(st.info["coefficients"]) == TDGLCoefficients.from_dict(
        _COEFFS
    )
    assert st.info["equation"] == "Eq. (hybrid_GL5_red)"
    # the unstable layering mode grew from the noise to the saturated branch
    with h5py.File(out) as fh:
        m = fh["tdgl_statistics/max_abs"][:]
        assert m[0] < 0.05 and 0.5 < m[-1] < 1.2
        assert fh["tdgl_statistics/projections/abarbar"].shape == (1, 16)
    assert not list(tmp_path.glob("*.h5.tmp*")) and len(list(tmp_path.glob("*.h5"))) == 1


def test_tdgl_command_refuses_unbounded_coefficients(tmp_path, capsys):
    bad = dict(_COEFFS, beta_bar=1.0)
    cpath = tmp_path / "c.json"
    cpath.write_text(json.dumps(bad))
    out = tmp_path / "a.h5"
    rc = main(
        [
            "tdgl",
            "--coeffs",
            str(cpath),
            "--grid",
            "8",
            "--until",
            "0.1",
            "--order",
            "3",
            "--out",
            str(out),
            "--no-progress",
        ]
    )
    assert rc == 1
    assert "no bounded solution" in capsys.readouterr().err
    assert not out.exists()
