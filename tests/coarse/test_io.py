"""Trajectory reading (H5MD layout, truncated files) and frame selection."""

from __future__ import annotations

import numpy as np
import pytest

from shearband.coarse import (
    H5MDTrajectory,
    Snapshot,
    coarse_grain,
    open_trajectory,
    register_reader,
    select_frames,
)
from shearband.coarse.fields import coarse_grain_snapshot


@pytest.fixture
def run_file(tmp_path, trajectory_writer, frame_maker):
    rng = np.random.default_rng(0)
    frames = frame_maker(rng, 40, 12.0, [0.5, 1.0], 4)
    path = trajectory_writer(
        tmp_path / "run.h5",
        12.0,
        frames,
        parameters={"snapshot_taus": np.array([0.5, 1.0]), "samples": 4},
    )
    return path, frames


def test_reader_returns_the_frames_written(run_file):
    path, frames = run_file
    with open_trajectory(path) as traj:
        assert isinstance(traj, H5MDTrajectory)
        assert traj.n_frames == 8 and traj.box_length == 12.0
        snap = traj.frame(5)
        np.testing.assert_array_equal(snap.positions, frames[5]["positions"])
        np.testing.assert_array_equal(snap.velocities, frames[5]["velocities"])
        assert snap.offset == frames[5]["offset"] and snap.sample_group == 1
        assert traj.parameters["samples"] == 4
        assert traj.frame(2, velocities=False).velocities is None


def test_truncated_file_uses_complete_frames_only(tmp_path, trajectory_writer, frame_maker):
    frames = frame_maker(np.random.default_rng(1), 30, 12.0, [0.5], 6)
    path = trajectory_writer(
        tmp_path / "killed.h5", 12.0, frames, truncate={"velocity": 5, "tau": 4, "offset": 5}
    )
    with open_trajectory(path) as traj:
        assert traj.n_frames == 4
        assert len(traj.taus) == 4
        with pytest.raises(ValueError, match="index"):
            traj.frame(4)


def test_frame_selection_by_snapshot_group(run_file):
    path, _ = run_file
    with open_trajectory(path) as traj:
        assert select_frames(traj, 1.0, 4) == [4, 5, 6, 7]
        assert len(select_frames(traj, 0.5, 2)) == 2
        assert select_frames(traj, 0.5, 10) == [0, 1, 2, 3]  # fewer available: warning
        with pytest.raises(ValueError, match="taus"):
            select_frames(traj, 7.0, 4)
        with pytest.raises(ValueError, match="samples"):
            select_frames(traj, 1.0, 0)


def test_snapshot_and_arrays_give_the_same_fields(run_file):
    path, _ = run_file
    with open_trajectory(path) as traj:
        snap = traj.frame(3)
    a = coarse_grain_snapshot(snap, grid=24)
    b = coarse_grain(snap.positions, snap.velocities, box_length=12.0, offset=snap.offset, grid=24)
    for fa, fb in zip(a, b, strict=True):
        np.testing.assert_array_equal(fa.data, fb.data)


def test_empty_trajectory_is_an_error(tmp_path, trajectory_writer, frame_maker):
    frames = frame_maker(np.random.default_rng(2), 10, 12.0, [0.5], 2)
    path = trajectory_writer(tmp_path / "empty.h5", 12.0, frames, truncate={"position": 0})
    with pytest.raises(ValueError, match="empty"):
        open_trajectory(path)


def test_unreadable_and_unknown_files_are_errors(tmp_path):
    bad = tmp_path / "bad.h5"
    bad.write_bytes(b"not hdf5")
    with pytest.raises(ValueError, match="not a readable HDF5"):
        open_trajectory(bad)
    with pytest.raises(ValueError, match="unknown format"):
        open_trajectory(tmp_path / "x.xyz")
    with pytest.raises(FileNotFoundError):
        open_trajectory(tmp_path / "missing.h5")


def test_registered_reader_is_used_for_its_suffix(tmp_path):
    class One:
        def __init__(self, path):
            self.path = path
            self.box_length = 10.0
            self.parameters = {}
            self.n_frames = 1
            self.taus = np.zeros(1)
            self.sample_groups = None

        def frame(self, index, velocities=True):
            return Snapshot(np.full((3, 2), 5.0), None, 10.0)

        def close(self):
            pass

    register_reader([".fake"], One)
    reader = open_trajectory(tmp_path / "a.fake")
    assert reader.frame(0).positions.shape == (3, 2)


def test_reads_files_of_the_dem_trajectory_writer(tmp_path):
    dem = pytest.importorskip("shearband.dem.trajectory")
    rng = np.random.default_rng(3)
    L, n = 12.0, 20
    path = tmp_path / "dem.h5"
    frames = []
    with dem.TrajectoryWriter(path, n, L, {"snapshot_taus": [0.5], "samples": 2}) as w:
        for k in range(2):
            pos, vel = rng.uniform(0, L, (n, 2)), rng.normal(size=(n, 2))
            w.append(10 * k, 0.1 * k, pos, vel, np.arange(n), 0.5, 0.2 * k, 0)
            frames.append((pos, vel))
    with open_trajectory(path) as traj:
        assert traj.n_frames == 2
        assert select_frames(traj, 0.5, 2) == [0, 1]
        snap = traj.frame(1)
        np.testing.assert_array_equal(snap.positions, frames[1][0])
        assert snap.offset == pytest.approx(0.2) and snap.step == 10
