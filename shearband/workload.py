r"""Work sizes of a run, estimated before it starts, and the limits past which they are refused.

Every command and every scene estimates what it is about to do (DEM particle-steps and
memory from the number of disks and steps, snapshot frames, TDGL steps and memory from the
grid and the time step, the number of runs) and refuses, before any work, a size past the
limits below or past the machine's memory, with the estimate and the limit in one line.
The limits refuse absurd sizes, not real work: each is far above the packaged scenes (the
paper's scenes run :math:`N = 8192` to :math:`\tau = 20`, about :math:`7 \times 10^7` steps
and :math:`6 \times 10^{11}` particle-steps; docs/run.md, "Work limits").

Units: times in the paper's :math:`2d/U` (:math:`t`) or :math:`\tau = \varepsilon^2 t`;
memory in bytes.

Examples
--------
>>> from shearband.workload import dem_steps, particle_steps
>>> dem_steps(until_t=100.0, dt=0.0025)
40000
>>> particle_steps(1024, 40000, runs=4)
163840000.0
"""

from __future__ import annotations

import math
import os

__all__ = [
    "DEM_BYTES_BASE",
    "DEM_BYTES_PER_PARTICLE",
    "FRAME_BYTES_PER_PARTICLE",
    "MAX_PARTICLE_STEPS",
    "MAX_RUNS",
    "MAX_SNAPSHOT_BYTES",
    "MAX_SNAPSHOT_FRAMES",
    "MAX_TDGL_CELLS",
    "MAX_TDGL_CELL_STEPS",
    "MAX_TDGL_STEPS",
    "PARTICLE_STEPS_PER_CPU_SECOND",
    "TDGL_CELL_STEPS_PER_CPU_SECOND",
    "TDGL_SOLVER_ARRAYS",
    "WorkloadError",
    "check_count",
    "check_memory",
    "check_tdgl_run",
    "check_work",
    "dem_memory_bytes",
    "dem_steps",
    "format_bytes",
    "format_seconds",
    "machine_memory_bytes",
    "particle_steps",
    "snapshot_bytes",
    "tdgl_memory_bytes",
    "tdgl_steps",
]

# ------------------------------------------------------------------------------ throughput
#: DEM throughput assumed by the CPU-time estimates (particle-steps per CPU-second, one
#: thread, with observables): measured over the default rheology scan (N = 2048,
#: nu = 0.05-0.60) on the shared 2-core machine; 1.0e8 at nu = 0.6, 2.7e8 at nu = 0.05.
PARTICLE_STEPS_PER_CPU_SECOND: float = 2.0e8

#: TDGL throughput assumed by the CPU-time estimates (grid cells times steps per CPU-second):
#: the ``etdrk4`` solver with the statistics tracker of a scene run, measured 2.0e6-2.2e6 on
#: 64^2, 128^2 and 256^2 grids (one thread, the shared 2-core machine).
TDGL_CELL_STEPS_PER_CPU_SECOND: float = 2.0e6

# ------------------------------------------------------------------------------ limits
#: Most DEM particle-steps one command (or one scene, all replicas) may ask for: about
#: 6 CPU-days at :data:`PARTICLE_STEPS_PER_CPU_SECOND`, 170 times the paper's scenes.
MAX_PARTICLE_STEPS: float = 1.0e14

#: Most runs one command may lay out (spectrum replicas, rheology points, sweep variants).
MAX_RUNS: int = 10_000

#: Most snapshot frames one DEM run may store (the packaged scenes store at most 1000).
MAX_SNAPSHOT_FRAMES: int = 100_000

#: Most bytes of snapshot frames one scene may store (all replicas; on disk).
MAX_SNAPSHOT_BYTES: int = 256 * 1024**3

#: Largest TDGL grid (cells): 2048^2, about 1.3 GiB of solver memory.
MAX_TDGL_CELLS: int = 2**22

#: Most time steps of one TDGL run (the packaged scenes take 16 000).
MAX_TDGL_STEPS: float = 1.0e8

#: Most cells times steps of one TDGL run: about 6 CPU-days at
#: :data:`TDGL_CELL_STEPS_PER_CPU_SECOND` (the packaged scenes: at most 2.6e8).
MAX_TDGL_CELL_STEPS: float = 1.0e12

