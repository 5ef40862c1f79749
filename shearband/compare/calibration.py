"""Calibration of TDGL coefficients against a band's density-mode history.

The data are the relative density modes ``c_m(tau)`` of the DEM (one history, or one per
replica; :mod:`~shearband.compare.amplitude`), which fix ``s c_nu Abar / nu_0``; the fitted
``betabar``/``gammabar`` therefore refer to the eigenvector normalisation ``c_nu`` and the
amplitude scale ``s`` passed in (``scale = s c_nu / nu_0``).  The forward model is the 1D
amplitude equation (Eqs. red_TDGL3_layer, GL5_red), integrated from the first data row by the
fixed-step batched ETDRK4 of :class:`~shearband.compare.amplitude_model.AmplitudeModel`.

What is fitted, and how the answer is judged:

* **Objective.**  ``chi^2 = sum ((model - data) / noise)^2 + sum_p ((theta_p - theory_p) /
  w_p)^2`` over the real and imaginary parts of ``c_1..c_M`` after the first row: least
  squares with a Gaussian prior about the theory values of stated width ``w_p`` (a
  :class:`Prior`; ``w_p = prior_width x |theory_p|``), which keeps directions the data do not
  see at the theory value instead of letting them wander to where an optimiser stops.
  ``noise`` is the standard error of each mode (from the replicas' scatter) or, if not given,
  estimated from the residuals (stated in the message).
* **Convergence.**  ``scipy.optimize.least_squares`` (trf) to ``xtol = ftol = 1e-10``; a fit that
  stops on its evaluation cap is ``converged = False`` and is never used as a result.  With a
  fixed-step model and no adaptive stopping point the result is the same arithmetic on every
  machine.
* **Error bars: profile likelihood.**  For every fitted coefficient the penalised ``chi^2`` is
  minimised over the others on a grid of its values; its 68 % interval is where the profile
  rises by less than 1 (:class:`Profile`).  Unlike the Jacobian's ``(J^T J)^-1``, this stays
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
from scipy.optimize import least_squares

from .amplitude import envelope_to_modes, modes_to_envelope
from .amplitude_model import AmplitudeModel, integrate_amplitude, model_modes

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

COEFFICIENT_NAMES: tuple[str, ...] = ("sigma_c", "D", "beta_bar", "gamma_bar")

#: A coefficient is determined when its profile interval is at most this fraction of the
#: prior's width (the data shrink the prior at least twofold).
IDENTIFY_RATIO = 0.5

#: The neighbour modes (``m != m_b``) carry the envelope's modulation, the only thing ``D``
#: acts on: their mean power over their noise power (1 for pure noise) must exceed this for
#: ``D`` to count as determined.  Below it the profile of ``D`` is not to be trusted (the fit
#: can trade a noise-level modulation against ``D``, and the profile-likelihood interval
#: then comes out narrow around a spurious value).
MODULATION_POWER = 4.0

#: Floor of a prior width (a theory value of 0 still gets a prior of finite width).
WIDTH_FLOOR = {"sigma_c": 0.05, "D": 0.01, "beta_bar": 0.1, "gamma_bar": 1.0}


@dataclass(frozen=True)
class Prior:
    """Gaussian prior about the theory values: ``theta_p ~ N(centre_p, width_p^2)``."""

    centre: dict[str, float]
    width: dict[str, float]

    @classmethod
    def relative(cls, theory: Mapping[str, float | None], relative_width: float) -> Prior:
        """Widths ``relative_width x |theory value|`` (at least :data:`WIDTH_FLOOR`)."""
        if not relative_width > 0 or not math.isfinite(relative_width):
            raise ValueError(f"relative_width = {relative_width} must be > 0")
        centre = {k: float(v) for k, v in theory.items() if v is not None}
        width = {
            k: max(relative_width * abs(v), WIDTH_FLOOR.get(k, 0.0)) for k, v in centre.items()
        }
        return cls(centre, width)

    def describe(self, names: Sequence[str]) -> str:
        """One line: the prior of the named coefficients."""
        parts = [f"{k} = {self.centre[k]:.4g} +- {self.width[k]:.3g}" for k in names]
        return "Gaussian prior about the theory values: " + ", ".join(parts)

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe form."""
        return {"centre": dict(self.centre), "width": dict(self.width)}


