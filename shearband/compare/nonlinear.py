r"""The nonlinear second-harmonic ratio of seeded DEM replicas, beside the theory's.

A seeded ``n = 1`` density layer drives, through the nonlinear terms of the hydrodynamics, an
``n = 2`` response slaved to the square of the ``n = 1`` mode sum: :math:`a_2(t) = H\, w(t)\,
a_1(t)^2`, with the number mode sums :math:`a_n` per particle (dimensionless) and the
build-up :math:`w(t)` of the slaved harmonic (1 once the acoustic transient has decayed).  The
harmonic ratio :math:`H` (dimensionless) is measured replica by replica by the in-phase
projection of :func:`shearband.modes.power.harmonic_ratio` and put beside

* the amplitude expansion (:func:`shearband.theory.landau.landau_expansion`, slaved harmonic
  :math:`\nu_0 h_{2,0}`), with the paper's and the Enskog dissipation;
* the 1D layering hydrodynamics (:class:`shearband.theory.hydro1d.LayeringHydro1D`) run from
  the DEM's start: the ratio :math:`\nu_0 a_2 / a_1^2` at the end of the run; its Enskog
  history, normalised to its end, is the template :math:`w(t)`.

:func:`measure_nonlinear` analyses kept seeded runs (``seeded*.h5`` of ``shearband spectrum
--method seeded --keep-runs`` or ``shearband nonlinear --keep-runs``); :func:`run_nonlinear`
runs the seeded replicas with the machinery of :mod:`~shearband.compare.spectroscopy` first.
Times in :math:`2d/U`, rates in :math:`1/(2d/U)`.  ``docs/nonlinear.md``.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
import time
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from ..modes.ensemble import load_runs, run_ensemble, steady_temperature
from ..modes.power import harmonic_ratio
from ..modes.seed_sets import pooled_errors
from ..params import ContactLaw

__all__ = [
    "CLOSURES",
    "UNITS",
    "NonlinearSpec",
    "harmonic_sets",
    "harmonic_shape",
    "hydro_ratio",
    "load_mode_sums",
    "measure_nonlinear",
    "run_nonlinear",
    "settled_hydro_ratio",
    "theory_values",
]

#: The dissipation options the theory values are given for.
CLOSURES: tuple[str, ...] = ("paper", "enskog")
#: The units of the records of ``shearband nonlinear``.
UNITS: dict[str, str] = {
    "harmonic_ratio": "1 (a_2 = H a_1^2, number mode sums per particle)",
    "time": "2d/U",
    "rate": "1/(2d/U)",
    "length": "d",
    "cpu": "CPU seconds",
}
#: The layer amplitude of the hydrodynamic runs of the template (as in the power calculation).
TEMPLATE_AMPLITUDE = 0.3
#: The hydrodynamic ratio is kept while :math:`|a_1|` stays above this fraction of its start,
HYDRO_MIN_SIGNAL = 0.01
HYDRO_SETTLED = 0.1  #: and it is settled within this fraction (:func:`settled_hydro_ratio`)


def theory_values(nu: float, box: float, restitution: float, closures: str) -> dict[str, float]:
    r"""Linear rate, cubic coefficient, slaved harmonic and slow projection of a layer.

    Parameters
    ----------
    nu : float
        Area fraction :math:`\nu_0`.
    box : float
        Box side ``L`` in ``d``.
    restitution : float
        Normal restitution ``e``.
    closures : str
        Dissipation option (``"paper"`` or ``"enskog"``).

    Returns
    -------
    dict
        ``s`` (linear rate, :math:`1/(2d/U)`), ``beta`` (:math:`dA/dt = sA + \beta A|A|^2`, ``A``
        of the density modulation, :math:`1/(2d/U)`), ``harmonic_ratio`` (:math:`H`, mode
        sums, dimensionless), ``slow_fraction`` (slow share of a density layer) and
        ``acoustic_time`` (the fast branches decay by :math:`e^{-3}`, :math:`2d/U`).
    """
    from ..theory.base_state import BaseState  # deferred: loads the theory
    from ..theory.landau import landau_expansion  # deferred: loads the theory
    from ..theory.linear import critical_mode, layering_spectrum  # deferred: loads the theory

    base = BaseState(nu, restitution, 2.0 / box, closures)
    le = landau_expansion(base, math.pi, n_harm=3, max_order=3)
    mode = critical_mode(base, math.pi)
    lam = layering_spectrum(base, math.pi) * base.eps**2
    return {
        "s": float(le.s.real),
        "beta": float(le.beta_t.real),
        "harmonic_ratio": float((nu * le.h[(2, 0)][0]).real),
        "slow_fraction": float(np.conj(mode.psi[0]).real),
        "acoustic_time": float(3.0 / abs(lam[1].real)),
    }


def hydro_ratio(
    nu: float,
    box: float,
    restitution: float,
    closures: str,
    t_end: float,
    amplitude: float = TEMPLATE_AMPLITUDE,
) -> tuple[np.ndarray, np.ndarray]:
    r"""The history :math:`\nu_0 a_2 / a_1^2` of the layering hydrodynamics from a layer.

    Parameters
    ----------
    nu, box, restitution, closures
        As in :func:`theory_values`.
    t_end : float
        Length of the run (:math:`2d/U`).
    amplitude : float
        Relative amplitude of the starting density layer.

    Returns
    -------
    (numpy.ndarray, numpy.ndarray)
        Times (:math:`2d/U`) and the ratio (dimensionless) up to the first sample where
        :math:`|a_1|` falls below :data:`HYDRO_MIN_SIGNAL` of its start or
        :math:`\operatorname{Re}(a_1 / a_1(0))` changes sign (the signal near zero).
    """
    from ..theory.base_state import BaseState  # deferred: loads the theory

    # deferred: loads py-pde
    from ..theory.hydro1d import LayeringHydro1D, mode_amplitude, run_layering, zeta_grid

    base = BaseState(nu, restitution, 2.0 / box, closures)
    eq = LayeringHydro1D(base)
    grid = zeta_grid(32)
    state = eq.base_state(grid)
    state.data[0] = nu * (1.0 + amplitude * np.cos(math.pi * grid.axes_coords[0]))
    tau, states = run_layering(base, state, t_end * base.eps**2, n_out=200)
    m1 = np.array([mode_amplitude(s, 1) for s in states])
    m2 = np.array([mode_amplitude(s, 2) for s in states])
    low = (np.abs(m1) < HYDRO_MIN_SIGNAL * abs(m1[0])) | ((m1 / m1[0]).real <= 0)
    stop = int(np.argmax(low)) if low.any() else m1.size
    with np.errstate(divide="ignore", invalid="ignore"):
        return tau[:stop] / base.eps**2, (nu * m2[:stop] / m1[:stop] ** 2).real


def settled_hydro_ratio(
    hydro: tuple[np.ndarray, np.ndarray], t_end: float, box_length: float, name: Any = None
) -> float:
    """The hydrodynamic harmonic ratio of a run, taken where the :math:`n = 1` signal holds.

    Parameters
    ----------
    hydro : (numpy.ndarray, numpy.ndarray)
        :func:`hydro_ratio`: times (:math:`2d/U`) and the ratio (dimensionless).
    t_end : float
        The length of the run asked of :func:`hydro_ratio` (:math:`2d/U`).
    box_length : float
        The box side ``L`` (``d``; named in the message).
    name : callable, optional
        How a message names a parameter (by its own name by default).

    Returns
    -------
    float
        The ratio at the end of the run or, where :func:`hydro_ratio` cut it, at the last
        sample kept if it has settled (within :data:`HYDRO_SETTLED` over the last quarter).

    Raises
    ------
    ValueError
        Naming ``box_length`` when the run was cut and the ratio had not settled: in small
        boxes the acoustic part of the layer swings the :math:`n = 1` sum through zero.
    """
    nm = name or (lambda s: s)
    t, r = np.asarray(hydro[0], dtype=float), np.asarray(hydro[1], dtype=float)
    if r.size >= 2 and t[-1] >= t_end * (1.0 - 1e-6) and math.isfinite(r[-1]):
        return float(r[-1])
    spread = math.inf  # settled: within HYDRO_SETTLED over the last quarter of >= 8 samples
    if r.size >= 8 and np.isfinite(r).all() and r[-1] != 0:
        tail = r[-max(2, r.size // 4) :]
        spread = float(np.max(np.abs(tail - r[-1])) / abs(r[-1]))
        if spread <= HYDRO_SETTLED:
            return float(r[-1])
    why = f"it varies by {100 * spread:.0f} % over the last quarter before"
    raise ValueError(
        f"{nm('box_length')} {box_length!r}: the layering hydrodynamics' n = 1 mode sum comes "
        f"near zero at t = {t[-1]:.3g} of the run's {t_end:.3g} 2d/U before its ratio a_2/a_1^2 "
        f"settles ({why}); the n = 2 response is not slaved to the layer in this box, no "
        "hydrodynamic ratio can be given (use a larger box)"
    )


def harmonic_shape(t: np.ndarray, hydro: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
    """The template :math:`w(t)`: a hydrodynamic ratio history normalised to its end.

    Parameters
    ----------
    t : numpy.ndarray
        Sample times of the DEM's mode sums (:math:`2d/U`).
    hydro : (numpy.ndarray, numpy.ndarray)
        :func:`hydro_ratio` (Enskog dissipation).

    Returns
    -------
    numpy.ndarray
        :math:`w` at ``t`` (dimensionless).
    """
    return np.interp(t, hydro[0], hydro[1] / hydro[1][-1])


def load_mode_sums(folders: Sequence[str | os.PathLike]) -> dict[str, Any]:
    """Number mode sums :math:`a_1`, :math:`a_2` of every replica of the folders.

    Each folder is one seed set: its ``seeded*.h5`` files (sorted by name).  The CPU time of a
    folder ``runs_S`` is read from ``set_S.json`` beside it where that exists (its ``run``
    block, as the seed-set script writes it).

    Parameters
    ----------
    folders : sequence of path
        Folders of kept seeded runs.

    Returns
    -------
    dict
        ``t`` (from the first sample, :math:`2d/U`), ``dt`` (sampling interval), ``m1``,
        ``m2`` (``(R, T)`` complex), ``cpu_per_particle_time`` (CPU seconds per particle and
        :math:`2d/U`, or None), ``sets`` (the folder index of every replica), ``parameters``
        (of the first run, as stored), ``box_length`` (``d``) and ``n_particles`` of the first
        run, ``samples`` (the samples of every file; the series are cut to the shortest).

    Raises
    ------
    ValueError
        Naming a folder without ``seeded*.h5`` files.
    """
    reps: list[Any] = []
    cpu, pt, sets, files = 0.0, 0.0, [], []
    for i, f in enumerate(Path(x) for x in folders):
        paths = sorted(f.glob("seeded*.h5"))
        if not paths:
            raise ValueError(f"runs folder {str(f)!r} holds no seeded*.h5 file")
        these = load_runs(paths, modes=2)
        reps += these
        files += [str(p) for p in paths]
        sets += [i] * len(these)
        doc = f.parent / f"set_{f.name.split('_', 1)[-1]}.json"
        if "_" in f.name and doc.exists():
            run = json.loads(doc.read_text())["run"]
            cpu += run["cpu_seconds_runs"]
            pt += run["n"] * run["seeded_time"] * len(these)
    m = min(r.values.shape[0] for r in reps)
    return {
        "t": reps[0].time[:m] - reps[0].time[0],
        "dt": float(reps[0].interval),
        "m1": np.array([r.mode(1)[:m, 0] for r in reps]),
        "m2": np.array([r.mode(2)[:m, 0] for r in reps]),
        "cpu_per_particle_time": cpu / pt if pt > 0 else None,
        "sets": np.array(sets),
        "parameters": dict(reps[0].parameters),
        "box_length": float(reps[0].box_length),
        "n_particles": int(reps[0].n_particles),
        "samples": {f: int(r.values.shape[0]) for f, r in zip(files, reps, strict=True)},
    }


def harmonic_sets(data: dict[str, Any], shape: np.ndarray, after: float) -> dict[str, Any]:
    r"""The harmonic ratio of all replicas, set by set (pooled errors), and after ``after``.

    Parameters
    ----------
    data : dict
        :func:`load_mode_sums`.
    shape : numpy.ndarray
        The template :math:`w(t)` on ``data["t"]`` (:func:`harmonic_shape`); the series are
        cut to the shorter of the two.
    after : float
        Start of the window of the second estimate, without template (:math:`2d/U`; the
        end of the acoustic transient).

    Returns
    -------
    dict
        ``value``, ``err``, ``quadrature``, ``quadrature_err``, ``sd_per_replica``,
        ``replicas``, ``template`` (:func:`shearband.modes.power.harmonic_ratio`);
        ``sets`` (with two or more folders: the sets' values, their pooled and own errors and
        :math:`\chi^2/\mathrm{dof}`); ``after_acoustic`` (``t_min``, ``value``, ``err``; None
        where the runs end before ``after``).
    """
    k = min(data["m1"].shape[1], shape.size)
    m1, m2 = data["m1"][:, :k], data["m2"][:, :k]
    h = harmonic_ratio(m1, m2, shape[:k])
    per = np.array(h["per_replica"])
    out = {key: h[key] for key in ("value", "err", "quadrature", "quadrature_err",
                                   "sd_per_replica", "replicas")}  # fmt: skip
    out["template"] = h["template"]
    labels = data["sets"]
    if len(set(labels.tolist())) >= 2:
        vals = [float(per[labels == i].mean()) for i in sorted(set(labels.tolist()))]
        own = [float(per[labels == i].std(ddof=1) / math.sqrt((labels == i).sum()))
               for i in sorted(set(labels.tolist()))]  # fmt: skip
        reps = [int((labels == i).sum()) for i in sorted(set(labels.tolist()))]
        sig = pooled_errors(own, reps)
        w = 1.0 / sig**2
        mean = float((w * vals).sum() / w.sum())
        out["sets"] = {"values": vals, "errs_pooled": sig.tolist(), "errs_own": own,
                       "chi2_dof": float((w * (np.array(vals) - mean) ** 2).sum()
                                         / (len(vals) - 1))}  # fmt: skip
    late = data["t"][:k] >= after
    if late.sum() >= 2:
        hl = harmonic_ratio(m1[:, late], m2[:, late])
        out["after_acoustic"] = {"t_min": after, "value": hl["value"], "err": hl["err"]}
    else:  # the runs end before the acoustic transient does
        out["after_acoustic"] = {"t_min": after, "value": None, "err": None}
    return out


def measure_nonlinear(
    folders: Sequence[str | os.PathLike],
    area_fraction: float,
    box_length: float,
    restitution: float | None = None,
    amplitude: float = TEMPLATE_AMPLITUDE,
    name: Any = None,
) -> dict[str, Any]:
    r"""The harmonic-ratio record of kept seeded runs, beside the theory's values.

    Parameters
    ----------
    folders : sequence of path
        Folders of kept seeded runs, one seed set each (:func:`load_mode_sums`).
    area_fraction : float
        :math:`\nu_0` of the theory values, in (0, 0.7).
    box_length : float
        Box side ``L`` in ``d``, at least 10.
    restitution : float, optional
        ``e`` in (0, 1) (default: the runs' stored one, else the paper's contact law).
    amplitude : float
        The seeded layer amplitude ``a`` in (0, 1) (recorded; the template's hydrodynamics
        starts from it).
    name : callable, optional
        How a message names a parameter (by its own name by default).

    Returns
    -------
    dict
        The record: ``quantity`` (``"harmonic_ratio"``), ``area_fraction``, ``box_length``,
        ``restitution``, ``amplitude``, ``value``, ``err``, ``theory_paper``,
        ``theory_enskog``, ``hydro_paper``, ``hydro_enskog``, ``sigma_from_zero``; and
        ``quadrature``, ``quadrature_err``, ``replicas``, ``sd_per_replica``,
        ``after_acoustic``, ``sets`` (with two or more folders), ``run_length`` (:math:`2d/U`).

    Raises
    ------
    ValueError
        Naming a parameter outside its range, or a folder without runs.
    """
    check_point(area_fraction, box_length, restitution, amplitude, name)
    data = load_mode_sums(folders)
    lengths = data["samples"]
    if len(set(lengths.values())) > 1:
        short = min(lengths, key=lambda f: lengths[f])
        raise ValueError(
            f"the runs differ in length: {short!r} has {lengths[short]} samples, others up to "
            f"{max(lengths.values())} (a run that did not finish?)"
        )
    if data["m1"].shape[0] < 2:
        raise ValueError(f"the runs folders hold {data['m1'].shape[0]} replica; at least 2")
    nm = name or (lambda s: s)
    if abs(data["box_length"] - box_length) > 1e-9 * box_length:
        raise ValueError(
            f"{nm('box_length')} {box_length!r} is not the runs' box length {data['box_length']!r}"
        )
    n_wanted = area_fraction * box_length**2 * 4.0 / math.pi
    if abs(data["n_particles"] - n_wanted) > 1.0:
        raise ValueError(
            f"{nm('area_fraction')} {area_fraction!r} is not the runs' "
            f"({data['n_particles']} disks in L = {data['box_length']!r}: "
            f"{data['n_particles'] * math.pi / 4.0 / data['box_length'] ** 2:.4g})"
        )
    e = restitution
    if e is None:
        stored = data["parameters"].get("restitution")
        e = float(stored) if stored is not None else ContactLaw().restitution
    nu, box = float(area_fraction), float(box_length)
    th = {c: theory_values(nu, box, e, c) for c in CLOSURES}
    t_run = float(data["t"][-1])
    tr = {c: hydro_ratio(nu, box, e, c, t_run, amplitude) for c in CLOSURES}
    hv = {c: settled_hydro_ratio(tr[c], t_run, box, nm) for c in CLOSURES}
    h = harmonic_sets(data, harmonic_shape(data["t"], tr["enskog"]), th["enskog"]["acoustic_time"])
    rec: dict[str, Any] = {
        "quantity": "harmonic_ratio",
        "area_fraction": nu,
        "box_length": box,
        "restitution": e,
        "amplitude": float(amplitude),
        "value": h["value"],
        "err": h["err"],
        "theory_paper": th["paper"]["harmonic_ratio"],
        "theory_enskog": th["enskog"]["harmonic_ratio"],
        "hydro_paper": hv["paper"],
        "hydro_enskog": hv["enskog"],
        "sigma_from_zero": abs(h["value"]) / h["err"] if h["err"] > 0 else math.inf,
        "quadrature": h["quadrature"],
        "quadrature_err": h["quadrature_err"],
        "replicas": h["replicas"],
        "sd_per_replica": h["sd_per_replica"],
        "after_acoustic": h["after_acoustic"],
        "run_length": t_run,
    }
    if "sets" in h:
        rec["sets"] = h["sets"]
    return rec


def check_point(
    area_fraction: float,
    box_length: float,
    restitution: float | None,
    amplitude: float,
    name: Any = None,
) -> None:
    """Refuse a point outside the valid ranges (:func:`measure_nonlinear`).

    Parameters
    ----------
    area_fraction, box_length, restitution, amplitude
        As in :func:`measure_nonlinear`.
    name : callable, optional
        How a message names a parameter (by its own name by default).

    Raises
    ------
    ValueError
        Naming the parameter, its value and the valid range.
    """
    nm = name or (lambda s: s)
    if not 0 < area_fraction < 0.7:
        raise ValueError(
            f"{nm('area_fraction')} {area_fraction!r} is outside the valid range (0, 0.7)"
        )
    if not 10 <= box_length < math.inf:
        raise ValueError(f"{nm('box_length')} {box_length!r} is outside the valid range [10, inf)")
    if restitution is not None and not 0 < restitution < 1:
        raise ValueError(f"{nm('restitution')} {restitution!r} is outside the valid range (0, 1)")
    if not 0 < amplitude < 1:
        raise ValueError(f"{nm('amplitude')} {amplitude!r} is outside the valid range (0, 1)")


@dataclass(frozen=True)
class NonlinearSpec:
    """What ``shearband nonlinear`` runs: seeded replicas of one layer.

    Parameters
    ----------
    area_fraction : float
        Wanted :math:`\\nu_0` in (0, 0.7).
    box_length : float
        Side ``L`` in ``d``, at least 10.
    amplitude : float
        Seeded layer amplitude ``a`` in (0, 1) (below the insertion's limit).
    replicas : int
        Seeded replicas, at least 2.
    seed : int
        Seed of the first run (as in :class:`~shearband.compare.spectroscopy.SpectrumSpec`).
    restitution : float, optional
        ``e`` in (0, 1) (default: the paper's contact law).
    seeded_time : float, optional
        Run length in :math:`2d/U` (default: that of ``shearband spectrum``).
    workers : int, optional
        Local worker processes (default: the cores).
    keep_runs : path, optional
        Directory to keep the trajectories in (default: a temporary one).
    progress : bool
        Show the progress bar of the runs.
    """

    area_fraction: float
    box_length: float
    amplitude: float = 0.6
    replicas: int = 8
    seed: int = 0
    restitution: float | None = None
    seeded_time: float | None = None
    workers: int | None = None
    keep_runs: str | os.PathLike[str] | None = None
    progress: bool = True

    def spectrum_spec(self) -> Any:
        """The seeded :class:`~shearband.compare.spectroscopy.SpectrumSpec` of the runs."""
        from .spectroscopy import SpectrumSpec  # deferred: loads the theory

        return SpectrumSpec(
            area_fraction=self.area_fraction, box_length=self.box_length,
            restitution=self.restitution, replicas=self.replicas, method="seeded",
            amplitudes=(self.amplitude,), seed=self.seed, seeded_time=self.seeded_time,
            workers=self.workers, keep_runs=self.keep_runs, progress=self.progress,
        )  # fmt: skip

    def check(self, name: Any = None) -> None:
        """Refuse a spec outside the valid ranges, before any run.

        Parameters
        ----------
        name : callable, optional
            How a message names a parameter (by its own name by default).

        Raises
        ------
        ValueError
            Naming the parameter, its value and the valid range.
        """
        nm = name or (lambda s: s)
        check_point(self.area_fraction, self.box_length, self.restitution, self.amplitude, nm)
        if self.replicas < 2:
            raise ValueError(
                f"{nm('replicas')} {self.replicas} is outside the valid range [2, inf)"
            )
        # the rest (insertion limit of the amplitude, seeds, run length, workers) as the
        # spectroscopy checks it; its own replica minimum (3) is not the harmonic ratio's
        replace(self.spectrum_spec(), replicas=max(3, self.replicas)).check(nm)


def run_nonlinear(spec: NonlinearSpec, name: Any = None) -> dict[str, Any]:
    """Run the seeded replicas of ``spec`` and measure their harmonic ratio.

    The runs are those of ``shearband spectrum --method seeded`` (the plan, base temperature
    and run specs of :mod:`~shearband.compare.spectroscopy`, on the task farm).

    Parameters
    ----------
    spec : NonlinearSpec
        What to run; checked first, and refused before any run when the layering
        hydrodynamics' ratio does not settle over the planned run length
        (:func:`settled_hydro_ratio`).
    name : callable, optional
        How a message names a parameter (by its own name by default).

    Returns
    -------
    dict
        ``records`` (one :func:`measure_nonlinear` record), ``units`` and ``run`` (the
        options, the run length in :math:`2d/U`, CPU seconds of the runs and of the analysis,
        wall seconds).
    """
    from .spectroscopy import plan_runs, run_specs  # deferred: loads the theory

    spec.check(name)
    w0, c0 = time.perf_counter(), time.process_time()
    sspec = spec.spectrum_spec()
    plan = plan_runs(sspec)
    box, law = plan.box, plan.law
    for c in CLOSURES:  # the hydrodynamic ratio must be measurable in this box: refuse first
        t_end = float(plan.seeded_time)
        hydro = hydro_ratio(spec.area_fraction, spec.box_length, law.restitution, c, t_end,
                            spec.amplitude)  # fmt: skip
        settled_hydro_ratio(hydro, t_end, spec.box_length, name)
    with tempfile.TemporaryDirectory(prefix="shearband-nonlinear-") as tmp:
        rundir = Path(spec.keep_runs) if spec.keep_runs else Path(tmp)
        rundir.mkdir(parents=True, exist_ok=True)
        temp = steady_temperature(box.n, box.box_length, law.k_n, law.eta_n, seed=spec.seed + 999)
        specs = run_specs(sspec, plan, rundir, temp)
        runs = run_ensemble(specs, workers=spec.workers, progress=spec.progress)
        rec = measure_nonlinear(
            [rundir], spec.area_fraction, spec.box_length, law.restitution, spec.amplitude
        )
    return {
        "records": [rec],
        "units": dict(UNITS),
        "run": {
            "options": {
                "area_fraction": spec.area_fraction,
                "box_length": spec.box_length,
                "amplitude": spec.amplitude,
                "replicas": spec.replicas,
                "seed": spec.seed,
                "restitution": spec.restitution,
                "seeded_time": spec.seeded_time,
                "keep_runs": str(spec.keep_runs) if spec.keep_runs else None,
            },
            "n": box.n,
            "restitution": law.restitution,
            "seeded_time": plan.seeded_time,
            "base_temperature": temp,
            "cpu_seconds_runs": float(sum(r["cpu_seconds"] for r in runs)),
            "cpu_seconds_main": time.process_time() - c0,
            "wall_seconds": time.perf_counter() - w0,
        },
    }
