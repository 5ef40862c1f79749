"""Gaussian coarse graining of particle data onto py-pde grids, and the paper's profiles.

Public names (imported lazily, so ``shearband --help`` does not load numba/py-pde):

* :class:`CoarseGrainer` (configured once, ``.compute(frame)`` per frame) and its one-call
  forms :func:`coarse_grain`, :func:`coarse_grain_arrays` (:mod:`.grainer`);
  :func:`make_grid`, :func:`parse_fields`, :data:`FIELD_NAMES` (:mod:`.fields`)
* :class:`GaussianKernel` (:mod:`.kernel`)
* :func:`select_frames` (:mod:`.selection`); the trajectory layer's :func:`open_trajectory`,
  :func:`register_reader`, :class:`TrajectoryReader` and :class:`Frame`, from
  :mod:`shearband.io`
* :func:`x_average`, :func:`symmetrise`, :func:`symmetrise_collection`,
  :func:`sample_average`, :func:`paper_profiles`, :class:`ProfileStats`, :data:`PARITY`,
  :func:`zeta_grid` (:mod:`.profiles`)
* :func:`reference_coarse_grain` (:mod:`.reference`, brute-force numpy check)
* :func:`average_snapshots`, :func:`average_trajectory`, :class:`SnapshotAverage`
  (:mod:`.averaging`: trajectory -> sample-averaged fields and profiles per snapshot time)
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from .._lazy import load_export

if TYPE_CHECKING:  # the lazy exports below, for mypy and IDEs ("X as X": a re-export)
    from ..io import Frame as Frame
    from ..io import TrajectoryReader as TrajectoryReader
    from ..io import open_trajectory as open_trajectory
    from ..io import register_reader as register_reader
    from .averaging import SnapshotAverage as SnapshotAverage
    from .averaging import average_snapshots as average_snapshots
    from .averaging import average_trajectory as average_trajectory
    from .fields import FIELD_NAMES as FIELD_NAMES
    from .fields import make_grid as make_grid
    from .fields import parse_fields as parse_fields
    from .grainer import CoarseGrainer as CoarseGrainer
    from .grainer import coarse_grain as coarse_grain
    from .grainer import coarse_grain_arrays as coarse_grain_arrays
    from .kernel import GaussianKernel as GaussianKernel
    from .profiles import PARITY as PARITY
    from .profiles import ProfileStats as ProfileStats
    from .profiles import paper_profiles as paper_profiles
    from .profiles import sample_average as sample_average
    from .profiles import symmetrise as symmetrise
    from .profiles import symmetrise_collection as symmetrise_collection
    from .profiles import x_average as x_average
    from .profiles import zeta_grid as zeta_grid
    from .reference import reference_coarse_grain as reference_coarse_grain
    from .selection import select_frames as select_frames

#: name -> module of this package (or "module:attribute" elsewhere)
_EXPORTS: dict[str, str] = {
    "FIELD_NAMES": "fields",
    "CoarseGrainer": "grainer",
    "coarse_grain": "grainer",
    "coarse_grain_arrays": "grainer",
    "make_grid": "fields",
    "parse_fields": "fields",
    "GaussianKernel": "kernel",
    "Frame": "shearband.io:Frame",
    "TrajectoryReader": "shearband.io:TrajectoryReader",
    "open_trajectory": "shearband.io:open_trajectory",
    "register_reader": "shearband.io:register_reader",
    "select_frames": "selection",
    "PARITY": "profiles",
    "ProfileStats": "profiles",
    "paper_profiles": "profiles",
    "sample_average": "profiles",
    "symmetrise": "profiles",
    "symmetrise_collection": "profiles",
    "x_average": "profiles",
    "zeta_grid": "profiles",
    "reference_coarse_grain": "reference",
    "SnapshotAverage": "averaging",
    "average_snapshots": "averaging",
    "average_trajectory": "averaging",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    return load_export(globals(), _EXPORTS, name)


def __dir__() -> list[str]:
    return __all__
