"""The particle stages' results: what the other stages read from the DEM runs and their
coarse graining (:mod:`shearband.scenes.stages.dem`, :mod:`shearband.scenes.stages.coarse`)
and the hydrodynamics runs (:mod:`shearband.scenes.stages.hydro`); the band history is in
:mod:`shearband.scenes.stages.history`.

Kept apart from the stages that make them, so that a stage reading these results (theory,
TDGL, comparison, figures, report) does not carry the DEM engine's or the coarse graining's
code in its fingerprint (:mod:`shearband.scenes.fingerprint`): an edit of a DEM kernel reruns
the DEM and what depends on its results, never a stage that only names the result types.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..results import StageOutput
from ..storage import FieldSeries, read_fields

if TYPE_CHECKING:
    from ..loader import Scene

__all__ = [
    "HISTORY_MODES",
    "CoarseOutput",
    "DemOutput",
    "HydroOutput",
    "SlowRateOutput",
    "hydro_closures",
]

#: Highest density mode kept in the band-mode histories (DEM and TDGL).
HISTORY_MODES = 8


@dataclass(frozen=True)
class DemOutput(StageOutput):
    """The DEM runs: their trajectories (H5MD), snapshot-group times and diagnostics.

    Attributes
    ----------
    trajectory : Path
        Replica 0's trajectory (the fields and the figures are made from it).
    group_taus : list of float
    diagnostics : dict
        Replica 0's end-of-run diagnostics (temperature, ...).
    replicas : list of Path
        Every replica's trajectory, replica 0 first.
    """

    trajectory: Path
    group_taus: list[float]
    diagnostics: dict[str, float]
    replicas: list[Path] | None = None

    def trajectories(self) -> list[Path]:
        """Every replica's trajectory (just ``trajectory`` for one run)."""
        return list(self.replicas) if self.replicas else [self.trajectory]


@dataclass(frozen=True)
class SlowRateOutput(StageOutput):
    """The measured slow rate of the DEM's layering mode (``report.json``'s
    ``dem_measured_slow_rate``; :func:`slow_rate_stage`).
    """

    measured: dict[str, Any]


@dataclass(frozen=True)
class CoarseOutput(StageOutput):
    """The coarse stage's files and the times and frames they hold.

    Attributes
    ----------
    taus : list of float
        The compare times.
    mean_frame_taus : list of float
        Mean tau of the K frames averaged at each time.
    fields : list of str
        Field names.
    frames : list of int
        First trajectory frame of each time (the particles of Fig. 1).
    fields_file, profiles_file, stderr_file : Path
        The py-pde storage files (module docstring).
    """

    taus: list[float]
    mean_frame_taus: list[float]
    fields: list[str]
    frames: list[int]
    fields_file: Path
    profiles_file: Path
    stderr_file: Path

    def field_series(self) -> FieldSeries:
        """The sample-averaged 2D fields."""
        return read_fields(self.fields_file)

    def profiles(self) -> FieldSeries:
        r"""The profiles of Eqs. (barnu)-(baruy) on :math:`0 < \zeta < 1`."""
        return read_fields(self.profiles_file)

    def profile_errors(self) -> FieldSeries:
        """The standard errors of :meth:`profiles`."""
        return read_fields(self.stderr_file)

    def field_files(self) -> dict[str, Path]:
        """The py-pde storage files of this result."""
        return {
            "fields": self.fields_file,
            "profiles": self.profiles_file,
            "profiles_stderr": self.stderr_file,
        }


def hydro_closures(scene: Scene) -> tuple[list[str], list[tuple[str, str]]]:
    """The closures of ``hydro.closures`` that run, and those left out with the reason.

    ``"measured"`` needs the scene's ``theory.rheology`` file.

    Parameters
    ----------
    scene : Scene
        The validated scene.
    """
    path = scene.rheology_path()
    run, left = [], []
    for c in scene.hydro.closures:
        if c == "measured" and path is None:
            left.append((c, "the scene names no theory.rheology file"))
        else:
            run.append(c)
    return run, left


@dataclass(frozen=True)
class HydroOutput(StageOutput):
    """The hydrodynamics runs: one storage file per closure, and what did not run.

    Attributes
    ----------
    files : dict of str to Path
        ``profiles_<closure>.h5`` of every closure that ran.
    theta0 : dict of str to float
        The closures' base temperature as Eq. (cgtm), :math:`\\theta_0/2`, in
        :math:`U^2/4`.
    skipped : dict of str to str
        Closures that did not run, with the reason.
    nu0 : float
        The mean area fraction of the runs.
    closures : list of str
        The closures that ran, in the scene's order (``hydro.closures``; a record's
        mappings come back with their keys sorted).
    """

    files: dict[str, Path]
    theta0: dict[str, float]
    skipped: dict[str, str]
    nu0: float
    closures: list[str]

    def profiles(self, closure: str) -> FieldSeries:
        """The stored profiles of one closure (``nu, u, w, theta`` against :math:`\\tau`)."""
        return read_fields(self.files[closure])

    def field_files(self) -> dict[str, Path]:
        """The py-pde storage files of this result."""
        return {f"profiles_{c}": p for c, p in self.files.items()}
