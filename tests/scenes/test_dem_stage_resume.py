"""An interrupted DEM stage resumes from its checkpoint (slow: runs a killed subprocess)."""

import os
import signal
import subprocess
import sys
import time

import pytest

SCENE = """
[scene]
name = "resume"
[dem]
n = 400
area_fraction = 0.3
until_tau = 60.0
checkpoint_seconds = 1.0
[compare]
taus = [0.0, 60.0]
samples = 2
history_points = 4
[coarse]
grid = 32
[outputs]
figures = ["fig2_fields"]
report = false
"""


@pytest.mark.slow
def test_killed_dem_stage_resumes_from_checkpoint(tmp_path):
    (tmp_path / "s.toml").write_text(SCENE)
    out = tmp_path / "run"
    env = dict(os.environ, PYTHONPATH=os.getcwd())
    cmd = [
        sys.executable,
        "-m",
        "shearband",
        "run",
        str(tmp_path / "s.toml"),
        "--out",
        str(out),
        "--no-progress",
    ]
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    deadline = time.time() + 240
    ck = None
    while time.time() < deadline and ck is None:
        found = list(out.glob("stages/dem-*/checkpoint.npz"))
        if found and found[0].stat().st_size > 0 and time.time() - found[0].stat().st_mtime < 5:
            ck = found[0]
        time.sleep(0.5)
    time.sleep(3)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert ck is not None, "no checkpoint appeared"
    assert not (ck.parent / "stage.json").exists()
    r = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "dem: resuming" in r.stdout
    assert (ck.parent / "stage.json").exists()
