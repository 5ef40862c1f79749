"""Figures (PNG, matplotlib Agg): the paper's Figs. 1-4 analogues, diagnostics and a movie.

Each figure has a ``draw_*`` function returning the matplotlib ``Figure`` (inspected by
:func:`figure_problems`: labels, legends, overlaps, layout warnings) and a ``*_figure``
function writing it as PNG.
"""

from ._common import FIELD_LABELS, figure_problems
from .diagnostics import (
    amplitude_history_figure,
    draw_amplitude_history,
    draw_spectrum,
    spectrum_figure,
)
from .figures import (
    draw_errors,
    draw_fig1_density,
    draw_fig2_fields,
    draw_profiles,
    errors_figure,
    fig1_density,
    fig2_fields,
    profiles_figure,
)
from .movie import density_movie, draw_density_movie

__all__ = [
    "FIELD_LABELS",
    "amplitude_history_figure",
    "density_movie",
    "draw_amplitude_history",
    "draw_density_movie",
    "draw_errors",
    "draw_fig1_density",
    "draw_fig2_fields",
    "draw_profiles",
    "draw_spectrum",
    "errors_figure",
    "fig1_density",
    "fig2_fields",
    "figure_problems",
    "profiles_figure",
    "spectrum_figure",
]
