"""``shearband bench tdgl``: work-precision of TDGL solvers and explicit-solver stability.

Work-precision: the hybrid cubic TDGL (Eq. (hybrid_GL3_red)) with time-dependent
``D1(tau)``, ``D2(tau)`` on 128^2 and 256^2 periodic grids over ``[-1, 1)^2`` is
solved to ``tau_end`` by py-pde's euler, runge-kutta (fixed and adaptive),
crank-nicolson, implicit and scipy solvers and by the ETDRK4 solver with
finite-difference symbols (the same discretisation).  Each run reports its relative
L2 error at ``tau_end`` against a converged ETDRK4 reference, the solver wall time
and the compilation time separately (py-pde's profiler).  The Lees-Edwards problem
(:data:`LE_COEFFS`, ``--problem lees-edwards``) is the same with the quadratic Lees-Edwards
operator ``sigma_c - D (p - k tau/eps)^2``: ETDRK4 with its exact time-dependent
integrating factor against py-pde's solvers on its real-space form ``D1 = D tau^2/eps^2``,
``D2 = -2 D tau/eps`` (same finite differences).

Stability (``--stability``): for each explicit py-pde solver the largest ``dt``
that stays clean (no NaN, no spurious grid-scale growth seen by the
:class:`~shearband.tdgl.trackers.GuardTracker`, final grid-scale energy fraction
below ``1e-10``) is found by bisection on a grid of ``(D1, D, dx)`` and compared
with the linear bound :func:`~shearband.tdgl.trackers.explicit_stability_limit`;
then the guard is shown to stop a run at 1.2x that ``dt`` before its stored output
is garbage.  Finally :func:`resolved_run_verdicts` runs two resolved ETDRK4 runs that move
energy into the grid scale by themselves (no ``xi`` diffusion) at two ``dt``, with the
lab-frame form and with the Lees-Edwards quadratic operator: the guard must pass all of them
(its verdict judges the physics, not the time step).

This module is longer than 600 lines because every file of ``shearband/bench`` is one
``shearband bench`` subcommand (``tests/test_cli.py``): the two work-precision problems, the
stability stress test and their report code are the one ``bench tdgl`` command.
"""

from __future__ import annotations

import logging
import math
import os
import subprocess
import sys
import time
from typing import Any

import numpy as np

from ..cli_types import add_command

_logger = logging.getLogger(__name__)

#: Coefficients of the benchmark problem (scaled units): the layering mode q = (0, pi)
#: grows (sigma_c - D pi^2 = 2.1) and saturates at |A|^2 ~ sigma_c/|beta_bar| ~ 1.
BENCH_COEFFS: dict[str, Any] = {
    "sigma_c": 12.0,
    "D": 1.0,
    "beta_bar": -12.0,
    "eps": 2.0 / 189.0,
    "D1": "0.5 + 0.5*exp(-4*tau)",
    "D2": "0.4*exp(-4*tau)",
    "source": "user",
}


def bench_problem(n: int, tau_end: float = 0.1):
    """Equation, initial state and end time of the benchmark on an ``n x n`` grid.

    Parameters
    ----------
    n : int
        Cells per axis of the grid over :math:`[-1, 1)^2`.
    tau_end : float
        End time (:math:`\\tau`).

    Returns
    -------
    eq : HybridTDGL3
    state : pde.ScalarField
    tau_end : float
    """
    import pde

    from ..tdgl import HybridTDGL3, TDGLCoefficients, default_grid

    eq = HybridTDGL3(TDGLCoefficients.from_dict(BENCH_COEFFS))
    grid = default_grid((n, n))
    x, z = grid.cell_coords[..., 0], grid.cell_coords[..., 1]
    a = 0.3 * np.exp(1j * np.pi * z) * (1 + 0.4 * np.cos(np.pi * x + 0.3))
    a = a + 0.1 * np.exp(1j * np.pi * (x - 2 * z)) + 0.05 * np.exp(-2j * np.pi * (x + z))
    return eq, pde.ScalarField(grid, a, dtype=complex), tau_end


