"""The ``shearband coarse`` command and bad-input errors naming the argument."""

from __future__ import annotations

import numpy as np
import pde
import pytest

from shearband.cli import main
from shearband.coarse import coarse_grain, coarse_grain_arrays, paper_profiles
from shearband.io.fields import QUANTITY_UNITS, UNIT_SYSTEM, read_field_metadata


@pytest.fixture
def run_file(snapshot_file):
    return snapshot_file(5, 50, [4.8, 11.2], 3)


def test_coarse_command_writes_one_collection_per_tau(run_file, tmp_path):
    path, frames = run_file
    out = tmp_path / "fields.h5"
    argv = [str(path), "--fields", "nu,theta", "--taus", "4.8,11.2", "--samples", "3"]
    status = main(["coarse", *argv, "--out", str(out), "--grid", "24", "--no-progress"])
    assert status == 0
    st = pde.FileStorage(out, write_mode="readonly")
    assert len(st) == 2
    assert list(st.times) == [4.8, 11.2]
    assert st.info["kernel"]["width"] == 1.0
    assert st.info["fields"] == ["nu", "theta"]
    assert st.info["parameters"]["samples"] == 3
    assert st.info["samples"] == [3, 3]
    meta = read_field_metadata(out)  # the package's one metadata block
    assert meta.quantities == ("nu", "theta")
    assert meta.units[1] == QUANTITY_UNITS["theta"]
    assert meta.source == f"shearband coarse {path}"
    assert st.info["units"] == UNIT_SYSTEM
    fc = st[1]
    assert [f.label for f in fc] == ["nu", "theta"]
    want = np.mean(
        [
            coarse_grain(
                fr["positions"],
                fr["velocities"],
                box_length=12.0,
                offset=fr["offset"],
                fields="nu,theta",
                grid=24,
            )["theta"].data
            for fr in frames[3:6]
        ],
        axis=0,
    )
    np.testing.assert_allclose(fc["theta"].data, want, rtol=1e-13)
    assert not list(tmp_path.glob(".fields.h5.tmp*"))
    st.close()


def test_coarse_command_profiles_json_matches_paper_profiles(run_file, tmp_path):
    import json

    from shearband.coarse import paper_profiles

    path, frames = run_file
    out, prof = tmp_path / "f.h5", tmp_path / "p.json"
    argv = ["coarse", str(path), "--taus", "11.2", "--out", str(out), "--grid", "24"]
    assert main([*argv, "--profiles", str(prof), "--no-progress"]) == 0
    rec = json.loads(prof.read_text())["profiles"][0]
    assert rec["tau"] == 11.2
    assert rec["samples"] == 3
    snaps = [
        coarse_grain(
            fr["positions"], fr["velocities"], box_length=12.0, offset=fr["offset"], grid=24
        )
        for fr in frames[3:6]
    ]
    stats = paper_profiles(snaps)
    np.testing.assert_allclose(rec["mean"]["u"], stats.mean["u"].data, rtol=1e-13)
    np.testing.assert_allclose(rec["stderr"]["nu"], stats.stderr["nu"].data, rtol=1e-12)
    np.testing.assert_allclose(rec["zeta"], stats.mean["nu"].grid.axes_coords[0])


def test_coarse_command_error_leaves_no_output(run_file, tmp_path, capsys):
    path, _ = run_file
    out = tmp_path / "f.h5"
    status = main(["coarse", str(path), "--taus", "3.0", "--out", str(out), "--no-progress"])
    assert status == 1
    assert not out.exists()
    assert "taus" in capsys.readouterr().err
    status = main(["coarse", str(path), "--fields", "rho", "--out", str(out)])
    assert status == 1
    assert not out.exists()
    assert "fields" in capsys.readouterr().err


