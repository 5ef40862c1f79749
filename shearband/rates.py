r"""One rate result: a measured rate with its standard error, time unit, estimator and window.

Every estimator of the package that measures a rate returns (or holds) a :class:`Rate`:

* :func:`shearband.compare.fit_rate` returns a :class:`~shearband.compare.RateFit` whose
  ``rate`` is one (the band amplitude's rate, :math:`1/\tau`);
* :func:`shearband.modes.slow_rate.measured_slow_rate` returns one (:math:`1/(2d/U)`);
* :func:`shearband.modes.fluctuation_spectrum` and :func:`shearband.modes.fit_seeded` give a
  :class:`~shearband.modes.BranchEstimate` per branch, holding two: ``rate``
  (:math:`\operatorname{Re} \lambda`) and ``frequency`` (:math:`\operatorname{Im} \lambda`),
  :math:`1/(2d/U)`;
* :func:`shearband.modes.seed_sets.pooled_set_rates` gives one per seed set and a combined
  one (:math:`1/(2d/U)`).

The error is always ``err`` (one standard error); the time unit is always stated (``unit``:
:data:`PER_T`, per :math:`2d/U`, or :data:`PER_TAU`, per :math:`\tau = \epsilon^2 t`) and the window
is in the same time (:math:`2d/U` or ``tau``).  :meth:`Rate.in_unit` converts between the two with
the box's :math:`\epsilon = 2d/L`.  The files the package writes keep their own keys
(``rate_re_err``, ``rate_stderr``, ``stderr``, ...); the holders' ``to_dict`` methods write them.

``estimator`` names how the value and its error were obtained, one of :data:`ESTIMATORS`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

__all__ = ["ESTIMATORS", "PER_T", "PER_TAU", "UNITS", "Rate"]

#: Per unit time ``2d/U`` (the DEM's time).
PER_T = "1/(2d/U)"
#: Per unit ``tau = eps^2 t`` (the TDGL's slow time).
PER_TAU = "1/tau"
#: The units a rate may carry.
UNITS = (PER_T, PER_TAU)

#: The estimators and what their error is.
ESTIMATORS: dict[str, str] = {
    "seeded": (
        "damped exponentials fitted to a seeded replica mean, jackknife over replicas floored "
        "at FISHER_FACTOR x the fit's noise-model (Fisher) error (shearband.modes.seeded)"
    ),
    "seeded, pooled sets": "seeded sets of one point, the per-replica scatter pooled over the sets",
    "fluctuation": "generator of steady-state time correlations, block bootstrap",
    "replica scatter": "exponential fit to the replica mean, scatter of per-replica fits",
    "fit covariance": "exponential fit to the replica mean, the fit's own covariance",
    "single run": "exponential fit to one run, Ornstein-Uhlenbeck parametric bootstrap",
    "TDGL run (no noise)": "exponential fit to a noiseless TDGL run, no statistical error",
    "none": "not fitted",
}


@dataclass(frozen=True)
class Rate:
    r"""A measured rate (module docstring).

    Attributes
    ----------
    value : float
        The rate (negative: decay), in ``unit``; NaN when not measured.
    err : float
        Its standard error, in ``unit`` (NaN when unknown, 0 for an exact value).
    unit : str
        :data:`PER_T` (:math:`1/(2d/U)`) or :data:`PER_TAU` (:math:`1/\tau`).
    estimator : str
        One of :data:`ESTIMATORS`.
    window : tuple of float or None
        The times (or lags) the estimate used, in :math:`2d/U` for :data:`PER_T` and ``tau`` for
        :data:`PER_TAU`.
    n_points : int or None
        Samples in the window.
    n_replicas : int or None
        Independent runs the estimate used.

    Raises
    ------
    ValueError
        For a unit or an estimator outside the lists.
    """

    value: float
    err: float
    unit: str
    estimator: str
    window: tuple[float, float] | None = None
    n_points: int | None = None
    n_replicas: int | None = None

    def __post_init__(self) -> None:
        if self.unit not in UNITS:
            raise ValueError(f"unit = {self.unit!r} is not one of {UNITS}")
        if self.estimator not in ESTIMATORS:
            raise ValueError(f"estimator = {self.estimator!r} is not one of {tuple(ESTIMATORS)}")

    @property
    def measured(self) -> bool:
        """Whether there is a finite value."""
        return math.isfinite(self.value)

    @property
    def relative_error(self) -> float:
        r""":math:`\text{err} / \lvert \text{value}\rvert` (inf if the value is 0 or not finite)."""
        return abs(self.err / self.value) if self.measured and self.value else math.inf

    def in_unit(self, unit: str, eps: float) -> Rate:
        r"""The same rate in ``unit`` (window converted too).

        Parameters
        ----------
        unit : str
            :data:`PER_T` or :data:`PER_TAU`.
        eps : float
            The box's :math:`\epsilon = 2d/L` (:math:`\tau = \epsilon^2 t`), > 0.

        Returns
        -------
        Rate
        """
        if unit not in UNITS:
            raise ValueError(f"unit = {unit!r} is not one of {UNITS}")
        if not eps > 0:
            raise ValueError(f"eps = {eps!r} is outside the valid range (0, inf)")
        if unit == self.unit:
            return self
        e2 = eps**2
        if unit == PER_TAU:  # rates per tau are rates per t over eps^2; times in tau, eps^2 t

            def rate(x: float) -> float:
                return x / e2

            def time(x: float) -> float:
                return x * e2
        else:

            def rate(x: float) -> float:
                return x * e2

            def time(x: float) -> float:
                return x / e2

        window = None if self.window is None else (time(self.window[0]), time(self.window[1]))
        return replace(self, value=rate(self.value), err=rate(self.err), unit=unit, window=window)
