"""Hybrid TDGL amplitude equations on py-pde: coefficients, PDE classes, solver, trackers.

Public names (imported lazily, so ``shearband --help`` does not load py-pde/numba):

- :class:`TDGLCoefficients`, :class:`TimeCoefficient`, :class:`UnboundedEquationError`
  (:mod:`.coefficients`)
- :class:`HybridTDGL3`, :class:`HybridTDGL5`, :func:`default_grid`, :func:`check_state`
  (:mod:`.pdes`, Eqs. (hybrid_GL3_red), (hybrid_GL5_red); on 1D grids
  Eqs. (red_TDGL3_layer), (GL5_red))
- :class:`ETDRK4Solver` (py-pde solver ``"etdrk4"``), :func:`etdrk4_weights`,
  :func:`etdrk4_weights_contour` (:mod:`.spectral`)
- :class:`AmplitudeStatisticsTracker`, :class:`GuardTracker`, :class:`TDGLInstabilityError`,
  :func:`explicit_stability_limit` (:mod:`.trackers`)

Importing any of them also registers the ``"etdrk4"`` solver with py-pde.
"""

from __future__ import annotations

import importlib

_EXPORTS = {
    "TDGLCoefficients": "coefficients",
    "TimeCoefficient": "coefficients",
    "UnboundedEquationError": "coefficients",
    "HybridTDGL3": "pdes",
    "HybridTDGL5": "pdes",
    "check_state": "pdes",
    "default_grid": "pdes",
    "ETDRK4Solver": "spectral",
    "etdrk4_weights": "spectral",
    "etdrk4_weights_contour": "spectral",
    "AmplitudeStatisticsTracker": "trackers",
    "GuardTracker": "trackers",
    "TDGLInstabilityError": "trackers",
    "explicit_stability_limit": "trackers",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    try:
        module = _EXPORTS[name]
    except KeyError:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}") from None
    # the solver must be registered with py-pde whenever the equations are used
    importlib.import_module(".spectral", __name__)
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(list(globals()) + __all__)
