r"""Planning the layering stability map: modes per box, estimator per mode, run lengths, cost.

The planner puts numbers on the map's error criterion (a rate to
:math:`\max(0.1 |\sigma|, 3 \times 10^{-6})` per :math:`2d/U`) before anything runs: the
DEM's slow rate is planned from the theory's
(:func:`shearband.compare.stability_map.theory_slow_rates`, scaled by ``rate_scale``), the
errors from the calibration constants below, the CPU from the measured DEM speed.  This is
where the measurement (:mod:`shearband.stability.measure`) meets the theory, like the
spectrum command; docs/stability_map.md section 1 states the rules.
"""

from __future__ import annotations

import argparse
import math
from typing import Any

from ..docstrings import fill_in_docstring

#: Relative error of a fluctuation estimate times sqrt(decay times of both steady runs),
#: and of a seeded one (a = 0.3, all replicas pooled): from the runs of docs/spectrum.md
#: (n = 1 slow at nu_0 = 0.18 and 0.30: 1.37-1.47 and 0.22-0.38).
C_FLUCTUATION = 1.5
C_SEEDED = 0.4
#: Decay times of each steady run at least (plateau and blocks), of each seeded replica.
STEADY_MIN_DECAYS = 15.0
SEEDED_DECAYS = 3.0
#: Caps (2d/U) and replica bounds.
MAX_STEADY_T = 200_000.0
MAX_SEEDED_T = 40_000.0
MIN_REPLICAS, MAX_REPLICAS = 4, 32
#: The DEM's slow rates are planned as this fraction of the faster theory option's rate magnitude
#: (the DEM measured 0.4-0.7 times the printed rate at e = 0.905, nu_0 <= 0.45).
DEFAULT_RATE_SCALE = 0.5
#: Largest k (1/d) of the small-k fit (the theory's slow branch follows the two/three-term
#: form to the map's error target up to about there; tests/modes/test_stability_map_fit.py).
DEFAULT_FIT_K_MAX = 0.11
#: Single-core DEM speed (particle-steps per CPU-second) against nu_0, measured on the shared
#: machine of the development (L = 60; the contact count grows with density).
SPEED_NU = (0.30, 0.45, 0.60)
SPEED_PSTEPS = (3.4e8, 2.2e8, 1.4e8)
#: Sampling interval of the mode sums (2d/U), as ``shearband spectrum``.
SAMPLE_INTERVAL = 5.0


@fill_in_docstring
def modes_for_box(box_length: float, highest: int | None = None) -> tuple[int, ...]:
    r"""Modes measured in a box: :math:`n = 1, \dots, \min(4, \operatorname{round}(240/L))`.

    That is 4 modes at :math:`L = 60`, 2 at 120, 1 at 240.

    Parameters
    ----------
    box_length : float
        {ARG_BOX_LENGTH}
    highest : int, optional
        Highest mode to measure (default: the rule above).

    Returns
    -------
    tuple of int
        The mode numbers :math:`1, \dots, n_\text{max}`.
    """
    top = highest if highest is not None else max(1, min(4, round(240.0 / box_length)))
    return tuple(range(1, top + 1))


def particle_steps_per_second(area_fraction: float) -> float:
    """Planned single-core DEM speed at ``nu_0`` (:data:`SPEED_PSTEPS`)."""
    import numpy as np  # deferred: keeps the import of this module light

    return float(np.interp(area_fraction, SPEED_NU, SPEED_PSTEPS))


