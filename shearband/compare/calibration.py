r"""Calibration of TDGL coefficients against a band's density-mode history.

The data are the relative density modes :math:`c_m(\tau)` of the DEM (one history, or one per
replica; :mod:`~shearband.compare.amplitude`), which fix :math:`s c_\nu \bar{A} / \nu_0`; the fitted
``betabar``/``gammabar`` therefore refer to the eigenvector normalisation ``c_nu`` and the amplitude
scale ``s`` passed in (:math:`\text{scale} = s c_\nu / \nu_0`).  The forward model is the 1D
amplitude equation (Eqs. red_TDGL3_layer, GL5_red), integrated from the first data row by the
fixed-step batched ETDRK4 of :class:`~shearband.compare.amplitude_model.AmplitudeModel`.

What is fitted, and how the answer is judged:

* **Objective.**  :math:`\chi^2 = \sum ((\text{model} - \text{data}) / \text{noise})^2 + \sum_p
  ((\theta_p - \mathtt{theory\_p}) / w_p)^2` over the real and imaginary parts of ``c_1..c_M`` after
  the first row: least squares with a Gaussian prior about the theory values of stated width ``w_p``
  (a
  :class:`Prior`; :math:`w_p = \mathtt{prior\_width} \times \lvert \mathtt{theory\_p}\rvert`), which
  keeps directions the data do not see at the theory value instead of letting them wander to where
  an optimiser stops. ``noise`` is the standard error of each mode (from the replicas' scatter) or,
  if not given, estimated from the residuals (stated in the message).
* **Convergence.**  ``scipy.optimize.least_squares`` (trf) to :math:`\text{xtol} = \text{ftol} =
  1\times 10^{-10}`; a fit that stops on its evaluation cap is ``converged = False`` and is never
  used as a result.  With a fixed-step model and no adaptive stopping point the result is the same
  arithmetic on every machine.
* **Error bars: profile likelihood.**  For every fitted coefficient the penalised :math:`\chi^2` is
  minimised over the others on a grid of its values; its 68 % interval is where the profile
  rises by less than 1 (:class:`Profile`).  Unlike the Jacobian's :math:`(J^T J)^{-1}`, this stays
  right where a direction is flat or the model is nonlinear.
* **Identifiability.**  A coefficient is *determined* by the data when its profile interval is
  at most half the prior's (``half_width <= IDENTIFY_RATIO w_p``): the data, not the prior, fix
  it.  ``D`` acts only on the envelope's modulation, so it also needs the neighbour modes
  (``m != m_b``) above their noise (:data:`MODULATION_POWER`): a pure band mode carries no
  information on ``D``, and a profile over noise-level modes is not to be trusted.
  :func:`calibrate_determined` fits all the named coefficients once, keeps the determined
  ones and fits those again with the others at their theory values; the coefficient set it
  returns holds no undetermined fitted value.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .amplitude_model import integrate_amplitude, model_modes
from .likelihood import (
    COEFFICIENT_NAMES,
    Prior,
    Profile,
    _jacobian,
    _noise_array,
    _Problem,
    _profile,
)

__all__ = [
    "COEFFICIENT_NAMES",
    "IDENTIFY_RATIO",
    "Calibration",
    "Prior",
    "Profile",
    "calibrate_amplitude",
    "calibrate_determined",
    "integrate_amplitude",
    "model_modes",
]

#: A coefficient is determined when its profile interval is at most this fraction of the
#: prior's width (the data shrink the prior at least twofold).
IDENTIFY_RATIO = 0.5

#: The neighbour modes (``m != m_b``) carry the envelope's modulation, the only thing ``D``
#: acts on: their mean power over their noise power (1 for pure noise) must exceed this for
#: ``D`` to count as determined.  Below it the profile of ``D`` is not to be trusted (the fit
#: can trade a noise-level modulation against ``D``, and the profile-likelihood interval
#: then comes out narrow around a spurious value).
MODULATION_POWER = 4.0


@dataclass
class Calibration:
    r"""Fitted TDGL coefficients, their profile-likelihood intervals and identifiability.

    Attributes
    ----------
    values : dict
        All coefficients (fitted and fixed).
    stderr : dict
        Half width of each fitted coefficient's profile interval (0 for fixed ones).
    fitted : tuple of str
        The coefficients fitted in this fit.
    determined : tuple of str
        Those the data determine (:data:`IDENTIFY_RATIO`).
    undetermined : tuple of str
        Named coefficients left at their theory values because the data do not determine
        them (filled by :func:`calibrate_determined`).
    screening : dict
        The profile intervals of the first fit of :func:`calibrate_determined` (every named
        coefficient, with the prior), which decided what is determined.
    profiles : dict of Profile
    reasons : dict of str
        Why a fitted coefficient is not determined, by name.
    prior : Prior or None
    converged : bool
        The least-squares fit met its tolerances (not its evaluation cap).
    rms : float
        RMS residual of the density modes (unscaled).
    chi2 : float
        Penalised :math:`\chi^2` at the optimum; ``dof`` the number of data minus fitted values.
    noise : float
        The RMS noise level per mode the residuals were scaled by.
    message : str
    initial_envelope : complex ndarray
        Envelope at the first time (of the first replica).
    """

    values: dict[str, float | None]
    stderr: dict[str, float]
    fitted: tuple[str, ...]
    determined: tuple[str, ...]
    profiles: dict[str, Profile]
    prior: Prior | None
    converged: bool
    rms: float
    chi2: float
    dof: int
    noise: float
    message: str = ""
    undetermined: tuple[str, ...] = ()
    screening: dict[str, tuple[float, float]] = field(default_factory=dict)
    reasons: dict[str, str] = field(default_factory=dict)
    initial_envelope: np.ndarray = field(default_factory=lambda: np.zeros(0, complex), repr=False)

    @property
    def success(self) -> bool:
        """Converged, and at least one coefficient determined: a result to use."""
        return self.converged and bool(self.determined)

    def interval(self, name: str) -> tuple[float, float]:
        """The 68 % profile interval of a fitted coefficient."""
        p = self.profiles[name]
        return p.low, p.high

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe summary."""
        return {
            "values": dict(self.values),
            "stderr": dict(self.stderr),
            "fitted": list(self.fitted),
            "determined": list(self.determined),
            "undetermined": list(self.undetermined),
            "intervals": {k: [p.low, p.high] for k, p in self.profiles.items()},
            "screening_intervals": {k: list(v) for k, v in self.screening.items()},
            "reasons": dict(self.reasons),
            "profiles": {k: p.to_dict() for k, p in self.profiles.items()},
            "prior": None if self.prior is None else self.prior.to_dict(),
            "converged": self.converged,
            "success": self.success,
            "rms": self.rms,
            "chi2": self.chi2,
            "dof": self.dof,
            "noise": self.noise,
            "message": self.message,
        }


