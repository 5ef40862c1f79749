"""The measured layering spectrum of DEM runs: estimates, their records, the estimators'
agreement, and the spectrum of existing trajectories.

:func:`analyse` runs the fluctuation estimator (steady runs, modes ``1..M``) and the seeded
one (replicas of a seeded start, mode 1) on recorded mode series
(:class:`shearband.modes.series.ModeSeries`); :func:`estimate_records` turns the estimates
into the JSON records of :func:`shearband.compare.spectrum.spectrum_records` (the theory's
branches beside them); :func:`measure_trajectories` does both for trajectory files (the body
of ``shearband modes``).  :mod:`shearband.compare.spectroscopy` plans and runs the DEM runs
these analyse.  Rates are in :math:`1/(2d/U)`, times in :math:`2d/U`.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..io import same_file
from ..modes.fluctuation import fluctuation_spectrum
from ..modes.seeded import fit_seeded
from ..modes.series import read_mode_series
from .spectrum import spectrum_records

__all__ = [
    "MAX_MODE",
    "MeasuredModes",
    "ParameterName",
    "agreement",
    "analyse",
    "check_trajectories",
    "check_trajectory_options",
    "choose_method",
    "estimate_records",
    "measure_trajectories",
    "summary_lines",
]

#: Highest mode a spectrum measures.
MAX_MODE = 16

#: How a check names a parameter in its message: ``name("area_fraction")`` stands before the
#: offending value (the parameter's own name by default; the command line gives its option).
ParameterName = Callable[[str], str]


def parameter_name(name: str) -> str:
    """The default :data:`ParameterName`: the parameter's own name."""
    return name


def analyse(
    steady: list[Any],
    seeded: dict[float, list[Any]],
    *,
    modes: int,
    discard: float,
    t_min: float = 20.0,
) -> dict[str, Any]:
    """Fluctuation estimates of modes 1..M and seeded estimates of mode 1 per amplitude.

    Parameters
    ----------
    steady : list of ModeSeries
        :class:`~shearband.modes.series.ModeSeries` of steady runs.
    seeded : dict
        Amplitude -> the replicas' series.
    modes : int
        Highest mode of the fluctuation estimator.
    discard : float
        Start of each steady run to drop (:math:`2d/U`).
    t_min : float
        Seeded fits start at this time (:math:`2d/U`).

    Returns
    -------
    dict
        ``estimates`` (list of (mode, BranchEstimate, amplitude or None)), ``fluctuation``
        (mode -> FluctuationResult) and ``seeded`` (amplitude -> SeededResult).
    """
    estimates: list[tuple[int, Any, float | None]] = []
    fluct = {}
    if steady:
        interval = steady[0].interval
        for n in range(1, modes + 1):
            runs = [s.after(s.time[0] + discard).mode(n) for s in steady]
            res = fluctuation_spectrum(runs, interval, mode=n)
            fluct[n] = res
            for b in res.branches.values():
                estimates.append((n, b, None))
    fits = {}
    for a, reps in seeded.items():
        m = min(r.values.shape[0] for r in reps)
        data = np.stack([r.mode(1)[:m] for r in reps])
        sres = fit_seeded(data, reps[0].interval, mode=1, t0=float(reps[0].time[0]), t_min=t_min)
        fits[a] = sres
        for b in sres.branches.values():
            estimates.append((1, b, a))
    return {"estimates": estimates, "fluctuation": fluct, "seeded": fits}


