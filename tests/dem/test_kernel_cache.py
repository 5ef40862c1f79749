"""numba's cache of the DEM kernels is keyed by their sources (and respects NUMBA_CACHE_DIR)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

from shearband import __version__
from shearband.dem import kernels
from shearband.dem.kernels.cache import cache_key

KERNELS = Path(kernels.__file__).parent


def test_editing_any_kernel_source_changes_the_cache_key(tmp_path):
    copy = tmp_path / "kernels"
    shutil.copytree(KERNELS, copy, ignore=shutil.ignore_patterns("__pycache__"))
    key = cache_key(copy, "1.0")
    assert key == cache_key(KERNELS, "1.0")
    forces = copy / "forces.py"  # a callee of the advance kernel, in another file
    forces.write_text(forces.read_text() + "\n# edited\n")
    assert cache_key(copy, "1.0") != key
    assert cache_key(KERNELS, "1.1") != cache_key(KERNELS, "1.0")


def test_the_cache_lives_in_a_keyed_directory_under_numba_cache_dir(tmp_path):
    code = (
        "from shearband.dem import kernels; "
        "print(kernels.CACHE_DIR); "
        "kernels.lees_edwards_offset(3, 0.1, 2.0, 10.0)"
    )
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))
    r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    where = Path(r.stdout.strip())
    assert where.parent == tmp_path
    assert where.name == f"shearband-dem-kernels-{cache_key(KERNELS, __version__)}"
    assert any(p.name.startswith("geometry.lees_edwards_offset") for p in where.iterdir())