#: The Lees-Edwards benchmark: the same growth and saturation, with the quadratic
#: Lees-Edwards operator ``sigma_c - D (p - k tau/eps)^2`` (sheared coordinates; its
#: real-space form ``D1 = D tau^2/eps^2``, ``D2 = -2 D tau/eps`` for py-pde's solvers).
LE_COEFFS: dict[str, Any] = {
    "sigma_c": 12.0,
    "D": 1.0,
    "beta_bar": -12.0,
    "eps": 2.0 / 189.0,
    "kelvin": "quadratic",
    "source": "user",
}
#: Its default end time (tau/eps = 1.9 at the end: D1 grows from 0 to 3.6 D; the explicit
#: limit shrinks 4.6x over the run; 2150 runge-kutta steps at 256^2).
LE_TAU_END = 0.02


def lees_edwards_problem(n: int, tau_end: float = LE_TAU_END):
    """Equation (``kelvin="quadratic"``), initial state and end time on an ``n x n`` grid.

    Parameters
    ----------
    n : int
        Cells per axis.
    tau_end : float
        End time (:math:`\\tau`).

    Returns
    -------
    eq, state, tau_end
        As for :func:`bench_problem`.
    """
    import pde

    from ..tdgl import HybridTDGL3, TDGLCoefficients, default_grid

    eq = HybridTDGL3(TDGLCoefficients.from_dict(LE_COEFFS))
    _, state, _ = bench_problem(n, tau_end)
    return eq, pde.ScalarField(default_grid((n, n)), state.data, dtype=complex), tau_end


def _fit_dt(dt: float | None, tau_end: float) -> float | None:
    """Largest dt <= ``dt`` dividing ``tau_end`` (fixed steppers round the step count)."""
    return None if dt is None else tau_end / math.ceil(tau_end / dt - 1e-9)


def _run(eq, state, tau_end, solver: str, dt: float | None, **kw) -> dict[str, Any]:
    if solver == "scipy":  # compile the (cached) numba rhs outside the timed solve
        eq.make_pde_rhs(state, backend="numba")(state.data, 0.0)
    if not kw.get("adaptive") and solver != "scipy":
        dt = _fit_dt(dt, tau_end)
    t0 = time.perf_counter()
    try:
        res, info = eq.solve(
            state, t_range=tau_end, dt=dt, solver=solver, tracker=None, ret_info=True, **kw
        )
    except Exception as exc:  # a solver failing is a result of the benchmark
        return {"failed": f"{type(exc).__name__}: {exc}", "wall": time.perf_counter() - t0}
    prof = info["controller"]["profiler"]
    return {
        "data": res.data,
        "seconds": float(prof["solver"]),
        "compile_seconds": float(prof["compilation"]),
        "wall": time.perf_counter() - t0,
        "steps": int(info["solver"].get("steps") or 0),
    }


