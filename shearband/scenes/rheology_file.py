"""The rheology document a scene names (``theory.rheology``): where it is, whether it fits.

:func:`rheology_path` resolves the key against the scene file's directory;
:func:`check_rheology` is the loader's check of the file, so that a bad file is refused
before any stage runs; :func:`file_digest` is the SHA-256 the ``closures`` stage's
configuration holds, so an edited file reruns it.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

__all__ = ["check_measured", "check_rheology", "file_digest", "rheology_path"]


def rheology_path(value: str, scene_path: str | None) -> Path:
    """``theory.rheology`` as a path: a relative one is taken from the scene file's directory
    (from the working directory for a packaged scene or a scene without a file).

    Parameters
    ----------
    value : str
        The scene's ``theory.rheology`` value.
    scene_path : str or None
        The scene file (None for a packaged scene or none).
    """
    p = Path(value).expanduser()
    if p.is_absolute() or scene_path is None or not Path(scene_path).is_file():
        return p.resolve()
    return (Path(scene_path).resolve().parent / p).resolve()


def file_digest(path: Path) -> str:
    """SHA-256 of a file's bytes (hex)."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def check_rheology(path: Path, nu0: float, restitution: float) -> None:
    r"""Refuse a rheology file the ``closures`` stage could not use.

    Parameters
    ----------
    path : Path
        The rheology file (``shearband rheology`` output).
    nu0 : float
        The scene's area fraction :math:`\nu_0`.
    restitution : float
        The scene's restitution coefficient :math:`e`.

    Raises
    ------
    ValueError
        Naming the file and what is wrong: missing, not a rheology document, ``nu0`` outside
        its measured range, or a restitution more than
        :data:`~shearband.rheology.compare.RESTITUTION_TOLERANCE` away from the scene's.
    """
    from ..rheology.compare import RESTITUTION_TOLERANCE  # deferred: loads the theory
    from ..theory.measured_closures import MeasuredClosures  # deferred: as above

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


def check_measured(path: Path, nu0: float, eps: float) -> None:
    r"""Refuse a measured-coefficients file (``tdgl.measured``) the scene could not use.

    Parameters
    ----------
    path : Path
        The file (``shearband coeffs --from-dem ... --out``).
    nu0 : float
        The scene's area fraction :math:`\nu_0`.
    eps : float
        The scene's :math:`\epsilon = 2d/L`.

    Raises
    ------
    ValueError
        Naming the file and what is wrong: missing, not a measured-coefficients file, or
        coefficients of another area fraction (by more than 1e-3) or box (by more than
        0.1 % in :math:`\epsilon`).
    """
    from ..compare.measured_coefficients import read_measured  # deferred: loads the TDGL

    if not path.is_file():
        raise ValueError(
            f"file {path} does not exist (write one with `shearband coeffs --from-dem "
            "SPECTRUM.json [NONLINEAR.json] --for-box-length L --out FILE`)"
        )
    c = read_measured(path).coefficients
    if c.nu0 is None or abs(c.nu0 - nu0) > 1e-3:
        raise ValueError(f"{path} is for nu_0 = {c.nu0}, the scene has {nu0:.6g}")
    if abs(c.eps / eps - 1.0) > 1e-3:
        raise ValueError(
            f"{path} is for eps = {c.eps:.6g} (L = {2 / c.eps:.6g} d), the scene has "
            f"{eps:.6g} (L = {2 / eps:.6g} d): give --for-box-length to shearband coeffs"
        )
