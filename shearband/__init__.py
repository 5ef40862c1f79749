"""shearband: sheared granular flow, from DEM to the hybrid TDGL amplitude equation.

Implements Saitoh & Hayakawa, "Quantitative test of the time dependent
Ginzburg-Landau equation for sheared granular flow in two dimension", with the
findings recorded in the package documentation (docs/theory).  Units are the
paper's throughout (mass m, length d, time 2d/U); see :mod:`shearband.units`.
"""

__version__ = "0.2.0"

from .params import ContactLaw, ShearBox

__all__ = ["ContactLaw", "ShearBox", "__version__"]