@dataclass(frozen=True)
class Profile:
    """The profile of the penalised ``chi^2`` of one coefficient.

    Attributes
    ----------
    values, delta_chi2 : ndarray
        Grid of the coefficient and ``chi^2_min(value) - chi^2_min`` (the others re-fitted).
    low, high : float
        The 68 % interval (``delta_chi2 <= 1``); ``-inf``/``inf`` where the profile stays
        below 1 to the end of the scanned range (not bounded by the data).
    """

    values: np.ndarray
    delta_chi2: np.ndarray
    low: float
    high: float

    @property
    def half_width(self) -> float:
        """Half the interval (``inf`` if open)."""
        return 0.5 * (self.high - self.low)

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe form (an open end is null)."""
        return {
            "values": self.values.tolist(),
            "delta_chi2": self.delta_chi2.tolist(),
            "low": self.low if math.isfinite(self.low) else None,
            "high": self.high if math.isfinite(self.high) else None,
        }


@dataclass
class Calibration:
    """Fitted TDGL coefficients, their profile-likelihood intervals and identifiability.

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
        Penalised ``chi^2`` at the optimum; ``dof`` the number of data minus fitted values.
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


class _Problem:
    """The penalised least-squares problem of one calibration (residuals in batches)."""

    def __init__(
        self,
        taus: np.ndarray,
        data: np.ndarray,
        *,
        carrier_mode: int,
        scale: complex,
        base: dict[str, float | None],
        names: tuple[str, ...],
        prior: Prior | None,
        noise: np.ndarray,
        eps: float,
        n_grid: int,
        h_max: float,
        fit_initial: bool = False,
        max_nfev: int | None = None,
    ) -> None:
        self.max_nfev = max_nfev
        self.data = data  # (R, T, M + 1)
        self.modes = data.shape[2] - 1
        self.mb = carrier_mode
        self.scale = scale
        self.base = base
        self.names = names
        self.prior = prior
        self.noise = noise  # (R or 1, T or 1, M or 1), broadcastable to the residual rows
        self.eps = eps
        self.model = AmplitudeModel(taus, n_grid, h_max=h_max)
        self.a0 = np.stack(
            [
                modes_to_envelope(d[0], carrier_mode=carrier_mode, scale=scale, n=n_grid)
                for d in data
            ]
        )
        # the envelope modes alpha_j the data fix: j = m - m_b for the density modes m = 1..M
        jj = np.fft.fftfreq(n_grid, 1.0 / n_grid).astype(int)
        known = (jj >= 1 - carrier_mode) & (jj <= self.modes - carrier_mode)
        self.free_init = np.flatnonzero(known) if fit_initial else np.zeros(0, int)
        self.alpha0 = np.fft.fft(self.a0, axis=1) / n_grid  # (R, n)
        self.rows = 0 if fit_initial else 1  # the first row is data only when it is fitted

    @property
    def n_initial(self) -> int:
        """Number of fitted initial-envelope parameters (real and imaginary parts)."""
        return 2 * self.free_init.size * self.data.shape[0]

    def initial_vector(self) -> np.ndarray:
        """The initial-envelope parameters of the data's first rows."""
        a = self.alpha0[:, self.free_init]
        return np.concatenate([a.real.ravel(), a.imag.ravel()])

    def envelopes(self, x: np.ndarray) -> np.ndarray:
        """Initial envelopes (B, R, n) of the parameter vectors ``x``."""
        b, r = x.shape[0], self.data.shape[0]
        if not self.free_init.size:
            return np.broadcast_to(self.a0, (b, r, self.a0.shape[1]))
        k = self.free_init.size * r
        tail = x[:, len(self.names) :]
        al = np.broadcast_to(self.alpha0, (b, r, self.alpha0.shape[1])).copy()
        al[:, :, self.free_init] = (tail[:, :k] + 1j * tail[:, k:]).reshape(b, r, -1)
        return np.fft.ifft(al, axis=2) * self.alpha0.shape[1]

    def coefficients(self, x: np.ndarray) -> np.ndarray:
        """(B, 4) coefficient sets of the parameter vectors ``x`` (B, len(names))."""
        x = np.atleast_2d(x)
        full = np.empty((x.shape[0], 4))
        for i, name in enumerate(COEFFICIENT_NAMES):
            v = self.base.get(name)
            full[:, i] = 0.0 if v is None else float(v)
        for j, name in enumerate(self.names):
            full[:, COEFFICIENT_NAMES.index(name)] = x[:, j]
        return full

    def predict(self, x: np.ndarray) -> np.ndarray:
        """Predicted modes (B, R, T, M + 1) of the parameter vectors ``x`` (B, k)."""
        c = self.coefficients(x)
        b, r = c.shape[0], self.data.shape[0]
        rep = np.repeat
        traj = self.model.run(
            self.envelopes(np.atleast_2d(x)).reshape(b * r, -1),
            rep(c[:, 0], r),
            rep(c[:, 1], r),
            rep(c[:, 2], r),
            rep(self.eps * c[:, 3], r),  # gamma_bar None counts as 0: the cubic equation
        )
        pred = envelope_to_modes(traj, carrier_mode=self.mb, scale=self.scale, modes=self.modes)
        return pred.reshape(b, r, *pred.shape[1:])

    def data_residuals(self, x: np.ndarray) -> np.ndarray:
        """Scaled data residuals (B, n_data); 1e3 where the model blew up."""
        pred = self.predict(x)
        b = pred.shape[0]
        i = self.rows
        d = (pred[:, :, i:, 1:] - self.data[None, :, i:, 1:]) / self.noise[None]
        out = np.concatenate([d.real.reshape(b, -1), d.imag.reshape(b, -1)], axis=1)
        return np.where(np.isfinite(out), out, 1e3)

    def prior_residuals(self, x: np.ndarray) -> np.ndarray:
        x = np.atleast_2d(x)
        if self.prior is None:
            return np.zeros((x.shape[0], 0))
        cols = [
            (x[:, j] - self.prior.centre[n]) / self.prior.width[n]
            for j, n in enumerate(self.names)
            if n in self.prior.centre
        ]
        return np.stack(cols, axis=1) if cols else np.zeros((x.shape[0], 0))

    def residuals(self, x: np.ndarray) -> np.ndarray:
        return np.concatenate([self.data_residuals(x), self.prior_residuals(x)], axis=1)

    def fit(
        self,
        x0: np.ndarray,
        lo: np.ndarray,
        hi: np.ndarray,
        fixed: Mapping[int, float] | None = None,
        tol: float = 1e-10,
    ) -> tuple[np.ndarray, float, bool, str]:
        """Minimise over the free entries of x (``fixed``: index -> value); (x, chi2, ok, msg).

        ``tol`` is least_squares' ``xtol`` = ``ftol`` = ``gtol`` (the profile points use a
        looser one: they need ``chi^2`` to ~1e-5, not the optimum's last digits).
        """
        fixed = dict(fixed or {})
        free = [i for i in range(x0.size) if i not in fixed]

        def full(xf: np.ndarray) -> np.ndarray:
            xs = np.atleast_2d(xf)
            out = np.empty((xs.shape[0], x0.size))
            for i, v in fixed.items():
                out[:, i] = v
            out[:, free] = xs
            return out

        def fun(xf: np.ndarray) -> np.ndarray:
            return self.residuals(full(xf))[0]

        def jac(xf: np.ndarray) -> np.ndarray:
            steps = 1e-6 * np.maximum(np.abs(xf), 1e-2)
            # forward differences inside the bounds (backward at an upper bound)
            sign = np.where(xf + steps > hi[free], -1.0, 1.0)
            pts = np.vstack([xf, xf + np.diag(sign * steps)])
            r = self.residuals(full(pts))
            return ((r[1:] - r[0]) / (sign * steps)[:, None]).T

        start = np.clip(x0[free], lo[free], hi[free])
        sol = least_squares(
            fun,
            start,
            jac=jac,
            bounds=(lo[free], hi[free]),
            method="trf",
            x_scale="jac",
            xtol=tol,
            ftol=tol,
            gtol=tol,
            max_nfev=self.max_nfev or 200 * (len(free) + 1),
        )
        x = x0.copy()
        x[free] = sol.x
        for i, v in fixed.items():
            x[i] = v
        return x, float(sol.fun @ sol.fun), bool(sol.status > 0), str(sol.message)


