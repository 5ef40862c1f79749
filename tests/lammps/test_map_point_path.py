"""The path of a stability-map point too large for one machine (docs/lammps.md): a scene's deck
from ``shearband export-lammps``, run by LAMMPS, its dump read back by ``shearband coarse``
and ``shearband modes``; here on a small box."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from shearband.lammps import lammps_available, parse_deck, read_dump, run_lammps

pytestmark = pytest.mark.skipif(not lammps_available(), reason="lammps not installed")

SCENE = """\
[scene]
name = "map-point-small"
description = "a stability-map point on a small box"
[dem]
n = 300
area_fraction = 0.4
seed = 4
initial = "seeded"
seed_amplitude = 0.2
until_tau = 0.02
[compare]
taus = [0.0, 0.01, 0.02]
samples = 1
"""


def test_scene_deck_runs_in_lammps_and_its_dump_goes_through_coarse_and_modes(tmp_path):
    import pde

    from shearband.cli import main

    scene = tmp_path / "point.toml"
    scene.write_text(SCENE)
    deck = tmp_path / "deck"
    assert main(["export-lammps", str(scene), "--out", str(deck), "--dump-every", "5"]) == 0
    got = parse_deck(deck / "in.shear")
    assert got["dump_every"] == 5
    out = run_lammps(deck / "in.shear")
    assert out["step"] == got["n_steps"] > 1000
    dump = deck / "dump.lammpstrj"
    frames = read_dump(dump, got["tilt_lead"])  # as shearband.io.open_trajectory reads it
    assert len(frames) == got["n_steps"] // 5 + 1
    L = frames[0].box_length
    for f in frames:  # shearband's conventions: in the box, the Lees-Edwards offset of the step
        assert (f.positions >= 0).all()
        assert (f.positions < L).all()
        assert f.offset == pytest.approx((2.0 * f.step * got["dt"]) % L, abs=1e-9)

    fields = tmp_path / "fields.h5"
    argv = ["coarse", str(dump), "--taus", "0.01,0.02", "--samples", "1", "--grid", "32"]
    assert main([*argv, "--out", str(fields), "--no-progress"]) == 0
    storage = pde.FileStorage(fields, write_mode="readonly")
    assert len(storage) == 2
    nu0 = 300 * math.pi / 4 / L**2
    for collection in storage:
        nu = collection[0].data  # the area fraction; the grid normalisation keeps the mass
        assert nu.mean() == pytest.approx(nu0, rel=1e-9)
        assert np.isfinite(collection[3].data).all()
        assert (collection[3].data > 0).all()

    modes = tmp_path / "modes.json"
    argv = ["modes", str(dump), "--out", str(modes), "--modes", "2"]
    assert main([*argv, "--restitution", "0.9053844735147347"]) == 0
    doc = json.loads(modes.read_text())
    assert len(doc["trajectories"]) == 1
    records = doc["records"]
    assert {r["mode"] for r in records} == {1, 2}
    for r in records:  # the box and law the dump and the deck carry, a finite rate with error
        assert r["box_length"] == pytest.approx(L, rel=1e-12)
        assert r["area_fraction"] == pytest.approx(0.4, rel=1e-12)
        assert math.isfinite(r["rate_re"])
        assert r["rate_re_err"] > 0