def work_precision(
    grids=(128, 256),
    tau_end: float = 0.1,
    fractions=(1.0, 0.5),
    quick: bool = False,
    scipy_large: bool = False,
    problem: str = "lab",
) -> list[dict[str, Any]]:
    """Run the work-precision benchmark; return JSON-safe records.

    ``problem``: ``"lab"`` (:data:`BENCH_COEFFS`, the lab-frame ``D1(tau)``, ``D2(tau)``)
    or ``"lees-edwards"`` (:data:`LE_COEFFS`; py-pde's solvers run its real-space form
    on the same finite-difference discretisation, their fixed steps at the explicit limit
    of ``tau_end``, where it is smallest).

    Parameters
    ----------
    grids : sequence of int
        Cells per axis.
    tau_end : float
        End time (:math:`\\tau`).
    fractions : sequence of float
        Fixed steps of the explicit solvers as fractions of 0.95 times their limit.
    quick : bool
        Fewer ETDRK4 steps; no crank-nicolson or implicit runs above 128^2.
    scipy_large : bool
        Also run scipy above 128^2 (slow).
    problem : {"lab", "lees-edwards"}
        The benchmark problem.

    Returns
    -------
    list of dict
        Keys ``problem, solver, grid, dt, error, seconds, compile_seconds`` (plus ``steps``,
        ``options`` and ``failed`` when a run failed).

    Raises
    ------
    ValueError
        For an unknown ``problem``.
    """
    from ..tdgl import explicit_stability_limit

    if problem not in ("lab", "lees-edwards"):
        raise ValueError(f"problem = {problem!r} is not one of lab, lees-edwards")
    le = problem == "lees-edwards"
    records: list[dict[str, Any]] = []
    for n in grids:
        eq, state, t_end = lees_edwards_problem(n, tau_end) if le else bench_problem(n, tau_end)
        t_lim = t_end if le else 0.0
        ref_dt = t_end / (256 if le else 1024)
        ref = _run(eq, state, t_end, "etdrk4", ref_dt, symbols="finite-difference")
        ref2 = _run(eq, state, t_end, "etdrk4", 2 * ref_dt, symbols="finite-difference")
        norm = float(np.linalg.norm(ref["data"]))
        ref_err = float(np.linalg.norm(ref2["data"] - ref["data"]) / norm)
        _logger.warning("grid %d: reference self-check (dt vs 2dt) %.2e", n, ref_err)
        records.append(
            {
                "problem": problem,
                "solver": "reference-check",
                "grid": f"{n}x{n}",
                "dt": 2 * ref_dt,
                "error": ref_err,
                "seconds": ref2["seconds"],
                "compile_seconds": 0.0,
            }
        )
        lim_euler = explicit_stability_limit(eq, state.grid, "euler", t_lim, amplitude=1.0)
        lim_rk = explicit_stability_limit(eq, state.grid, "runge-kutta", t_lim, amplitude=1.0)
        runs: list[tuple[str, float | None, dict]] = []
        for f in fractions:
            runs.append(("euler", 0.95 * f * lim_euler, {}))
            runs.append(("runge-kutta", 0.95 * f * lim_rk, {"adaptive": False}))
            runs.append(("crank-nicolson", 0.95 * f * lim_euler, {"maxerror": 1e-10}))
            runs.append(("implicit", 0.95 * f * lim_euler, {"maxerror": 1e-10}))
        for tol in (1e-6, 1e-8):
            runs.append(("runge-kutta", 0.5 * lim_rk, {"adaptive": True, "tolerance": tol}))
        # scipy (solve_ivp, RK45) is slow (Python per step, ~9 ms per step at 128^2 on the
        # shared machine): one tolerance reaching 1e-6, on 256^2 only if asked for
        if n <= 128 or scipy_large:
            runs.append(("scipy", None, {"rtol": 1e-7, "atol": 1e-10}))
        steps = (
            ((2, 4, 8, 16) if not quick else (4, 8))
            if le
            else ((5, 10, 20, 40) if not quick else (10, 20))
        )
        for m in steps:
            runs.append(("etdrk4", t_end / m, {"symbols": "finite-difference"}))
        for solver, dt, kw in runs:
            if quick and solver in ("crank-nicolson", "implicit") and n > 128:
                continue
            r = _run(eq, state, t_end, solver, dt, **kw)
            rec = {
                "problem": problem,
                "solver": solver + ("-adaptive" if kw.get("adaptive") else ""),
                "grid": f"{n}x{n}",
                "dt": dt,
                "options": {k: v for k, v in kw.items()},
            }
            if "failed" in r:
                rec.update(error=None, seconds=None, compile_seconds=None, failed=r["failed"])
            else:
                err = float(np.linalg.norm(r["data"] - ref["data"]) / norm)
                rec.update(
                    error=err if np.isfinite(err) else None,
                    seconds=r["seconds"],
                    compile_seconds=r["compile_seconds"],
                    steps=r["steps"],
                )
            _logger.warning("%s", {k: v for k, v in rec.items() if k != "options"})
            records.append(rec)
    return records


