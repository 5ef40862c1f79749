"""The reliability audit: everything a user can type fails with one line, never a traceback.

Each case is a command line that must be refused.  The harness runs it through
:func:`shearband.cli.main` and asserts: a non-zero exit status, exactly one line on stderr that
names the argument or file at fault (``expect``, a regular expression), no traceback, and no
pre-existing file in the working directory changed.  The cases are grouped by the package that
owns them; each group's own test module may add set-up (files to refuse, hostile inputs).
"""

from __future__ import annotations

import hashlib
import re
from pathlib import Path

import pytest

from shearband.cli import main


def _snapshot(root: Path) -> dict[str, str]:
    return {
        str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(root.rglob("*"))
        if p.is_file()
    }


def refused(argv: list[str], expect: str, cwd: Path, capsys, monkeypatch) -> str:
    """Run ``argv`` in ``cwd``; assert the audit's four points; return the stderr line."""
    monkeypatch.chdir(cwd)
    before = _snapshot(cwd)
    capsys.readouterr()
    rc = main(argv)
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert rc != 0, f"{argv}: exit status 0"
    assert "Traceback" not in err, err
    assert len(lines) == 1, f"{argv}: stderr is not one line:\n{err}"
    assert re.search(expect, lines[0]), f"{argv}: {lines[0]!r} does not match {expect!r}"
    after = _snapshot(cwd)
    changed = {k for k in before if before[k] != after.get(k)}
    assert not changed, f"{argv} changed or removed pre-existing files {sorted(changed)}"
    return lines[0]


# --------------------------------------------------------------------------------------
# group: dem, coarse, lammps (trajectory I/O)   -- cases: (argv, expect)
# --------------------------------------------------------------------------------------
_DEM = ["dem", "--area-fraction", "0.2", "--n", "64", "--until-tau", "0.001", "--no-progress"]
DEM_CASES: list[tuple[list[str], str]] = [
    (
        ["dem", "--n", "64", "--area-fraction", "0.2", "--until-tau", "0.01", "--out", "o.h5"]
        + ["--observables", "temperature"],
        r"--observables needs --observables-every STEPS",
    ),
    (
        ["dem", "--n", "64", "--area-fraction", "0.2", "--until-tau", "0.01", "--out", "o.h5"]
        + ["--observables-every", "10", "--observables", "bogus"],
        r"unknown observable 'bogus'; valid names are",
    ),
    # a blow-up is one line naming the step, the bound and where the partial output is
    (
        ["dem", "--n", "1024", "--area-fraction", "0.3", "--until-tau", "0.01", "--noise", "1000"]
        + ["--out", "blow.h5", "--no-progress"],
        r"DEM blow-up at step \d+ .*partial trajectory is kept in .*\.blow\.partial-",
    ),
    ([*_DEM, "--out", "existing.txt"], r"--out existing.txt exists; pass --force"),
    ([*_DEM, "--out", "x.h5", "--checkpoint", "existing.txt"], r"--checkpoint existing.txt exists"),
    (
        [*_DEM, "--out", "same.h5", "--checkpoint", "same.h5"],
        r"--checkpoint same.h5 is the same file as --out",
    ),
    (
        [*_DEM, "--out", "same.h5", "--checkpoint", "./same.h5", "--force"],
        r"--checkpoint ./same.h5 is the same file as --out",
    ),
    (["dem", "--n", "64", "--until-tau", "1", "--out", "x.h5"], "give --area-fraction"),
    (["dem", "--area-fraction", "0.2", "--n", "64", "--out", "x.h5"], "give --until-tau"),
    ([*_DEM[:-1]], r"--out is required"),
    ([*_DEM, "--out", "x.h5", "--dt", "1.0"], r"dt = 1.0 is outside the valid range"),
    ([*_DEM, "--out", "x.h5", "--observables-every", "-1"], r"--observables-every -1 is outside"),
    ([*_DEM, "--out", "x.h5", "--samples", "0"], r"samples = 0 is outside"),
    (["dem", "--resume", "missing.npz"], r"checkpoint missing.npz does not exist"),
    (["dem", "--resume", "fake.h5"], r"fake.h5 is damaged or not a shearband checkpoint"),
    (["dem", "--resume", "not_json.json"], r"not_json.json is damaged or not a shearband"),
    (["dem", "--resume", "c.npz", "--out", "x.h5"], r"--out cannot be given with --resume"),
    # coarse
    (["coarse", "fake.h5", "--out", "fake.h5"], r"--out fake.h5 is also an input"),
    (["coarse", "fake.h5", "--out", "./fake.h5", "--force"], r"--out fake.h5 is also an input"),
    (["coarse", "fake.h5", "--out", "existing.txt"], r"--out existing.txt exists; pass --force"),
    (["coarse", "fake.h5", "--out", "o.h5", "--profiles", "fake.h5"], r"--profiles fake.h5 is"),
    (["coarse", "fake.h5", "--out", "o.h5", "--grid", "0"], r"--grid 0 is outside the valid range"),
    (
        ["coarse", "fake.h5", "--out", "o.h5", "--grid", "100000"],
        r"--grid = 100000x100000 needs about .* GiB, over the memory budget",
    ),
    (["coarse", "fake.h5", "--out", "o.h5"], r"fake.h5 is not a readable HDF5 file"),
    (["coarse", "missing.h5", "--out", "o.h5"], r"trajectory missing.h5 does not exist"),
    (["coarse", "t.xyz", "--out", "o.h5"], r"t.xyz: unknown format '.xyz'"),
    (["coarse", "fake.h5", "--out", "o.h5", "--fields", "rho"], r"unknown field 'rho'"),
    # export-lammps
    (["export-lammps", "quick", "--out", "existing.txt"], r"give a directory or a path ending"),
    (["export-lammps", "quick", "--dump-every", "-1"], r"--dump-every -1 is outside"),
]

