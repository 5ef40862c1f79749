"""Jenkins-Richman hydrodynamics: closures, base state, linear stability, amplitude coefficients."""