def speedup_at(
    records: list[dict[str, Any]], grid: str, target: float = 1e-6, problem: str = "lab"
) -> dict[str, Any]:
    """Fastest ETDRK4 and fastest built-in run reaching ``error <= target`` on ``grid``.

    Parameters
    ----------
    records : list of dict
        Records of :func:`work_precision`.
    grid : str
        The grid, e.g. ``"256x256"``.
    target : float
        Relative L2 error to reach.
    problem : {"lab", "lees-edwards"}
        The benchmark problem.

    Returns
    -------
    dict
        ``etdrk4`` and ``builtin`` (the fastest records, where any) and ``speedup`` (the
        built-in's solver time over ETDRK4's, where both).
    """
    ok = [
        r
        for r in records
        if r["grid"] == grid
        and r.get("problem", "lab") == problem
        and r.get("error") is not None
        and r["error"] <= target
        and r["solver"] != "reference-check"
    ]
    ours = [r for r in ok if r["solver"] == "etdrk4"]
    builtin = [r for r in ok if r["solver"] != "etdrk4"]
    out: dict[str, Any] = {"problem": problem, "grid": grid, "target": target}
    if ours:
        out["etdrk4"] = min(ours, key=lambda r: r["seconds"])
    if builtin:
        out["builtin"] = min(builtin, key=lambda r: r["seconds"])
    if ours and builtin:
        out["speedup"] = out["builtin"]["seconds"] / out["etdrk4"]["seconds"]
    return out


def cached_start_seconds() -> list[dict[str, float]]:
    """Time ``solve()`` (and the whole process) of an ETDRK4 run in two new processes.

    The children import nothing from the working directory (``PYTHONSAFEPATH``, and the
    ``''`` entry of ``python -c`` removed from ``sys.path`` for Python 3.10).
    """
    from ..interrupts import safe_path_env

    code = (
        "import sys; sys.path[:] = [p for p in sys.path if p != ''];"
        "import time; t0=time.perf_counter();"
        "from shearband.bench.tdgl import bench_problem;"
        "eq, st, _ = bench_problem(256); t1=time.perf_counter();"
        "eq.solve(st, t_range=0.01, dt=0.01, solver='etdrk4', tracker=None,"
        " symbols='finite-difference');"
        "t2=time.perf_counter(); print(t1-t0, t2-t1)"
    )
    out = []
    for _ in range(2):
        t0 = time.perf_counter()
        r = subprocess.run(
            [sys.executable, "-c", code],
            capture_output=True,
            text=True,
            check=True,
            cwd=os.getcwd(),
            env=safe_path_env(),
        )
        imp, solve = map(float, r.stdout.split())
        out.append(
            {
                "import_seconds": imp,
                "solve_seconds": solve,
                "process_seconds": time.perf_counter() - t0,
            }
        )
    return out


# --------------------------------------------------------------------------------------
# stability stress test
# --------------------------------------------------------------------------------------
def _clean_run(eq, state, solver: str, dt: float, t_end: float, guard_every: int = 20):
    """Run with a guard; return (clean, guard, final_fraction)."""
    from ..tdgl import GuardTracker
    from ..tdgl.trackers import TDGLInstabilityError

    guard = GuardTracker(guard_every * dt, eq=eq, solver=solver, dt=dt)
    try:
        res = eq.solve(
            state,
            t_range=t_end,
            dt=dt,
            solver=solver,
            backend="numpy",
            tracker=[guard],
            adaptive=False,
        )
    except TDGLInstabilityError:
        return False, guard, None
    p = np.abs(np.fft.fftn(res.data)) ** 2
    frac = float(p[guard._mask].sum() / p.sum())
    return frac < 1e-10, guard, frac


def largest_clean_dt(eq, state, solver: str, t_end: float, rel: float = 0.002) -> float:
    """Bisection for the largest clean ``dt`` (relative resolution ``rel``).

    Parameters
    ----------
    eq : HybridTDGL3
        The equation.
    state : pde.ScalarField
        The initial state.
    solver : str
        An explicit py-pde solver (``"euler"``, ``"runge-kutta"``).
    t_end : float
        Length of each run (:math:`\\tau`).
    rel : float
        Relative resolution of the bisection.

    Returns
    -------
    float
        The largest clean ``dt`` found (:math:`\\tau`).

    Raises
    ------
    RuntimeError
        If the run is not clean even at half the linear bound.
    """
    from ..tdgl import explicit_stability_limit

    lim = explicit_stability_limit(eq, state.grid, solver, 0.0, amplitude=0.0)
    lo, hi = 0.5 * lim, 2.0 * lim
    if not _clean_run(eq, state, solver, lo, t_end)[0]:
        raise RuntimeError(f"{solver}: not clean even at dt = {lo:g}")
    while hi / lo > 1 + rel:
        mid = np.sqrt(lo * hi)
        if _clean_run(eq, state, solver, mid, t_end)[0]:
            lo = mid
        else:
            hi = mid
    return lo


