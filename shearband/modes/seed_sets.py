"""Independent seed sets of one point: rates with a pooled replica error, and their agreement.

A seeded rate (:func:`~.seeded.fit_seeded`) carries a delete-one jackknife error over its
``R`` replicas.  That error is itself an estimate with :math:`R - 1` degrees of freedom: at
``R = 8`` its relative scatter is about :math:`1/\\sqrt{2 (R - 1)} = 27 \\%` (more when the
per-replica rates are not Gaussian, as in the DEM), and a set whose replicas happen to agree
gets an error several times too small.  Weighted by their own errors, independent sets then
scatter beyond them (a chi^2/dof of 2 to 6 from six DEM sets of 8 replicas at
``nu_0 = 0.18``, ``L = 60``, dominated by the one set whose jackknife error was three times
smaller than the others'; docs/spectrum.md).  Neither the start of the fit window nor the
model choice removes it (the same sets fitted with the slow branch alone, from ``t = 25`` to
``800``, give the same picture).

The per-replica scatter of the rate is a property of the point (box, density, start, window),
not of the set: :func:`pooled_set_rates` pools it over every replica of every set,

.. math:: v = \\frac{\\sum_i (R_i - 1)\\, R_i\\, V_i}{\\sum_i (R_i - 1)}, \\qquad
          \\sigma_i = \\sqrt{v / R_i},

(``V_i`` the jackknife variance of set ``i``), so that each set's error has
:math:`\\sum_i (R_i - 1)` degrees of freedom instead of :math:`R_i - 1`, and reports the sets'
:math:`\\chi^2` about their weighted mean (:math:`k - 1` degrees of freedom for ``k`` sets; for
consistent errors :math:`\\chi^2/\\text{dof}` is 1 with a standard deviation :math:`\\sqrt{2/(k -
1)}`).  The combined rate is the weighted mean with the pooled errors.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..rates import PER_T, Rate
from .seeded import SeededResult

__all__ = ["SeedSets", "pooled_errors", "pooled_set_rates"]


@dataclass(frozen=True)
class SeedSets:
    r"""Independent seed sets of one point (module docstring).

    Attributes
    ----------
    branch : str
        The branch compared (``"slow"``).
    sets : list of Rate
        Each set's rate (:math:`\operatorname{Re} \lambda`, :math:`1/(2d/U)`) with its pooled error
        (estimator ``"seeded, pooled sets"``).
    jackknife_err : list of float
        Each set's own jackknife error (:math:`1/(2d/U)`).
    combined : Rate
        The weighted mean of the sets with its error.
    chi2 : float
        :math:`\sum_i (r_i - \operatorname{mean})^2 / \sigma_i^2` with the pooled errors.
    dof : int
        :math:`k - 1`.
    chi2_own : float
        The same with each set's own jackknife error (the check the pooled errors pass and
        the own errors may fail).
    printed_err : list of float
        Each set's printed error (:func:`~.seeded.fit_seeded`: the jackknife floored at
        ``FISHER_FACTOR`` times the Fisher error), :math:`1/(2d/U)`.
    chi2_printed : float
        The :math:`\chi^2` with the printed errors (the check of one set's error).
    """

    branch: str
    sets: list[Rate]
    jackknife_err: list[float]
    combined: Rate
    chi2: float
    dof: int
    chi2_own: float
    printed_err: list[float]
    chi2_printed: float

    @property
    def chi2_dof(self) -> float:
        """``chi2 / dof`` (pooled errors)."""
        return self.chi2 / self.dof

    @property
    def chi2_dof_own(self) -> float:
        """``chi2_own / dof`` (each set's own error)."""
        return self.chi2_own / self.dof

    @property
    def chi2_dof_printed(self) -> float:
        """``chi2_printed / dof`` (each set's printed error)."""
        return self.chi2_printed / self.dof

    def to_dict(self) -> dict:
        """Plain values (JSON; rates in :math:`1/(2d/U)`)."""
        return {
            "branch": self.branch,
            "units": PER_T,
            "set_rates": [r.value for r in self.sets],
            "set_errs_pooled": [r.err for r in self.sets],
            "set_errs_jackknife": list(self.jackknife_err),
            "set_replicas": [r.n_replicas for r in self.sets],
            "rate": self.combined.value,
            "err": self.combined.err,
            "chi2": self.chi2,
            "dof": self.dof,
            "chi2_dof": self.chi2_dof,
            "chi2_dof_sd": math.sqrt(2.0 / self.dof),
            "chi2_dof_own_errors": self.chi2_dof_own,
            "set_errs_printed": list(self.printed_err),
            "chi2_dof_printed_errors": self.chi2_dof_printed,
        }


def pooled_errors(
    errs: Sequence[float] | np.ndarray, replicas: Sequence[int] | None = None
) -> np.ndarray:
    r"""Each set's error from the per-replica variance pooled over all sets.

    Parameters
    ----------
    errs : sequence of float
        Each set's own standard error :math:`e_i > 0` (any unit).
    replicas : sequence of int, optional
        Each set's replica count :math:`R_i \ge 2`.  Without it the sets are taken to have
        the same design (equal replica counts, or estimators such as the fluctuation one
        whose error is not a replica scatter): the pooled error of every set is then
        :math:`\sqrt{\overline{e_i^2}}`.

    Returns
    -------
    numpy.ndarray
        :math:`\sigma_i = \sqrt{v / R_i}` with
        :math:`v = \sum_i (R_i - 1) R_i e_i^2 / \sum_i (R_i - 1)` (module docstring), in the
        unit of ``errs``.

    Raises
    ------
    ValueError
        If ``errs`` is empty, an error is not finite and positive, ``replicas`` has another
        length, or a replica count is below 2.
    """
    e = np.asarray(errs, dtype=float)
    if e.ndim != 1 or e.size == 0 or not (np.isfinite(e).all() and (e > 0).all()):
        raise ValueError(f"errs = {list(e.ravel())!r} must be non-empty, finite and > 0")
    if replicas is None:
        return np.full(e.size, math.sqrt(float(np.mean(e**2))))
    n = np.asarray(replicas, dtype=float)
    if n.shape != e.shape:
        raise ValueError(f"replicas has {n.size} entries, errs {e.size} (they must match)")
    if not (n >= 2).all():
        raise ValueError(f"replicas = {list(replicas)!r}: each must be >= 2")
    per_replica = float(((n - 1.0) * n * e**2).sum() / (n - 1.0).sum())
    return np.sqrt(per_replica / n)


def _chi2(r: np.ndarray, e: np.ndarray) -> tuple[float, float, float]:
    w = 1.0 / e**2
    mean = float((w * r).sum() / w.sum())
    return float((w * (r - mean) ** 2).sum()), mean, float(1.0 / math.sqrt(w.sum()))


def pooled_set_rates(results: Sequence[SeededResult], branch: str = "slow") -> SeedSets:
    """The rates of independent seed sets of one point with a pooled replica error.

    Parameters
    ----------
    results : sequence of SeededResult
        One :func:`~.seeded.fit_seeded` result per independent seed set (same point, same
        window), at least 2.
    branch : str
        The branch to compare (it must be in every result's ``branches``).

    Returns
    -------
    SeedSets

    Raises
    ------
    ValueError
        For fewer than 2 sets, a set without the branch, or a branch without a finite
        positive error.
    """
    if len(results) < 2:
        raise ValueError(f"{len(results)} seed set(s) are too few (the valid range is >= 2)")
    ests = []
    for i, res in enumerate(results):
        if branch not in res.branches:
            raise ValueError(f"seed set {i} has no {branch!r} branch")
        est = res.branches[branch]
        jk = dict((k, a) for k, a, _ in est.error_parts).get("jackknife", est.rate.err)
        if not (math.isfinite(jk) and jk > 0 and est.rate.err > 0):
            raise ValueError(f"seed set {i}: the {branch} rate error {est.rate.err!r} is not > 0")
        ests.append((est, res.n_replicas))
    r = np.array([e.rate.value for e, _ in ests])
    printed = np.array([e.rate.err for e, _ in ests])
    own = np.array([dict((k, a) for k, a, _ in e.error_parts).get("jackknife", e.rate.err)
                    for e, _ in ests])  # fmt: skip
    n = np.array([float(k) for _, k in ests])
    pooled = pooled_errors(own, [int(k) for k in n])
    chi2, mean, err = _chi2(r, pooled)
    chi2_own, _, _ = _chi2(r, own)
    chi2_printed, _, _ = _chi2(r, printed)
    sets = [
        Rate(
            float(e.rate.value),
            float(p),
            PER_T,
            "seeded, pooled sets",
            e.rate.window,
            e.rate.n_points,
            int(k),
        )
        for (e, k), p in zip(ests, pooled, strict=True)
    ]
    combined = Rate(mean, err, PER_T, "seeded, pooled sets", ests[0][0].rate.window, None,
                    int(n.sum()))  # fmt: skip
    return SeedSets(
        branch=branch,
        sets=sets,
        jackknife_err=[float(x) for x in own],
        combined=combined,
        chi2=chi2,
        dof=len(results) - 1,
        chi2_own=chi2_own,
        printed_err=[float(x) for x in printed],
        chi2_printed=chi2_printed,
    )
