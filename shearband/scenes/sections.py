"""The typed scene: one frozen dataclass per section of :data:`~shearband.scenes.schema.SCHEMA`.

The schema declares every key (type, default, range, documentation) and validates a scene
file once (:func:`shearband.scenes.loader.validate`); the result is a tree of these frozen
dataclasses, one per section, with the same names as the keys (lists become tuples).
:func:`section_class` maps a schema section to its class; a test keeps the two in step, so a
new key is declared in the schema and given its field here, and then read by the one stage
that uses it (its configuration's ``from_scene``, :mod:`shearband.scenes.stages`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

__all__ = [
    "CalibrationSection",
    "CoarseSection",
    "CompareSection",
    "DemSection",
    "ExplicitSection",
    "HydroSection",
    "IdentitySection",
    "OutputsSection",
    "TDGLSection",
    "TheorySection",
    "section_class",
    "section_values",
]


@dataclass(frozen=True)
class IdentitySection:
    """``[scene]``: the scene's identity and what its run does."""

    name: str
    description: str
    workflow: str


@dataclass(frozen=True)
class DemSection:
    """``[dem]``: the DEM system (units of the schema)."""

    n: int
    box_length: float | None
    area_fraction: float | None
    k_n: float
    eta_n: float | None
    restitution: float | None
    dt: float | None
    seed: int
    initial: str
    seed_amplitude: float
    seed_mode: int
    until_tau: float | None
    replicas: int
    checkpoint_seconds: float


@dataclass(frozen=True)
class CompareSection:
    """``[compare]``: times and sampling of the DEM-vs-TDGL comparison."""

    taus: tuple[float, ...]
    samples: int
    sample_every: int
    error_mean: str
    scaling: str
    wavenumber_drift: str
    amplitude_scaling: str
    history_points: int


@dataclass(frozen=True)
class CoarseSection:
    """``[coarse]``: the coarse graining."""

    width: float
    grid: int
    fields: tuple[str, ...]


@dataclass(frozen=True)
class TheorySection:
    """``[theory]``: the theory's options."""

    dissipation: str
    rheology: str | None


@dataclass(frozen=True)
class ExplicitSection:
    """``[tdgl.explicit]``: user-given TDGL coefficients (None: not given)."""

    sigma_c: float | None
    q_c: float | None
    D: float | None
    beta_bar: float | None
    gamma_bar: float | None
    eigenvector: tuple[float, ...] | None


@dataclass(frozen=True)
class TDGLSection:
    """``[tdgl]`` with its sub-table ``[tdgl.explicit]``."""

    order: int
    grid: tuple[int, ...]
    dt: float
    sources: tuple[str, ...]
    initial: str
    noise: float
    seed: int
    until_tau: float | None
    projections: int
    measured: str | None
    explicit: ExplicitSection


@dataclass(frozen=True)
class CalibrationSection:
    """``[calibration]``: the fit of TDGL coefficients to the DEM."""

    fit: tuple[str, ...]
    modes: int
    fit_initial: bool
    prior_width: float
    start_tau: float


@dataclass(frozen=True)
class HydroSection:
    """``[hydro]``: the 1D nonlinear hydrodynamics beside the DEM and the TDGL."""

    closures: tuple[str, ...]
    grid: int
    points: int


@dataclass(frozen=True)
class OutputsSection:
    """``[outputs]``: what the run produces."""

    figures: tuple[str, ...]
    report: bool
    movie: bool
    dpi: int


_CLASSES: dict[str, type] = {
    "scene": IdentitySection,
    "dem": DemSection,
    "compare": CompareSection,
    "coarse": CoarseSection,
    "theory": TheorySection,
    "tdgl": TDGLSection,
    "tdgl.explicit": ExplicitSection,
    "calibration": CalibrationSection,
    "hydro": HydroSection,
    "outputs": OutputsSection,
}


def section_class(name: str) -> type:
    """The dataclass of schema section ``name`` (``KeyError`` if there is none)."""
    return _CLASSES[name]


def _frozen(value: Any) -> Any:
    return tuple(value) if isinstance(value, list) else value


def _thawed(value: Any) -> Any:
    return list(value) if isinstance(value, tuple) else value


def build_section(name: str, values: Mapping[str, Any], **sub: Any) -> Any:
    """The dataclass of section ``name`` from its validated values (lists as tuples).

    Parameters
    ----------
    name : str
        The section's dotted name (``"dem"``, ``"tdgl.explicit"``).
    values : mapping
        Its validated values (:func:`~shearband.scenes.values.validate_section`).
    **sub
        Its sub-sections, already built, by their last name part.
    """
    return section_class(name)(**{k: _frozen(v) for k, v in values.items()}, **sub)


def section_values(section: Any) -> dict[str, Any]:
    """A section's own keys and values, JSON-safe (tuples as lists; sub-tables left out)."""
    return {
        f.name: _thawed(getattr(section, f.name))
        for f in dataclasses.fields(section)
        if not dataclasses.is_dataclass(getattr(section, f.name))
    }
