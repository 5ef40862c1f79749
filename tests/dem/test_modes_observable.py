"""The ``modes/layering`` observable: recorded sums equal the frames' sums; bits unchanged."""

import numpy as np

from shearband import ShearBox
from shearband.dem import Simulation
from shearband.dem.observables import LayeringModes, registered_observables
from shearband.io import open_trajectory
from shearband.modes import frame_mode_sums, read_mode_series


def _sim():
    return Simulation(
        ShearBox(300, area_fraction=0.25), seed=2, initial="seeded", seed_amplitude=0.3
    )


def test_layering_modes_is_registered_under_modes_layering():
    assert "modes/layering" in registered_observables()
    assert LayeringModes.modes == 16


def test_the_costly_mode_sums_are_recorded_only_when_named():
    from shearband.dem import commands
    from shearband.dem.observables import DEFAULT_OBSERVABLES_EVERY, default_observables

    assert "modes/layering" not in default_observables()
    assert set(default_observables()) == set(registered_observables()) - {"modes/layering"}
    assert commands.DEFAULT_OBSERVABLES_EVERY == DEFAULT_OBSERVABLES_EVERY


def test_the_bare_observables_flag_records_every_default_interval(tmp_path):
    from shearband.cli import main
    from shearband.dem.observables import DEFAULT_OBSERVABLES_EVERY, default_observables

    out = tmp_path / "d.h5"
    args = ["dem", "--n", "64", "--area-fraction", "0.2", "--until-tau", "0.02", "--out"]
    assert main([*args, str(out), "--observables-every", "--no-progress"]) == 0
    with open_trajectory(out) as tr:
        assert set(default_observables()) <= set(tr.observable_names)
        assert "modes/layering" not in tr.observable_names
        steps = tr.observable("temperature").step
        assert steps[1] - steps[0] == DEFAULT_OBSERVABLES_EVERY
    out2 = tmp_path / "m.h5"
    named = ["--observables-every", "50", "--observables", "modes/layering", "--no-progress"]
    assert main([*args, str(out2), *named]) == 0
    with open_trajectory(out2) as tr:
        assert "modes/layering" in tr.observable_names
        assert "temperature" not in tr.observable_names


def test_recorded_mode_sums_equal_the_sums_of_the_frames_at_the_same_steps(tmp_path):
    sim = _sim()
    ts = [k * 50 * sim.dt for k in range(6)]
    path = sim.run(
        snapshot_ts=ts, path=tmp_path / "t.h5", progress=False, observables_every=50,
        observables=["modes/layering"],
    )  # fmt: skip
    with open_trajectory(path) as tr:
        rec = tr.observable("modes/layering")
        assert rec.value.shape == (6, 16, 4)
        assert np.iscomplexobj(rec.value)
        for k in range(len(tr)):
            np.testing.assert_allclose(rec.value[k], frame_mode_sums(tr.frame(k), 16), atol=1e-14)
    a = read_mode_series(path, source="recorded")
    b = read_mode_series(path, modes=16, source="frames")
    np.testing.assert_allclose(a.values, b.values, atol=1e-14)
    np.testing.assert_allclose(a.time, b.time)


def test_recording_mode_sums_leaves_the_trajectory_bits_unchanged(tmp_path):
    ts = [0.0, 200 * _sim().dt]
    pa = _sim().run(snapshot_ts=ts, path=tmp_path / "a.h5", progress=False)
    pb = _sim().run(
        snapshot_ts=ts, path=tmp_path / "b.h5", progress=False, observables_every=7,
        observables=["modes/layering"],
    )  # fmt: skip
    with open_trajectory(pa) as ta, open_trajectory(pb) as tb:
        for k in range(2):
            np.testing.assert_array_equal(ta.frame(k).positions, tb.frame(k).positions)
            np.testing.assert_array_equal(ta.frame(k).velocities, tb.frame(k).velocities)