# ------------------------------------------------------------------------------ memory model
#: DEM memory per disk (bytes): state, forces, neighbour pairs and cell lists of the engine,
#: the integrator's work arrays and frame buffers (an upper estimate: the peak resident size
#: grew by 0.33 KiB per disk at N = 400 000).
DEM_BYTES_PER_PARTICLE: int = 1024

#: DEM memory independent of N (bytes): interpreter, numba and the compiled kernels.
DEM_BYTES_BASE: int = 300 * 1024**2

#: Bytes per disk of one stored snapshot frame (position, velocity: 4 float64; id: int64).
FRAME_BYTES_PER_PARTICLE: int = 40

#: Complex grid-sized arrays held by a TDGL solve (the ETDRK4 step's stages, operators and
#: py-pde's state copies); 16 bytes per cell each.
TDGL_SOLVER_ARRAYS: int = 20


class WorkloadError(ValueError):
    """A run would be larger than a limit; the message names the input, the estimate and the
    limit.
    """


def format_bytes(n: float) -> str:
    """``n`` bytes as ``"1.5 GiB"`` (binary units)."""
    n = float(n)
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if abs(n) < 1024.0 or unit == "PiB":
            return f"{n:.3g} {unit}"
        n /= 1024.0
    return f"{n:.3g} PiB"  # pragma: no cover


def format_seconds(s: float) -> str:
    """A duration in s, min, h, days or years (3 significant digits)."""
    s = float(s)
    for unit, size in (("years", 365.25 * 86400), ("days", 86400), ("h", 3600), ("min", 60)):
        if s >= 2 * size:
            return f"{s / size:.3g} {unit}"
    return f"{s:.3g} s"


def machine_memory_bytes() -> int | None:
    """Physical memory of the machine (bytes), or None where the system does not say."""
    try:
        pages = os.sysconf("SC_PHYS_PAGES")
        size = os.sysconf("SC_PAGE_SIZE")
    except (AttributeError, ValueError, OSError):  # pragma: no cover (not POSIX)
        return None
    if pages <= 0 or size <= 0:  # pragma: no cover
        return None
    return int(pages) * int(size)


# ------------------------------------------------------------------------------ estimators
#: The step count of a run whose steps overflow a float (far past every limit).
_STEPS_CAP = 2**63 - 1


def _positive_step(dt: float) -> float:
    dt = float(dt)
    if not dt > 0:
        raise ValueError(f"dt = {dt!r} is outside the valid range (0, inf)")
    return dt


def dem_steps(
    *,
    until_t: float | None = None,
    dt: float,
    until_tau: float | None = None,
    eps: float | None = None,
) -> int:
    r"""Time steps of a DEM run to ``until_t`` or to ``until_tau`` at shear rate ``eps``.

    Parameters
    ----------
    until_t : float, optional
        End time in :math:`2d/U` (give it or ``until_tau``).
    dt : float
        Time step in :math:`2d/U` (> 0).
    until_tau : float, optional
        End time in the slow time :math:`\tau = \varepsilon^2 t`.
    eps : float, optional
        Shear rate :math:`\varepsilon = 2d/L` (dimensionless); needed with ``until_tau``.

    Returns
    -------
    int
        :math:`\operatorname{round}(t / \Delta t)`, or :math:`2^{63} - 1` if that overflows.

    Raises
    ------
    ValueError
        If neither or both end times are given, ``until_tau`` comes without ``eps``, or
        ``dt`` is not positive.
    """
    if (until_t is None) == (until_tau is None):
        raise ValueError("give exactly one of until_t and until_tau")
    if until_tau is not None:
        if eps is None:
            raise ValueError("until_tau needs eps")
        until_t = float(until_tau) / float(eps) ** 2
    assert until_t is not None
    steps = float(until_t) / _positive_step(dt)
    if not math.isfinite(steps):
        return _STEPS_CAP
    return int(round(steps))


def particle_steps(n: int, steps: float, runs: float = 1) -> float:
    r"""DEM work: ``n`` disks times ``steps`` steps times ``runs`` runs (particle-steps).

    Parameters
    ----------
    n : int
        Number of disks.
    steps : float
        Time steps per run.
    runs : float
        Number of runs.

    Returns
    -------
    float
        The work in particle-steps, :math:`n \cdot n_\text{steps} \cdot n_\text{runs}`.
    """
    return float(n) * float(steps) * float(runs)


