"""The ``shearband tdgl`` command."""

import json

import h5py
import numpy as np
import pde
import pytest

from shearband.cli import main
from shearband.io.fields import UNIT_SYSTEM, read_field_metadata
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
    assert len(st) == 5
    assert np.iscomplexobj(st[-1].data)
    assert TDGLCoefficients.from_dict(st.info["coefficients"]) == TDGLCoefficients.from_dict(
        _COEFFS
    )
    assert st.info["equation"] == "Eq. (hybrid_GL5_red)"
    meta = read_field_metadata(out)  # the package's one metadata block
    assert meta.quantities == ("A",)
    assert meta.time == "tau"
    assert st.info["units"] == UNIT_SYSTEM
    assert meta.source.startswith("shearband tdgl --coeffs")
    # the unstable layering mode grew from the noise to the saturated branch
    with h5py.File(out) as fh:
        m = fh["tdgl_statistics/max_abs"][:]
        assert m[0] < 0.05
        assert 0.5 < m[-1] < 1.2
        assert fh["tdgl_statistics/projections/abarbar"].shape == (1, 16)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.h5", "c.json"]  # no leftovers


def _blow_up_args(cpath, out):
    # A' = A|A|^2 from A = 1 blows up at tau = 1/2: the guard stops it at its bound
    return [
        "tdgl", "--coeffs", str(cpath), "--grid", "8", "--until", "1", "--dt", "0.001",
        "--order", "3", "--init", "uniform", "--amplitude", "1", "--interval", "0.01",
        "--allow-unbounded", "--no-progress", "--out", str(out),
    ]  # fmt: skip


def test_a_stopped_run_leaves_an_existing_output_as_it_was_and_keeps_its_clean_states(
    tmp_path, capsys
):
    # issue 11 section 2: a failing `tdgl ... --out good.h5` replaced a good file by a
    # 0-frame one; section 5: the statistics kept the row that triggered the stop
    cpath = tmp_path / "c.json"
    cpath.write_text(json.dumps({"sigma_c": 0.0, "D": 0.1, "beta_bar": 1.0, "eps": 0.01}))
    good = tmp_path / "good.h5"
    good.write_bytes(b"a good result")
    rc = main([*_blow_up_args(cpath, good), "--force"])
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert rc == 1
    assert good.read_bytes() == b"a good result"
    kept = tmp_path / "good.stopped.h5"
    assert "TDGL run stopped at tau = 0.5" in err
    assert str(kept) in err
    assert "not written" in err
    st = pde.FileStorage(kept, write_mode="readonly")
    assert len(st) > 10
    assert np.all(np.isfinite(st.data))
    assert np.max(np.abs(st.data)) < 1000
    assert st.times[-1] < 0.505
    with h5py.File(kept) as fh:
        m = fh["tdgl_statistics/max_abs"][:]
        tau = fh["tdgl_statistics/tau"][:]
    assert np.all(np.isfinite(m))
    assert m.max() < 1000
    assert tau[-1] == pytest.approx(st.times[-1])
    # a second stopped run never replaces the first one's states
    assert main([*_blow_up_args(cpath, good), "--force"]) == 1
    assert (tmp_path / "good.stopped-1.h5").exists()
    assert kept.exists()


def test_the_command_refuses_an_existing_output_and_an_output_on_its_input(tmp_path, capsys):
    cpath = tmp_path / "c.json"
    cpath.write_text(json.dumps(_COEFFS))
    good = tmp_path / "good.h5"
    good.write_bytes(b"keep")
    base = ["tdgl", "--coeffs", str(cpath), "--grid", "8", "--until", "0.1", "--no-progress"]
    assert main([*base, "--out", str(good)]) == 1
    assert "exists; pass --force" in capsys.readouterr().err
    assert main([*base, "--out", str(cpath), "--force"]) == 1
    assert "is also an input" in capsys.readouterr().err
    assert good.read_bytes() == b"keep"
    assert json.loads(cpath.read_text()) == _COEFFS
    assert main([*base, "--out", str(good), "--force"]) == 0
    assert len(pde.FileStorage(good, write_mode="readonly")) == 11  # every dt = 0.01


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


def test_the_readme_theory_to_tdgl_commands_run_as_written(tmp_path, monkeypatch, capsys):
    """README's "From the theory to the TDGL" block: the two commands, parsed from the README."""
    import re
    import shlex
    from pathlib import Path

    readme = (Path(__file__).parents[2] / "README.md").read_text()
    block = re.search(r"## From the theory to the TDGL\s+```bash\n(.*?)```", readme, re.S)
    assert block, "README lost its theory -> TDGL block"
    lines = [ln for ln in block.group(1).splitlines() if ln.strip()]
    assert [ln.split()[:2] for ln in lines] == [["shearband", "coeffs"], ["shearband", "tdgl"]]
    monkeypatch.chdir(tmp_path)
    coeffs, target = lines[0].split(">")
    assert main(shlex.split(coeffs)[1:]) == 0
    Path(target.strip()).write_text(capsys.readouterr().out)
    assert main(shlex.split(lines[1])[1:]) == 0
    out = shlex.split(lines[1])[shlex.split(lines[1]).index("--out") + 1]
    storage = pde.FileStorage(tmp_path / out, write_mode="readonly")
    assert len(storage) > 1
    assert storage.info["kelvin"] == "quadratic"
    assert np.all(np.isfinite(storage[-1].data))
