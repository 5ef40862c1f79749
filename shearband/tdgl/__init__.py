"""Hybrid TDGL amplitude equations on py-pde: coefficients, PDE classes, solver, trackers.

Public names (imported lazily, so ``shearband --help`` does not load py-pde/numba):

- :class:`TDGLCoefficients`, :class:`TimeCoefficient`, :class:`UnboundedEquationError`
  (:mod:`.coefficients`, :mod:`.time_coefficients`); :func:`parse_expression`
  (:mod:`.expression`, the whitelist parser of coefficient formulas)
- :func:`default_grid`, :func:`check_state`, :func:`fourier_symbols` (:mod:`.grid`)
- :class:`HybridTDGL3`, :class:`HybridTDGL5`, :func:`equation_class`
  (:mod:`.pdes`, Eqs. (hybrid_GL3_red), (hybrid_GL5_red); on 1D grids
  Eqs. (red_TDGL3_layer), (GL5_red))
- :class:`ETDRK4Solver` (py-pde solver ``"etdrk4"``, :mod:`.spectral`),
  :func:`etdrk4_weights`, :func:`etdrk4_weights_contour` (:mod:`.etdrk4`)
- :class:`AmplitudeStatisticsTracker`, :class:`GuardTracker`, :class:`TDGLInstabilityError`,
  :func:`explicit_stability_limit` (:mod:`.trackers`)
- :func:`run_tdgl`, :func:`initial_state`, :class:`TDGLRunResult` (:mod:`.run`)
- :class:`QuadraticKelvinOperator`, :class:`ExactKelvinOperator` (:mod:`.operators`, the
  Lees-Edwards linear operators in sheared coordinates)
- :func:`to_lab_frame`, :func:`to_sheared_frame`, :func:`to_slow_grid`, :func:`to_dem_grid`,
  :func:`resample` (:mod:`.frames`)
- :func:`start_amplitude` (:mod:`.start`: the TDGL's start amplitude ``A(xi, zeta)`` of a
  DEM frame or coarse-grained density)

Importing any of them also registers the ``"etdrk4"`` solver with py-pde.
"""

from __future__ import annotations

import importlib
from typing import Any

from .._lazy import load_export

_EXPORTS = {
    "TDGLCoefficients": "coefficients",
    "TimeCoefficient": "time_coefficients",
    "UnboundedEquationError": "coefficients",
    "parse_expression": "expression",
    "check_state": "grid",
    "default_grid": "grid",
    "fourier_symbols": "grid",
    "HybridTDGL3": "pdes",
    "HybridTDGL5": "pdes",
    "equation_class": "pdes",
    "ETDRK4Solver": "spectral",
    "etdrk4_weights": "etdrk4",
    "etdrk4_weights_contour": "etdrk4",
    "AmplitudeStatisticsTracker": "trackers",
    "GuardTracker": "trackers",
    "TDGLInstabilityError": "trackers",
    "explicit_stability_limit": "trackers",
    "TDGLRunResult": "run",
    "initial_state": "run",
    "run_tdgl": "run",
    "QuadraticKelvinOperator": "operators",
    "ExactKelvinOperator": "operators",
    "to_lab_frame": "frames",
    "to_sheared_frame": "frames",
    "to_slow_grid": "frames",
    "to_dem_grid": "frames",
    "resample": "frames",
    "start_amplitude": "start",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    # the solver must be registered with py-pde whenever the equations are used
    if name in _EXPORTS:
        importlib.import_module(".spectral", __name__)
    return load_export(globals(), _EXPORTS, name)


def __dir__() -> list[str]:
    return sorted(list(globals()) + __all__)
