r"""Hybrid TDGL amplitude equations on py-pde: coefficients, PDE classes, solver, trackers.

Public names (imported lazily, so ``shearband --help`` does not load py-pde/numba):

- :class:`TDGLCoefficients`, :func:`default_kelvin`, :class:`TimeCoefficient`,
  :class:`UnboundedEquationError`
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
- the TDGL's start amplitude :math:`A(\xi, \zeta)` of a DEM frame or coarse-grained density is
  :func:`shearband.compare.start_amplitude` (it needs the DEM-side band modes)

Importing any of them also registers the ``"etdrk4"`` solver with py-pde.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from .._lazy import load_export

if TYPE_CHECKING:  # the lazy exports below, for mypy and IDEs ("X as X": a re-export)
    from .coefficients import TDGLCoefficients as TDGLCoefficients
    from .coefficients import UnboundedEquationError as UnboundedEquationError
    from .coefficients import default_kelvin as default_kelvin
    from .etdrk4 import etdrk4_weights as etdrk4_weights
    from .etdrk4 import etdrk4_weights_contour as etdrk4_weights_contour
    from .expression import parse_expression as parse_expression
    from .frames import resample as resample
    from .frames import to_dem_grid as to_dem_grid
    from .frames import to_lab_frame as to_lab_frame
    from .frames import to_sheared_frame as to_sheared_frame
    from .frames import to_slow_grid as to_slow_grid
    from .grid import check_state as check_state
    from .grid import default_grid as default_grid
    from .grid import fourier_symbols as fourier_symbols
    from .operators import ExactKelvinOperator as ExactKelvinOperator
    from .operators import QuadraticKelvinOperator as QuadraticKelvinOperator
    from .pdes import HybridTDGL3 as HybridTDGL3
    from .pdes import HybridTDGL5 as HybridTDGL5
    from .pdes import equation_class as equation_class
    from .run import TDGLRunResult as TDGLRunResult
    from .run import initial_state as initial_state
    from .run import run_tdgl as run_tdgl
    from .spectral import ETDRK4Solver as ETDRK4Solver
    from .time_coefficients import TimeCoefficient as TimeCoefficient
    from .trackers import AmplitudeStatisticsTracker as AmplitudeStatisticsTracker
    from .trackers import GuardTracker as GuardTracker
    from .trackers import TDGLInstabilityError as TDGLInstabilityError
    from .trackers import explicit_stability_limit as explicit_stability_limit

_EXPORTS = {
    "TDGLCoefficients": "coefficients",
    "TimeCoefficient": "time_coefficients",
    "UnboundedEquationError": "coefficients",
    "default_kelvin": "coefficients",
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
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    # the solver must be registered with py-pde whenever the equations are used
    if name in _EXPORTS:
        importlib.import_module(".spectral", __name__)
    return load_export(globals(), _EXPORTS, name)


def __dir__() -> list[str]:
    return sorted(list(globals()) + __all__)
