"""Steady uniform shear rheology of the DEM, and the closures it measures.

* :mod:`.runs` — one steady-shear run (:class:`ShearPoint`, :func:`run_point`: resumable
  files, warm-up cut, block means, homogeneity check); it measures only;
* :mod:`.analysis` — ``p``, ``eta``, ``N1``, ``T``, cooling from the blocks, with jackknife
  errors, beside the Jenkins-Richman steady state (printed and Enskog dissipation), and the
  reduced closure functions (:func:`analyse_point`);
* :mod:`.scan` — a scan over area fractions and seeds through
  :func:`shearband.farm.map_tasks` and the rheology document (:func:`plan_scan`,
  :func:`run_scan`, :func:`assemble`);
* :mod:`shearband.plots.rheology` — its figure; :mod:`.compare` — theory coefficients with
  the paper's, the Enskog and the measured closures side by side
  (:func:`coefficients_side_by_side`);
* :mod:`.commands` — ``shearband rheology``.

The measured closures themselves are :class:`shearband.theory.measured_closures.MeasuredClosures`
(:meth:`shearband.theory.MeasuredClosures.from_rheology`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from .._lazy import load_export

if TYPE_CHECKING:  # the lazy exports below, for mypy and IDEs ("X as X": a re-export)
    from ..plots.rheology import plot_rheology as plot_rheology
    from .analysis import analyse_point as analyse_point
    from .compare import coefficients_side_by_side as coefficients_side_by_side
    from .runs import ShearPoint as ShearPoint
    from .runs import run_point as run_point
    from .scan import DEFAULTS as DEFAULTS
    from .scan import assemble as assemble
    from .scan import plan_scan as plan_scan
    from .scan import run_scan as run_scan

_EXPORTS: dict[str, str] = {
    "ShearPoint": "runs",
    "run_point": "runs",
    "analyse_point": "analysis",
    "DEFAULTS": "scan",
    "assemble": "scan",
    "plan_scan": "scan",
    "run_scan": "scan",
    "plot_rheology": "shearband.plots.rheology",
    "coefficients_side_by_side": "compare",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    return load_export(globals(), _EXPORTS, name)


def __dir__() -> list[str]:
    return __all__
