"""Steady uniform shear rheology of the DEM (placeholder while being written)."""