# --------------------------------------------------------------------------------------
# group: tdgl, theory (coefficients, solver)
# --------------------------------------------------------------------------------------
_TDGL = ["tdgl", "--coeffs", "missing.json", "--out", "a.h5", "--no-progress"]
TDGL_CASES: list[tuple[list[str], str]] = [
    # the coefficient file (read after every command-line check)
    (["tdgl", "--coeffs", "fake.h5", "--out", "a.h5"], r"--coeffs file fake\.h5 is not valid JSON"),
    (["tdgl", "--coeffs", "not_json.json", "--out", "a.h5"], r"not_json\.json is not valid JSON"),
    (["tdgl", "--coeffs", "missing.json", "--out", "a.h5"], r"missing\.json does not exist"),
    (["tdgl", "--coeffs", "existing.txt", "--out", "a.h5"], r"existing\.txt is not valid JSON"),
    # numbers out of range (issue 11 section 6: --until inf was an OverflowError, --interval
    # nan named no argument)
    ([*_TDGL, "--until", "inf"], r"--until inf is outside the valid range \(0, inf\)"),
    ([*_TDGL, "--until", "nan"], r"--until nan is outside"),
    ([*_TDGL, "--until", "0"], r"--until 0\.0 is outside"),
    ([*_TDGL, "--interval", "nan"], r"--interval nan is outside the valid range"),
    ([*_TDGL, "--interval", "-1"], r"--interval -1\.0 is outside"),
    ([*_TDGL, "--dt", "inf"], r"--dt inf is outside"),
    ([*_TDGL, "--dt", "0"], r"--dt 0\.0 is outside"),
    ([*_TDGL, "--length", "nan"], r"--length nan is outside"),
    ([*_TDGL, "--amplitude", "0"], r"--amplitude 0\.0 is outside"),
    ([*_TDGL, "--tolerance", "nan"], r"--tolerance nan is outside"),
    ([*_TDGL, "--guard-interval", "nan"], r"--guard-interval nan is outside"),
    ([*_TDGL, "--guard-bound", "-1"], r"--guard-bound -1\.0 is outside"),
    ([*_TDGL, "--seed", "-1"], r"--seed -1 is outside the valid range \[0, inf\)"),
    ([*_TDGL, "--projection-times", "nan"], r"--projection-times nan is outside"),
    ([*_TDGL, "--until", "1", "--projection-times", "2"], r"--projection-times 2\.0 is outside"),
    ([*_TDGL, "--grid", "0"], r"--grid 0: need 1 or 2 sizes >= 4"),
    ([*_TDGL, "--grid", "8x8x8"], r"--grid 8x8x8: need 1 or 2 sizes"),
    ([*_TDGL, "--grid", "abc"], r"--grid 'abc' must look like 128x128"),
    ([*_TDGL, "--grid", "100000x100000"], r"--grid 100000x100000 has 10000000000 cells"),
    ([*_TDGL, "--solver", "nope"], r"--solver 'nope' is not a py-pde solver"),
    # a start state the guard would stop at once (it used to leave an empty file)
    ([*_TDGL, "--amplitude", "1e6"], r"--amplitude 1e\+06 .* above --guard-bound 1000"),
    # outputs: never replace silently, never an input
    (["tdgl", "--coeffs", "missing.json", "--out", "existing.txt"], r"--out existing\.txt exists"),
    (
        ["tdgl", "--coeffs", "not_json.json", "--out", "not_json.json", "--force"],
        r"--out not_json\.json is also an input",
    ),
    (["tdgl", "--coeffs", "missing.json", "--out", "."], r"--out \. is a directory"),
    # coeffs: help says --n-harm >= 3
    (["coeffs", "--n-harm", "2"], r"--n-harm 2 is outside the valid range \[3, inf\)"),
    (["coeffs", "--scan", "0.2:0.4:x"], r"--scan = '0\.2:0\.4:x' must be LO:HI or LO:HI:N"),
    (["coeffs", "--scan", "0.2:0.4:2"], r"N = 2 is outside the valid range \[3, inf\)"),
    (
        ["coeffs", "--scan", "0.2:0.4:3", "--output", "existing.txt"],
        r"--output existing\.txt exists",
    ),
    (["coeffs", "--area-fraction", "nan"], r"nu0 must be finite"),
    (["coeffs", "--eps", "inf"], r"eps must be finite"),
]