def stability_stress(
    d1_values=(0.05, 0.2), d_values=(0.05, 0.2), sizes=(16, 32), steps_at_bound: int = 2000
) -> list[dict[str, Any]]:
    """Largest clean dt of euler and runge-kutta versus the linear bound; guard check.

    The run length is ``steps_at_bound`` steps of the linear bound of each case (so
    the result depends on it: a marginally unstable dt needs many steps to grow
    from round-off).  Runs use py-pde's numpy backend (same arithmetic as numba, no
    compile time).

    Parameters
    ----------
    d1_values, d_values : sequence of float
        The coefficients :math:`D_1` and :math:`D` of the cases.
    sizes : sequence of int
        Cells per axis of the grids.
    steps_at_bound : int
        Run length in steps of the linear bound.

    Returns
    -------
    list of dict
        One record per grid, coefficients and solver.
    """
    import pde

    from ..tdgl import GuardTracker, HybridTDGL3, TDGLCoefficients, default_grid
    from ..tdgl import explicit_stability_limit as esl
    from ..tdgl.trackers import TDGLInstabilityError

    out = []
    for n in sizes:
        for d1 in d1_values:
            for d in d_values:
                c = TDGLCoefficients(
                    sigma_c=1.0, D=d, beta_bar=-1.0, D1=d1, D2=0.0, eps=2.0 / 189.0, kelvin="none"
                )
                eq = HybridTDGL3(c)
                grid = default_grid((n, n))
                x, z = grid.cell_coords[..., 0], grid.cell_coords[..., 1]
                rng = np.random.default_rng(0)
                a = 0.3 * np.exp(1j * np.pi * z) * (1 + 0.2 * np.cos(np.pi * x))
                a = a + 1e-8 * (rng.normal(size=a.shape) + 1j * rng.normal(size=a.shape))
                state = pde.ScalarField(grid, a, dtype=complex)
                for solver in ("euler", "runge-kutta"):
                    bound = esl(eq, grid, solver, 0.0)
                    t_end = steps_at_bound * bound
                    try:
                        dt_clean = largest_clean_dt(eq, state, solver, t_end)
                    except RuntimeError as exc:
                        out.append(
                            {
                                "solver": solver,
                                "n": n,
                                "D1": d1,
                                "D": d,
                                "linear_bound": bound,
                                "failed": str(exc),
                            }
                        )
                        continue
                    # guard at 1.2x: must stop the run and keep clean output in storage
                    storage = pde.MemoryStorage()
                    dt_bad = 1.2 * dt_clean
                    guard = GuardTracker(dt_bad, eq=eq, solver=solver, dt=dt_bad)  # every step
                    caught, msg = False, ""
                    trackers = [guard, guard.storage_tracker(storage, 5 * dt_bad)]
                    try:
                        eq.solve(
                            state,
                            t_range=t_end,
                            dt=dt_bad,
                            solver=solver,
                            backend="numpy",
                            tracker=trackers,
                            adaptive=False,
                        )
                    except TDGLInstabilityError as exc:
                        caught, msg = True, str(exc)
                    last = np.asarray(storage.data[-1]) if len(storage) else None
                    p = np.abs(np.fft.fftn(last)) ** 2 if last is not None else None
                    last_frac = float(p[guard._mask].sum() / p.sum()) if p is not None else None
                    rec = {
                        "solver": solver,
                        "n": n,
                        "dx": 2.0 / n,
                        "D1": d1,
                        "D": d,
                        "linear_bound": bound,
                        "bound_with_nonlinear_stiffness": esl(
                            eq, grid, solver, 0.0, float(np.abs(a).max())
                        ),
                        # |A| = 1 is the saturated uniform state sqrt(sigma_c/|beta_bar|)
                        "bound_at_saturation": esl(eq, grid, solver, 0.0, 1.0),
                        "guard_tau": guard.failure["tau"] if guard.failure else None,
                        "dt_clean": dt_clean,
                        "ratio": dt_clean / bound,
                        "guard_caught_1.2x": caught,
                        "last_stored_tau": float(storage.times[-1]) if len(storage) else None,
                        "last_stored_finite": bool(last is not None and np.all(np.isfinite(last))),
                        "last_stored_gridscale_fraction": last_frac,
                        "message": msg,
                    }
                    _logger.warning("%s", rec)
                    out.append(rec)
    return out


