"""Frame selection for the sample averages, and coarse graining a frame of a trajectory."""

from __future__ import annotations

import numpy as np
import pytest

from shearband.coarse import coarse_grain, open_trajectory, select_frames
from shearband.io import Frame, TrajectoryError


@pytest.fixture
def run_file(snapshot_file):
    return snapshot_file(0, 40, [0.5, 1.0], 4)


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


def test_selection_in_an_empty_trajectory_is_an_error(tmp_path, trajectory_writer, frame_maker):
    frames = frame_maker(np.random.default_rng(2), 10, 12.0, [0.5], 2)
    path = trajectory_writer(tmp_path / "empty.h5", 12.0, frames, truncate={"position": 0})
    with open_trajectory(path) as traj, pytest.raises(TrajectoryError, match="empty"):
        select_frames(traj, 0.5, 2)


def test_frame_and_arrays_give_the_same_fields(run_file):
    path, _ = run_file
    with open_trajectory(path) as traj:
        frame = traj.frame(3)
    assert frame.offset != 0.0
    a = coarse_grain(frame, grid=24)
    b = coarse_grain(
        frame.positions, frame.velocities, box_length=12.0, offset=frame.offset, grid=24
    )
    for fa, fb in zip(a, b, strict=True):
        np.testing.assert_array_equal(fa.data, fb.data)


def test_a_frame_carries_its_offset_so_it_cannot_be_given_twice(run_file):
    path, _ = run_file
    with open_trajectory(path) as traj:
        frame = traj.frame(3)
    with pytest.raises(TypeError, match="offset must not be given with a Frame"):
        coarse_grain(frame, offset=0.0, grid=24)
    with pytest.raises(TypeError, match="box_length, offset"):
        coarse_grain(frame, box_length=12.0, offset=1.0, grid=24)


def test_arrays_without_an_offset_are_refused_because_zero_would_be_wrong():
    rng = np.random.default_rng(5)
    pos = rng.uniform(0, 12.0, (30, 2))
    with pytest.raises(TypeError, match=r"offset .* is required"):
        coarse_grain(pos, box_length=12.0, fields="nu", grid=24)
    # the offset changes the fields of particles near the sheared boundary
    pos[0] = [6.0, 0.2]
    a = coarse_grain(Frame(pos, None, 12.0, offset=0.0), fields="nu", grid=24)
    b = coarse_grain(Frame(pos, None, 12.0, offset=5.0), fields="nu", grid=24)
    assert not np.allclose(a[0].data, b[0].data)
