"""The ``closures`` stage: the theory with the paper, Enskog and measured closures side by side.

Planned when the scene names a rheology document (``theory.rheology``, a ``shearband rheology
--out`` file): :func:`shearband.rheology.coefficients_side_by_side` computes the base-state
temperature, ``sigma_c``, ``q_c``, ``D``, ``beta_bar``, ``gamma_bar`` and the regime at the
scene's ``(nu_0, L, e)`` with Table I and the printed Eq. (chi) ("paper"), with the Enskog
dissipation ("enskog") and with the DEM's measured pressure, viscosity and cooling
("measured"); the report lays the three columns side by side.  The scene loader checks the
file (:func:`shearband.scenes.rheology_file.check_rheology`: it exists, reads as a rheology
document, covers ``nu_0`` and was measured at the scene's restitution), so that a bad file is
refused before any stage runs.  The stage's configuration holds the file's SHA-256, so an
edited file reruns it.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ...docstrings import fill_in_docstring
from ..results import CTX, Inputs, StageContext, StageOutput
from ..rheology_file import file_digest

if TYPE_CHECKING:
    from ..loader import Scene

__all__ = ["ClosuresConfig", "ClosuresOutput", "closures_stage"]


@dataclass(frozen=True)
class ClosuresConfig:
    """The rheology file (path and SHA-256) and the scene's ``(nu_0, L in d, e)``."""

    rheology: str
    sha256: str
    nu0: float
    box_length: float
    restitution: float

    @classmethod
    def from_scene(cls, scene: Scene) -> ClosuresConfig | None:
        """The closures of the scene's ``theory.rheology`` (None: the scene names none)."""
        path = scene.rheology_path()
        if path is None:
            return None
        box = scene.box()
        e = scene.contact_law().restitution
        return cls(str(path), file_digest(path), box.area_fraction, box.box_length, e)


@dataclass(frozen=True)
class ClosuresOutput(StageOutput):
    """The side-by-side table (:func:`shearband.rheology.coefficients_side_by_side`)."""

    table: dict[str, Any]


@fill_in_docstring
def closures_stage(
    cfg: ClosuresConfig, inputs: Inputs, wd: Path, ctx: StageContext = CTX
) -> ClosuresOutput:
    r"""The three columns at the scene's ``(nu_0, L, e)`` (module docstring).

    Parameters
    ----------
    cfg : ClosuresConfig
        The scene's :math:`(\nu_0, L, e)` (:math:`L` in :math:`d`) and rheology file.
    inputs : Inputs
        None used (the stage reads only its configuration).
    wd : Path
        {ARG_STAGE_DIR}
    ctx : StageContext
        {ARG_STAGE_CONTEXT}
    """
    from ...rheology import coefficients_side_by_side

    path = Path(cfg.rheology)
    if file_digest(path) != cfg.sha256:
        raise ValueError(f"{path} changed after the scene was planned: run the scene again")
    table = coefficients_side_by_side(cfg.nu0, cfg.box_length, cfg.restitution, path)
    table["file"] = str(path)
    return ClosuresOutput(table)