def estimate_records(
    estimates: list[tuple[int, Any, float | None]], nu0: float, e: float, L: float
) -> list[dict[str, Any]]:
    """The JSON records of :func:`analyse`'s estimates (with the seeded amplitude), sorted
    by mode, method, amplitude and branch.

    Parameters
    ----------
    estimates : list of (int, estimate, float or None)
        ``(mode, estimate, amplitude)`` per estimate: the mode ``n``, a fluctuation or
        seeded estimate (rates in :math:`1/(2d/U)`), and the seeded start's relative density
        amplitude (None for the fluctuation estimator).
    nu0 : float
        Base area fraction (dimensionless).
    e : float
        Normal restitution.
    L : float
        Box side, in :math:`d` (:math:`k_n = 2\\pi n/L`).

    Returns
    -------
    list of dict
        One :func:`~shearband.compare.spectrum.spectrum_records` record per estimate (the
        theory's branches beside the measured rates), with ``amplitude`` where given.
    """
    out = []
    for mode, est, amp in estimates:
        rec = spectrum_records([(mode, est)], nu0, e, L)[0]
        if amp is not None:
            rec["amplitude"] = float(amp)
        out.append(rec)
    order = {"fluctuation": 0, "seeded": 1}
    branch_order = {"slow": 0, "acoustic": 1, "fourth": 2}
    out.sort(
        key=lambda r: (
            r["mode"], order.get(r["method"], 9), r.get("amplitude", 0.0),
            branch_order.get(r["branch"], 9),
        )
    )  # fmt: skip
    return out


def agreement(records: list[dict[str, Any]]) -> dict[str, Any] | None:
    """Fluctuation vs seeded ``n = 1`` slow rate: difference in combined standard errors."""
    fl = [
        r
        for r in records
        if r["mode"] == 1 and r["branch"] == "slow" and r["method"] == "fluctuation"
    ]
    sd = [
        r for r in records if r["mode"] == 1 and r["branch"] == "slow" and r["method"] == "seeded"
    ]
    if not fl or not sd:
        return None
    a, b = fl[0], sd[0]
    err = math.hypot(a["rate_re_err"], b["rate_re_err"])
    return {
        "fluctuation": a["rate_re"],
        "fluctuation_err": a["rate_re_err"],
        "seeded": b["rate_re"],
        "seeded_err": b["rate_re_err"],
        "difference_in_sigma": abs(a["rate_re"] - b["rate_re"]) / err if err > 0 else math.inf,
        "seeded_relative_error": b["rate_re_err"] / abs(b["rate_re"]) if b["rate_re"] else math.inf,
    }


def summary_lines(doc: Mapping[str, Any]) -> list[str]:
    """The agreement and timing lines printed after the dispersion table of a spectrum's
    JSON document (:meth:`Spectrum.to_dict`).
    """
    lines = []
    ag = doc.get("agreement_n1_slow")
    if ag is not None:
        lines.append(
            f"n = 1 slow: fluctuation {ag['fluctuation']:.3e} ± {ag['fluctuation_err']:.1e}, "
            f"seeded {ag['seeded']:.3e} ± {ag['seeded_err']:.1e} "
            f"({ag['seeded_relative_error']:.1%}); difference {ag['difference_in_sigma']:.2f} sigma"
        )
    run = doc["run"]
    line = f"wall {run['wall_seconds']:.0f} s, CPU of the runs {run['cpu_seconds_runs']:.0f} s"
    if run.get("idle_wall_seconds") is not None:
        line += (
            f" (about {run['idle_wall_seconds']:.0f} s of wall on {run['workers']} idle core(s))"
        )
    lines.append(line)
    return lines


@dataclass(frozen=True)
class MeasuredModes:
    """The spectrum of existing trajectories (:func:`measure_trajectories`).

    Attributes
    ----------
    records : list of dict
        As :attr:`Spectrum.records` (without amplitudes).
    method : str
        The estimator used (``"fluctuation"`` or ``"seeded"``).
    area_fraction, box_length, restitution : float
        The box of the first trajectory (``d``) and the restitution used.
    """

    records: list[dict[str, Any]]
    method: str
    area_fraction: float
    box_length: float
    restitution: float


def check_trajectories(paths: Sequence[Path]) -> None:
    """Refuse a missing trajectory, or one given twice (by name, link or inode): the runs of
    a spectrum must be independent.
    """
    for p in paths:
        if not p.exists():
            raise FileNotFoundError(2, "No such file or directory", str(p))
    for i, p in enumerate(paths):
        for q in paths[:i]:
            if same_file(p, q):
                raise ValueError(
                    f"trajectory {p} is given twice (also as {q}); every trajectory must be a "
                    "different run"
                )


