"""First-run compilation of the numba kernels a scene runs: detect it, announce it, overlap it.

numba compiles the DEM and coarse-graining kernels on their first call and caches the machine
code on disk (``cache=True``); the first ``shearband run`` after an installation or an edit of
those kernels spends ~15 CPU-s on each family.  :func:`cold_families` tells, before anything
runs, which families have no cache yet (numba writes one index file per compiled function,
next to the source or under ``NUMBA_CACHE_DIR``), so the run can say "compiling kernels (first
run only)" instead of showing a progress bar's meaningless ETA, and :func:`warm` compiles a
family by a tiny run, so that the DEM stage can compile the coarse-graining kernels on its
second core while the first compiles and runs the DEM.
"""

from __future__ import annotations

import importlib
import time
from pathlib import Path

__all__ = ["FAMILIES", "cold_families", "warm"]

#: Kernel families: the module and the compiled functions whose cache marks them compiled.
FAMILIES: dict[str, tuple[str, tuple[str, ...]]] = {
    "dem": ("shearband.dem.kernels.integrator", ("advance_serial",)),
    "coarse": ("shearband.coarse.scatter", ("scatter", "cell_sort", "ratios")),
}


def _cached(family: str) -> bool:
    """Whether every marker function of ``family`` has a numba cache index on disk.

    Unknown (numba's private cache attributes missing) counts as cached: then nothing is
    announced, which is the harmless mistake.
    """
    module, names = FAMILIES[family]
    mod = importlib.import_module(module)
    for name in names:
        try:
            index = mod.__dict__[name]._cache._cache_file._index_path
        except (AttributeError, KeyError):
            return True
        if not Path(index).is_file():
            return False
    return True


def cold_families(families: tuple[str, ...] = tuple(FAMILIES)) -> list[str]:
    """The families among ``families`` that will be compiled on their first call."""
    return [f for f in families if not _cached(f)]


def warm(family: str) -> float:
    """Compile (or load) the kernels of ``family`` by a tiny run; return the seconds taken.

    The tiny run uses the argument types of the real ones (float64 arrays, the four fields),
    so the real call finds the compiled code in the cache.
    """
    import numpy as np

    t0 = time.perf_counter()
    if family == "dem":
        from ..dem import Simulation
        from ..params import ShearBox

        sim = Simulation(ShearBox(64, area_fraction=0.3), seed=0, threads=1)
        sim.advance(2)
    elif family == "coarse":
        from ..coarse import coarse_grain
        from ..io import Frame

        rng = np.random.default_rng(0)
        pos = rng.uniform(0.0, 10.0, (32, 2))
        frame = Frame(pos, rng.normal(size=(32, 2)), box_length=10.0, offset=1.0)
        coarse_grain(frame, grid=8, width=1.0)
    else:
        raise ValueError(f"kernel family {family!r} is not one of {', '.join(FAMILIES)}")
    return time.perf_counter() - t0
