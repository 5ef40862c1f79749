"""Interrupts lose nothing and leave nothing behind; child interpreters import nothing from the cwd.

Every case runs the real ``shearband`` command in a new session (so that the whole process
tree is known: every process it starts stays in that session), interrupts it as a terminal
(Ctrl-C: SIGINT to the process group) or a batch scheduler (SIGTERM to the main process)
would, and checks the exit status, what is left on disk, and that no process of the session
is alive 10 s later (read from ``/proc``).  Whatever happens, the session is killed at the end.
"""

from __future__ import annotations

import contextlib
import os
import re
import signal
import subprocess
import sys
import textwrap
import threading
import time
from collections.abc import Callable
from pathlib import Path

import pytest

pytestmark = pytest.mark.skipif(
    not Path("/proc/self/stat").is_file() or os.name != "posix",
    reason="needs POSIX signals and /proc to list the processes left behind",
)

SCRIPT = Path(sys.executable).with_name("shearband")

SCENE = """
[scene]
name = "interrupt"
[dem]
n = 200
area_fraction = 0.3
seed = 2
initial = "seeded"
seed_amplitude = 0.3
until_tau = {dem_until}
replicas = {replicas}
checkpoint_seconds = 1.0
[compare]
taus = [0.0, 0.25, 0.5]
samples = 3
sample_every = 20
history_points = 6
[coarse]
grid = 16
[tdgl]
grid = [4, 16]
dt = 0.01
until_tau = {tdgl_until}
projections = 41
[calibration]
modes = 2
[outputs]
dpi = 40
"""

COEFFS = '{"sigma_c": 12.0, "D": 1.0, "beta_bar": -12.0, "eps": 0.0105, "source": "user"}'


def _scene(tmp_path: Path, *, dem_until=0.5, replicas=1, tdgl_until=2.0) -> Path:
    path = tmp_path / "interrupt.toml"
    path.write_text(SCENE.format(dem_until=dem_until, replicas=replicas, tdgl_until=tdgl_until))
    return path


class Command:
    """A ``shearband`` command in its own session, its output collected as it comes."""

    def __init__(self, argv: list[str], cwd: Path) -> None:
        if not SCRIPT.is_file():
            pytest.skip(f"no shearband console script beside {sys.executable}")
        env = dict(os.environ, PYTHONUNBUFFERED="1")
        self.proc = subprocess.Popen(
            [sys.executable, str(SCRIPT), *argv],
            cwd=cwd,
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            start_new_session=True,
        )
        self.sid = self.proc.pid
        self.out: list[str] = []
        self.err: list[str] = []
        self._threads = [
            threading.Thread(target=self._read, args=(s, b), daemon=True)
            for s, b in ((self.proc.stdout, self.out), (self.proc.stderr, self.err))
        ]
        for t in self._threads:
            t.start()

    @staticmethod
    def _read(stream, buf: list[str]) -> None:
        for chunk in iter(lambda: stream.read(1), ""):
            buf.append(chunk)

    @property
    def stdout(self) -> str:
        return "".join(self.out)

    @property
    def stderr(self) -> str:
        return "".join(self.err)

    def wait_for(self, what: str, ok: Callable[[], bool], timeout: float) -> None:
        """Wait until ``ok()`` (fail if the command ends first or ``timeout`` s pass)."""
        deadline = time.monotonic() + timeout
        while not ok():
            if self.proc.poll() is not None:
                pytest.fail(f"ended (status {self.proc.returncode}) before {what}:\n{self.stderr}")
            if time.monotonic() > deadline:
                pytest.fail(f"no {what} within {timeout:g} s:\n{self.stdout}\n{self.stderr}")
            time.sleep(0.1)

    def ctrl_c(self) -> None:
        """What a terminal does on Ctrl-C: SIGINT to the whole foreground process group."""
        os.killpg(self.sid, signal.SIGINT)

    def terminate(self) -> None:
        """What ``kill PID`` or a batch scheduler does: SIGTERM to the main process only."""
        self.proc.send_signal(signal.SIGTERM)

    def status_within(self, seconds: float) -> int:
        """The exit status; fail if the command is still running after ``seconds``."""
        try:
            return self.proc.wait(timeout=seconds)
        except subprocess.TimeoutExpired:
            pytest.fail(f"still running {seconds:g} s after the signal:\n{self.stderr}")

    def left_behind(self, within: float = 10.0) -> list[str]:
        """Processes of the session still alive ``within`` s from now (empty if none)."""
        deadline = time.monotonic() + within
        while True:
            alive = _session_processes(self.sid)
            if not alive or time.monotonic() > deadline:
                return alive
            time.sleep(0.2)

    def kill(self) -> None:
        """Kill the whole session (clean-up of the test, whatever happened)."""
        for pid in _session_pids(self.sid):
            with contextlib.suppress(OSError):
                os.kill(pid, signal.SIGKILL)
        if self.proc.poll() is None:
            self.proc.kill()
        self.proc.wait()
        for t in self._threads:
            t.join(5)