@fill_in_docstring
def plan_point(
    restitution: float,
    area_fraction: float,
    box_length: float,
    *,
    seed: int = 0,
    rate_scale: float = DEFAULT_RATE_SCALE,
    max_steady_time: float = MAX_STEADY_T,
    max_seeded_time: float = MAX_SEEDED_T,
    highest_mode: int | None = None,
    max_replicas: int = MAX_REPLICAS,
) -> Any:
    r"""The :class:`~shearband.stability.measure.MapPoint` of one box, planned.

    The rules are in the module docstring.

    For each mode the steady length that reaches the error target
    :math:`\max(0.1 |\sigma|, 3 \times 10^{-6})` with the fluctuation estimator; for
    :math:`n = 1` the seeded ensemble instead when it is cheaper and a layer fits under the
    insertion limit.

    Parameters
    ----------
    restitution : float
        Normal restitution coefficient :math:`e` (dimensionless).
    area_fraction : float
        Area fraction :math:`\nu_0` (dimensionless); the disk count is
        :math:`N = \operatorname{round}(4 \nu_0 L^2 / \pi)`.
    box_length : float
        {ARG_BOX_LENGTH}
    seed : int
        First random seed of the point.
    rate_scale : float
        The DEM's slow rate planned as this fraction of the theory's rate magnitude.
    max_steady_time : float
        Longest steady run, in :math:`2d/U`.
    max_seeded_time : float
        Longest seeded replica, in :math:`2d/U`.
    highest_mode : int, optional
        Highest mode measured (default :func:`modes_for_box`).
    max_replicas : int
        Most seeded replicas per set.

    Returns
    -------
    MapPoint
        The planned point with its run lengths, methods and cost estimate.
    """
    from ..compare.stability_map import rate_error_target, theory_slow_rates  # deferred
    from ..dem.initial import MAX_INSERTION_FRACTION  # deferred
    from ..params import ContactLaw, ShearBox  # deferred: keeps the import of this module light
    from ..stability.measure import MapPoint  # deferred: keeps the import of this module light

    L = float(box_length)
    box = ShearBox.from_area_fraction(area_fraction, L)
    n = box.n
    law = ContactLaw.from_restitution(restitution)
    modes = modes_for_box(L, highest_mode)
    th = theory_slow_rates(box.area_fraction, law.restitution, L, modes)
    rate = {m: rate_scale * max(abs(th["paper"][m]), abs(th["enskog"][m]), 1e-9) for m in modes}
    target = {m: rate_error_target(rate[m]) for m in modes}

    def steady_need(m: int) -> float:
        # C^2 |r| / err^2 of both runs pooled -> per run, at least STEADY_MIN_DECAYS
        return max(0.5 * C_FLUCTUATION**2 * rate[m] / target[m] ** 2, STEADY_MIN_DECAYS / rate[m])

    def fluct_err(m: int, t_run: float) -> float:
        # outside the calibrated regime (runs shorter than their decay-time minimum) the
        # error grows faster than the square root: penalised by the missing fraction
        short = max(1.0, math.sqrt(STEADY_MIN_DECAYS / (rate[m] * t_run)))
        return short * C_FLUCTUATION * math.sqrt(rate[m] / (2 * t_run))

    def seeded_err(amp: float, reps: int, t_rep: float) -> float:
        short = max(1.0, SEEDED_DECAYS / (rate[1] * t_rep))
        return short * C_SEEDED * 0.3 / amp * math.sqrt(rate[1] / (reps * t_rep))

    # option F: every mode from the steady runs
    t_f = min(max(steady_need(m) for m in modes), max_steady_time)
    err_f, cost_f = fluct_err(1, t_f), 2 * t_f
    # option S: n = 1 from a seeded ensemble (if a layer fits), the others from steady runs
    amp = min(0.3, 0.95 * (MAX_INSERTION_FRACTION / box.area_fraction - 1.0))
    rest = [steady_need(m) for m in modes if m != 1]
    t_s = min(max(rest), max_steady_time) if rest else 0.0
    use_seeded = False
    if amp >= 0.05:
        t_rep = min(SEEDED_DECAYS / rate[1], max_seeded_time)
        one = seeded_err(amp, 1, t_rep)
        reps = min(max(math.ceil((one / target[1]) ** 2), MIN_REPLICAS), max_replicas)
        err_s, cost_s = seeded_err(amp, reps, t_rep), 2 * t_s + reps * t_rep
        ok_f, ok_s = err_f <= target[1], err_s <= target[1]
        use_seeded = (cost_s < cost_f) if ok_f == ok_s and ok_f else (ok_s and not ok_f)
        if not ok_f and not ok_s:
            use_seeded = err_s < err_f
    methods = {m: "fluctuation" for m in modes}
    seeded_time, replicas = 0.0, 0
    if use_seeded:
        methods[1] = "seeded"
        seeded_time, replicas = t_rep, reps
    fl = [m for m in modes if methods[m] == "fluctuation"]
    t_run = (t_s if use_seeded else t_f) if fl else 0.0
    slowest = min(rate[m] for m in fl) if fl else rate[1]
    discard = min(1.0 / slowest, 0.2 * t_run) if fl else 0.0
    steady_time = t_run + discard if fl else 0.0
    predicted = {
        m: fluct_err(m, t_run)
        if methods[m] == "fluctuation"
        else seeded_err(amp, replicas, seeded_time)
        for m in modes
    }
    dt = law.default_time_step()
    every = max(1, int(round(SAMPLE_INTERVAL / dt)))
    start = "dense" if box.area_fraction > MAX_INSERTION_FRACTION else "random"
    point = MapPoint(
        restitution=float(law.restitution),
        area_fraction=float(box.area_fraction),
        box_length=L,
        n=n,
        k_n=float(law.k_n),
        eta_n=float(law.eta_n),
        modes=modes,
        methods=methods,
        steady_time=float(steady_time),
        discard=float(discard),
        seeded_time=float(seeded_time),
        replicas=int(replicas),
        amplitude=float(amp) if methods[1] == "seeded" else 0.0,
        observables_every=every,
        seed=int(seed),
        start=start,
        target_err={m: float(target[m]) for m in modes},
    )
    speed = particle_steps_per_second(box.area_fraction)
    cpu = point.cost() / dt / speed
    # what reaching every target would cost: uncapped steady runs (fluctuations for all modes)
    t_full = max(steady_need(m) for m in modes)
    cpu_full = (
        point.sets * n * 2 * (t_full + min(1.0 / min(rate.values()), 0.2 * t_full)) / dt / speed
    )
    plan = {
        "cpu_seconds_to_target": cpu_full,
        "planned_rate": {str(m): rate[m] for m in modes},
        "predicted_err": {str(m): predicted[m] for m in modes},
        "criterion_expected": {str(m): bool(predicted[m] <= target[m] * 1.0001) for m in modes},
        "cpu_seconds_estimate": cpu,
        "rate_scale": rate_scale,
    }
    return MapPoint(**{**point.__dict__, "plan": plan})