def dem_memory_bytes(n: int) -> int:
    """Upper estimate of the memory one DEM process with ``n`` disks needs (bytes)."""
    return DEM_BYTES_BASE + DEM_BYTES_PER_PARTICLE * int(n)


def snapshot_bytes(n: int, frames: int) -> int:
    """Bytes of ``frames`` stored snapshot frames of ``n`` disks (before HDF5 overhead).

    Parameters
    ----------
    n : int
        Number of disks.
    frames : int
        Number of stored frames.

    Returns
    -------
    int
        :data:`FRAME_BYTES_PER_PARTICLE` times ``n`` times ``frames`` (bytes).
    """
    return FRAME_BYTES_PER_PARTICLE * int(n) * int(frames)


def tdgl_steps(until_tau: float, dt: float) -> int:
    r"""Time steps of a TDGL run to ``until_tau`` with step ``dt``.

    Parameters
    ----------
    until_tau : float
        Duration of the run in the slow time :math:`\tau`.
    dt : float
        Time step in :math:`\tau` (> 0).

    Returns
    -------
    int
        :math:`\lceil \tau_\text{end} / \Delta\tau \rceil` (up to a rounding margin of
        :math:`10^{-9}`), or :math:`2^{63} - 1` if that overflows.
    """
    steps = float(until_tau) / _positive_step(dt)
    if not math.isfinite(steps):
        return _STEPS_CAP
    return int(math.ceil(steps - 1e-9))


def tdgl_memory_bytes(cells: int, stored_states: int = 0, projection_values: int = 0) -> int:
    """Upper estimate of the memory of a TDGL run on ``cells`` cells (bytes).

    The solver's :data:`TDGL_SOLVER_ARRAYS` complex arrays, ``stored_states`` complex states
    kept in memory (snapshots), and ``projection_values`` complex numbers of the stored
    zeta-projections (times x zeta cells).

    Parameters
    ----------
    cells : int
        Grid cells of the TDGL state.
    stored_states : int
        Complete states kept in memory.
    projection_values : int
        Complex values of the stored zeta-projections.

    Returns
    -------
    int
        The estimate in bytes (16 bytes per complex value).
    """
    return 16 * (
        TDGL_SOLVER_ARRAYS * int(cells) + int(stored_states) * int(cells) + int(projection_values)
    )


# ------------------------------------------------------------------------------ checks
def _num(x: float) -> str:
    """A count: exact below 10^7, else 3 significant digits."""
    if float(x).is_integer() and abs(x) < 1e7:
        return str(int(x))
    return f"{float(x):.3g}"


def check_count(subject: str, count: float, limit: float, what: str) -> None:
    """Refuse ``count`` items of ``what`` over ``limit``.

    The message is ``"{subject} gives {count} {what}, over the limit of {limit}"``.

    Parameters
    ----------
    subject : str
        The input and its value (``"--replicas 100000000"``).
    count : float
        The estimated count.
    limit : float
        The largest count accepted.
    what : str
        What is counted (``"runs"``, ``"cells"``).

    Raises
    ------
    WorkloadError
        If ``count`` exceeds ``limit`` (or is NaN).
    """
    if not count <= limit:
        raise WorkloadError(
            f"{subject} gives {_num(count)} {what}, over the limit of {_num(limit)}"
        )


def check_work(
    subject: str, work: float, limit: float, unit: str, rate: float | None = None
) -> None:
    """Refuse ``work`` (``unit``: ``"particle-steps"``, ``"TDGL cell-steps"``) over ``limit``.

    Parameters
    ----------
    subject : str
        The inputs that give the work, with their values.
    work : float
        The estimated work, in ``unit``.
    limit : float
        The largest work accepted, in ``unit``.
    unit : str
        Unit of the work (``"particle-steps"``, ``"TDGL cell-steps"``).
    rate : float, optional
        Work per CPU-second: the message then also gives the CPU time it would take.

    Raises
    ------
    WorkloadError
        If ``work`` exceeds ``limit``.
    """
    if work <= limit:
        return
    if not math.isfinite(work):  # an estimate past the float range (e.g. until_tau = 1e300)
        shown, cpu = "more than 1e308", ""
    else:
        shown = f"{work:.3g}"
        cpu = (
            f" (about {format_seconds(work / rate)} of CPU at {rate:.2g} per CPU-s)" if rate else ""
        )
    raise WorkloadError(
        f"{subject} needs {shown} {unit}{cpu}, over the limit of {limit:.3g} {unit}"
    )


