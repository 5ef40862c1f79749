"""Figures (PNG, matplotlib Agg): the paper's Figs. 1-4 analogues and diagnostics."""

from .diagnostics import amplitude_history_figure, spectrum_figure
from .figures import errors_figure, fig1_density, fig2_fields, profiles_figure

__all__ = [
    "amplitude_history_figure",
    "errors_figure",
    "fig1_density",
    "fig2_fields",
    "profiles_figure",
    "spectrum_figure",
]
