r"""The spectroscopy of the layering modes: plan, run and analyse DEM runs against the theory.

:func:`run_spectrum` takes a :class:`SpectrumSpec` (the box, the contact law, the modes, the
estimators and their runs) and returns a :class:`Spectrum`: steady runs for the fluctuation
estimator and seeded replicas for the seeded one (on the task farm,
:func:`shearband.modes.ensemble.run_ensemble`), the measured rates of the modes
:math:`n = 1\ldots M` (:math:`k_n = 2 \pi n / L`) branch by branch, and the theory's branches (both
dissipation options) beside them (:func:`shearband.compare.spectrum.spectrum_records`).
:func:`shearband.compare.measured_spectrum.measure_trajectories` analyses trajectories that
exist already.  ``shearband
spectrum``, ``shearband modes`` and the ``spectrum`` scene call these functions.

The measurement (:mod:`shearband.modes`) is theory-free; this module lives in
:mod:`shearband.compare` because it uses the theory too: to choose run lengths (the default
run lengths follow the theory's slowest ``n = 1`` rate, the smaller of both dissipation
options, so that the seeded ``n = 1`` slow rate reaches about 10 % or better) and to put its
branches beside the measured ones.  Rates are in :math:`1/(2d/U)`, lengths in ``d``, times in
:math:`2d/U`.
"""

from __future__ import annotations

import math
import os
import tempfile
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Literal

from ..farm import default_workers, makespan, start_order
from ..modes.ensemble import (
    RunSpec,
    ensemble_costs,
    load_runs,
    run_ensemble,
    steady_temperature,
)
from ..params import ContactLaw, ShearBox
from .measured_spectrum import (
    MAX_MODE,
    ParameterName,
    agreement,
    analyse,
    estimate_records,
    parameter_name,
)
from .spectrum import eigenvector_profile, slowest_rate

__all__ = [
    "Spectrum",
    "SpectrumPlan",
    "SpectrumRun",
    "SpectrumSpec",
    "plan_runs",
    "run_specs",
    "run_spectrum",
]

#: Sampling interval of the mode sums (``2d/U``).
SAMPLE_INTERVAL = 5.0
#: Seeded run length in slowest theory decay times ``1/|Re lambda_slow|``.
SEEDED_DECAY_TIMES = 3.0
#: Length of each of the two steady runs in slowest decay times.
STEADY_DECAY_TIMES = 15.0
#: Caps of the run lengths (``2d/U``), for boxes near the theory's onset.
MAX_SEEDED_T = 40000.0
MAX_STEADY_T = 200000.0
#: The estimators a spectroscopy runs, and the seeded starts.
METHODS: tuple[str, ...] = ("fluctuation", "seeded", "both")
STARTS: tuple[str, ...] = ("layer", "eigenvector")


