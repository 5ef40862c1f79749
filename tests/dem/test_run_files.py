"""The files of a DEM run: partial trajectory, run identity, locks, damaged files, observables."""

from __future__ import annotations

import json

import numpy as np
import pytest

from shearband import ShearBox
from shearband.dem import (
    CheckpointError,
    ObservableBase,
    Simulation,
)
from shearband.dem.observables import default_observables
from shearband.io import ExclusiveLock, LockedError, TrajectoryError, open_trajectory


def _make(seed=4):
    return Simulation(ShearBox(256, area_fraction=0.3), seed=seed, noise=0.2, threads=1)


RUN = dict(until_t=20.0, snapshot_ts=[0.0, 5.0, 10.0, 15.0], samples=2, sample_every=20)


class _Stop(Exception):
    """Raised by the probe observable: an interruption at a chosen step."""


@pytest.fixture
def probe():
    """An observable that calls ``probe.hook(sim)`` at every row (unregistered afterwards)."""

    class Probe(ObservableBase):
        name = "test_probe"
        hook = staticmethod(lambda sim: None)

        def compute(self, sim):
            Probe.hook(sim)
            return 0.0

    yield Probe
    ObservableBase._registry.pop("test_probe")


def _interrupted_run(sim, probe, out, ckpt, at_step, **extra):
    """Run until ``at_step`` and stop there as if killed (checkpoints at every chunk)."""

    def hook(s):
        if s.step >= at_step:
            raise _Stop(f"stopped at {s.step}")

    probe.hook = staticmethod(hook)
    with pytest.raises(_Stop) as info:
        sim.run(
            **RUN,
            path=out,
            checkpoint_path=ckpt,
            checkpoint_every_s=0.0,
            progress=False,
            observables_every=10,
            observables=("temperature", "test_probe"),
            **extra,
        )
    probe.hook = staticmethod(lambda s: None)
    return info.value


def test_the_trajectory_grows_under_a_partial_name_and_is_renamed_at_the_end(tmp_path, probe):
    out = tmp_path / "run.h5"
    seen = []
    probe.hook = staticmethod(lambda s: seen.append((out.exists(), s.plan.partial_path)))
    sim = _make()
    assert sim.run(**RUN, path=out, progress=False, observables_every=100) == out
    assert seen
    assert not any(exists for exists, _ in seen)
    partial = seen[0][1]
    assert partial.endswith(".h5")
    assert "/.run.partial-" in partial
    assert out.exists()
    assert not list(tmp_path.glob(".run.partial-*"))
    with open_trajectory(out) as tr:
        assert len(tr) == 8
        assert tr.run_id == sim.plan.run_id
        assert list(tr.observable("test_probe").step) == list(range(0, sim.step + 1, 100))


def test_a_stopped_run_keeps_its_partial_trajectory_and_says_where(tmp_path, probe):
    out, ckpt = tmp_path / "run.h5", tmp_path / "run.npz"
    exc = _interrupted_run(_make(), probe, out, ckpt, at_step=3000)
    (partial,) = tmp_path.glob(".run.partial-*.h5")
    assert not out.exists()
    notes = " ".join(getattr(exc, "__notes__", []))
    assert str(partial) in notes
    assert f"--resume {ckpt}" in notes
    sim = Simulation.resume(ckpt, progress=False)
    assert out.exists()
    assert not partial.exists()
    ref = _make()
    ref.run(**RUN, path=tmp_path / "ref.h5", progress=False, observables_every=10)
    with open_trajectory(out) as a, open_trajectory(tmp_path / "ref.h5") as b:
        assert len(a) == len(b) == 8
        for k in range(8):
            assert np.array_equal(a[k].positions, b[k].positions)
        ta, tb = a.observable("temperature"), b.observable("temperature")
        assert np.array_equal(ta.step, tb.step)
        assert np.array_equal(ta.value, tb.value)
    assert np.array_equal(sim.frame().velocities, ref.frame().velocities)


