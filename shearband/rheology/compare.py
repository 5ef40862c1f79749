"""The theory at one scene with three closures side by side: printed, Enskog, measured.

:func:`coefficients_side_by_side` is what a scene report calls to show how the constitutive
laws move the theory's predictions: the base-state temperature, the leading layering growth
rate ``sigma_c``, ``D``, ``beta_bar``, ``gamma_bar`` and the regime, with Table I and the
printed Eq. (chi), with the Enskog dissipation, and with the DEM's measured pressure,
viscosity and cooling (:meth:`shearband.theory.MeasuredClosures.from_rheology`).
"""

from __future__ import annotations

import math
import os
from typing import Any

__all__ = ["RESTITUTION_TOLERANCE", "coefficients_side_by_side"]

#: Largest difference between the scene's and the rheology's restitution accepted (the
#: measured column then uses the rheology's, and says so).
RESTITUTION_TOLERANCE: float = 5e-3

#: Scalars of each column.
COLUMNS: tuple[str, ...] = (
    "theta0", "T0", "sigma_c", "q_c", "D", "beta_bar", "gamma_bar", "regime",
    "linearly_stable", "restitution", "dissipation",
)  # fmt: skip


def _column(rec: Any, eps: float) -> dict[str, Any]:
    return {
        "theta0": rec.theta0,
        "T0": rec.theta0 / eps**2,
        "sigma_c": rec.sigma_c,
        "q_c": rec.q_c,
        "D": rec.D,
        "beta_bar": rec.beta_bar,
        "gamma_bar": rec.gamma_bar,
        "regime": rec.regime,
        "linearly_stable": rec.linearly_stable,
        "restitution": rec.restitution,
        "dissipation": rec.dissipation,
    }


def coefficients_side_by_side(
    nu0: float,
    box_length: float,
    restitution: float,
    rheology: str | os.PathLike | Any,
    *,
    degree: int | str = "auto",
    kelvin: bool = False,
) -> dict[str, Any]:
    r"""Theory coefficients at :math:`(\nu_0, L, e)` with the printed, Enskog and measured closures.

    Parameters
    ----------
    nu0 : float
        Mean area fraction of the scene.
    box_length : float
        Box side ``L`` in ``d`` (:math:`\epsilon = 2/L`).
    restitution : float
        The scene's restitution coefficient (columns "paper" and "enskog").
    rheology : path or MeasuredClosures
        A ``shearband rheology --json`` file (fitted with ``degree``), or measured closures.
    degree : int or "auto"
        Degree of the closure fits (:func:`~shearband.theory.measured_closures.fit_ratio`).
    kelvin : bool
        Also compute the ``D1, D2`` tables (slower).

    Returns
    -------
    dict
        ``nu0``, ``box_length``, ``eps``, and the columns ``paper``, ``enskog``, ``measured`` (each:
        :data:`COLUMNS`; ``theta0`` is :math:`\langle \lvert V\rvert ^2 \rangle` in :math:`(U/2)^2`,
        :math:`T_0 = \theta_0/\epsilon^2`), ``measured_closures`` (the fits and what stays
        theoretical), ``notes`` (e.g. the restitution used by the measured column).

    Raises
    ------
    ValueError
        If ``nu0`` is outside the measured range, or the restitutions differ by more than
        :data:`RESTITUTION_TOLERANCE`.
    """
    from ..theory import compute_coefficients  # deferred: loads scipy
    from ..theory.measured_closures import MeasuredClosures  # deferred: loads scipy

    mc = (
        rheology
        if isinstance(rheology, MeasuredClosures)
        else MeasuredClosures.from_rheology(rheology, degree)
    )
    assert isinstance(mc, MeasuredClosures)
    eps = 2.0 / float(box_length)
    notes = []
    if abs(mc.restitution - restitution) > RESTITUTION_TOLERANCE:
        raise ValueError(
            f"restitution = {restitution!r} of the scene and {mc.restitution!r} of the rheology "
            f"data differ by more than {RESTITUTION_TOLERANCE}: measure the rheology at the "
            "scene's restitution"
        )
    if mc.restitution != restitution:
        notes.append(
            f"the measured column uses the rheology's restitution {mc.restitution:.6g} "
            f"(scene: {restitution:.6g}) for the functions that stay theoretical"
        )
    out: dict[str, Any] = {"nu0": nu0, "box_length": float(box_length), "eps": eps}
    for label in ("paper", "enskog"):
        rec = compute_coefficients(nu0, restitution, eps, dissipation=label, kelvin=kelvin)
        out[label] = _column(rec, eps)
    rec = compute_coefficients(nu0, mc.restitution, eps, closures=mc, kelvin=kelvin)
    out["measured"] = _column(rec, eps)
    out["measured_closures"] = mc.describe()
    out["notes"] = notes
    if not math.isfinite(out["measured"]["sigma_c"]):  # pragma: no cover - defensive
        notes.append("the measured column has a non-finite growth rate")
    return out