@dataclass(frozen=True)
class SpectrumSpec:
    r"""What a spectroscopy measures and how (the options of ``shearband spectrum``).

    Parameters
    ----------
    area_fraction : float
        Wanted ``nu_0`` in (0, 0.7); the box holds :math:`N = \operatorname{round}(\nu_0 L^2 4 /
        \pi)` disks (:meth:`shearband.params.ShearBox.from_area_fraction`).
    box_length : float
        Side ``L`` in ``d``, at least 10.
    restitution : float, optional
        ``e`` in (0, 1) (default: the paper's contact law).
    modes : int
        Highest mode ``M`` of the fluctuation estimator (1..16).
    replicas : int
        Seeded replicas per amplitude (at least 3).
    method : {"fluctuation", "seeded", "both"}
        The estimators (steady runs, seeded replicas, or both).
    amplitudes : tuple of float
        Seeded layer amplitudes ``a`` (relative density modulation).
    start : {"layer", "eigenvector"}
        Seeded start: a plain density layer, or the theory's slow eigenvector (density,
        velocity and temperature profiles; Enskog dissipation).
    seed : int
        Seed of the first run; the runs take ``seed + 100 .. seed + 1001``.
    seeded_time, steady_time : float, optional
        Run lengths in :math:`2d/U` (default: 3 and 15 slowest theory decay times, capped).
    workers : int, optional
        Local worker processes (default: the cores).
    dask : str, optional
        Dask scheduler address (the runs go to that cluster).
    keep_runs : path, optional
        Directory to keep the trajectories in (default: a temporary one).
    progress : bool
        Show the progress bar of the runs.
    """

    area_fraction: float
    box_length: float
    restitution: float | None = None
    modes: int = 4
    replicas: int = 8
    method: Literal["fluctuation", "seeded", "both"] = "both"
    amplitudes: tuple[float, ...] = (0.3,)
    start: Literal["layer", "eigenvector"] = "layer"
    seed: int = 0
    seeded_time: float | None = None
    steady_time: float | None = None
    workers: int | None = None
    dask: str | None = None
    keep_runs: str | os.PathLike[str] | None = None
    progress: bool = True

    def check(self, name: ParameterName = parameter_name) -> None:
        """Refuse a spec outside the valid ranges, before any run.

        Parameters
        ----------
        name : callable
            How a message names a parameter (by its own name by default).

        Raises
        ------
        ValueError
            Naming the parameter, its value and the valid range.
        """
        from ..dem.config import MAX_SEED  # deferred: loads numba
        from ..dem.initial import MAX_INSERTION_FRACTION as peak_max  # deferred: loads numba

        nu, L = self.area_fraction, self.box_length
        if not (0 < nu < 0.7):
            raise ValueError(f"{name('area_fraction')} {nu!r} is outside the valid range (0, 0.7)")
        if not (10 <= L < math.inf):
            raise ValueError(f"{name('box_length')} {L!r} is outside the valid range [10, inf)")
        if not (1 <= self.modes <= MAX_MODE):
            raise ValueError(
                f"{name('modes')} {self.modes} is outside the valid range [1, {MAX_MODE}]"
            )
        if self.replicas < 3:
            raise ValueError(
                f"{name('replicas')} {self.replicas} is outside the valid range [3, inf)"
            )
        if self.method not in METHODS:
            raise ValueError(f"{name('method')} {self.method!r} is not one of {METHODS}")
        if self.start not in STARTS:
            raise ValueError(f"{name('start')} {self.start!r} is not one of {STARTS}")
        if not self.amplitudes:
            raise ValueError(f"{name('amplitudes')} needs at least one value")
        # the layer amplitudes only matter for seeded runs: a dense box (nu_0 > 0.4, where no
        # default a = 0.3 layer fits) can still be measured with method "fluctuation"
        nu_box = self.box().area_fraction  # the realised one, as the DEM's insertion checks it
        for a in self.amplitudes if self.method != "fluctuation" else []:
            if not (0 < a < 1) or nu_box * (1 + a) > peak_max:
                raise ValueError(
                    f"{name('amplitudes')} {a!r} is outside the valid range "
                    f"(0, {min(0.99, peak_max / nu_box - 1):.4g}] (the insertion reaches a local "
                    f"area fraction of {peak_max})"
                )
        if self.restitution is not None and not (0 < self.restitution < 1):
            raise ValueError(
                f"{name('restitution')} {self.restitution!r} is outside the valid range (0, 1)"
            )
        for opt in ("seeded_time", "steady_time"):
            v = getattr(self, opt)
            if v is not None and not (100 < v < math.inf):
                raise ValueError(f"{name(opt)} {v!r} is outside the valid range (100, inf)")
        # the runs take seeds SEED + 999 .. SEED + 100 (amplitudes + 1) + replicas (run_specs)
        top = MAX_SEED - max(1001, 100 * (len(self.amplitudes) + 1) + self.replicas)
        if not 0 <= self.seed <= top:
            raise ValueError(f"{name('seed')} {self.seed} is outside the valid range [0, {top}]")
        if self.workers is not None and self.workers < 1:
            raise ValueError(
                f"{name('workers')} {self.workers} is outside the valid range [1, inf)"
            )

    def box(self) -> ShearBox:
        r"""The DEM box: :math:`N = \operatorname{round}(\nu_0 L^2 4 / \pi)` disks in ``L x L``."""
        return ShearBox.from_area_fraction(self.area_fraction, self.box_length)

    def contact_law(self) -> ContactLaw:
        """The contact law of the runs (the paper's unless ``restitution`` is given)."""
        if self.restitution:
            return ContactLaw.from_restitution(self.restitution)
        return ContactLaw()

    def run_counts(self) -> tuple[int, int]:
        """(steady runs, seeded runs) of the spectroscopy."""
        steady = 2 if self.method in ("fluctuation", "both") else 0
        seeded = self.replicas * len(self.amplitudes) if self.method in ("seeded", "both") else 0
        return steady, seeded

    def run_file_names(self) -> list[str]:
        """The trajectory files the spectroscopy writes into its run directory."""
        names = []
        if self.method in ("fluctuation", "both"):
            names += [f"steady{r}.h5" for r in range(2)]
        if self.method in ("seeded", "both"):
            names += [
                f"seeded_a{ia}_r{r}.h5" for ia in range(len(self.amplitudes))
                for r in range(self.replicas)
            ]  # fmt: skip
        return names