def plan_map(args: argparse.Namespace, box_lengths: list[float] | None = None) -> list[Any]:
    r"""Every point of the map's first stage (the given boxes).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options of ``shearband stability-map`` (``restitutions``,
        ``area_fractions``, ``box_lengths``, ``seed``, ``rate_scale``, ``max_steady_time``,
        ``max_seeded_time``, ``modes``, ``max_replicas``).
    box_lengths : list of float, optional
        Box sides :math:`L` in :math:`d` (default ``args.box_lengths``).

    Returns
    -------
    list of MapPoint
        The planned points (:func:`plan_point`), in (:math:`e`, :math:`\nu_0`, :math:`L`) order.
    """
    points = []
    i = 0
    for e in args.restitutions:
        for nu in args.area_fractions:
            for L in box_lengths or args.box_lengths:
                points.append(
                    plan_point(
                        e,
                        nu,
                        L,
                        seed=args.seed + 100_000 * i,
                        rate_scale=args.rate_scale,
                        max_steady_time=args.max_steady_time,
                        max_seeded_time=args.max_seeded_time,
                        highest_mode=args.modes,
                        max_replicas=args.max_replicas,
                    )
                )
                i += 1
    return points


def plan_table(points: list[Any]) -> str:
    """Markdown table of the planned work (``--plan``)."""
    head = (
        "| e | nu_0 | L | N | start | modes: method | steady (2d/U) x 2 | seeded R x T | "
        "pred. err / target (n = 1) | CPU est. (h) |\n|---|---|---|---|---|---|---|---|---|---|\n"
    )
    rows = []
    for p in points:
        meth = ", ".join(f"{m}: {p.methods[m][:5]}" for m in p.modes)
        pe, tg = p.plan["predicted_err"]["1"], p.target_err[1]
        rows.append(
            f"| {p.restitution:.3f} | {p.area_fraction:.4f} | {p.box_length:g} | {p.n} | "
            f"{p.start} | {meth} | {p.steady_time:.4g} | "
            f"{p.replicas} x {p.seeded_time:.4g} | {pe:.2e} / {tg:.2e} | "
            f"{p.plan['cpu_seconds_estimate'] / 3600:.2f} |"
        )
    return head + "\n".join(rows) + "\n"


# ------------------------------------------------------------------------------- results