#: Coefficients of the resolved runs of :func:`resolved_run_verdicts` (no xi diffusion: the
#: equation itself feeds the xi grid scale through the cubic term).
RESOLVED_COEFFS: dict[str, Any] = {
    "kelvin": "none",  # the lab-frame form of issue 11 (no xi diffusion); also run "quadratic"
    "sigma_c": 1.0,
    "D": 0.01,
    "beta_bar": -1.0,
    "gamma_bar": -1.0,
    "eps": 0.01,
}

#: ``(grid, tau_end)`` of the resolved runs (``shearband tdgl`` defaults otherwise).
RESOLVED_CASES: tuple[tuple[tuple[int, int], float], ...] = (((64, 64), 5.0), ((16, 16), 1.0))


def _judged_max(history: list[tuple[float, float, float]]) -> float:
    """Largest ratio to the guard's bound over the judged checks (not ``nan``)."""
    return max((h[2] for h in history if not math.isnan(h[2])), default=0.0)


def resolved_run_verdicts(
    cases: Any = RESOLVED_CASES,
    dts: tuple[float, ...] = (0.01, 0.001),
    kelvins: tuple[str, ...] = ("none", "quadratic"),
) -> list[dict[str, Any]]:
    """The guard's verdict on resolved ETDRK4 runs at several ``dt``.

    Each case is run as ``shearband tdgl --grid NxM --until T --dt DT`` does (smooth noise
    of rms 0.01, seed 0, statistics and guard every ``T/100``).

    Parameters
    ----------
    cases : sequence of ((int, int), float)
        Grid shape and end time (:math:`\\tau`) of each case.
    dts : tuple of float
        Time steps (:math:`\\tau`); the first is the reference of ``state_difference``.
    kelvins : tuple of str
        Linear operators: the lab form (``"none"``) and the Lees-Edwards quadratic
        operator (``"quadratic"``), same coefficients.

    Returns
    -------
    list of dict
        One record per case, operator and ``dt`` with ``stopped`` (the guard's message or
        None), the final :math:`\\max |A|`, the largest ratio of the shell amplitude to what
        the equation allows over the judged checks (``max_guard_ratio``; the guard needs
        more than 1.2 in 5 consecutive checks), and the largest difference of the final state from
        the run at the first ``dt`` (``state_difference``).
    """
    from ..tdgl import TDGLCoefficients, default_grid
    from ..tdgl.run import initial_state, run_tdgl

    out = []
    for kelvin, (shape, until) in ((k, c) for k in kelvins for c in cases):
        coeffs = TDGLCoefficients.from_dict({**RESOLVED_COEFFS, "kelvin": kelvin})
        ref = None
        for dt in dts:
            grid = default_grid(shape)
            res = run_tdgl(
                coeffs,
                initial_state(grid, "noise", 0.01, 0),
                t_range=until,
                dt=dt,
                statistics_interval=until / 100,
            )
            data = res.state.data
            ref = data if ref is None else ref
            guard = res.info.get("guard")
            rec = {
                "kelvin": kelvin,
                "grid": "x".join(map(str, shape)),
                "until": until,
                "dt": dt,
                "stopped": res.stopped,
                "stopped_at": None if guard is None else guard["tau"],
                "final_tau": float(res.table["tau"][-1]),
                "final_max_abs": float(res.table["max_abs"][-1]),
                "max_guard_ratio": _judged_max(res.guard.history) if res.guard else None,
                "state_difference": float(np.max(np.abs(data - ref))),
            }
            _logger.warning("%s", rec)
            out.append(rec)
    return out


