"""The paper's reported comparison numbers (Sec. III D, captions of Figs. 3 and 4).

Used only to lay our fitted factors and errors *beside* the paper's; nothing is ever
fitted or tuned toward them.
"""

from __future__ import annotations

#: Scaling factors of Eq. (scaling) quoted in the caption of Fig. 3 (also used for Fig. 4).
PAPER_FACTORS: dict[str, float] = {
    "tau_star": 0.14,
    "a_nu": 0.24,
    "a_u": 0.02,
    "a_w": 1.96,
    "a_theta": 0.02,
}

#: zeta*_X(tau) quoted in the caption of Fig. 3, by tau (theta has no value at 4.8).
PAPER_ZETA_STAR: dict[str, dict[float, float]] = {
    "nu": {4.8: 1.6, 11.2: 0.9, 20.0: 0.75},
    "u": {4.8: 0.8, 11.2: 0.8, 20.0: 0.8},
    "w": {4.8: 1.5, 11.2: 1.1, 20.0: 1.8},
    "theta": {11.2: 1.6, 20.0: 1.35},
}

#: Relative errors, Eq. (err), of Figs. 3 (supercritical, nu_0 = 0.18) and 4 (subcritical).
PAPER_ERRORS: dict[str, dict[str, float]] = {
    "supercritical": {"nu": 0.09, "u": 0.07, "w": 0.10, "theta": 0.35},
    "subcritical": {"nu": 0.10, "u": 0.07, "w": 0.40, "theta": 0.43},
}

#: Times of the paper's profile comparison (Figs. 3-4); theta is not shown at 4.8.
PAPER_PROFILE_TAUS: tuple[float, ...] = (4.8, 11.2, 20.0)

#: The paper's regime boundary below Eq. (hybrid_GL5_red): ``beta_bar < 0`` (supercritical)
#: for ``nu_0 < 0.245``, ``beta_bar > 0`` (subcritical, quintic) above it.
PAPER_SUPERCRITICAL_BELOW: float = 0.245


def paper_case(nu0: float) -> str:
    """Which of the paper's Err tables a scene at ``nu0`` is shown beside.

    ``"supercritical"`` (Fig. 3) below :data:`PAPER_SUPERCRITICAL_BELOW`, else
    ``"subcritical"`` (Fig. 4): the paper's regime by density, for display only (the
    package's own regime comes from its theory, which may disagree).
    """
    return "supercritical" if nu0 < PAPER_SUPERCRITICAL_BELOW else "subcritical"
