"""The penalised least-squares problem of the calibration and its profile likelihood.

:class:`_Problem` holds the data (one history or replicas), the forward model
(:class:`~shearband.compare.amplitude_model.AmplitudeModel`), the noise and the
:class:`Prior`, and evaluates scaled residuals for whole batches of parameter vectors (a
Jacobian or a profile in one model call); :func:`_profile` scans one coefficient with the others
re-fitted.  :mod:`shearband.compare.calibration` is the public face (what is fitted, what is
determined); this module is split from it only to keep both under 600 lines.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import least_squares

from .amplitude import envelope_to_modes, modes_to_envelope
from .amplitude_model import AmplitudeModel

__all__ = ["COEFFICIENT_NAMES", "WIDTH_FLOOR", "Prior", "Profile"]

COEFFICIENT_NAMES: tuple[str, ...] = ("sigma_c", "D", "beta_bar", "gamma_bar")

#: Floor of a prior width (a theory value of 0 still gets a prior of finite width).
WIDTH_FLOOR = {"sigma_c": 0.05, "D": 0.01, "beta_bar": 0.1, "gamma_bar": 1.0}


@dataclass(frozen=True)
class Prior:
    r"""Gaussian prior about the theory values: :math:`\theta_p \sim N(c_p, w_p^2)`."""

    centre: dict[str, float]
    width: dict[str, float]

    @classmethod
    def relative(cls, theory: Mapping[str, float | None], relative_width: float) -> Prior:
        r"""Widths ``relative_width`` :math:`\times \lvert \text{theory value} \rvert` (at least
        :data:`WIDTH_FLOOR`).

        Parameters
        ----------
        theory : mapping of str to float or None
            Theory values, the centres (None entries are left out).
        relative_width : float
            Width relative to :math:`|\\text{theory value}|` (> 0, dimensionless).

        Returns
        -------
        Prior
            Centres the theory values, widths :math:`\\max(r |v|, \\text{floor})`.

        Raises
        ------
        ValueError
            If ``relative_width`` is not a finite positive number.
        """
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
    r"""The profile of the penalised :math:`\chi^2` of one coefficient.

    Attributes
    ----------
    values, delta_chi2 : ndarray
        Grid of the coefficient and :math:`\chi^2_\mathrm{min}(\text{value}) - \chi^2_\mathrm{min}`
        (the others re-fitted).
    low, high : float
        The 68 % interval (:math:`\Delta\chi^2 \le 1`); ``-inf``/``inf`` where the profile stays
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
        self.model = AmplitudeModel(list(taus), n_grid, h_max=h_max)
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


def _jacobian(prob: _Problem, x: np.ndarray, hi: np.ndarray) -> np.ndarray:
    steps = 1e-6 * np.maximum(np.abs(x), 1e-2)
    sign = np.where(x + steps > hi, -1.0, 1.0)
    r = prob.residuals(np.vstack([x, x + np.diag(sign * steps)]))
    return ((r[1:] - r[0]) / (sign * steps)[:, None]).T
