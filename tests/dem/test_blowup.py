"""A blow-up stops the run with a clear error and leaves the checkpoint intact."""

import numpy as np
import pytest

from shearband import ShearBox
from shearband.dem import DEMBlowUpError, Simulation


def _sim():
    return Simulation(ShearBox(256, area_fraction=0.4), seed=2, threads=1, noise=0.1)


def test_overlap_blow_up_raises_and_keeps_last_checkpoint(tmp_path):
    sim = _sim()
    ckpt = tmp_path / "c.npz"
    sim.run(until_t=2.0, checkpoint_path=ckpt, progress=False)
    good = ckpt.read_bytes()
    # fire disk 0 at its nearest neighbour at 60 U/2: the overlap exceeds 0.25 d
    d = np.hypot(sim.x - sim.x[0], sim.y - sim.y[0])
    d[0] = np.inf
    j = int(np.argmin(d))
    e = np.array([sim.x[j] - sim.x[0], sim.y[j] - sim.y[0]]) / d[j]
    sim.vx[0], sim.vy[0] = 60 * e
    sim.state_changed()
    with pytest.raises(DEMBlowUpError, match=r"overlap of .* exceeds the bound"):
        sim.advance(200)
    assert ckpt.read_bytes() == good
    restored = Simulation.load_checkpoint(ckpt)
    assert restored.step == int(round(2.0 / sim.dt))
    assert restored.diagnostics()["max_overlap"] < 0.25
    with pytest.raises(DEMBlowUpError, match="blown up"):
        sim.run(until_t=5.0, checkpoint_path=ckpt, progress=False)
    assert ckpt.read_bytes() == good


def test_non_finite_state_is_detected_before_anything_is_written(tmp_path):
    sim = _sim()
    sim.vx[3] = np.nan
    sim.state_changed()
    ckpt = tmp_path / "c.npz"
    with pytest.raises(DEMBlowUpError, match="non-finite"):
        sim.run(until_t=1.0, checkpoint_path=ckpt, path=tmp_path / "t.h5", progress=False)
    assert not ckpt.exists()


def test_non_finite_velocity_during_the_run_is_detected():
    sim = _sim()
    sim.advance(10)
    sim.vx[5] = np.inf
    with pytest.raises(DEMBlowUpError, match="non-finite"):
        sim.advance(100)