def test_a_resume_refuses_a_trajectory_another_run_wrote_meanwhile(tmp_path, probe):
    # issue 11: kill a run with --checkpoint m.npz --out m.h5, run another with --out m.h5,
    # then resume m.npz: it used to append its frames to the other run's file (exit 0)
    from shearband.cli import main

    out, ckpt = tmp_path / "m.h5", tmp_path / "m.npz"
    _interrupted_run(_make(seed=4), probe, out, ckpt, at_step=3000)
    other = _make(seed=5)
    other.run(**RUN, path=out, progress=False)
    before = out.read_bytes()
    with pytest.raises(TrajectoryError, match=r"m.h5 was written after this run started"):
        Simulation.resume(ckpt, progress=False)
    assert main(["dem", "--resume", str(ckpt), "--no-progress"]) == 1
    assert out.read_bytes() == before
    with open_trajectory(out) as tr:
        assert tr.run_id == other.plan.run_id


def test_a_resume_refuses_a_partial_trajectory_of_another_run(tmp_path, probe):
    import shutil

    out, ckpt = tmp_path / "m.h5", tmp_path / "m.npz"
    _interrupted_run(_make(seed=4), probe, out, ckpt, at_step=3000)
    (mine,) = tmp_path.glob(".m.partial-*.h5")
    b = tmp_path / "b"
    _interrupted_run(_make(seed=5), probe, b / "m.h5", b / "m.npz", at_step=3000)
    (theirs,) = b.glob(".m.partial-*.h5")
    shutil.copyfile(theirs, mine)
    with pytest.raises(TrajectoryError, match="belongs to another run"):
        Simulation.resume(ckpt, progress=False)


def test_a_resume_whose_partial_trajectory_is_missing_is_a_clear_error(tmp_path, probe):
    out, ckpt = tmp_path / "t.h5", tmp_path / "t.npz"
    _interrupted_run(_make(), probe, out, ckpt, at_step=3000)
    for p in tmp_path.glob(".t.partial-*.h5"):
        p.unlink()
    with pytest.raises(FileNotFoundError, match=r"named by checkpoint .* is missing"):
        Simulation.resume(ckpt, progress=False)