_GOOD_COEFFS = {"sigma_c": 12.0, "D": 1.0, "beta_bar": -12.0, "eps": 0.01}

#: tdgl cases that need a coefficient file ``c.json`` (written by the test below).
TDGL_FILE_CASES: list[tuple[dict, list[str], str]] = [
    ({**_GOOD_COEFFS, "beta_bar": 1.0}, [], r"c\.json|no bounded solution"),
    ({**_GOOD_COEFFS, "D1": "__import__('os').system('touch pwned')"}, [], r"c\.json: .*D1"),
    ({**_GOOD_COEFFS, "D2": "tau.__class__"}, [], r"c\.json: .*D2 .*attribute access"),
    ({**_GOOD_COEFFS, "D1": "x" * 2000}, [], r"c\.json: .*D1 .*2000 characters"),
    ({**_GOOD_COEFFS, "D": "1"}, [], r"c\.json: D must be a real number"),
    ({"sigma_c": 1.0}, [], r"c\.json: coefficient record lacks the required key 'D'"),
    ({**_GOOD_COEFFS, "tau_table": [0, 1], "D1_table": [1.0]}, [], r"c\.json: D1_table"),
]


@pytest.mark.parametrize(("record", "extra", "expect"), TDGL_FILE_CASES)
def test_bad_coefficient_files_are_refused_with_one_line(
    record, extra, expect, workdir, capsys, monkeypatch
):
    import json

    (workdir / "c.json").write_text(json.dumps(record))
    argv = ["tdgl", "--coeffs", "c.json", "--grid", "8", "--until", "0.1", "--no-progress"]
    refused([*argv, *extra, "--out", "a.h5"], expect, workdir, capsys, monkeypatch)
    assert not (workdir / "a.h5").exists()
    assert not (workdir / "pwned").exists()


# --------------------------------------------------------------------------------------
# group: scenes, sweep, plots, report
# --------------------------------------------------------------------------------------
SCENE_CASES: list[tuple[list[str], str]] = [
    (["run", "no-such-scene", "--out", "r"], "no-such-scene"),
    (["run", "quick", "--out", "existing.txt"], r"--out existing\.txt exists and is not a dir"),
    (["run", "quick", "--set", "dem.n=-5", "--out", "r"], r"dem\.n"),
    (
        ["run", "quick", "--set", "theory.rheology=none.json", "--out", "r"],
        r"theory\.rheology.*none\.json does not exist",
    ),
    (["sweep", "no-such-scene", "--out", "s", "--no-progress"], "no-such-scene"),
    (["sweep", "quick", "--out", "existing.txt"], r"--out existing\.txt exists and is not a dir"),
    (["sweep", "quick", "--vary", "dem.n=-5,1024", "--out", "s"], r"dem\.n.*-5"),
    (["sweep", "quick", "--seeds", "0", "--out", "s"], r"seeds"),
]

