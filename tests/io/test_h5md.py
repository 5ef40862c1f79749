"""The H5MD trajectory writer and reader: frames, observables time series, killed writers."""

from __future__ import annotations

import h5py
import numpy as np
import pytest

from shearband.io import (
    Frame,
    FrameNotFoundError,
    H5MDReader,
    H5MDWriter,
    TrajectoryError,
    open_trajectory,
)

L = 12.0


def _frame(rng, n=20, step=0, group=0):
    return Frame(
        positions=rng.uniform(0, L, (n, 2)),
        velocities=rng.normal(size=(n, 2)),
        box_length=L,
        offset=(0.01 * step) % L,
        tau=1e-4 * step,
        time=0.1 * step,
        step=step,
        sample_group=group,
    )


@pytest.fixture
def frames():
    rng = np.random.default_rng(1)
    return [_frame(rng, step=10 * k, group=k // 2) for k in range(5)]


def _write(path, frames, **kw):
    with H5MDWriter(path, frames[0].n, L, {"snapshot_taus": [0.0, 1.0], "samples": 2}, **kw) as w:
        for f in frames:
            w.append_frame(f)
    return path


def test_frames_round_trip_bit_for_bit_with_their_times_and_offsets(tmp_path, frames):
    path = _write(tmp_path / "t.h5", frames)
    with open_trajectory(path) as tr:
        assert isinstance(tr, H5MDReader)
        assert len(tr) == 5
        assert tr.n == 20
        assert tr.box_length == L
        for k, f in enumerate(frames):
            g = tr[k]
            np.testing.assert_array_equal(g.positions, f.positions)
            np.testing.assert_array_equal(g.velocities, f.velocities)
            np.testing.assert_array_equal(g.ids, np.arange(20))
            assert (g.step, g.time, g.tau, g.offset, g.sample_group) == (
                f.step,
                f.time,
                f.tau,
                f.offset,
                f.sample_group,
            )
        assert list(tr.sample_groups) == [0, 0, 1, 1, 2]
        assert [fr.step for fr in tr.group(1)] == [20, 30]
        assert all(fr.velocities is None for fr in tr.group(1, velocities=False))
        assert tr.frame(2, velocities=False).velocities is None
        assert tr.parameters["samples"] == 2
        assert tr.parameters["snapshot_taus"] == [0.0, 1.0]
        assert tr.run_id is not None
        assert len(tr.run_id) == 32


def test_observables_are_time_series_of_any_shape_at_their_own_interval(tmp_path, frames):
    path = tmp_path / "obs.h5"
    with H5MDWriter(path, 20, L) as w:
        w.append_frame(frames[0])
        for step in range(0, 50, 5):
            w.append_observable("temperature", 0.01 * step, step, 0.1 * step)
            if step % 10 == 0:
                modes = np.array([1 + 2j, step * 1j, -1.0])
                w.append_observable("modes/nu", modes, step, 0.1 * step)
        assert w.observable_rows == {"temperature": 10, "modes/nu": 5}
        on_disk = w._file["observables/temperature/value"]
        assert on_disk.shape == (0,)  # buffered until the writer flushes
        w.flush()
        assert on_disk.shape == (10,)
    with open_trajectory(path) as tr:
        assert {"temperature", "modes/nu", "tau"} <= set(tr.observable_names)
        t = tr.observable("temperature")
        assert len(t) == 10
        assert list(t.step) == list(range(0, 50, 5))
        np.testing.assert_allclose(t.time, 0.1 * t.step)
        np.testing.assert_array_equal(t.value, 0.01 * np.arange(0, 50, 5))
        m = tr.observable("modes/nu")
        assert m.value.shape == (5, 3)
        assert np.iscomplexobj(m.value)
        assert m.value[2, 1] == 20j
        with pytest.raises(TrajectoryError, match="no observable 'pressure'"):
            tr.observable("pressure")


@pytest.mark.parametrize("name", ["tau", "sample_group", "bad name", "/x", "a//b", ""])
def test_observable_names_are_checked(tmp_path, name):
    with H5MDWriter(tmp_path / "n.h5", 3, L) as w, pytest.raises(ValueError, match="series"):
        w.append_observable(name, 1.0, 0, 0.0)


def test_the_reader_opens_its_file_once(tmp_path, frames, monkeypatch):
    path = _write(tmp_path / "t.h5", frames)
    opened = []
    real = h5py.File

    def counting(*args, **kwargs):
        opened.append(args[0])
        return real(*args, **kwargs)

    monkeypatch.setattr(h5py, "File", counting)
    with open_trajectory(path) as tr:
        for f in tr:
            assert f.n == 20
        tr.frame(-1)
    assert len(opened) == 1


def test_a_missing_frame_is_one_error_type_that_is_a_value_and_an_index_error(tmp_path, frames):
    path = _write(tmp_path / "t.h5", frames)
    with open_trajectory(path) as tr:
        for bad in (5, -6, 100):
            with pytest.raises(FrameNotFoundError, match=r"outside the valid range \[-5, 5\)"):
                tr.frame(bad)
        assert issubclass(FrameNotFoundError, ValueError)
        assert issubclass(FrameNotFoundError, IndexError)
        assert tr[-1].step == 40


def test_a_writer_killed_mid_frame_leaves_its_complete_frames_readable(tmp_path, frames):
    path = _write(tmp_path / "t.h5", frames)
    with h5py.File(path, "r+") as f:  # as if killed after the positions of frame 4
        f["particles/all/velocity/value"].resize(4, axis=0)
        f["observables/tau/value"].resize(3, axis=0)
    with open_trajectory(path) as tr:
        assert len(tr) == 3
        assert len(tr.taus) == 3
        with pytest.raises(FrameNotFoundError):
            tr.frame(3)


def test_a_damaged_file_is_one_clear_error(tmp_path, frames):
    path = _write(tmp_path / "t.h5", frames)
    data = path.read_bytes()
    cut = tmp_path / "cut.h5"
    cut.write_bytes(data[: len(data) // 2])
    with pytest.raises(TrajectoryError, match=r"cut.h5 is not a readable HDF5 file"):
        open_trajectory(cut)
    junk = tmp_path / "junk.h5"
    junk.write_bytes(b"not hdf5")
    with pytest.raises(TrajectoryError, match="damaged or truncated"):
        open_trajectory(junk)
    with h5py.File(tmp_path / "other.h5", "w") as f:
        f["x"] = 1
    with pytest.raises(TrajectoryError, match="lacks the H5MD group"):
        open_trajectory(tmp_path / "other.h5")
    with pytest.raises(TrajectoryError, match="cannot be reopened"):
        H5MDWriter.reopen(cut, run_id=None, frames=0)


def test_reopen_cuts_back_to_the_counts_and_refuses_another_run(tmp_path, frames):
    path = tmp_path / "t.h5"
    with H5MDWriter(path, 20, L, run_id="run-a") as w:
        for f in frames:
            w.append_frame(f)
        for s in range(7):
            w.append_observable("temperature", float(s), s, 0.0)
    with pytest.raises(TrajectoryError, match=r"belongs to another run .*run-a.*expects run-b"):
        H5MDWriter.reopen(path, run_id="run-b", frames=3)
    with pytest.raises(TrajectoryError, match="fewer than the 6"):
        H5MDWriter.reopen(path, run_id="run-a", frames=6)
    with pytest.raises(TrajectoryError, match="lacks the time series pressure"):
        H5MDWriter.reopen(path, run_id="run-a", frames=3, observables={"pressure": 1})
    with H5MDWriter.reopen(path, run_id="run-a", frames=3, observables={"temperature": 4}) as w:
        assert w.n_frames == 3
        assert w.observable_rows == {"temperature": 4}
        w.append_frame(frames[4])
        w.append_observable("temperature", 99.0, 9, 0.0)
    with open_trajectory(path) as tr:
        assert [f.step for f in tr] == [0, 10, 20, 40]
        assert list(tr.observable("temperature").value) == [0.0, 1.0, 2.0, 3.0, 99.0]
        assert tr.run_id == "run-a"


def test_frames_check_their_shapes():
    with pytest.raises(ValueError, match=r"positions must have shape \(N, 2\)"):
        Frame(np.zeros((3, 3)), None, L)
    with pytest.raises(ValueError, match="velocities must have shape"):
        Frame(np.zeros((3, 2)), np.zeros((2, 2)), L)
    with pytest.raises(ValueError, match="ids must have shape"):
        Frame(np.zeros((3, 2)), None, L, ids=np.arange(4))
    f = Frame(np.ones((3, 2)), np.zeros((3, 2)), L)
    assert list(f.id) == [0, 1, 2]


# --------------------------------------------------------------------------------------
# metadata other tools look for: the Lees-Edwards boundary, units, the paper's U units
# --------------------------------------------------------------------------------------
_DEM_PARAMETERS = {"k_n": 2000.0, "eta_n": 2.0, "shear_velocity": 2.0, "dt": 0.0025, "n": 20}


def test_the_file_says_lees_edwards_where_h5md_tools_look(tmp_path, frames):
    path = _write_with(tmp_path / "t.h5", frames, _DEM_PARAMETERS)
    with h5py.File(path) as f:
        box = f["particles/all/box"]
        # H5MD allows only "periodic" or "none" per dimension; the shear is said beside it
        assert [b.decode() if isinstance(b, bytes) else b for b in box.attrs["boundary"]] == [
            "periodic",
            "periodic",
        ]
        le = f[box.attrs["lees_edwards"]]
        assert le.name == "/particles/all/lees_edwards"
        assert int(le["direction"][()]) == 0
        assert int(le["normal"][()]) == 1
        assert le.attrs["shear_velocity"] == 2.0
        assert le.attrs["shear_rate"] == 2.0 / L
        # ESPResSo's layout: particles/<group>/lees_edwards/offset/{value,step,time}
        np.testing.assert_array_equal(le["offset/value"][:], [fr.offset for fr in frames])
        assert le["offset"] == f["observables/lees_edwards_offset"]  # one object, two names
        np.testing.assert_array_equal(le["offset/step"][:], [fr.step for fr in frames])
    with open_trajectory(path) as tr:
        assert tr.lees_edwards["shear_rate"] == 2.0 / L
        assert tr.lees_edwards["normal"] == 1


def test_datasets_carry_h5md_unit_attributes(tmp_path, frames):
    path = _write_with(tmp_path / "t.h5", frames, _DEM_PARAMETERS)
    with h5py.File(path) as f:
        units = {
            "particles/all/position/value": "d",
            "particles/all/velocity/value": "0.5 U",
            "particles/all/position/time": "2 d U-1",
            "particles/all/box/edges": "d",
            "observables/lees_edwards_offset/value": "d",
            "observables/tau/time": "2 d U-1",
        }
        for name, unit in units.items():
            assert f[name].attrs["unit"] == unit, name
        assert "unit" not in f["observables/tau/value"].attrs  # tau is dimensionless
        assert "U: relative speed" in f["h5md"].attrs["unit_symbols"]


def test_the_contact_law_is_stored_in_the_units_the_docs_quote_too(tmp_path, frames):
    path = _write_with(tmp_path / "t.h5", frames, _DEM_PARAMETERS)
    with open_trajectory(path) as tr:
        p = tr.parameters
        assert p["k_n"] == 2000.0
        assert p["k_n_U_units"] == 500.0
        assert p["eta_n"] == 2.0
        assert p["eta_n_U_units"] == 1.0
        assert tr.parameter_units["k_n"] == "0.25 m U2 d-2"
        assert tr.parameter_units["k_n_U_units"] == "m U2 d-2"
        assert tr.parameter_units["dt"] == "2 d U-1"
        assert "n" not in tr.parameter_units


def test_files_without_the_new_metadata_still_read(tmp_path, frames):
    """A file of the earlier layout: no lees_edwards group, no units, no U-unit parameters."""
    path = _write_with(tmp_path / "old.h5", frames, _DEM_PARAMETERS)
    with h5py.File(path, "r+") as f:
        del f["particles/all/lees_edwards"]
        del f["parameters/units"]
        for name in ("k_n_U_units", "eta_n_U_units"):
            del f["parameters"].attrs[name]
        del f["particles/all/box"].attrs["lees_edwards"]

        def strip(name, obj):
            if "unit" in obj.attrs:
                del obj.attrs["unit"]

        f.visititems(strip)
    with open_trajectory(path) as tr:
        assert len(tr) == 5
        assert tr.lees_edwards is None
        assert tr.parameter_units == {}
        np.testing.assert_array_equal(tr.offsets, [fr.offset for fr in frames])
        np.testing.assert_array_equal(tr[3].positions, frames[3].positions)
        assert tr.parameters["k_n"] == 2000.0
        assert "k_n_U_units" not in tr.parameters


def _write_with(path, frames, parameters):
    with H5MDWriter(path, frames[0].n, L, parameters) as w:
        for f in frames:
            w.append_frame(f)
    return path
