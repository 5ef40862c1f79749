"""DEM-vs-TDGL comparison: reconstruction, scaling fits, Eq. (err), calibration.

Public names::

    reconstruct_fields, wavenumber, amplitude_scale, mode_vector, project_amplitude,
    symmetrise                                   (Eqs. Abarbar, tdgl_nu ... tdgl_th)
    fit_scaling, ScalingFit, scaled              (Eq. scaling)
    relative_error                               (Eq. err)
    density_modes, profile_modes, envelope_to_modes, modes_to_envelope,
    fit_growth_rate, GrowthFit                   (band amplitudes)
    integrate_amplitude, calibrate_amplitude, Calibration   (coefficient calibration)
    PAPER_FACTORS, PAPER_ERRORS, PAPER_ZETA_STAR (the paper's numbers, for display)
    write_report, render_markdown, REPORT_KEYS   (report.md / report.json)
"""

from .amplitude import (
    GrowthFit,
    density_modes,
    envelope_to_modes,
    fit_growth_rate,
    modes_to_envelope,
    profile_modes,
)
from .calibration import Calibration, calibrate_amplitude, integrate_amplitude, model_modes
from .error import ERROR_MEANS, relative_error
from .paper import PAPER_ERRORS, PAPER_FACTORS, PAPER_PROFILE_TAUS, PAPER_ZETA_STAR
from .reconstruction import (
    amplitude_scale,
    mode_vector,
    project_amplitude,
    reconstruct_fields,
    symmetrise,
    wavenumber,
)
from .report import REPORT_KEYS, render_markdown, write_report
from .scaling import ScalingFit, fit_scaling, scaled

__all__ = [
    "ERROR_MEANS",
    "PAPER_ERRORS",
    "PAPER_FACTORS",
    "PAPER_PROFILE_TAUS",
    "PAPER_ZETA_STAR",
    "REPORT_KEYS",
    "Calibration",
    "GrowthFit",
    "ScalingFit",
    "amplitude_scale",
    "calibrate_amplitude",
    "density_modes",
    "envelope_to_modes",
    "fit_growth_rate",
    "fit_scaling",
    "integrate_amplitude",
    "mode_vector",
    "model_modes",
    "modes_to_envelope",
    "profile_modes",
    "project_amplitude",
    "reconstruct_fields",
    "relative_error",
    "render_markdown",
    "scaled",
    "symmetrise",
    "wavenumber",
    "write_report",
]
