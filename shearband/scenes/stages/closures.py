"""The ``closures`` stage: the theory with the paper, Enskog and measured closures side by side.

Planned when the scene names a rheology document (``theory.rheology``, a ``shearband rheology
--out`` file): :func:`shearband.rheology.coefficients_side_by_side` computes the base-state
temperature, ``sigma_c``, ``q_c``, ``D``, ``beta_bar``, ``gamma_bar`` and the regime at the
scene's ``(nu_0, L, e)`` with Table I and the printed Eq. (chi) ("paper"), with the Enskog
dissipation ("enskog") and with the DEM's measured pressure, viscosity and cooling
("measured"); the report lays the three columns side by side.  :func:`check_rheology` is the
scene loader's check of the file (it exists, reads as a rheology document, covers ``nu_0``
and was measured at the scene's restitution), so that a bad file is refused before any stage
runs.  The stage's configuration holds the file's SHA-256, so an edited file reruns it.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..results import CTX, Config, Inputs, StageContext, StageOutput

__all__ = ["ClosuresOutput", "check_rheology", "closures_stage", "file_digest", "rheology_path"]


@dataclass(frozen=True)
class ClosuresOutput(StageOutput):
    """The side-by-side table (:func:`shearband.rheology.coefficients_side_by_side`)."""

    table: dict[str, Any]


def rheology_path(value: str, scene_path: str | None) -> Path:
    """``theory.rheology`` as a path: a relative one is taken from the scene file's directory
    (from the working directory for a packaged scene or a scene without a file)."""
    p = Path(value).expanduser()
    if p.is_absolute() or scene_path is None or not Path(scene_path).is_file():
        return p.resolve()
    return (Path(scene_path).resolve().parent / p).resolve()


def file_digest(path: Path) -> str:
    """SHA-256 of a file's bytes (hex)."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def check_rheology(path: Path, nu0: float, restitution: float) -> None:
    """Refuse a rheology file the ``closures`` stage could not use.

    Raises
    ------
    ValueError
        Naming the file and what is wrong: missing, not a rheology document, ``nu0`` outside
        its measured range, or a restitution more than
        :data:`~shearband.rheology.compare.RESTITUTION_TOLERANCE` away from the scene's.
    """
    from ...rheology.compare import RESTITUTION_TOLERANCE
    from ...theory.measured_closures import MeasuredClosures

    if path.is_dir():
        raise ValueError(f"{path} is a directory, not a rheology file")
    if not path.is_file():
        raise ValueError(
            f"file {path} does not exist (write one with `shearband rheology --restitution E "
            "--area-fractions LO:HI:N --out FILE`)"
        )
    try:
        mc = MeasuredClosures.from_rheology(path)
    except (ValueError, TypeError, KeyError, OSError) as exc:
        raise ValueError(f"{path} is not a usable rheology document: {exc}") from None
    mc.check_nu0(nu0)
    if abs(mc.restitution - restitution) > RESTITUTION_TOLERANCE:
        raise ValueError(
            f"{path} was measured at restitution {mc.restitution:.6g}, the scene has "
            f"{restitution:.6g} (more than {RESTITUTION_TOLERANCE:g} apart)"
        )


def closures_stage(
    cfg: Config, inputs: Inputs, wd: Path, ctx: StageContext = CTX
) -> ClosuresOutput:
    """The three columns at the scene's ``(nu_0, L, e)`` (module docstring)."""
    from ...rheology import coefficients_side_by_side

    path = Path(cfg["rheology"])
    if file_digest(path) != cfg["sha256"]:
        raise ValueError(f"{path} changed after the scene was planned: run the scene again")
    table = coefficients_side_by_side(cfg["nu0"], cfg["box_length"], cfg["restitution"], path)
    table["file"] = str(path)
    return ClosuresOutput(table)