def calibrate_amplitude(
    taus: Sequence[float],
    data_modes: np.ndarray,
    *,
    carrier_mode: int,
    scale: complex,
    fit: Sequence[str] = ("sigma_c", "D", "beta_bar"),
    fixed: Mapping[str, float | None] | None = None,
    initial: Mapping[str, float] | None = None,
    prior: Prior | None = None,
    noise: float | np.ndarray | None = None,
    eps: float = 0.0,
    n_grid: int = 32,
    d_max: float = 2.0,
    h_max: float = 0.1,
    fit_initial: bool = False,
    profiles: bool = True,
    max_nfev: int | None = None,
) -> Calibration:
    r"""Fit the amplitude equation's coefficients to density-mode histories (module docstring).

    Parameters
    ----------
    taus : sequence of float
        Times of the data (increasing); the first row gives the initial envelope.
    data_modes : complex array (T, M + 1) or (R, T, M + 1)
        Relative density modes ``c_m``, m = 0..M (``density_modes``), of one history or of R
        replicas (fitted jointly, each from its own first row).
    carrier_mode : int
        Mode number ``m_b`` of the band carrier (:math:`q = \pi m_b`).
    scale : complex
        :math:`s c_\nu / \nu_0` (amplitude scale times eigenvector density entry over nu_0).
    fit : sequence of str
        Coefficients to fit, among sigma_c, D, beta_bar, gamma_bar.
    fixed : mapping
        Values of the coefficients not fitted (gamma_bar None: cubic).
    initial : mapping
        Start values of the fitted coefficients (default: the prior's centre, else fixed).
    prior : Prior, optional
        Gaussian prior of the fitted coefficients (none: plain least squares).
    noise : float or array, optional
        Standard error of the real and imaginary part of each mode, broadcastable to
        (R, T, M); None: estimated from the residuals of a first fit (RMS over all).
    eps : float
        Multiplies the quintic term.
    n_grid : int
        Fourier grid of the model (>= 2 (M + m_b) + 2).
    d_max : float
        Upper bound of a fitted ``D``.
    h_max : float
        Largest ETDRK4 step of the forward model (tau).
    fit_initial : bool
        Also fit the initial envelope modes that the data fix (each replica's), with the
        first row as data; else the envelope is demodulated from the first row.
    profiles : bool
        Compute the profile likelihood of every fitted coefficient (else ``stderr`` is the
        Laplace estimate from the Jacobian and nothing is marked determined).
    max_nfev : int, optional
        Cap on the residual evaluations of each least-squares fit (default :math:`200 (k + 1)`
        for k free parameters); a fit that reaches it is not converged and gives no result.

    Returns
    -------
    Calibration
    """
    fit = tuple(fit)
    for name in fit:
        if name not in COEFFICIENT_NAMES:
            raise ValueError(f"fit contains {name!r}; valid: {COEFFICIENT_NAMES}")
    if not fit:
        raise ValueError("fit is empty: name at least one coefficient")
    t_data = np.asarray(taus, dtype=float)
    data = np.asarray(data_modes, dtype=complex)
    if data.ndim == 2:
        data = data[None]
    if data.ndim != 3 or data.shape[1] != t_data.size:
        raise ValueError(
            f"data_modes has shape {np.shape(data_modes)}, expected ({t_data.size}, M + 1) or "
            f"(R, {t_data.size}, M + 1)"
        )
    if t_data.size < len(fit) + 1:
        raise ValueError(f"{t_data.size} times cannot fix {len(fit)} coefficients")
    modes = data.shape[2] - 1
    if n_grid < 2 * (modes + carrier_mode) + 2:
        raise ValueError(
            f"n_grid = {n_grid} is too small for {modes} modes: the valid range "
            f"is >= {2 * (modes + carrier_mode) + 2}"
        )
    base: dict[str, float | None] = {"sigma_c": 0.0, "D": 0.0, "beta_bar": 0.0, "gamma_bar": None}
    base.update(fixed or {})
    start = {n: (prior.centre[n] if prior and n in prior.centre else base[n]) for n in fit}
    start = {
        n: (1.0 if n == "D" and not v else (0.0 if v is None else float(v)))
        for n, v in start.items()
    }
    start.update({k: float(v) for k, v in (initial or {}).items() if k in fit})
    shape = (data.shape[0], t_data.size - (0 if fit_initial else 1), modes)
    given = _noise_array(noise, shape)

    def problem(sigma: np.ndarray) -> _Problem:
        return _Problem(
            t_data, data, carrier_mode=carrier_mode, scale=scale, base=base, names=fit,
            prior=prior, noise=sigma, eps=eps, n_grid=n_grid, h_max=h_max,
            fit_initial=fit_initial, max_nfev=max_nfev,
        )  # fmt: skip

    init = problem(np.ones(shape))
    n_init = init.n_initial
    lo = np.array([0.0 if n == "D" else -np.inf for n in fit] + [-np.inf] * n_init)
    hi = np.array([d_max if n == "D" else np.inf for n in fit] + [np.inf] * n_init)
    x0 = np.concatenate([[start[n] for n in fit], init.initial_vector()])

    notes = []
    if given is None:  # the noise level from the residuals of a fit with unit weights
        unit = problem(np.ones(shape))
        unit.prior = None  # the data alone (a prior of unit-scaled width would dominate)
        xu, _, _, _ = unit.fit(x0, lo, hi)
        r = unit.data_residuals(xu[None])[0]
        level = float(np.sqrt(r @ r / max(r.size - x0.size, 1))) or 1e-12
        sigma = np.full(shape, level)
        notes.append(f"noise {level:.3g} per mode part estimated from the residuals")
        if prior is None:
            x0 = xu
    else:
        sigma = given
    prob = problem(sigma)
    x, chi2, converged, message = prob.fit(x0, lo, hi)
    rdata = prob.data_residuals(x[None])[0]
    n_data = rdata.size
    rms = float(np.sqrt(np.mean((rdata * np.concatenate([sigma.ravel()] * 2)) ** 2)))
    if not np.all(np.isfinite(prob.predict(x[None]))):
        converged, message = False, "the model blows up at the optimum"
    values = dict(base)
    values.update({n: float(v) for n, v in zip(fit, x[: len(fit)], strict=True)})
    profs: dict[str, Profile] = {}
    stderr = {n: 0.0 for n in COEFFICIENT_NAMES}
    determined: list[str] = []
    reasons: dict[str, str] = {}
    neighbours = [m - 1 for m in range(1, modes + 1) if m != carrier_mode]
    seen = data[:, prob.rows :, 1:][:, :, neighbours]
    modulation = (
        float(np.mean(np.abs(seen) ** 2 / (2.0 * sigma[:, :, neighbours] ** 2)))
        if neighbours
        else 0.0
    )
    if converged:
        jac = _jacobian(prob, x, hi)
        cov = np.linalg.pinv(jac.T @ jac)
        laplace = np.sqrt(np.clip(np.diag(cov), 0, None))
        for j, n in enumerate(fit):  # the coefficients (not the initial envelope)
            w = prior.width.get(n) if prior is not None else None
            span = 2.0 * float(laplace[j]) if laplace[j] > 0 else (w or 1.0)
            if w is not None:
                span = min(span, 2.0 * w)
            if not profiles:
                stderr[n] = float(laplace[j])
                continue
            p = _profile(prob, x, chi2, j, lo, hi, span=max(span, 1e-9))
            profs[n] = p
            stderr[n] = p.half_width
            bound = IDENTIFY_RATIO * w if w is not None else IDENTIFY_RATIO * abs(x[j])
            if n == "D" and modulation < MODULATION_POWER:
                reasons[n] = (
                    f"the envelope has no modulation above noise (neighbour-mode power "
                    f"{modulation:.2g} x the noise's)"
                )
            elif not (math.isfinite(p.half_width) and p.half_width <= bound):
                reasons[n] = (
                    f"profile interval +-{p.half_width:.3g}, more than {IDENTIFY_RATIO:g} x the "
                    f"prior's +-{w:.3g}"
                    if w is not None
                    else f"profile interval +-{p.half_width:.3g} wider than half the value"
                )
            else:
                determined.append(n)
    else:
        notes.append(f"the fit did not converge ({message})")
    if prior is not None:
        notes.append(prior.describe(fit))
    env = prob.envelopes(x[None])[0, 0]
    return Calibration(
        values=values,
        stderr=stderr,
        fitted=fit,
        determined=tuple(determined),
        profiles=profs,
        reasons=reasons,
        prior=prior,
        converged=converged,
        rms=rms,
        chi2=chi2,
        dof=n_data - x.size,
        noise=float(np.sqrt(np.mean(sigma**2))),
        message="; ".join([message] + notes),
        initial_envelope=env,
    )