def test_damaged_checkpoints_and_trajectories_are_one_clear_error(tmp_path, probe):
    out, ckpt = tmp_path / "t.h5", tmp_path / "t.npz"
    _interrupted_run(_make(), probe, out, ckpt, at_step=3000)
    data = ckpt.read_bytes()
    cut = tmp_path / "cut.npz"
    cut.write_bytes(data[: len(data) // 2])
    with pytest.raises(CheckpointError, match=r"cut.npz is damaged or not a shearband checkpoint"):
        Simulation.resume(cut, progress=False)
    (tmp_path / "junk.npz").write_bytes(b"PK\x03\x04 junk")
    with pytest.raises(CheckpointError, match=r"junk.npz is damaged"):
        Simulation.resume(tmp_path / "junk.npz", progress=False)
    np.savez(tmp_path / "other.npz", a=np.zeros(3))
    with pytest.raises(CheckpointError, match=r"other.npz is damaged .*config"):
        Simulation.load_checkpoint(tmp_path / "other.npz")
    with pytest.raises(FileNotFoundError, match="does not exist"):
        Simulation.resume(tmp_path / "none.npz", progress=False)
    (partial,) = tmp_path.glob(".t.partial-*.h5")
    raw = partial.read_bytes()
    partial.write_bytes(raw[: len(raw) // 3])
    with pytest.raises(TrajectoryError, match=r"cannot be reopened .*damaged or truncated"):
        Simulation.resume(ckpt, progress=False)


def test_a_second_process_on_the_same_output_or_checkpoint_is_refused(tmp_path):
    out, ckpt = tmp_path / "t.h5", tmp_path / "t.npz"
    with ExclusiveLock(out, "DEM trajectory"):  # noqa: SIM117
        with pytest.raises(LockedError, match=r"DEM trajectory .*t.h5 is in use .*pid \d+"):
            _make().run(**RUN, path=out, checkpoint_path=ckpt, progress=False)
    assert not ckpt.exists()
    with ExclusiveLock(ckpt, "DEM checkpoint"):  # noqa: SIM117
        with pytest.raises(LockedError, match="DEM checkpoint"):
            _make().run(until_t=1.0, checkpoint_path=ckpt, progress=False)


def test_output_and_checkpoint_must_differ(tmp_path):
    with pytest.raises(ValueError, match="path and checkpoint_path are the same file"):
        _make().run(until_t=1.0, path=tmp_path / "x", checkpoint_path=tmp_path / "x")


def test_observables_leave_the_trajectory_bit_identical(tmp_path):
    a, b = _make(), _make()
    a.run(**RUN, path=tmp_path / "a.h5", progress=False)
    b.run(**RUN, path=tmp_path / "b.h5", progress=False, observables_every=7)
    assert np.array_equal(a.frame().positions, b.frame().positions)
    with open_trajectory(tmp_path / "a.h5") as ta, open_trajectory(tmp_path / "b.h5") as tb:
        assert "temperature" not in ta.observable_names
        for k in range(len(ta)):
            assert np.array_equal(ta[k].velocities, tb[k].velocities)
        t = tb.observable("temperature")
        assert list(t.step) == list(range(0, b.step + 1, 7))
        np.testing.assert_allclose(t.time, t.step * b.dt, rtol=1e-15)
    assert tb.parameters["observables_every"] == 7
    # the default: every registered observable
    assert tb.parameters["observables"] == list(default_observables())


def test_temperature_is_half_the_mean_square_velocity_about_the_linear_profile():
    sim = _make()
    sim.advance(2500)  # sheared: disks have crossed the Lees-Edwards boundary
    f = sim.frame()
    L = sim.box.box_length
    V = f.velocities.copy()
    V[:, 0] -= 2.0 / L * (f.positions[:, 1] - L / 2)
    want = 0.5 * np.mean(np.sum(V**2, axis=1))
    from shearband.dem.observables import Temperature

    got = Temperature().compute(sim)
    assert got == pytest.approx(want, rel=1e-12)
    assert got == sim.diagnostics()["temperature"]
    # an image of a disk at y + L moves at +U: its V, hence the temperature, is the same
    y_img = f.positions[:, 1] + L
    V_img = f.velocities[:, 0] + 2.0 - 2.0 / L * (y_img - L / 2)
    np.testing.assert_allclose(V_img, V[:, 0], atol=1e-12)


def test_unknown_observables_are_refused_before_anything_runs(tmp_path):
    with pytest.raises(ValueError, match="unknown observable 'pressure'; valid names"):
        _make().run(
            until_t=1.0, path=tmp_path / "t.h5", observables_every=5, observables=["pressure"]
        )
    assert not list(tmp_path.iterdir())
    with pytest.raises(ValueError, match="path is required when observables are recorded"):
        _make().run(until_t=1.0, observables_every=5)


def test_checkpoints_of_shearband_0_2_still_load_and_resume(tmp_path):
    sim = _make()
    ckpt = tmp_path / "old.npz"
    sim.run(until_t=2.0, snapshot_ts=[0.0, 1.0], path=tmp_path / "old.h5", progress=False)
    sim.save_checkpoint(tmp_path / "new.npz")
    with np.load(tmp_path / "new.npz") as d:
        arrays = {k: d[k] for k in d.files if k != "config"}
        doc = json.loads(str(d["config"]))
    plan, prog = doc["plan"], doc["progress"]
    old = {
        "format": 1,
        "version": "0.2.0",
        **{k: v for k, v in doc["config"].items() if k != "corrector"},
        "step": doc["step"],
        "last_reorder": doc["last_reorder"],
        "plan": {
            **{k: plan[k] for k in ("end_step", "frame_steps", "frame_groups", "snapshot_taus")},
            **{k: plan[k] for k in ("samples", "sample_every", "path", "checkpoint_path")},
            "checkpoint_every_s": plan["checkpoint_every_s"],
            "frames_written": prog["frames_written"],
            "finished": True,
        },
    }
    np.savez(ckpt, **arrays, config=np.array(json.dumps(old)))
    back = Simulation.resume(ckpt, progress=False)
    assert back.step == sim.step
    assert back.corrector is False
    assert back.plan.run_id is None
    assert back.progress.finished
    assert np.array_equal(back.x, sim.x)
