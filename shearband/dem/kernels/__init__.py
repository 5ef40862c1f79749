"""Compiled DEM kernels: Lees-Edwards geometry, neighbour list, forces, integrator, measurements.

Everything here is numba-compiled (``cache=True``, cached by :mod:`.cache` under a key of
these sources) and works on structure-of-arrays float64 state (``x, y, vx, vy, fx, fy``) in
the paper's units (length ``d``, time ``2d/U``, velocity ``U/2``; the disk diameter and mass
set the scales).  The engine is hand-written (no library offers a numba Lees-Edwards DEM
with canonical, resumable arithmetic).

* :mod:`.meta` — status codes and the layout of the ``meta``/``fmeta`` bookkeeping arrays;
* :mod:`.geometry` — Lees-Edwards offset and minimum image (the package's convention);
* :mod:`.neighbours` — half Verlet list from a cell list, the rebuild rule and its proof,
  the locality reordering;
* :mod:`.edges` — the edge list: the disks that can leave the box before its next refresh
  (the drift's boundary test; its refresh rule and proof);
* :mod:`.near` — the near list: the listed pairs that can touch before its next refresh
  (the pair pass's search; its refresh rule and proof);
* :mod:`.forces` — spring-dashpot contact forces in the canonical summation order (why runs
  are bit-reproducible);
* :mod:`.integrator` — velocity Verlet over many steps per call (:func:`advance_serial`);
* :mod:`.team`, :mod:`.team_build`, :mod:`.sync` — the same steps on two threads meeting at
  a spinning barrier (:func:`advance_team`, the same bits);
* :mod:`.observables` — compiled measurements of the state (streaming temperature);
* :mod:`.modes` — Fourier mode sums of the densities (layering and sheared Kelvin labels).
"""

from __future__ import annotations

import os
from pathlib import Path

# numba's OpenMP regions (the coarse-graining kernels; the DEM's two-thread kernel uses no
# OpenMP): spinning worker threads (the GNU OpenMP default) stall for whole time slices on a
# shared machine, so passive waiting is the default here; only a default: OMP_WAIT_POLICY or
# GOMP_SPINCOUNT set by the user win.
if "OMP_WAIT_POLICY" not in os.environ and "GOMP_SPINCOUNT" not in os.environ:
    os.environ["OMP_WAIT_POLICY"] = "PASSIVE"

from ... import __version__
from . import cache

#: Where numba caches these kernels (None: numba's default locators).
CACHE_DIR = cache.install(__name__, Path(__file__).parent, __version__)

from .forces import contact_statistics, pair_forces  # noqa: E402
from .geometry import cell_grid_size, lees_edwards_offset  # noqa: E402
from .integrator import (  # noqa: E402
    PARALLEL_MIN_PARTICLES,
    ListArrays,
    ParticleArrays,
    StepParameters,
    advance_serial,
    effective_threads,
)
from .meta import (  # noqa: E402
    FMETA_BOUND,
    FMETA_SIZE,
    FMETA_VCAP,
    META_BUILD_STEP,
    META_FAIL_STEP,
    META_LAST_REORDER,
    META_N_BUILDS,
    META_NPAIRS,
    META_SEG1,
    META_SEG2,
    META_SIZE,
    META_SPLIT,
    STATUS_LIST_FULL,
    STATUS_NONFINITE,
    STATUS_OK,
    STATUS_OVERLAP,
)
from .modes import (  # noqa: E402
    MODE_FIELDS,
    kelvin_mode_sums,
    layering_mode_sums,
    layering_mode_sums_of_state,
)
from .neighbours import (  # noqa: E402
    build_list,
    build_pair_list,
    list_still_valid,
    reorder_by_cell,
    speeds_within_cap,
)
from .observables import streaming_temperature, streaming_temperature_of_state  # noqa: E402
from .team import advance_team  # noqa: E402

__all__ = [
    "CACHE_DIR",
    "FMETA_BOUND",
    "FMETA_SIZE",
    "FMETA_VCAP",
    "META_BUILD_STEP",
    "META_FAIL_STEP",
    "META_LAST_REORDER",
    "META_NPAIRS",
    "META_N_BUILDS",
    "META_SEG1",
    "META_SEG2",
    "META_SIZE",
    "META_SPLIT",
    "MODE_FIELDS",
    "PARALLEL_MIN_PARTICLES",
    "STATUS_LIST_FULL",
    "STATUS_NONFINITE",
    "STATUS_OK",
    "STATUS_OVERLAP",
    "ListArrays",
    "ParticleArrays",
    "StepParameters",
    "advance_serial",
    "advance_team",
    "build_list",
    "build_pair_list",
    "cell_grid_size",
    "contact_statistics",
    "effective_threads",
    "kelvin_mode_sums",
    "layering_mode_sums",
    "layering_mode_sums_of_state",
    "lees_edwards_offset",
    "list_still_valid",
    "pair_forces",
    "reorder_by_cell",
    "speeds_within_cap",
    "streaming_temperature",
    "streaming_temperature_of_state",
]