def _profile(
    prob: _Problem,
    x: np.ndarray,
    chi2: float,
    j: int,
    lo: np.ndarray,
    hi: np.ndarray,
    span: float,
    points: int = 2,
    extend: int = 3,
) -> Profile:
    """Profile of parameter ``j`` about the optimum ``x``.

    Each side is scanned in ``points`` steps out to ``span``, then to 3, 9 and 27 times that
    (``extend``), until the profile rises above 1 or the parameter's bound is reached; the
    others are re-fitted at every point, started from the previous one.
    """
    pts: dict[float, float] = {float(x[j]): 0.0}
    ends = []
    for side in (-1.0, 1.0):
        xs, reach, width = x.copy(), 0.0, span
        end = side * math.inf
        last_v, last_d = float(x[j]), 0.0
        for _ in range(extend + 1):
            for dist in np.linspace(reach, width, points + 1)[1:]:
                v = float(np.clip(x[j] + side * dist, lo[j], hi[j]))
                if len(x) > 1:
                    xs, c2, _, _ = prob.fit(xs, lo, hi, fixed={j: v}, tol=1e-7)
                else:
                    c2 = float(np.sum(prob.residuals(np.array([[v]]))[0] ** 2))
                d = max(c2 - chi2, 0.0)
                pts[v] = d
                if d > 1.0:  # the crossing, interpolated linearly in delta chi^2
                    end = last_v + (v - last_v) * (1.0 - last_d) / (d - last_d)
                    break
                last_v, last_d = v, d
                if v in (lo[j], hi[j]):  # bounded by the parameter's range, not by the data
                    end = v
                    break
            if math.isfinite(end):
                break
            reach, width = width, 3.0 * width
        ends.append(float(end))
    vals = np.array(sorted(pts))
    return Profile(vals, np.array([pts[v] for v in vals]), ends[0], ends[1])