# --------------------------------------------------------------------------------------
# group: rheology, stress (coarse stress fields, the measured closures)
# --------------------------------------------------------------------------------------
_RH = ["rheology", "--restitution", "0.905", "--area-fractions", "0.1,0.2", "--no-progress"]
RHEOLOGY_CASES: list[tuple[list[str], str]] = [
    ([*_RH[:-1], "--out", "existing.txt"], r"--out existing.txt exists; pass --force"),
    ([*_RH, "--out", "r.txt"], r"--out r.txt must end in \.json"),
    ([*_RH, "--out", "r.json", "--plot", "r.jpg"], r"--plot r.jpg must end in \.png"),
    ([*_RH, "--out", "r.json", "--plot", "r.json"], r"--plot r.json is also an input"),
    (
        ["rheology", "--restitution", "0.905", "--area-fractions", "0.1:0.5:x", "--out", "r.json"],
        r"--area-fractions must be LO:HI:N",
    ),
    ([*_RH, "--out", "r.json", "--fit-degree", "7"], r"--fit-degree 7 is outside the valid"),
    ([*_RH, "--out", "r.json", "--fit-degree", "x"], r"--fit-degree 'x' is not 0-4 or auto"),
    ([*_RH, "--out", "r.json", "--fit-degree", "3"], r"--fit-degree 3 needs at least 4 area"),
    (
        ["rheology", "--restitution", "1.5", "--area-fractions", "0.1", "--out", "r.json"],
        r"restitution = 1.5 is outside the valid range",
    ),
    (
        ["rheology", "--restitution", "0.9", "--area-fractions", "0.95", "--out", "r.json"],
        r"area_fraction = 0.95 is outside the valid range",
    ),
    ([*_RH, "--out", "r.json", "--n", "8"], r"n = 8 is outside the valid range \[16"),
    ([*_RH, "--out", "r.json", "--seeds", "1,1"], r"seeds = \[1, 1\] must be"),
    ([*_RH, "--out", "r.json", "--measure-strain", "0"], r"--measure-strain 0.0 is outside"),
    ([*_RH, "--out", "r.json", "--workers", "0"], r"--workers 0 is outside the valid range"),
    (
        [*_RH, "--out", "r.json", "--workdir", "existing.txt"],
        r"--workdir existing.txt exists and is not a directory",
    ),
    (["coarse", "fake.h5", "--out", "o.h5", "--fields", "sigma_xy,nu"], r"fake.h5 is not a"),
    (["coeffs", "--closures", "missing.json"], r"rheology file missing.json does not exist"),
    (["coeffs", "--closures", "not_json.json"], r"not_json.json is not valid JSON|not_json"),
    (["coeffs", "--closures", "fake.h5", "--scan", "0.1:0.2:3"], r"--closures cannot be given"),
]


def test_stress_fields_of_a_trajectory_without_a_contact_law_are_refused(
    workdir, capsys, monkeypatch
):
    """A trajectory whose parameters hold no k_n / eta_n (e.g. written by another code)."""
    import numpy as np

    from shearband.io import Frame, H5MDWriter

    rng = np.random.default_rng(0)
    with H5MDWriter(workdir / "nolaw.h5", 16, 10.0, {"n": 16, "box_length": 10.0}) as w:
        w.append_frame(
            Frame(positions=rng.uniform(0, 10, (16, 2)), velocities=np.zeros((16, 2)),
                  box_length=10.0, offset=0.0, tau=0.0, time=0.0, step=0)
        )  # fmt: skip
    refused(
        ["coarse", "nolaw.h5", "--out", "o.h5", "--fields", "sigma_xy", "--taus", "0",
         "--samples", "1", "--grid", "16", "--no-progress"],
        r"trajectory .*nolaw.h5: its parameters lack 'k_n'",
        workdir, capsys, monkeypatch,
    )  # fmt: skip


def test_sweep_refusals_leave_no_sweep_directory(workdir, capsys, monkeypatch):
    """An unknown scene or a bad variant is rejected before any variant runs."""
    for argv in (
        ["sweep", "no-such-scene", "--out", "s", "--no-progress"],
        ["sweep", "quick", "--vary", "dem.n=-5,1024", "--out", "s"],
    ):
        refused(argv, "sweep", workdir, capsys, monkeypatch)
        assert not (workdir / "s").exists()


def test_sweep_refuses_to_overwrite_an_earlier_sweep(workdir, capsys, monkeypatch):
    (workdir / "s").mkdir()
    (workdir / "s" / "sweep.json").write_text("[]\n")
    refused(
        ["sweep", "quick", "--out", "s", "--no-progress"],
        r"--out s.*sweep\.json exists; pass --force",
        workdir,
        capsys,
        monkeypatch,
    )