@dataclass(frozen=True)
class SpectrumPlan:
    r"""The runs of a spectroscopy (lengths from the theory's slowest rate).

    Attributes
    ----------
    box : ShearBox
        The DEM box.
    law : ContactLaw
        The contact law.
    slowest_theory_rate : float
        The theory's slowest ``n = 1`` decay rate :math:`\lvert \operatorname{Re} \lambda\rvert`
        (:math:`1/(2d/U)`).
    seeded_time : float
        Length of each seeded run (:math:`2d/U`).
    steady_time : float
        Length of each steady run, the discarded start included (:math:`2d/U`).
    discard : float
        Start of the steady runs the analysis drops (:math:`2d/U`).
    observables_every : int
        Steps between mode-sum samples.
    dt : float
        Time step (:math:`2d/U`).
    """

    box: ShearBox
    law: ContactLaw
    slowest_theory_rate: float
    seeded_time: float
    steady_time: float
    discard: float
    observables_every: int
    dt: float

    @property
    def n(self) -> int:
        """Disks of the box."""
        return self.box.n

    @property
    def interval(self) -> float:
        """Sampling interval of the mode sums (:math:`2d/U`)."""
        return self.observables_every * self.dt

    def steps(self, until_t: float) -> int:
        """Time steps of a run of length ``until_t`` (:math:`2d/U`)."""
        from ..workload import dem_steps  # deferred: keeps the import of this module light

        return dem_steps(until_t=until_t, dt=self.dt)


def plan_runs(spec: SpectrumSpec) -> SpectrumPlan:
    """The runs of ``spec``: their lengths from the theory's slowest rate (module docstring)."""
    box, law = spec.box(), spec.contact_law()
    L = float(spec.box_length)
    gamma = slowest_rate(box.area_fraction, law.restitution, L)
    t_seed = spec.seeded_time or min(SEEDED_DECAY_TIMES / gamma, MAX_SEEDED_T)
    t_steady = spec.steady_time or min(STEADY_DECAY_TIMES / gamma, MAX_STEADY_T)
    discard = min(1.0 / gamma, 0.2 * t_steady)
    dt = law.default_time_step()
    every = max(1, int(round(SAMPLE_INTERVAL / dt)))
    return SpectrumPlan(
        box=box,
        law=law,
        slowest_theory_rate=gamma,
        seeded_time=float(t_seed),
        steady_time=float(t_steady + discard),
        discard=float(discard),
        observables_every=every,
        dt=dt,
    )


