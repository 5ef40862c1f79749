"""Hybrid TDGL amplitude equations on py-pde: coefficients, PDE classes, solver, trackers."""

from .coefficients import TDGLCoefficients, TimeCoefficient, UnboundedEquationError
from .pdes import HybridTDGL3, HybridTDGL5, check_state, default_grid

__all__ = [
    "HybridTDGL3",
    "HybridTDGL5",
    "TDGLCoefficients",
    "TimeCoefficient",
    "UnboundedEquationError",
    "check_state",
    "default_grid",
]

from .spectral import ETDRK4Solver, etdrk4_weights, etdrk4_weights_contour  # noqa: E402

__all__ += ["ETDRK4Solver", "etdrk4_weights", "etdrk4_weights_contour"]

from .trackers import (  # noqa: E402
    AmplitudeStatisticsTracker,
    GuardTracker,
    TDGLInstabilityError,
    explicit_stability_limit,
)

__all__ += [
    "AmplitudeStatisticsTracker",
    "GuardTracker",
    "TDGLInstabilityError",
    "explicit_stability_limit",
]