def _noise_array(noise: Any, shape: tuple[int, int, int]) -> np.ndarray | None:
    if noise is None:
        return None
    arr = np.asarray(noise, dtype=float)
    try:
        out = np.broadcast_to(arr, shape).copy()
    except ValueError:
        raise ValueError(f"noise has shape {arr.shape}, not broadcastable to {shape}") from None
    if not np.all(np.isfinite(out)) or np.any(out <= 0):
        raise ValueError("noise must be finite and > 0")
    return out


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
    """Fit the amplitude equation's coefficients to density-mode histories (module docstring).

    Parameters
    ----------
    taus : sequence of float
        Times of the data (increasing); the first row gives the initial envelope.
    data_modes : complex array (T, M + 1) or (R, T, M + 1)
        Relative density modes ``c_m``, m = 0..M (``density_modes``), of one history or of R
        replicas (fitted jointly, each from its own first row).
    carrier_mode : int
        Mode number ``m_b`` of the band carrier (``q = pi m_b``).
    scale : complex
        ``s c_nu / nu_0`` (amplitude scale times eigenvector density entry over nu_0).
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
        Cap on the residual evaluations of each least-squares fit (default ``200 (k + 1)``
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


def _jacobian(prob: _Problem, x: np.ndarray, hi: np.ndarray) -> np.ndarray:
    steps = 1e-6 * np.maximum(np.abs(x), 1e-2)
    sign = np.where(x + steps > hi, -1.0, 1.0)
    r = prob.residuals(np.vstack([x, x + np.diag(sign * steps)]))
    return ((r[1:] - r[0]) / (sign * steps)[:, None]).T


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
    start = {n: first.values[n] for n in keep}
    second = calibrate_amplitude(
        taus,
        data_modes,
        fit=keep,
        fixed=fixed,
        prior=prior,
        initial=start,
        **kwargs,  # type: ignore[arg-type]
    )
    second.undetermined = tuple(n for n in fit if n not in keep)
    second.screening = first.screening
    second.reasons = {**first.reasons, **second.reasons}
    if second.converged and tuple(second.determined) != keep:
        lost = [n for n in keep if n not in second.determined]
        second.message += f"; {', '.join(lost)} no longer determined with the others fixed"
    return second
