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
from shearband.dem import Simulation
from shearband.io import open_trajectory

ROOT = Path(__file__).resolve().parents[2]

SETUP = dict(n=512, area_fraction=0.35, seed=4, noise=0.2, reorder_every=700)
RUN = dict(
    until_t=600.0,
    snapshot_ts=[0.0, 100.0, 300.0, 590.0],
    samples=3,
    sample_every=50,
    observables_every=50,
)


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
    except Exception:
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

    # the trajectory grows under its partial name: the final name appears only at the end
    assert not traj.exists()
    (partial,) = tmp_path.glob(".killed.partial-*.h5")
    with open_trajectory(partial) as tr:  # the killed writer's file is readable
        assert 1 <= len(tr) < 12
        assert tr[0].positions.shape == (512, 2)
        assert len(tr.observable("temperature")) >= 1

    resumed = Simulation.resume(ckpt, progress=False)
    assert resumed.step == end_step
    assert traj.exists()
    assert not partial.exists()

    reference = _make()
    ref_path = reference.run(**RUN, path=tmp_path / "ref.h5", progress=False)
    a, b = resumed.frame(), reference.frame()
    assert np.array_equal(a.positions, b.positions)
    assert np.array_equal(a.velocities, b.velocities)

    with open_trajectory(traj) as ta, open_trajectory(ref_path) as tb:
        assert len(ta) == len(tb) == 12
        assert np.array_equal(ta.steps, tb.steps)
        assert np.array_equal(ta.sample_groups, tb.sample_groups)
        for k in range(len(ta)):
            assert np.array_equal(ta[k].positions, tb[k].positions)
            assert np.array_equal(ta[k].velocities, tb[k].velocities)
        oa, ob = ta.observable("temperature"), tb.observable("temperature")
        assert np.array_equal(oa.step, ob.step)
        assert len(oa) == end_step // 50 + 1
        assert np.array_equal(oa.value, ob.value)
        assert ta.run_id != tb.run_id


def test_split_run_is_bit_identical_to_one_call(tmp_path):
    a = _make()
    b = _make()
    a.advance(3000)
    for n in (1, 699, 700, 1, 1599):
        b.advance(n)
    sa, sb = a.frame(), b.frame()
    assert np.array_equal(sa.positions, sb.positions)
    assert np.array_equal(sa.velocities, sb.velocities)


def test_checkpoint_round_trip_restores_state_exactly(tmp_path):
    a = _make()
    a.advance(1234)
    p = a.save_checkpoint(tmp_path / "c.npz")
    b = Simulation.load_checkpoint(p)
    assert b.config == a.config
    a.advance(2000)
    b.advance(2000)
    assert np.array_equal(a.frame().positions, b.frame().positions)
    assert np.array_equal(a.frame().velocities, b.frame().velocities)
    assert [f.name for f in os.scandir(tmp_path)] == ["c.npz"]  # no temporary left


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
    assert np.array_equal(a.frame().positions, b.frame().positions)
    assert np.array_equal(a.frame().velocities, b.frame().velocities)
