"""The hybrid TDGL runs under MPI (py-pde's explicit_mpi on 2 processes) and agrees with the
serial explicit Euler run of the same equation to round-off."""

import importlib.util
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

EXAMPLE = Path(__file__).resolve().parents[2] / "docs" / "examples" / "tdgl_mpi.py"


def _mpiexec():
    exe = shutil.which("mpiexec") or str(Path(sys.executable).parent / "mpiexec")
    return exe if Path(exe).exists() else None


needs_mpi = pytest.mark.skipif(
    importlib.util.find_spec("mpi4py") is None
    or importlib.util.find_spec("numba_mpi") is None
    or _mpiexec() is None,
    reason="MPI (mpi4py, numba-mpi, mpiexec) not installed",
)


@needs_mpi
def test_mpi_run_matches_serial_euler(tmp_path):
    env = dict(os.environ, PYTHONPATH=str(EXAMPLE.parents[2]))
    par = tmp_path / "par.npy"
    ser = tmp_path / "ser.npy"
    cmd = [_mpiexec(), "-n", "2", sys.executable, str(EXAMPLE), str(par)]
    r = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    r = subprocess.run(
        [sys.executable, str(EXAMPLE), str(ser), "euler"],
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert r.returncode == 0, r.stderr[-2000:]
    a, b = np.load(par), np.load(ser)
    sys.path.insert(0, str(EXAMPLE.parent))
    try:
        from tdgl_mpi import build
    finally:
        sys.path.pop(0)
    a0 = build()[1].data
    # a non-trivial evolution (diffusion, mixed derivative and growth all act) ...
    assert np.linalg.norm(a - a0) > 0.3 * np.linalg.norm(a0)
    # ... that the two processes reproduce to round-off
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-12)