def _pos(n=30, L=12.0):
    rng = np.random.default_rng(0)
    return rng.uniform(0, L, (n, 2)), rng.normal(size=(n, 2))


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"width": -1.0}, "width"),
        ({"width": 0.0}, "width"),
        ({"width": 2.0}, "width"),  # truncation radius beyond half the box
        ({"grid": pde.CartesianGrid([[0, 10], [0, 12]], 24, periodic=True)}, "grid"),
        ({"grid": pde.CartesianGrid([[0, 12], [0, 12]], 24, periodic=False)}, "periodic"),
        ({"grid": 4}, "grid"),  # spacing 3 d too coarse for the kernel
        ({"fields": "nu,rho"}, "fields"),
        ({"fields": ""}, "fields"),
        ({"normalisation": "none"}, "normalisation"),
        ({"box_length": -3.0}, "box_length"),
        ({"offset": float("nan")}, "offset"),
        ({"cutoff": 1.0}, "cutoff"),
    ],
)
def test_bad_input_raises_naming_the_argument(kwargs, match):
    pos, vel = _pos()
    kw = {"box_length": 12.0, "offset": 0.0, "grid": 24, **kwargs}
    with pytest.raises(ValueError, match=match):
        coarse_grain(pos, vel, **kw)


def test_bad_particle_arrays_raise_naming_the_argument():
    pos, vel = _pos()
    with pytest.raises(ValueError, match="positions outside the box"):
        coarse_grain(pos + [0, 12.0], vel, box_length=12.0, offset=0.0, grid=24)
    with pytest.raises(ValueError, match="positions outside the box"):
        coarse_grain(pos - [13.0, 0], vel, box_length=12.0, offset=0.0, grid=24)
    with pytest.raises(ValueError, match="positions is empty"):
        coarse_grain(np.empty((0, 2)), None, box_length=12.0, offset=0.0, fields="nu", grid=24)
    with pytest.raises(ValueError, match="positions must have shape"):
        coarse_grain(pos[:, :1], vel, box_length=12.0, offset=0.0, grid=24)
    with pytest.raises(ValueError, match="velocities is required"):
        coarse_grain(pos, None, box_length=12.0, offset=0.0, fields="u", grid=24)
    with pytest.raises(ValueError, match="velocities must have shape"):
        coarse_grain(pos, vel[:5], box_length=12.0, offset=0.0, grid=24)
    with pytest.raises(TypeError, match="grid"):
        coarse_grain_arrays(pos, vel, box_length=12.0, offset=0.0, grid="fine")


def test_profiles_from_command_output_are_consistent(run_file, tmp_path):
    _path, frames = run_file
    snaps = [
        coarse_grain(
            fr["positions"], fr["velocities"], box_length=12.0, offset=fr["offset"], grid=24
        )
        for fr in frames[:3]
    ]
    stats = paper_profiles(snaps)
    assert stats.n_samples == 3
    assert stats.mean["nu"].data.shape == (12,)


def test_bench_coarse_json_has_the_documented_keys(capsys):
    import json

    argv = ["bench", "coarse", "--json", "--n", "200", "--grids", "32", "--repeat", "1"]
    assert main([*argv, "--reference-particles", "20"]) == 0
    out = json.loads(capsys.readouterr().out)
    recs = out["records"]
    assert [r["fields"] for r in recs] == ["nu", "nu,u,w,theta"]
    for r in recs:
        assert {"grid", "fields", "seconds", "reference_seconds"} <= set(r)
        assert r["grid"] == 32
        assert r["seconds"] > 0
        assert r["reference_seconds"] > 0
        assert r["reference_extrapolated_from"] == 20


def test_average_snapshots_defaults_to_the_files_snapshot_times(run_file):
    from shearband.coarse import average_snapshots

    path, _ = run_file
    res = average_snapshots(path, fields="nu", grid=24, progress=False)
    assert [r.tau for r in res] == [4.8, 11.2]
    assert [r.frames for r in res] == [[0, 1, 2], [3, 4, 5]]
    assert res[0].profiles.n_samples == 3
    assert res[1].mean_frame_tau == pytest.approx(11.2, abs=1e-6)