def _stat(pid: str) -> list[str] | None:
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    return text[text.rindex(")") + 2 :].split()  # state, ppid, pgrp, session, ...


def _session_pids(sid: int) -> list[int]:
    out = []
    for d in os.listdir("/proc"):
        if d.isdigit() and (st := _stat(d)) is not None and int(st[3]) == sid and st[0] != "Z":
            out.append(int(d))
    return out


def _session_processes(sid: int) -> list[str]:
    out = []
    for pid in _session_pids(sid):
        try:
            cmd = Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()
        except OSError:
            continue
        out.append(f"{pid}: {cmd[:120]}")
    return out


@pytest.fixture
def command(tmp_path):
    started: list[Command] = []

    def start(argv: list[str]) -> Command:
        c = Command(argv, tmp_path)
        started.append(c)
        return c

    yield start
    for c in started:
        c.kill()


def _stage_dirs(run: Path, name: str) -> list[Path]:
    return sorted((run / "stages").glob(f"{name}-*"))


# --------------------------------------------------------------------------------------
# the TDGL: py-pde's Controller turns Ctrl-C into a normal return
# --------------------------------------------------------------------------------------
def test_ctrl_c_during_a_tdgl_solve_exits_130_and_writes_no_file(tmp_path, command):
    (tmp_path / "c.json").write_text(COEFFS)
    c = command(
        ["tdgl", "--coeffs", "c.json", "--grid", "32x32", "--until", "2000", "--dt", "0.01"]
        + ["--out", "i1.h5"]
    )
    # py-pde's progress bar shows tau: interrupt once the solve has advanced past tau = 1
    advanced = re.compile(r"\|\s*([0-9]*[1-9][0-9]*(?:\.[0-9]+)?|[0-9]+\.[0-9]*[1-9])/2000")
    c.wait_for("TDGL progress", lambda: bool(advanced.search(c.stderr)), timeout=120)
    c.ctrl_c()
    assert c.status_within(20) == 130, c.stderr
    assert "wrote" not in c.stdout
    assert "interrupted" in c.stderr.splitlines()[-1]
    assert not list(tmp_path.glob("*.h5"))
    assert not list(tmp_path.glob(".*partial*"))
    assert c.left_behind() == []


def test_ctrl_c_in_the_tdgl_stage_of_run_leaves_the_stage_unfinished(tmp_path, command):
    scene = _scene(tmp_path, tdgl_until=5000.0)
    run = tmp_path / "run"
    c = command(["run", str(scene), "--out", str(run), "--no-progress"])
    c.wait_for("the TDGL stage", lambda: "tdgl_theory: running" in c.stdout, timeout=300)
    time.sleep(4.0)  # into its time steps (5e5 of them: minutes)
    c.ctrl_c()
    assert c.status_within(20) == 130, c.stderr
    (tdgl,) = _stage_dirs(run, "tdgl_theory")
    assert not (tdgl / "stage.json").exists(), "the interrupted TDGL was cached as finished"
    assert (_stage_dirs(run, "history")[0] / "stage.json").is_file()  # the stages before it
    assert not (run / "report.md").exists()
    assert not list(run.rglob("*.lock"))
    assert c.left_behind() == []


def test_ctrl_c_in_the_tdgl_stages_of_a_sweep_caches_none_of_them(tmp_path, command):
    scene = _scene(tmp_path, tdgl_until=5000.0)
    c = command(
        ["sweep", str(scene), "--seeds", "2", "--workers", "2", "--out", "sw", "--no-progress"]
    )
    sweep = tmp_path / "sw"
    started = lambda: len(list(sweep.glob("*/stages/tdgl_theory-*"))) == 2  # noqa: E731
    c.wait_for("both variants' TDGL stages", started, timeout=300)
    time.sleep(4.0)
    c.ctrl_c()
    assert c.status_within(20) == 130, c.stderr
    assert not list(sweep.glob("*/stages/tdgl_theory-*/stage.json"))
    assert not (sweep / "sweep.json").exists()
    assert c.left_behind() == []


# --------------------------------------------------------------------------------------
# SIGTERM: the task farm stops its workers, the stage stays resumable
# --------------------------------------------------------------------------------------
def test_sigterm_to_run_stops_its_dem_workers_and_exits_143(tmp_path, command):
    scene = _scene(tmp_path, dem_until=40.0, replicas=2)
    run = tmp_path / "run"
    c = command(["run", str(scene), "--out", str(run), "--no-progress"])
    c.wait_for("the DEM replicas", lambda: "2 DEM replicas on" in c.stdout, timeout=120)
    pool = (os.cpu_count() or 1) >= 2  # 2 workers and the resource tracker, else in-process
    c.wait_for("the workers", lambda: len(_session_pids(c.sid)) >= (4 if pool else 1), 60)
    time.sleep(3.0)
    c.terminate()
    assert c.status_within(15) == 143, c.stderr
    assert "terminated" in c.stderr.splitlines()[-1]
    assert c.left_behind(10.0) == []
    (dem,) = _stage_dirs(run, "dem")
    assert not (dem / "stage.json").exists()  # unfinished: the next run resumes it
    assert not list(run.rglob("*.lock"))


