"""One process per run directory: a second `shearband run --out D` refuses at once.

Two real `shearband run` processes on one output directory: before the lock, the second one
"resumed" the first one's live DEM stage and died with a BlockingIOError traceback (started
2 s apart), or both ran stages in the same folders (8-11 s apart).
"""

import os
import subprocess
import sys
import time
from pathlib import Path

SCENE = """
[scene]
name = "lock"
[dem]
n = 400
area_fraction = 0.3
until_tau = 40.0
checkpoint_seconds = 1.0
[compare]
taus = [0.0, 40.0]
samples = 2
history_points = 4
[coarse]
grid = 32
[outputs]
figures = ["fig2_fields"]
report = false
"""


def _run(scene: Path, out: Path, **kw) -> subprocess.Popen:
    cmd = [sys.executable, "-m", "shearband", "run", str(scene), "--out", str(out)]
    env = dict(os.environ, PYTHONPATH=os.getcwd())
    return subprocess.Popen(
        cmd + ["--no-progress"], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, **kw
    )


def test_second_run_into_a_live_run_directory_refuses_naming_directory_and_pid(tmp_path):
    scene = tmp_path / "lock.toml"
    scene.write_text(SCENE)
    out = tmp_path / "run"
    first = _run(scene, out, text=True)
    try:
        # wait until the first run works inside the directory (its DEM stage has started)
        deadline = time.time() + 120
        while time.time() < deadline and not list(out.glob("stages/dem-*")):
            assert first.poll() is None, first.communicate()
            time.sleep(0.2)
        assert list(out.glob("stages/dem-*")), "the first run never started its DEM stage"
        t0 = time.perf_counter()
        second = _run(scene, out, text=True)
        stdout, stderr = second.communicate(timeout=60)
        elapsed = time.perf_counter() - t0
        assert second.returncode == 1, stdout + stderr
        assert "Traceback" not in stderr, stderr
        lines = [ln for ln in stderr.splitlines() if ln.strip()]
        assert len(lines) == 1, stderr
        assert str(out) in lines[0] and f"pid {first.pid}" in lines[0], lines[0]  # noqa: PT018
        assert elapsed < 15.0  # at once: no stage work, only start-up
        assert first.poll() is None, "the refused run disturbed the first one"
    finally:
        first.kill()
        first.communicate()