def calibrate_determined(
    taus: Sequence[float],
    data_modes: np.ndarray,
    *,
    fit: Sequence[str],
    theory: Mapping[str, float | None],
    prior: Prior,
    **kwargs: Any,
) -> Calibration:
    """Fit only what the data determine (module docstring).

    First all of ``fit`` with the prior; then the determined ones again, the others at their
    ``theory`` values (``theory`` also gives the coefficients not named in ``fit``).  The
    result's ``undetermined`` names the coefficients left at theory; if none is determined,
    the first fit is returned (``success`` is False: there is no calibrated set to use).

    Parameters
    ----------
    taus : sequence of float
        Times of the data, in :math:`\\tau` (increasing).
    data_modes : numpy.ndarray
        Relative density modes, complex :math:`(T, M + 1)` or :math:`(R, T, M + 1)`
        (:func:`calibrate_amplitude`).
    fit : sequence of str
        Names of the coefficients to fit (of :data:`COEFFICIENT_NAMES`).
    theory : mapping of str to float or None
        The theory's coefficients: the values of the ones not fitted, and of the ones the
        data do not determine.
    prior : Prior
        The Gaussian prior about the theory values.
    **kwargs
        Passed on to :func:`calibrate_amplitude` (``carrier_mode`` and ``scale`` are needed).

    Returns
    -------
    Calibration
        The second fit (or the first, see above), with ``undetermined`` and ``screening``.
    """
    fixed = {k: theory.get(k) for k in COEFFICIENT_NAMES}
    first = calibrate_amplitude(taus, data_modes, fit=fit, fixed=fixed, prior=prior, **kwargs)
    first.screening = {n: first.interval(n) for n in first.profiles}
    if not first.converged or not first.determined:
        first.undetermined = tuple(n for n in fit if n not in first.determined)
        return first
    keep = tuple(n for n in fit if n in first.determined)
    if keep == tuple(fit):
        return first
    start = {n: float(v) for n in keep if (v := first.values[n]) is not None}
    second = calibrate_amplitude(
        taus,
        data_modes,
        fit=keep,
        fixed=fixed,
        prior=prior,
        initial=start,
        **kwargs,
    )
    second.undetermined = tuple(n for n in fit if n not in keep)
    second.screening = first.screening
    second.reasons = {**first.reasons, **second.reasons}
    if second.converged and tuple(second.determined) != keep:
        lost = [n for n in keep if n not in second.determined]
        second.message += f"; {', '.join(lost)} no longer determined with the others fixed"
    return second