def check_trajectory_options(
    modes: int, discard: float, name: ParameterName = parameter_name
) -> None:
    """Refuse the options of :func:`measure_trajectories` outside their ranges.

    Parameters
    ----------
    modes : int
        Number of layering modes, in ``[1, MAX_MODE]``.
    discard : float
        Time dropped at the start of each run, in :math:`2d/U` (:math:`\\ge 0`).
    name : callable
        Maps a parameter's name to the name the message uses (a CLI passes its option
        names).

    Raises
    ------
    ValueError
        Naming the parameter, its value and the valid range.
    """
    if not (1 <= modes <= MAX_MODE):
        raise ValueError(f"{name('modes')} {modes} is outside the valid range [1, {MAX_MODE}]")
    if discard < 0:
        raise ValueError(f"{name('discard')} {discard!r} is outside the valid range [0, inf)")


def choose_method(n_paths: int, method: str, name: ParameterName = parameter_name) -> str:
    """The estimator for ``n_paths`` trajectories: ``"auto"`` is seeded for three or more,
    else fluctuation; seeded needs three or more.

    Parameters
    ----------
    n_paths : int
        Number of trajectories.
    method : {"auto", "seeded", "fluctuation"}
        The requested estimator.
    name : callable
        Maps a parameter's name to the name the message uses.

    Returns
    -------
    str
        ``"seeded"`` or ``"fluctuation"`` (or ``method`` itself if it is another name).

    Raises
    ------
    ValueError
        If ``method`` is ``"seeded"`` with fewer than three trajectories.
    """
    if method == "auto":
        method = "seeded" if n_paths >= 3 else "fluctuation"
    if method == "seeded" and n_paths < 3:
        raise ValueError(f"{name('method')} seeded needs at least 3 trajectories, got {n_paths}")
    return method


def measure_trajectories(
    paths: Sequence[str | os.PathLike[str]],
    *,
    modes: int = 4,
    method: str = "auto",
    discard: float = 0.0,
    t_min: float = 20.0,
    restitution: float | None = None,
    name: ParameterName = parameter_name,
) -> MeasuredModes:
    """The spectrum of recorded mode series or frames of existing trajectories.

    Parameters
    ----------
    paths : sequence of path
        H5MD or LAMMPS trajectories: one or more steady runs (fluctuation estimator), or
        three or more replicas of the same seeded start (seeded estimator, mode 1).
    modes : int
        Highest mode (1..16).
    method : {"auto", "fluctuation", "seeded"}
        ``"auto"``: seeded for three or more trajectories, else fluctuation.
    discard : float
        Steady runs: drop ``t < discard`` (:math:`2d/U`).
    t_min : float
        Seeded runs: fit from ``t`` (:math:`2d/U`).
    restitution : float, optional
        ``e`` when the trajectory does not store it.
    name : callable
        How a message names a parameter (by its own name by default).

    Raises
    ------
    ValueError
        For bad options, a trajectory given twice, a missing restitution, or series from
        which no mode can be measured.
    """
    files = [Path(p) for p in paths]
    check_trajectories(files)
    check_trajectory_options(modes, discard, name)
    method = choose_method(len(files), method, name)
    series = [read_mode_series(p, modes=modes) for p in files]
    s0 = series[0]
    e = restitution if restitution is not None else s0.parameters.get("restitution")
    if e is None:
        raise ValueError(f"{files[0]} stores no restitution: give {name('restitution')}")
    nu0, L = s0.area_fraction, s0.box_length
    if method == "fluctuation":
        result = analyse(series, {}, modes=modes, discard=discard)
    else:
        result = analyse([], {0.0: series}, modes=1, discard=0.0, t_min=t_min)
    estimates: list[tuple[int, Any, float | None]] = [
        (m, b, None) for m, b, _ in result["estimates"]
    ]
    records = estimate_records(estimates, nu0, float(e), L)
    if not records:
        raise ValueError(
            f"no mode could be measured from {', '.join(map(str, files))} "
            f"({name('method')} {method}): the series are too short or constant"
        )
    return MeasuredModes(records, method, nu0, L, float(e))