def _format_table(records: list[dict[str, Any]]) -> str:
    lines = [
        f"{'problem':<14}{'solver':<22}{'grid':>9}{'dt':>11}{'error':>11}{'seconds':>10}"
        f"{'compile':>9}"
    ]
    for r in records:
        dt = "auto" if r.get("dt") is None else f"{r['dt']:.3g}"
        err = "FAILED" if r.get("error") is None else f"{r['error']:.2e}"
        sec = "-" if r.get("seconds") is None else f"{r['seconds']:.2f}"
        com = "-" if r.get("compile_seconds") is None else f"{r['compile_seconds']:.2f}"
        lines.append(
            f"{r.get('problem', 'lab'):<14}{r['solver']:<22}{r['grid']:>9}{dt:>11}{err:>11}"
            f"{sec:>10}{com:>9}"
        )
    return "\n".join(lines)


def _plot(records: list[dict[str, Any]], path: str) -> None:
    import matplotlib

    from ..io import save_figure

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = sorted(
        {(r.get("problem", "lab"), r["grid"]) for r in records},
        key=lambda pg: (pg[0], int(pg[1].split("x")[0])),
    )
    fig, axes = plt.subplots(1, len(panels), figsize=(6 * len(panels), 4.5), squeeze=False)
    for ax, (prob, g) in zip(axes[0], panels, strict=True):
        by: dict[str, list] = {}
        for r in records:
            if (
                r["grid"] == g
                and r.get("problem", "lab") == prob
                and r.get("error")
                and r["solver"] != "reference-check"
            ):
                by.setdefault(r["solver"], []).append((r["error"], r["seconds"]))
        for name, pts in sorted(by.items()):
            pts.sort()
            ax.loglog([p[0] for p in pts], [p[1] for p in pts], "o-", label=name)
        ax.axvline(1e-6, color="grey", ls=":")
        ax.set(
            xlabel="relative L2 error at tau_end",
            ylabel="solver wall time [s]",
            title=f"{prob} {g}",
        )
        ax.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, path, dpi=120)


