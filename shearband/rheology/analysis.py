r"""From block averages to the rheology: p, eta, N1, T, cooling, beside Jenkins-Richman.

Units (the DEM's, paper units: mass ``m``, length ``d``, time :math:`2d/U`, velocity :math:`U/2`):

* stresses ``P_ab`` (compressive positive), :math:`p = (P_{xx} + P_{yy})/2`, :math:`N_1 = P_{xx} -
  P_{yy}` in
  :math:`m (U/2)^2 / d^2`;
* the shear viscosity :math:`\eta = -P_{xy} / \epsilon'` in :math:`m (U/2) / d` (:math:`\epsilon' =
  U_{le}/L` the shear rate, the paper's ``eps``);
* :math:`T = \langle \lvert V\rvert ^2 \rangle /2` in :math:`(U/2)^2` (Eq. (cgtm)'s convention; the
  theory's :math:`\theta = 2T`);
* the cooling rate :math:`\zeta = \Gamma / E` (dissipated power over the kinetic energy :math:`E = N
  m T`) in :math:`1/(2d/U)`, and the dissipation rate per area :math:`\Gamma / A`.

The theory (Table I, Eqs. (stress), (chi)) writes the momentum density as :math:`\nu v` (mass per
area :math:`4 m / (\pi d^2)` per unit ``nu``), so its stresses are :math:`(\pi/4)` times the DEM's
and its ``chi`` is :math:`(\pi/4) \Gamma / A`.  The *reduced* measured functions, comparable with
Table I and independent of the shear rate in the hard-disk limit, are

* :math:`p_{\mathrm{red}} = (\pi/4) p / \theta`                          (Table I :math:`p(\nu)`)
* :math:`\eta_{\mathrm{red}} = (\pi/4) (-P_{xy}) 2 / (\epsilon' \theta^{1/2})`  (Table I
  :math:`\eta(\nu)`; :math:`e_{xy} = \epsilon'/2`)
* :math:`\chi_{\mathrm{coefficient}} = (\pi/4) (\Gamma/A) / (\nu^2 g \theta^{3/2})` (Eq. (chi)'s
  ``C``:
  :math:`(1-e^2)/\sqrt{2 \pi}` printed, twice that for Enskog)
* :math:`N_{1,\mathrm{red}} = (\pi/4) N_1 / \theta`                       (0 in Eq. (stress))
* :math:`T_{\mathrm{red}} = \theta / \epsilon'^2`                            (the base state's
  ``T_0``).

Two theoretical columns: ``jr_paper`` and ``jr_enskog`` are the steady uniform shear of the
Jenkins-Richman equations at the DEM's ``nu`` and ``eps'`` (:class:`BaseState`), with
Eq. (chi) as printed and with the Enskog dissipation: their ``theta_0`` differs, so every
quantity does.

Errors: delete-one jackknife over the pooled blocks of all seeds (each block several strain
units long, module :mod:`.runs`), and with three or more seeds the delete-one-*seed*
jackknife too; the larger is quoted (at low density the blocks are not quite independent:
at nu = 0.05 the seeds scatter about 2.5 times more than the blocks say).  Both are kept in
``error_check``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

__all__ = ["QUANTITIES", "REDUCED", "analyse_point", "jackknife"]

#: Reported quantities, their units and what the theory predicts for them.
QUANTITIES: dict[str, str] = {
    "p": "m (U/2)^2 / d^2",
    "Pxy": "m (U/2)^2 / d^2",
    "N1": "m (U/2)^2 / d^2",
    "eta": "m (U/2) / d",
    "T": "(U/2)^2",
    "cooling_rate": "1 / (2d/U)",
    "dissipation_rate": "m (U/2)^2 / (d^2 (2d/U))",
    "contact_fraction": "1",
    "energy_balance": "1",
}

#: Thresholds of the homogeneity check (:func:`shearband.rheology.runs.homogeneity`) above
#: which a point is flagged as not uniform: a density mode 10 times its random level, a
#: slab's mean flow 6 standard errors off the linear profile (the maxima over 3 modes or 8
#: slabs, 5 frames and the seeds are about 2-4 in a uniform gas).
UNIFORM_LAYERING: float = 10.0
UNIFORM_PROFILE: float = 6.0

#: Reduced (theory-unit) measured functions (module docstring).
REDUCED: dict[str, str] = {
    "p": "Table I p(nu)",
    "eta": "Table I eta(nu)",
    "chi_coefficient": "Eq. (chi) C",
    "N1": "0 (Eq. (stress))",
    "T": "base-state T_0 = theta_0 / eps^2",
}


def jackknife(blocks: dict[str, np.ndarray], func: Callable[[dict], float]) -> tuple[float, float]:
    """``(value, standard error)`` of ``func`` of the block means, delete-one jackknife.

    Parameters
    ----------
    blocks : dict of str to ndarray (B,)
        Block means by name (B >= 2).
    func : callable
        Maps a dict of (scalar) means to the quantity.
    """
    b = len(next(iter(blocks.values())))
    full = {k: float(np.mean(v)) for k, v in blocks.items()}
    value = float(func(full))
    tot = {k: float(np.sum(v)) for k, v in blocks.items()}
    loo = np.array(
        [func({k: (tot[k] - float(v[i])) / (b - 1) for k, v in blocks.items()}) for i in range(b)]
    )
    err = math.sqrt((b - 1) / b * float(np.sum((loo - loo.mean()) ** 2)))
    return value, err


def jackknife_groups(
    groups: Sequence[dict[str, np.ndarray]], func: Callable[[dict], float]
) -> float:
    r"""Delete-one-group jackknife error of ``func`` of the pooled block means (groups: seeds).

    Parameters
    ----------
    groups : sequence of dict of str to numpy.ndarray
        One dict per group (seed): per observable name, its block means (in the units of that
        observable, see the module docstring); every group has the same names.
    func : callable
        Maps pooled means (one float per name, the mean over all blocks of the groups kept) to
        the quantity whose error is wanted.

    Returns
    -------
    float
        The jackknife standard error
        :math:`\sqrt{\frac{g-1}{g}\sum_i (f_{(i)} - \bar f)^2}` over the :math:`g` groups,
        :math:`f_{(i)}` being ``func`` with group :math:`i` left out; in the units of ``func``.
    """
    g = len(groups)
    names = list(groups[0])
    sums = [{k: float(np.sum(gr[k])) for k in names} for gr in groups]
    sizes = [len(gr[names[0]]) for gr in groups]
    loo = []
    for i in range(g):
        n = sum(sizes) - sizes[i]
        loo.append(func({k: sum(sm[k] for j, sm in enumerate(sums) if j != i) / n for k in names}))
    arr = np.asarray(loo)
    return math.sqrt((g - 1) / g * float(np.sum((arr - arr.mean()) ** 2)))


def _pool(records: Sequence[dict[str, Any]]) -> dict[str, np.ndarray]:
    names = ("Pxx", "Pxy", "Pyy", "Cxx", "Cxy", "Cyy", "T", "Gamma")
    return {
        k: np.concatenate([np.asarray(r["blocks"][k], dtype=float) for r in records]) for k in names
    }


def _seed_sem(records: Sequence[dict[str, Any]], key: str) -> float | None:
    if len(records) < 2:
        return None
    means = np.array([np.mean(r["blocks"][key]) for r in records])
    return float(means.std(ddof=1) / math.sqrt(means.size))


def analyse_point(records: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """The rheology at one area fraction from its runs (one per seed).

    Parameters
    ----------
    records : sequence of dict
        Results of :func:`shearband.rheology.runs.run_point` for the same area fraction,
        restitution and N.

    Returns
    -------
    dict
        ``area_fraction``, ``box_length``, ``eps``, ``n``, ``seeds``, ``blocks``; ``dem``,
        ``jr_paper``, ``jr_enskog`` (the :data:`QUANTITIES` as ``[value, error]``, theory
        values with error 0), ``relative_difference`` (DEM / JR - 1 for both), ``reduced``
        (the :data:`REDUCED` functions, ``[value, error]``), ``table_one`` (their Table I /
        Eq. (chi) values), ``seed_sem`` (seed-to-seed errors of ``T`` and ``Pxy``),
        ``error_check``, ``homogeneity`` (the worst over seeds) and ``uniform`` (both below
        :data:`UNIFORM_LAYERING`, :data:`UNIFORM_PROFILE`).
    """
    from ..theory import BaseState  # deferred: loads scipy
    from ..theory.closures import Closures, nu2g  # deferred: loads scipy

    first = records[0]
    pt = first["point"]
    for r in records[1:]:
        same = all(r["point"][k] == pt[k] for k in ("area_fraction", "restitution", "n"))
        if not same:
            raise ValueError("analyse_point: records of different points were mixed")
    nu, n = float(pt["area_fraction"]), int(pt["n"])
    L, eps = float(first["box_length"]), float(first["eps"])
    area = L * L
    e = float(first["contact"]["restitution"])
    blocks = _pool(records)
    q4 = math.pi / 4.0
    n2g = float(nu2g(nu))

    def theta(m):
        return 2.0 * m["T"]

    fdem: dict[str, Callable[[dict], float]] = {
        "p": lambda m: 0.5 * (m["Pxx"] + m["Pyy"]),
        "Pxy": lambda m: m["Pxy"],
        "N1": lambda m: m["Pxx"] - m["Pyy"],
        "eta": lambda m: -m["Pxy"] / eps,
        "T": lambda m: m["T"],
        "cooling_rate": lambda m: m["Gamma"] / (n * m["T"]),
        "dissipation_rate": lambda m: m["Gamma"] / area,
        "contact_fraction": lambda m: (m["Cxx"] + m["Cyy"]) / (m["Pxx"] + m["Pyy"]),
        "energy_balance": lambda m: -m["Pxy"] * eps * area / m["Gamma"],
    }
    fred: dict[str, Callable[[dict], float]] = {
        "p": lambda m: q4 * 0.5 * (m["Pxx"] + m["Pyy"]) / theta(m),
        "eta": lambda m: q4 * (-m["Pxy"]) * 2.0 / (eps * math.sqrt(theta(m))),
        "chi_coefficient": lambda m: q4 * (m["Gamma"] / area) / (n2g * theta(m) ** 1.5),
        "N1": lambda m: q4 * (m["Pxx"] - m["Pyy"]) / theta(m),
        "T": lambda m: theta(m) / eps**2,
    }
    groups = [_pool([r]) for r in records]

    def estimate(f: Callable[[dict], float]) -> list[float]:
        value, err_blocks = jackknife(blocks, f)
        if len(groups) >= 3:  # seeds are independent for sure: never quote less than they say
            return [value, max(err_blocks, jackknife_groups(groups, f))]
        return [value, err_blocks]

    dem = {k: estimate(f) for k, f in fdem.items()}
    reduced = {k: estimate(f) for k, f in fred.items()}
    error_check = {
        k: {"blocks": jackknife(blocks, fdem[k])[1],
            "seeds": jackknife_groups(groups, fdem[k]) if len(groups) >= 3 else None}
        for k in ("T", "Pxy", "p")
    }  # fmt: skip
    table = Closures(e, "paper")
    out_theory: dict[str, dict[str, list[float]]] = {}
    for diss in ("paper", "enskog"):
        base = BaseState(nu, e, eps, diss)
        c = base.closures
        th = base.theta0
        C = c.chi_theta_coefficient
        out_theory[f"jr_{diss}"] = {
            "p": [float(c.pressure(nu) * th / q4), 0.0],
            "Pxy": [float(-c.shear_viscosity(nu) * math.sqrt(th) * eps / 2.0 / q4), 0.0],
            "N1": [0.0, 0.0],
            "eta": [float(c.shear_viscosity(nu) * math.sqrt(th) / 2.0 / q4), 0.0],
            "T": [th / 2.0, 0.0],
            # zeta = chi / (nu theta / 2) = 2 C (nu^2 g / nu) theta^{1/2}
            "cooling_rate": [2.0 * C * n2g / nu * math.sqrt(th), 0.0],
            "dissipation_rate": [float(C * n2g * th**1.5 / q4), 0.0],
        }
    rel: dict[str, dict[str, list[float] | None]] = {}
    for diss in ("paper", "enskog"):
        col = out_theory[f"jr_{diss}"]
        rel[f"jr_{diss}"] = {
            k: (
                None
                if col[k][0] == 0.0
                else [dem[k][0] / col[k][0] - 1.0, dem[k][1] / abs(col[k][0])]
            )
            for k in col
        }
    hom = [r.get("homogeneity", {}) for r in records]
    return {
        "area_fraction": nu,
        "box_length": L,
        "eps": eps,
        "n": n,
        "restitution": e,
        "seeds": [int(r["point"]["seed"]) for r in records],
        "blocks": int(blocks["T"].size),
        "strain_measured": float(sum(r["point"]["measure_strain"] for r in records)),
        "dem": dem,
        **out_theory,
        "relative_difference": rel,
        "reduced": reduced,
        "table_one": {
            "p": float(table.pressure(nu)),
            "eta": float(table.shear_viscosity(nu)),
            "chi_coefficient_paper": float(table.chi_theta_coefficient),
            "chi_coefficient_enskog": float(Closures(e, "enskog").chi_theta_coefficient),
            "T_paper": BaseState(nu, e, eps, "paper").T0,
            "T_enskog": BaseState(nu, e, eps, "enskog").T0,
        },
        "seed_sem": {"T": _seed_sem(records, "T"), "Pxy": _seed_sem(records, "Pxy")},
        "error_check": error_check,
        "homogeneity": {
            "layering": max(h.get("layering", float("nan")) for h in hom),
            "profile": max(h.get("profile", float("nan")) for h in hom),
        },
        "uniform": bool(
            max(h.get("layering", 0.0) for h in hom) < UNIFORM_LAYERING
            and max(h.get("profile", 0.0) for h in hom) < UNIFORM_PROFILE
        ),
        "cpu_seconds": float(sum(r.get("cpu_seconds", 0.0) for r in records)),
        "particle_steps": float(sum(r.get("particle_steps", 0.0) for r in records)),
    }
