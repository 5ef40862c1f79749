"""Trajectory files follow the shared H5MD layout and survive a killed writer."""

import h5py
import numpy as np
import pytest

from shearband import ShearBox
from shearband.dem import Simulation
from shearband.io import open_trajectory


@pytest.fixture(scope="module")
def run_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("traj") / "run.h5"
    sim = Simulation(ShearBox(128, area_fraction=0.25), seed=1, threads=1)
    eps2 = sim.box.eps**2
    sim.run(
        until_tau=30 * eps2,
        snapshot_taus=[0.0, 10 * eps2, 25 * eps2],
        samples=4,
        sample_every=7,
        path=path,
        progress=False,
    )
    return path, sim


def test_file_has_the_h5md_layout_and_parameters(run_file):
    path, sim = run_file
    with h5py.File(path, "r") as f:
        assert list(f["h5md"].attrs["version"]) == [1, 1]
        assert f["h5md/creator"].attrs["name"] == "shearband"
        assert "name" in f["h5md/author"].attrs
        box = f["particles/all/box"]
        assert box.attrs["dimension"] == 2
        assert [b.decode() if isinstance(b, bytes) else b for b in box.attrs["boundary"]] == [
            "periodic",
            "periodic",
        ]
        assert np.allclose(box["edges"][()], [sim.box.box_length, sim.box.box_length])
        assert f["particles/all/position/value"].shape == (12, 128, 2)
        assert f["particles/all/velocity/value"].dtype == np.float64
        assert f["particles/all/id/value"].dtype == np.int64
        assert f["particles/all/position/step"].dtype == np.int64
        for obs in ("tau", "lees_edwards_offset", "sample_group"):
            for ds in ("value", "step", "time"):
                assert f[f"observables/{obs}/{ds}"].shape == (12,)
        par = f["parameters"].attrs
        for key in [
            "n",
            "box_length",
            "area_fraction",
            "eps",
            "k_n",
            "eta_n",
            "mass",
            "restitution",
            "contact_time",
            "dt",
            "seed",
            "shear_velocity",
            "snapshot_taus",
            "samples",
            "sample_every",
            "initial",
            "shearband_version",
        ]:
            assert key in par
        assert par["shear_velocity"] == 2.0
        assert par["samples"] == 4
        assert par["sample_every"] == 7


def test_frames_are_sorted_by_id_grouped_and_timed(run_file):
    path, sim = run_file
    tr = open_trajectory(path)
    assert len(tr) == 12
    assert list(tr.sample_groups) == [0] * 4 + [1] * 4 + [2] * 4
    base = [int(round(t / sim.box.eps**2 / sim.dt)) for t in tr.parameters["snapshot_taus"]]
    assert list(tr.steps) == [b + 7 * k for b in base for k in range(4)]
    assert np.allclose(tr.times, tr.steps * sim.dt)
    assert np.allclose(tr.taus, sim.box.eps**2 * tr.times)
    assert np.allclose(tr.offsets, np.mod(2.0 * tr.times, sim.box.box_length))
    fr = tr[-1]
    assert np.array_equal(fr.ids, np.arange(128))
    assert np.all((fr.positions >= 0) & (fr.positions < sim.box.box_length))
    assert len(tr.group(1)) == 4
    # the run went on to until_tau after the last frame
    assert sim.step == int(round(30 / sim.dt)) > fr.step


def test_reader_copes_with_a_writer_killed_mid_frame(run_file, tmp_path):
    path, _ = run_file
    broken = tmp_path / "broken.h5"
    broken.write_bytes(path.read_bytes())
    with h5py.File(broken, "r+") as f:  # as if killed after writing positions of frame 12
        f["particles/all/velocity/value"].resize(11, axis=0)
        f["observables/tau/value"].resize(10, axis=0)
    tr = open_trajectory(broken)
    assert len(tr) == 10
    assert tr[-1].step == tr.steps[9]


def test_missing_file_is_a_clear_error(tmp_path):
    with pytest.raises(FileNotFoundError, match="does not exist"):
        open_trajectory(tmp_path / "none.h5")