def _command(args: Any) -> int:
    from ..io import check_output, dumps, write_json
    from . import int_list, positive_time

    if args.out:
        check_output(args.out, force=args.force, option="--out")
    if args.plot:
        if not args.plot.lower().endswith(".png"):
            raise ValueError(f"--plot {args.plot} must end in .png")
        check_output(args.plot, inputs=[args.out], force=args.force, option="--plot")
    grids = int_list(args.grids, "--grids", 8)
    positive_time(args.tau_end, "--tau-end")
    positive_time(args.le_tau_end, "--le-tau-end")
    if args.steps_at_bound < 1:
        raise ValueError(
            f"--steps-at-bound {args.steps_at_bound} is outside the valid range [1, inf)"
        )
    load = os.getloadavg()
    result: dict[str, Any] = {"load_average": load, "cpu_count": os.cpu_count()}
    if args.stability:
        result["stability"] = stability_stress(steps_at_bound=args.steps_at_bound)
        result["resolved"] = resolved_run_verdicts()
    else:
        problems = ("lab", "lees-edwards") if args.problem == "both" else (args.problem,)
        recs = []
        for prob in problems:
            recs += work_precision(
                grids,
                tau_end=args.tau_end if prob == "lab" else args.le_tau_end,
                quick=args.quick,
                scipy_large=args.scipy_large,
                problem=prob,
            )
        result["records"] = recs
        result["speedup"] = [
            speedup_at(recs, f"{n}x{n}", problem=prob) for prob in problems for n in grids
        ]
        if not args.no_cache_check:
            result["cached_start"] = cached_start_seconds()
        if args.plot:
            _plot(recs, args.plot)
    result["load_average_end"] = os.getloadavg()
    if args.out:
        write_json(args.out, result)
    if args.json:
        print(dumps(result))
        return 0
    if "records" in result:
        print(_format_table(result["records"]))
        for s in result["speedup"]:
            if "speedup" in s:
                print(
                    f"{s['problem']} {s['grid']}: at error <= 1e-6 etdrk4 "
                    f"{s['etdrk4']['seconds']:.2f} s vs "
                    f"{s['builtin']['solver']} {s['builtin']['seconds']:.2f} s: "
                    f"speed-up {s['speedup']:.1f}x"
                )
            else:
                print(f"{s['problem']} {s['grid']}: no comparison possible at 1e-6: {s}")
        for c in result.get("cached_start", []):
            print(
                f"new process: import {c['import_seconds']:.2f} s, solve() "
                f"{c['solve_seconds']:.2f} s, process {c['process_seconds']:.2f} s"
            )
    for r in result.get("stability", []):
        if "failed" in r:
            print(f"{r['solver']:<12} n={r['n']:<3} D1={r['D1']:<5} D={r['D']:<5} {r['failed']}")
            continue
        print(
            f"{r['solver']:<12} n={r['n']:<3} D1={r['D1']:<5} D={r['D']:<5} bound="
            f"{r['linear_bound']:.3e} sat={r['bound_at_saturation']:.3e} clean="
            f"{r['dt_clean']:.3e} ratio={r['ratio']:.3f} clean/sat="
            f"{r['dt_clean'] / r['bound_at_saturation']:.3f} guard@1.2x={r['guard_caught_1.2x']} "
            f"at tau={r['guard_tau']} last stored tau={r['last_stored_tau']} "
            f"frac={r['last_stored_gridscale_fraction']:.1e}"
        )
    for r in result.get("resolved", []):
        verdict = "clean" if r["stopped"] is None else f"STOPPED at tau = {r['stopped_at']}"
        print(
            f"resolved run {r['kelvin']} {r['grid']} until {r['until']:g} dt={r['dt']:g}: "
            f"guard {verdict}, largest ratio {r['max_guard_ratio']:.3g}, "
            f"final max|A| = {r['final_max_abs']:.4g}, state difference from the first dt "
            f"{r['state_difference']:.1e}"
        )
    print(f"load average start {load}, end {result['load_average_end']}")
    if "stability" in result:
        print(
            "ratio = dt_clean / linear bound; the clean dt sits near the bound that includes "
            "the nonlinear stiffness at the saturated amplitude (bound_at_saturation)"
        )
    return 0


def register(bench_subparsers: Any) -> None:
    """Add ``shearband bench tdgl``."""
    p = add_command(bench_subparsers, "tdgl", "TDGL solver work-precision and stability")
    p.add_argument("--json", action="store_true", help="print the JSON records (no table)")
    p.add_argument("--out", metavar="PATH", help="also write the JSON records to this file")
    p.add_argument("--force", action="store_true", help="replace existing --out/--plot files")
    p.add_argument("--plot", metavar="PNG", help="write the work-precision plot")
    p.add_argument("--grids", default="128,256", help="comma-separated grid sizes n (n x n)")
    p.add_argument("--tau-end", type=float, default=0.1, help="end time (tau), lab problem")
    p.add_argument(
        "--problem",
        choices=("lab", "lees-edwards", "both"),
        default="both",
        help="work-precision problem: lab-frame D1/D2, the Lees-Edwards quadratic operator, both",
    )
    p.add_argument(
        "--le-tau-end",
        type=float,
        default=LE_TAU_END,
        help="end time (tau) of the Lees-Edwards problem",
    )
    p.add_argument("--quick", action="store_true", help="fewer runs")
    p.add_argument(
        "--scipy-large",
        action="store_true",
        help="also run the (very slow) scipy solver on grids above 128^2",
    )
    p.add_argument("--no-cache-check", action="store_true", help="skip the new-process timing")
    p.add_argument("--stability", action="store_true", help="run the stability stress test")
    p.add_argument(
        "--steps-at-bound",
        type=int,
        default=2000,
        help="stability runs last this many steps of the linear bound",
    )
    p.set_defaults(func=_command)