def check_memory(subject: str, need: float, what: str, limit: float | None = None) -> None:
    """Refuse an estimate of ``need`` bytes for ``what`` over ``limit``.

    Parameters
    ----------
    subject : str
        The inputs that give the estimate, with their values.
    need : float
        Estimated memory in bytes.
    what : str
        What needs it (``"the TDGL run"``).
    limit : float, optional
        Largest memory accepted, in bytes (default: the machine's physical memory,
        :func:`machine_memory_bytes`; no check where the system does not say).

    Raises
    ------
    WorkloadError
        If ``need`` exceeds the limit.
    """
    where = "the limit of"
    if limit is None:
        limit = machine_memory_bytes()
        where = "the machine's memory of"
        if limit is None:  # pragma: no cover
            return
    if need > limit:
        raise WorkloadError(
            f"{subject} needs about {format_bytes(need)} of memory for {what}, over {where} "
            f"{format_bytes(limit)}"
        )


def check_tdgl_run(
    shape: tuple[int, ...] | list[int],
    duration: float,
    dt: float,
    *,
    runs: int = 1,
    stored_states: int = 0,
    projection_values: int = 0,
    grid_name: str = "grid",
    dt_name: str = "dt",
    until_name: str = "t_range",
    runs_name: str = "runs",
    projections_name: str = "projection_times",
) -> dict[str, float]:
    """Estimate a TDGL run's size and refuse it past the limits; return the estimate.

    Parameters
    ----------
    shape : sequence of int
        Grid cells per axis.
    duration, dt : float
        Length of the run and time step, in ``tau``.
    runs : int
        Runs of that size (their cell-steps add up; they run one after the other).
    stored_states, projection_values : int
        States and zeta-projection values kept in memory (:func:`tdgl_memory_bytes`).
    grid_name, dt_name, until_name, runs_name, projections_name : str
        How the messages name the grid, the time step, the end time, the runs and the
        projection times (the option or scene key).

    Returns
    -------
    dict
        ``cells``, ``steps`` (per run), ``cell_steps`` (all runs), ``memory_bytes`` (one
        run), ``cpu_seconds`` (at :data:`TDGL_CELL_STEPS_PER_CPU_SECOND`).

    Raises
    ------
    WorkloadError
        More than :data:`MAX_TDGL_CELLS` cells, memory past the machine's, more than
        :data:`MAX_TDGL_STEPS` steps or :data:`MAX_TDGL_CELL_STEPS` cell-steps.
    """
    cells = math.prod(int(v) for v in shape)
    grid = "x".join(str(int(v)) for v in shape)
    check_count(f"{grid_name} {grid}", cells, MAX_TDGL_CELLS, "cells")
    memory = tdgl_memory_bytes(cells, stored_states, projection_values)
    kept = f" and {projections_name} ({projection_values} values)" if projection_values else ""
    check_memory(f"{grid_name} {grid}{kept}", memory, "the TDGL run")
    steps = tdgl_steps(duration, dt)
    over = f"{dt_name} = {dt:g} over {until_name} = {duration:g}"
    check_count(over, steps, MAX_TDGL_STEPS, "TDGL steps")
    work = float(cells) * float(steps) * int(runs)
    each = f" x {runs_name} = {runs}" if runs != 1 else ""
    check_work(
        f"{grid_name} {grid} x {steps} steps ({over}){each}",
        work,
        MAX_TDGL_CELL_STEPS,
        "TDGL cell-steps",
        TDGL_CELL_STEPS_PER_CPU_SECOND,
    )
    return {
        "cells": float(cells),
        "steps": float(steps),
        "cell_steps": work,
        "memory_bytes": float(memory),
        "cpu_seconds": work / TDGL_CELL_STEPS_PER_CPU_SECOND,
    }
