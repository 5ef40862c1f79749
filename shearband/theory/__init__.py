r"""Jenkins-Richman hydrodynamics of the paper (Sec. II) and the amplitude-equation coefficients.

* :mod:`.closures` - Table I, Eqs. (radial), (stress), (heat), (chi);
* :mod:`.base_state` - uniform shear state, :math:`\theta_0 = \epsilon^2 T_0`;
* :mod:`.linear` - exact linearisation: layering spectrum, critical mode, Kelvin modes;
* :mod:`.landau` - Stuart-Watson expansion to quintic order (beta, gamma);
* :mod:`.amplitude` - :class:`AmplitudeCoefficients` record (``to_tdgl_dict``),
  :func:`compute_coefficients`, D1(tau)/D2(tau) from Kelvin modes;
* :mod:`.equations1d`, :mod:`.hydro1d` - the 1D layering equations (py-pde PDE).

py-pde is imported only by :mod:`.hydro1d` (import it explicitly).
"""

from .amplitude import (
    AmplitudeCoefficients,
    classify_regime,
    compute_coefficients,
    eigenvalue_derivatives,
    hybrid_linear_tables,
    kelvin_rate,
)
from .base_state import BaseState
from .closures import Closures, radial_distribution
from .landau import LandauExpansion, landau_expansion
from .linear import (
    CriticalMode,
    continuous_maximum,
    critical_mode,
    discrete_maximum,
    kelvin_evolution,
    layering_spectrum,
    linear_matrix,
)
from .measured_closures import MeasuredClosures

__all__ = [
    "AmplitudeCoefficients",
    "BaseState",
    "Closures",
    "CriticalMode",
    "LandauExpansion",
    "MeasuredClosures",
    "classify_regime",
    "compute_coefficients",
    "continuous_maximum",
    "critical_mode",
    "discrete_maximum",
    "eigenvalue_derivatives",
    "hybrid_linear_tables",
    "kelvin_evolution",
    "kelvin_rate",
    "landau_expansion",
    "layering_spectrum",
    "linear_matrix",
    "radial_distribution",
]
