"""DEM-vs-TDGL comparison: band histories, reconstruction, scaling fits, Eq. (err), report.

Public names::

    reconstruct_fields, ProfileModel, wavenumber, amplitude_scale, mode_vector,
    project_amplitude                            (Eqs. Abarbar, tdgl_nu ... tdgl_th)
    fit_scaling, refine_zeta_star, ScalingFit, scaled (Eq. scaling)
    relative_error                               (Eq. err)
    density_modes, profile_modes, envelope_to_modes, modes_to_envelope, carrier_mode,
    density_scale                                (band amplitudes)
    BandHistory, band_history, combine_replicas, noise_level (the DEM's band-mode history)
    fit_rate, RateFit                            (band rates with replica errors)
    integrate_amplitude, AmplitudeModel, model_modes   (the 1D amplitude equation)
    calibrate_amplitude, calibrate_determined, Prior, Profile, Calibration (calibration)
    compare_runs, Comparison, TDGLBand           (a scene's comparison)
    PAPER_FACTORS, PAPER_ERRORS, PAPER_ZETA_STAR, paper_case (the paper's numbers, for display)
    theory_statement, dem_statement, ...         (the report's statements)
    write_report, render_markdown, REPORT_KEYS   (report.md / report.json)
    start_amplitude                              (the TDGL's start amplitude of a DEM frame)

The (anti)symmetrisation of Eqs. (barnu)-(baruy) is :func:`shearband.coarse.profiles.symmetrise`.
"""

from .amplitude import (
    carrier_mode,
    density_modes,
    density_scale,
    envelope_to_modes,
    modes_to_envelope,
    profile_modes,
)
from .amplitude_model import AmplitudeModel, integrate_amplitude, model_modes
from .calibration import Calibration, Prior, Profile, calibrate_amplitude, calibrate_determined
from .comparison import (
    Comparison,
    TDGLBand,
    compare_runs,
    dem_amplitude_history,
    tdgl_amplitude_history,
    usable_profiles,
)
from .decay import RateFit, fit_rate
from .error import ERROR_MEANS, relative_error
from .history import BandHistory, band_history, combine_replicas, noise_level
from .paper import (
    PAPER_ERRORS,
    PAPER_FACTORS,
    PAPER_PROFILE_TAUS,
    PAPER_SUPERCRITICAL_BELOW,
    PAPER_ZETA_STAR,
    paper_case,
)
from .reconstruction import (
    ProfileModel,
    amplitude_scale,
    mode_vector,
    project_amplitude,
    reconstruct_fields,
    wavenumber,
)
from .report import REPORT_KEYS, render_markdown, write_report
from .scaling import ScalingFit, fit_scaling, refine_zeta_star, scaled
from .start import start_amplitude
from .statements import (
    answer,
    calibration_notes,
    convention_notes,
    dem_statement,
    temperature_statement,
    theory_statement,
)

__all__ = [
    "ERROR_MEANS",
    "PAPER_ERRORS",
    "PAPER_FACTORS",
    "PAPER_PROFILE_TAUS",
    "PAPER_SUPERCRITICAL_BELOW",
    "PAPER_ZETA_STAR",
    "REPORT_KEYS",
    "AmplitudeModel",
    "BandHistory",
    "Calibration",
    "Comparison",
    "Prior",
    "Profile",
    "ProfileModel",
    "RateFit",
    "ScalingFit",
    "TDGLBand",
    "amplitude_scale",
    "answer",
    "band_history",
    "calibrate_amplitude",
    "calibrate_determined",
    "calibration_notes",
    "carrier_mode",
    "combine_replicas",
    "compare_runs",
    "convention_notes",
    "dem_amplitude_history",
    "dem_statement",
    "density_modes",
    "density_scale",
    "envelope_to_modes",
    "fit_rate",
    "fit_scaling",
    "integrate_amplitude",
    "mode_vector",
    "model_modes",
    "modes_to_envelope",
    "noise_level",
    "paper_case",
    "profile_modes",
    "project_amplitude",
    "reconstruct_fields",
    "refine_zeta_star",
    "relative_error",
    "render_markdown",
    "scaled",
    "start_amplitude",
    "tdgl_amplitude_history",
    "temperature_statement",
    "theory_statement",
    "usable_profiles",
    "wavenumber",
    "write_report",
]