def run_specs(
    spec: SpectrumSpec, plan: SpectrumPlan, rundir: Path, temperature: float
) -> list[RunSpec]:
    """The :class:`~shearband.modes.ensemble.RunSpec` of every run, steady ones first.

    Parameters
    ----------
    spec : SpectrumSpec
        What to measure (method, modes, replicas, seeds).
    plan : SpectrumPlan
        The box, contact law and run lengths (in :math:`2d/U`) of the runs.
    rundir : pathlib.Path
        Directory of the trajectories.
    temperature : float
        Base temperature of the seeded starts, :math:`\\langle|V|^2\\rangle/2` in
        :math:`U^2/4`.

    Returns
    -------
    list of RunSpec
        The steady runs, then the seeded replicas.
    """
    from ..dem.config import SimulationConfig  # deferred: loads numba
    from ..dem.initial import LayerProfile  # deferred: loads numba

    box, law = plan.box, plan.law

    def config(seed: int) -> SimulationConfig:
        return SimulationConfig(box, law, seed=seed, threads=1)

    specs = []
    if spec.method in ("fluctuation", "both"):
        for r in range(2):
            specs.append(
                RunSpec(
                    config(spec.seed + 1000 + r),
                    until_t=plan.steady_time,
                    observables_every=plan.observables_every,
                    path=str(rundir / f"steady{r}.h5"),
                    kind="steady",
                    group="steady",
                )
            )
    if spec.method in ("seeded", "both"):
        for ia, a in enumerate(spec.amplitudes):
            if spec.start == "eigenvector":
                prof = eigenvector_profile(
                    box.area_fraction, law.restitution, box.box_length, 1, "slow", "enskog", a,
                    temperature,
                )  # fmt: skip
            else:
                prof = LayerProfile(1, a, 0.0, 0.0, 0.0, temperature)
            for r in range(spec.replicas):
                specs.append(
                    RunSpec(
                        config(spec.seed + 100 * (ia + 1) + r),
                        until_t=plan.seeded_time,
                        observables_every=plan.observables_every,
                        path=str(rundir / f"seeded_a{ia}_r{r}.h5"),
                        profile=prof.to_dict(),
                        kind="seeded",
                        group=f"{a:g}",
                    )
                )
    return specs


@dataclass(frozen=True)
class SpectrumRun:
    r"""How a spectrum was measured (the ``run`` block of ``spectrum.json``).

    Lengths in ``d``, times in :math:`2d/U`, rates in :math:`1/(2d/U)`, temperatures :math:`\langle
    \lvert V\rvert ^2 \rangle /2` in
    :math:`U^2/4`; ``seeded_time`` (``steady_time``) is None without seeded (steady) runs.

    Costs in seconds: ``wall_seconds`` and ``cpu_seconds_main`` (this process: the pilot
    run, reading and analysing the runs) from the start of :func:`run_spectrum` to its end,
    ``cpu_seconds_runs`` the sum over the DEM runs, ``runs`` each run's ``kind``, ``group``,
    ``steps``, ``cpu_seconds`` and ``wall_seconds``.  ``idle_wall_seconds`` estimates the
    wall time on ``workers`` otherwise idle cores from the CPU times alone (valid on a loaded
    machine too): ``cpu_seconds_main`` plus the makespan of the runs' CPU times on the
    workers, started as the farm starts them (:func:`shearband.farm.makespan`; with one
    worker the runs are in this process's CPU time); None for a Dask run.
    """

    n: int
    area_fraction: float
    box_length: float
    restitution: float
    base_temperature: float
    slowest_theory_rate: float
    seeded_time: float | None
    steady_time: float | None
    discard: float
    sample_interval: float
    replicas: int
    amplitudes: list[float]
    start: str
    wall_seconds: float
    cpu_seconds_runs: float
    cpu_seconds_main: float
    load_average_1min: float
    workers: int | None = None
    idle_wall_seconds: float | None = None
    runs: list[dict[str, Any]] = field(default_factory=list)
    units: str = "rates in 1/(2d/U), k in 1/d"


@dataclass(frozen=True)
class Spectrum:
    """A measured spectrum: records, the ``n = 1`` agreement of both estimators, the run.

    Attributes
    ----------
    records : list of dict
        One per (mode, branch, method[, amplitude]): :func:`estimate_records`.
    agreement : dict or None
        :func:`agreement` of the records (None unless both estimators measured ``n = 1``).
    run : SpectrumRun
        How it was measured.
    """

    records: list[dict[str, Any]]
    agreement: dict[str, Any] | None
    run: SpectrumRun

    def to_dict(self) -> dict[str, Any]:
        """The JSON document of ``shearband spectrum`` (``records``, ``agreement_n1_slow``,
        ``run``).
        """
        return {
            "records": self.records,
            "agreement_n1_slow": self.agreement,
            "run": asdict(self.run),
        }