def test_sigterm_to_sweep_leaves_no_process_after_10_s(tmp_path, command):
    scene = _scene(tmp_path, dem_until=40.0, replicas=2)
    c = command(
        ["sweep", str(scene), "--seeds", "2", "--workers", "2", "--out", "sw", "--no-progress"]
    )
    # two variants (and the resource tracker), each with its own pool of two DEM workers
    n = 4 + (4 if (os.cpu_count() or 1) >= 2 else 0)
    c.wait_for("the nested workers", lambda: len(_session_pids(c.sid)) >= n, timeout=180)
    time.sleep(3.0)
    c.terminate()
    assert c.status_within(20) == 143, c.stderr
    assert c.left_behind(10.0) == []
    assert not (tmp_path / "sw" / "sweep.json").exists()
    for stage in (tmp_path / "sw").glob("*/stages/dem-*"):
        assert not (stage / "stage.json").exists()


# --------------------------------------------------------------------------------------
# commands that ignored Ctrl-C or took a minute to stop
# --------------------------------------------------------------------------------------
def _cpu_seconds(pid: int) -> float:
    st = _stat(str(pid))
    return 0.0 if st is None else (int(st[11]) + int(st[12])) / os.sysconf("SC_CLK_TCK")


def test_bench_tdgl_stops_at_the_first_ctrl_c(tmp_path, command):
    # the stability test steps py-pde's numpy backend (no compilation): a Ctrl-C lands in
    # py-pde's time loop, which used to swallow it and go on with the next run
    c = command(["bench", "tdgl", "--stability", "--no-cache-check"])
    c.wait_for("its runs", lambda: _cpu_seconds(c.proc.pid) > 8.0, timeout=240)
    c.ctrl_c()
    assert c.status_within(10) == 130, c.stderr
    assert c.left_behind() == []


def test_rheology_stops_within_seconds_of_ctrl_c(tmp_path, command):
    c = command(
        ["rheology", "--restitution", "0.9", "--area-fractions", "0.2:0.5:8", "--n", "400"]
        + ["--workers", "2", "--no-progress", "--out", "r.json"]
    )
    runs = tmp_path / "r.runs"
    c.wait_for("a first finished run", lambda: bool(list(runs.glob("*.json"))), timeout=240)
    c.ctrl_c()
    t0 = time.monotonic()
    assert c.status_within(15) == 130, c.stderr
    assert time.monotonic() - t0 < 10.0
    assert not (tmp_path / "r.json").exists()
    assert c.left_behind() == []


# --------------------------------------------------------------------------------------
# no code from the working directory
# --------------------------------------------------------------------------------------
PLANTED = """
import os
with open(os.path.join({marker!r}, "imported-" + __name__ + "-" + str(os.getpid())), "w"):
    pass
raise ImportError("the planted {name}.py of the working directory was imported")
"""


@pytest.mark.skipif(sys.version_info < (3, 11), reason="PYTHONSAFEPATH needs Python >= 3.11")
def test_workers_and_timing_children_import_nothing_from_the_working_directory(tmp_path):
    """A ``multiprocessing.py`` and a ``numpy.py`` planted in the cwd of a task farm (spawned
    workers start as ``python -c``) and of ``bench tdgl``'s timing children."""
    cwd, marker = tmp_path / "cwd", tmp_path / "marker"
    cwd.mkdir()
    marker.mkdir()
    for name in ("multiprocessing", "numpy"):
        (cwd / f"{name}.py").write_text(PLANTED.format(marker=str(marker), name=name))
    driver = tmp_path / "driver.py"  # outside cwd: sys.path[0] is the driver's directory
    driver.write_text(
        textwrap.dedent(
            """
            import os
            from shearband.sweep import map_tasks
            if __name__ == "__main__":
                pids = map_tasks(os.getpid, [()] * 4, workers=2, progress=True)
                assert len(set(pids) - {os.getpid()}) >= 1, pids
                from shearband.bench.tdgl import cached_start_seconds
                print(cached_start_seconds())
            """
        )
    )
    r = subprocess.run(
        [sys.executable, str(driver)], cwd=cwd, capture_output=True, text=True, timeout=300
    )
    assert r.returncode == 0, r.stderr
    assert list(marker.iterdir()) == []


# --------------------------------------------------------------------------------------
# lock files
# --------------------------------------------------------------------------------------
def test_a_finished_dem_run_leaves_no_lock_files(tmp_path, monkeypatch, capsys):
    from shearband.cli import main

    monkeypatch.chdir(tmp_path)
    argv = ["dem", "--area-fraction", "0.2", "--n", "64", "--until-tau", "0.001", "--no-progress"]
    assert main([*argv, "--out", "t.h5", "--checkpoint", "t.npz"]) == 0
    assert (tmp_path / "t.h5").is_file()
    assert not list(tmp_path.glob(".*.lock"))
