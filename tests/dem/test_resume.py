"""A run killed with SIGKILL and resumed ends bit-identically; its trajectory stays readable."""

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

from shearband import ShearBox
from shearband.dem import Simulation, read_trajectory

ROOT = Path(__file__).resolve().parents[2]

SETUP = dict(n=512, area_fraction=0.35, seed=4, noise=0.2, reorder_every=700)
RUN = dict(until_t=600.0, snapshot_ts=[0.0, 100.0, 300.0, 590.0], samples=3, sample_every=50)


def _make():
    return Simulation(
        ShearBox(SETUP["n"], area_fraction=SETUP["area_fraction"]),
        seed=SETUP["seed"],
        noise=SETUP["noise"],
        threads=1,
        reorder_every=SETUP["reorder_every"],
    )


SCRIPT = textwrap.dedent(
    """
    import sys
    sys.path.insert(0, {root!r})
    from shearband import ShearBox
    from shearband.dem import Simulation
    sim = Simulation(ShearBox({n}, area_fraction={area_fraction}), seed={seed}, noise={noise},
                     threads=1, reorder_every={reorder_every})
    sim.run(**{run!r}, path={path!r}, checkpoint_path={ckpt!r}, checkpoint_every_s=0.0,
            progress=False)
    """
)


def _checkpoint_step(path: Path) -> int:
    try:
        with np.load(path) as d:
            return int(json.loads(str(d["config"]))["step"])
    except Exception:  # noqa: BLE001 - being replaced or not yet written
        return -1


def test_sigkill_and_resume_equals_uninterrupted_run(tmp_path):
    traj = tmp_path / "killed.h5"
    ckpt = tmp_path / "killed.npz"
    script = SCRIPT.format(root=str(ROOT), **SETUP, run=RUN, path=str(traj), ckpt=str(ckpt))
    proc = subprocess.Popen([sys.executable, "-c", script])
    end_step = int(round(RUN["until_t"] / _make().dt))
    deadline = time.monotonic() + 120
    killed_at = -1
    try:
        while time.monotonic() < deadline and proc.poll() is None:
            step = _checkpoint_step(ckpt)
            if step > 0.3 * end_step:
                proc.send_signal(signal.SIGKILL)
                killed_at = step
                break
            time.sleep(0.02)
    finally:
        if proc.poll() is None and killed_at < 0:
            proc.kill()
        proc.wait()
    if killed_at < 0:
        pytest.fail("the subprocess finished before it could be killed mid-way")
    assert proc.returncode == -signal.SIGKILL

    # the killed writer's file is readable and holds the frames written so far
    partial = read_trajectory(traj)
    assert 1 <= len(partial) < 12
    assert partial[0].position.shape == (512, 2)

    resumed = Simulation.resume(ckpt, progress=False)
    assert resumed.step == end_step

    reference = _make()
    ref_path = reference.run(**RUN, path=tmp_path / "ref.h5", progress=False)
    a, b = resumed.state(), reference.state()
    assert np.max(np.abs(a["position"] - b["position"])) <= 1e-12
    assert np.max(np.abs(a["velocity"] - b["velocity"])) <= 1e-12

    ta, tb = read_trajectory(traj), read_trajectory(ref_path)
    assert len(ta) == len(tb) == 12
    assert np.array_equal(ta.steps, tb.steps)
    assert np.array_equal(ta.sample_groups, tb.sample_groups)
    for k in range(len(ta)):
        assert np.max(np.abs(ta[k].position - tb[k].position)) <= 1e-12
        assert np.max(np.abs(ta[k].velocity - tb[k].velocity)) <= 1e-12


def test_split_run_is_bit_identical_to_one_call(tmp_path):
    a = _make()
    b = _make()
    a.advance(3000)
    for n in (1, 699, 700, 1, 1599):
        b.advance(n)
    sa, sb = a.state(), b.state()
    assert np.array_equal(sa["position"], sb["position"])
    assert np.array_equal(sa["velocity"], sb["velocity"])


def test_checkpoint_round_trip_restores_state_exactly(tmp_path):
    a = _make()
    a.advance(1234)
    p = a.save_checkpoint(tmp_path / "c.npz")
    b = Simulation.load_checkpoint(p)
    a.advance(2000)
    b.advance(2000)
    assert np.array_equal(a.state()["position"], b.state()["position"])
    assert not any(f.name.startswith("c.npz.tmp") for f in os.scandir(tmp_path))


def test_two_threads_give_the_same_bits_as_one():
    import numba

    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("needs 2 numba threads")
    a = _make()
    b = Simulation(
        ShearBox(SETUP["n"], area_fraction=SETUP["area_fraction"]),
        seed=SETUP["seed"],
        noise=SETUP["noise"],
        threads=2,
        reorder_every=SETUP["reorder_every"],
    )
    a.advance(150)
    b.advance(150)
    assert np.array_equal(a.state()["position"], b.state()["position"])
    assert np.array_equal(a.state()["velocity"], b.state()["velocity"])


def test_reopened_writer_drops_a_partial_frame_written_after_the_checkpoint(tmp_path):
    import h5py

    from shearband.dem.trajectory import TrajectoryWriter

    sim = _make()
    traj = tmp_path / "k.h5"
    sim.run(until_t=30.0, snapshot_ts=[0.0, 10.0, 20.0], path=traj, progress=False)
    first = read_trajectory(traj)[0].position
    with h5py.File(traj, "r+") as f:  # as if killed while appending frame 1
        for g in ("particles/all/position", "particles/all/velocity", "particles/all/id"):
            for ds in ("value", "step", "time"):
                f[f"{g}/{ds}"].resize(2, axis=0)
        for g in ("observables/tau", "observables/lees_edwards_offset"):
            for ds in ("value", "step", "time"):
                f[f"{g}/{ds}"].resize(1, axis=0)
    assert len(read_trajectory(traj)) == 1  # the reader sees the last complete frame
    w = TrajectoryWriter(traj, 512, sim.box.L, {}, append_frames=1)  # what resume does
    w.close()
    with h5py.File(traj, "r") as f:
        assert f["particles/all/position/value"].shape[0] == 1
        assert f["observables/sample_group/value"].shape[0] == 1
    assert np.array_equal(read_trajectory(traj)[0].position, first)


def test_resume_with_missing_trajectory_is_a_clear_error(tmp_path):
    sim = _make()
    ckpt = tmp_path / "c.npz"
    sim.run(
        until_t=5.0,
        snapshot_ts=[0.0, 4.0],
        path=tmp_path / "t.h5",
        progress=False,
        checkpoint_path=ckpt,
        checkpoint_every_s=0.0,
    )
    # pretend the run was killed after the first frame: reopen the plan as unfinished
    s = Simulation.load_checkpoint(ckpt)
    s._plan["finished"] = False
    s._plan["frames_written"] = 1
    s.save_checkpoint(ckpt)
    (tmp_path / "t.h5").unlink()
    with pytest.raises(FileNotFoundError, match="is missing"):
        Simulation.resume(ckpt, progress=False)