def run_spectrum(spec: SpectrumSpec) -> Spectrum:
    """Plan, run and analyse a spectroscopy (module docstring).

    Parameters
    ----------
    spec : SpectrumSpec
        What to measure; checked first (:meth:`SpectrumSpec.check`).

    Returns
    -------
    Spectrum
        The records, the agreement of both estimators and the run's description.

    Examples
    --------
    The plan (what ``shearband spectrum --plan`` prints) comes from the theory alone; the
    spectroscopy itself runs the DEM ensemble, minutes to hours of CPU, so its call is not run
    here:

    >>> from shearband.compare.spectroscopy import SpectrumSpec, plan_runs, run_spectrum
    >>> spec = SpectrumSpec(area_fraction=0.18, box_length=60.0)
    >>> plan = plan_runs(spec)
    >>> plan.box.n
    825
    >>> bool(plan.steady_time > plan.seeded_time > 0)  # lengths in 2d/U
    True
    >>> spectrum = run_spectrum(spec)  # doctest: +SKIP
    """
    spec.check()
    w0, c0 = time.perf_counter(), time.process_time()
    plan = plan_runs(spec)
    box, law = plan.box, plan.law
    with tempfile.TemporaryDirectory(prefix="shearband-spectrum-") as tmp:
        rundir = Path(spec.keep_runs) if spec.keep_runs else Path(tmp)
        rundir.mkdir(parents=True, exist_ok=True)
        temp = steady_temperature(box.n, box.box_length, law.k_n, law.eta_n, seed=spec.seed + 999)
        specs = run_specs(spec, plan, rundir, temp)
        runs = run_ensemble(specs, workers=spec.workers, dask=spec.dask, progress=spec.progress)
        run_cpu = [float(r["cpu_seconds"]) for r in runs]
        steady = load_runs([s.path for s in specs if s.kind == "steady"], modes=spec.modes)
        seeded: dict[float, list[Any]] = {}
        for a in spec.amplitudes:
            paths = [s.path for s in specs if s.kind == "seeded" and s.group == f"{a:g}"]
            if paths:
                seeded[a] = load_runs(paths, modes=1)
        result = analyse(steady, seeded, modes=spec.modes, discard=plan.discard)
    records = estimate_records(
        result["estimates"], box.area_fraction, law.restitution, box.box_length
    )
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    workers = None if spec.dask else default_workers(len(specs), spec.workers)
    idle_wall = None
    if workers == 1:  # the runs ran in this process: its CPU time holds them
        idle_wall = cpu
    elif workers is not None:
        order = start_order(len(specs), ensemble_costs(specs))
        idle_wall = cpu + makespan(run_cpu, workers, order)
    run = SpectrumRun(
        n=box.n,
        area_fraction=box.area_fraction,
        box_length=box.box_length,
        restitution=law.restitution,
        base_temperature=temp,
        slowest_theory_rate=plan.slowest_theory_rate,
        seeded_time=plan.seeded_time if spec.method != "fluctuation" else None,
        steady_time=plan.steady_time if spec.method != "seeded" else None,
        discard=plan.discard,
        sample_interval=plan.interval,
        replicas=spec.replicas,
        amplitudes=list(spec.amplitudes),
        start=spec.start,
        wall_seconds=wall,
        cpu_seconds_runs=sum(run_cpu),
        cpu_seconds_main=cpu,
        load_average_1min=os.getloadavg()[0],
        workers=workers,
        idle_wall_seconds=idle_wall,
        runs=[
            {k: r[k] for k in ("kind", "group", "steps", "cpu_seconds", "wall_seconds")}
            for r in runs
        ],
    )
    return Spectrum(records, agreement(records), run)
