"""The reader registry: one open_trajectory for every format, readers by class attribute."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from shearband.io import (
    Frame,
    TrajectoryError,
    TrajectoryReader,
    open_trajectory,
    register_reader,
)
from shearband.io.trajectory import reader_for


def test_a_reader_subclass_is_registered_by_its_suffixes(tmp_path):
    class OneFrame(TrajectoryReader):
        suffixes = (".onefr",)

        def __init__(self, path):
            self.path = path
            self.box_length = 10.0
            self.parameters = {}

        @property
        def n_frames(self):
            return 1

        def _read_frame(self, index, velocities):
            return Frame(np.full((3, 2), 5.0), None, 10.0, offset=1.5)

    (tmp_path / "a.onefr").write_text("x")
    with open_trajectory(tmp_path / "A.ONEFR".lower()) as r:
        assert isinstance(r, OneFrame)
        assert r.frame(0).offset == 1.5
        assert r.n == 3
        assert list(r.offsets) == [1.5]
        assert r.sample_groups is None
        assert r.observable_names == ()
        with pytest.raises(TrajectoryError, match="no sample groups"):
            r.group(0)


def test_a_factory_can_be_registered_for_a_suffix(tmp_path):
    calls = []
    register_reader([".viafn"], lambda p: calls.append(p) or "reader")
    (tmp_path / "b.viafn").write_text("x")
    assert open_trajectory(tmp_path / "b.viafn") == "reader"
    assert len(calls) == 1


def test_unknown_and_missing_files_are_clear_errors(tmp_path):
    with pytest.raises(TrajectoryError, match=r"unknown format '\.xyz'; known suffixes .*\.h5"):
        open_trajectory(tmp_path / "x.xyz")
    with pytest.raises(FileNotFoundError, match=r"missing.h5 does not exist"):
        open_trajectory(tmp_path / "missing.h5")


def test_lammps_dumps_are_read_by_the_lammps_package_loaded_on_first_use():
    from shearband.lammps.dump import LammpsDumpTrajectory

    assert reader_for("run/dump.lammpstrj") is LammpsDumpTrajectory
    assert reader_for("x.dump") is LammpsDumpTrajectory


def test_the_io_layer_imports_no_package_above_it():
    code = (
        "import sys, shearband.io, shearband.io.h5md; "
        "bad = [m for m in sys.modules if m.startswith("
        "('shearband.dem', 'shearband.coarse', 'shearband.lammps', 'shearband.scenes'))]; "
        "print(bad); sys.exit(1 if bad else 0)"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