def test_sweep_on_dask_without_distributed_names_the_extra(workdir, capsys, monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed -> error
    refused(
        ["sweep", "quick", "--dask", "tcp://127.0.0.1:8786", "--out", "s", "--no-progress"],
        r"--dask needs .*distributed.*shearband\[dask\]",
        workdir,
        capsys,
        monkeypatch,
    )
    assert not (workdir / "s").exists()


def test_run_into_a_directory_in_use_is_refused_naming_the_holder(workdir, capsys, monkeypatch):
    """A second `shearband run --out D` while another process holds D (here a stand-in
    holder process; tests/scenes/test_run_lock.py races two real runs)."""
    import subprocess
    import sys
    import time

    run_dir = workdir / "r"
    run_dir.mkdir()
    holder = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "import sys, time\n"
            "from shearband.io import ExclusiveLock\n"
            "with ExclusiveLock(sys.argv[1], 'run directory'):\n"
            "    print('locked', flush=True)\n"
            "    time.sleep(60)\n",
            str(run_dir),
        ],
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert holder.stdout.readline().strip() == "locked"
        t0 = time.perf_counter()
        refused(
            ["run", "quick", "--out", "r", "--no-progress"],
            rf"run directory r is in use by another shearband process \(pid {holder.pid}\)",
            workdir,
            capsys,
            monkeypatch,
        )
        assert time.perf_counter() - t0 < 10.0
    finally:
        holder.kill()
        holder.wait()


# --------------------------------------------------------------------------------------
# group: modes (spectrum, modes)   -- cases: (argv, expect)
# --------------------------------------------------------------------------------------
_SPEC = ["spectrum", "--area-fraction", "0.2", "--box-length", "30", "--no-progress"]
MODES_CASES: list[tuple[list[str], str]] = [
    ([*_SPEC, "--out", "existing.txt"], r"--out existing.txt exists; pass --force"),
    ([*_SPEC, "--out", "o.json", "--plot", "existing.txt"], r"--plot existing.txt exists"),
    ([*_SPEC, "--out", "o.json", "--modes", "17"], r"--modes 17 is outside the valid range"),
    ([*_SPEC, "--out", "o.json", "--replicas", "2"], r"--replicas 2 is outside the valid range"),
    ([*_SPEC, "--out", "o.json", "--amplitudes", "0.9,2"], r"--amplitudes 2.0 is outside"),
    ([*_SPEC, "--out", "o.json", "--restitution", "1.5"], r"--restitution 1.5 is outside"),
    ([*_SPEC, "--out", "o.json", "--seeded-time", "5"], r"--seeded-time 5.0 is outside"),
    (
        ["spectrum", "--area-fraction", "0.8", "--box-length", "30", "--out", "o.json"],
        r"--area-fraction 0.8 is outside the valid range",
    ),
    (
        ["spectrum", "--area-fraction", "0.2", "--box-length", "3", "--out", "o.json"],
        r"--box-length 3.0 is outside the valid range",
    ),
    (["modes", "missing.h5", "--out", "o.json"], r"missing.h5: No such file"),
    (["modes", "fake.h5", "--out", "o.json"], r"fake.h5 is not a readable HDF5 file"),
    (["modes", "fake.h5", "--out", "fake.h5"], r"--out fake.h5 is also an input"),
    (["modes", "fake.h5", "--out", "o.json", "--modes", "0"], r"--modes 0 is outside"),
    (
        ["modes", "fake.h5", "--out", "o.json", "--method", "seeded"],
        r"--method seeded needs at least 3 trajectories",
    ),
]


@pytest.fixture
def workdir(tmp_path):
    """A working directory with a few pre-existing files the cases may name."""
    (tmp_path / "existing.txt").write_text("keep me\n")
    (tmp_path / "not_json.json").write_text("{broken")
    (tmp_path / "fake.h5").write_bytes(b"not an hdf5 file")
    return tmp_path


@pytest.mark.parametrize(
    ("argv", "expect"),
    DEM_CASES + TDGL_CASES + SCENE_CASES + RHEOLOGY_CASES + MODES_CASES,
    ids=lambda v: " ".join(v) if isinstance(v, list) else None,
)
def test_bad_input_is_refused_with_one_line(argv, expect, workdir, capsys, monkeypatch):
    refused(argv, expect, workdir, capsys, monkeypatch)


def test_the_harness_would_catch_a_silent_success(workdir, capsys, monkeypatch):
    with pytest.raises(AssertionError, match="exit status 0"):
        refused(["coeffs", "--area-fraction", "0.3"], "x", workdir, capsys, monkeypatch)


# --------------------------------------------------------------------------------------
# group dem, coarse, lammps: cases that need set-up
# --------------------------------------------------------------------------------------
def _finished_dem_run(workdir, name="m"):
    from shearband import ShearBox
    from shearband.dem import Simulation

    sim = Simulation(ShearBox(64, area_fraction=0.2), threads=1)
    sim.run(
        until_t=2.0,
        snapshot_ts=[0.0, 1.0],
        path=workdir / f"{name}.h5",
        checkpoint_path=workdir / f"{name}.npz",
        progress=False,
    )
    return sim


def _as_if_killed(workdir, sim, name="m"):
    """Turn a finished run's files into those of a run killed after its first frame."""
    import shutil

    from shearband.dem import Simulation

    ck = workdir / f"{name}.npz"
    s = Simulation.load_checkpoint(ck)
    s.progress.finished = False
    s.progress.frames_written = 1
    s.save_checkpoint(ck)
    shutil.move(workdir / f"{name}.h5", s.plan.partial_path)
    return s.plan.partial_path


def test_dem_resume_refuses_a_trajectory_another_run_wrote_meanwhile(workdir, capsys, monkeypatch):
    monkeypatch.chdir(workdir)
    _as_if_killed(workdir, _finished_dem_run(workdir))
    assert main([*_DEM, "--out", "m.h5", "--seed", "5"]) == 0  # another run, same --out
    refused(
        ["dem", "--resume", "m.npz"],
        r"m.h5 was written after this run started",
        workdir,
        capsys,
        monkeypatch,
    )


def test_dem_resume_refuses_a_damaged_trajectory(workdir, capsys, monkeypatch):
    from pathlib import Path

    monkeypatch.chdir(workdir)
    partial = Path(_as_if_killed(workdir, _finished_dem_run(workdir)))
    partial.write_bytes(partial.read_bytes()[:2000])
    refused(
        ["dem", "--resume", "m.npz"],
        r"cannot be reopened \(damaged or truncated",
        workdir,
        capsys,
        monkeypatch,
    )
    partial.unlink()
    refused(
        ["dem", "--resume", "m.npz"],
        r"named by checkpoint .*m.npz is missing",
        workdir,
        capsys,
        monkeypatch,
    )


def test_dem_resume_refuses_a_truncated_checkpoint(workdir, capsys, monkeypatch):
    monkeypatch.chdir(workdir)
    _finished_dem_run(workdir)
    ck = workdir / "m.npz"
    ck.write_bytes(ck.read_bytes()[:300])
    refused(
        ["dem", "--resume", "m.npz"],
        r"m.npz is damaged or not a shearband checkpoint",
        workdir,
        capsys,
        monkeypatch,
    )


def test_dem_refuses_an_output_another_process_is_writing(workdir, capsys, monkeypatch):
    from shearband.io import ExclusiveLock

    with ExclusiveLock(workdir / "busy.h5", "DEM trajectory"):
        refused(
            [*_DEM, "--out", "busy.h5"],
            r"DEM trajectory .*busy.h5 is in use by another "
            r"shearband process \(pid \d+\)",
            workdir,
            capsys,
            monkeypatch,
        )


def test_export_lammps_refuses_an_existing_deck_without_force(workdir, capsys, monkeypatch):
    deck = workdir / "lmp"
    deck.mkdir()
    (deck / "in.shear").write_text("# an earlier deck\n")
    refused(
        ["export-lammps", "quick", "--out", "lmp"],
        r"--out lmp/in.shear exists; pass "
        "--force",
        workdir,
        capsys,
        monkeypatch,
    )
    assert main(["export-lammps", "quick", "--out", "lmp", "--force"]) == 0
    assert "shearband DEM in LAMMPS" in (deck / "in.shear").read_text()


# --------------------------------------------------------------------------------------
# group modes: cases that need set-up
# --------------------------------------------------------------------------------------
def test_modes_refuses_a_trajectory_without_mode_sums_or_velocity_frames(
    workdir, capsys, monkeypatch
):
    from shearband import ShearBox
    from shearband.dem import Simulation

    Simulation(ShearBox(64, area_fraction=0.2)).run(
        until_t=1.0, snapshot_ts=[1.0], path=workdir / "one.h5", progress=False
    )
    refused(
        ["modes", "one.h5", "--out", "o.json"],
        r"one.h5: no recorded modes/layering series and fewer than 2 frames",
        workdir,
        capsys,
        monkeypatch,
    )
