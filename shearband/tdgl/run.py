r"""One TDGL run, set up the same way for ``shearband tdgl`` and for the scene's TDGL stage.

:func:`run_tdgl` takes the coefficients and a start state and does the rest: the equation
by order (:func:`~shearband.tdgl.pdes.equation_class`), the statistics tracker with its
zeta-projections, the stability guard, the storage (py-pde ``MemoryStorage``, or a
``FileStorage`` written atomically through :func:`shearband.io.atomic_output`), the solve,
and a typed :class:`TDGLRunResult`.  :func:`initial_state` builds the start states both
callers use.

Units: :math:`\tau = \varepsilon^2 t` for all times, :math:`(\xi, \zeta) = \varepsilon (x, y)`
for the box, :math:`A` dimensionless.

A run the guard stops is a result, not an exception: ``result.stopped`` holds the guard's
message (the state, statistics and storage end with the last clean state).  With a file
output, the file then does **not** replace ``out`` (an existing good file stays as it was);
the clean states are kept in a new file ``NAME.stopped.h5`` beside it (``result.partial_path``).
An interrupted run (Ctrl-C, SIGTERM) is not a result: ``KeyboardInterrupt`` propagates and no
file is written.
"""

from __future__ import annotations

import contextlib
import logging
import math
import os
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..io import atomic_output, check_free_space
from ..io.fields import QUANTITY_UNITS, FieldMetadata, open_field_storage
from ..workload import MAX_TDGL_CELLS, check_tdgl_run
from .coefficients import TDGLCoefficients
from .grid import check_state, wavenumbers
from .pdes import HybridTDGLBase, equation_class
from .trackers import AmplitudeStatisticsTracker, GuardTracker, TDGLInstabilityError

_logger = logging.getLogger(__name__)

__all__ = [
    "INITIAL_KINDS",
    "MAX_CELLS",
    "SOLVER_LOGGER",
    "TDGL_COORDINATES",
    "TDGLRunResult",
    "check_grid_size",
    "check_solver",
    "collect_solver_warnings",
    "initial_state",
    "run_tdgl",
    "stopped_name",
]

#: The coordinates of a TDGL state's grid (the metadata of its field file).
TDGL_COORDINATES = "(xi, zeta) = eps (x, y), zeta = 0 at the box centre"

#: Start states :func:`initial_state` builds.
INITIAL_KINDS = ("noise", "white", "uniform")

#: Largest grid (cells) a run accepts: 2048^2, about 1.3 GB of solver memory (the ETDRK4
#: step holds ~20 complex arrays of the grid's size, 16 bytes per cell each).
MAX_CELLS = MAX_TDGL_CELLS
#: Fewest cells per axis a run accepts (an axis of 2 or 3 cells resolves one wavenumber
#: besides 0; a run on it finishes and means nothing).
MIN_CELLS = 4


class _Stopped(Exception):
    """The guard stopped a run with a file output: keep its states, do not replace ``out``."""


def stopped_name(out: Path) -> Path:
    """A new file name beside ``out`` for the states of a stopped run (``NAME.stopped.h5``,
    ``NAME.stopped-1.h5``, ...: never an existing file).
    """
    candidate = out.with_name(f"{out.stem}.stopped{out.suffix}")
    i = 0
    while candidate.exists():
        i += 1
        candidate = out.with_name(f"{out.stem}.stopped-{i}{out.suffix}")
    return candidate


@dataclass(frozen=True)
class TDGLRunResult:
    """What a TDGL run produced.

    Attributes
    ----------
    equation : HybridTDGL3 or HybridTDGL5
        The equation that was solved.
    state : pde.ScalarField
        The final state (the last state that passed the guard if it stopped the run).
    statistics : AmplitudeStatisticsTracker
        The statistics table (``.table``) and zeta-projections (``.projections``).
    storage : pde storage
        The stored states (``MemoryStorage``, or the ``FileStorage`` re-opened read-only).
    stopped : str or None
        The guard's message if it stopped the run, else ``None``.
    path : Path or None
        The output file, if the run wrote one and finished.
    partial_path : Path or None
        Where the clean states of a stopped run with a file output are kept.
    info : dict
        py-pde's diagnostics of the run (``solver``, ``controller``; ``guard`` if stopped).
    guard : GuardTracker or None
        The run's guard (its ``history`` of checks: tau, shell energy fraction, ratio of the
        shell amplitude to what the equation allows).
    """

    equation: HybridTDGLBase
    state: Any
    statistics: AmplitudeStatisticsTracker
    storage: Any
    stopped: str | None = None
    path: Path | None = None
    partial_path: Path | None = None
    info: dict[str, Any] = field(default_factory=dict)
    guard: GuardTracker | None = None

    @property
    def ok(self) -> bool:
        """True if the run reached its end time."""
        return self.stopped is None

    @property
    def table(self) -> dict[str, np.ndarray]:
        """The statistics table (see :attr:`AmplitudeStatisticsTracker.table`)."""
        return self.statistics.table

    @property
    def projections(self) -> dict[str, np.ndarray]:
        """The zeta-projections (see :attr:`AmplitudeStatisticsTracker.projections`)."""
        return self.statistics.projections


def check_grid_size(shape: Sequence[int], name: str = "grid") -> tuple[int, ...]:
    """Refuse grids of the wrong size; return the shape as a tuple.

    Refused: fewer than 1 or more than 2 axes, fewer than :data:`MIN_CELLS` cells per axis, or
    more than :data:`MAX_CELLS` cells in all.

    Parameters
    ----------
    shape : sequence of int
        Cells per axis.
    name : str
        How the messages name the grid (the option or scene key).

    Returns
    -------
    tuple of int
        The shape.

    Raises
    ------
    ValueError
        For a shape out of those bounds.
    """
    shape = tuple(int(n) for n in shape)
    if len(shape) not in (1, 2) or min(shape) < MIN_CELLS:
        raise ValueError(
            f"{name} {'x'.join(map(str, shape))}: need 1 or 2 sizes >= {MIN_CELLS} (fewer "
            "cells resolve at most one wavenumber besides 0)"
        )
    cells = math.prod(shape)
    if cells > MAX_CELLS:
        raise ValueError(
            f"{name} {'x'.join(map(str, shape))} has {cells} cells, more than the limit of "
            f"{MAX_CELLS} (about 1.3 GB of solver memory)"
        )
    return shape


def check_solver(solver: Any, option: str = "solver") -> None:
    """Refuse a solver name py-pde does not know (``"etdrk4"`` is registered here).

    Parameters
    ----------
    solver : str or object
        A py-pde solver name (a class or instance is left to py-pde).
    option : str
        How the message names the option.

    Raises
    ------
    ValueError
        For an unknown solver name.
    """
    if not isinstance(solver, str):
        return  # a solver class or instance: py-pde checks it
    from pde.solvers import registered_solvers

    from . import spectral  # noqa: F401  (registers "etdrk4")

    names = sorted(n for n in registered_solvers() if not n.endswith("Solver"))
    if solver not in names:
        raise ValueError(f"{option} {solver!r} is not a py-pde solver ({', '.join(names)})")


def check_dt_resolves(
    dt: float,
    t0: float,
    t1: float,
    projection_times: Sequence[float] | np.ndarray = (),
    name: str = "dt",
) -> None:
    r"""Refuse a time step longer than the run or the spacing of its projection times.

    The projections are recorded at the first step past each listed time: a step of ``dt``
    (units :math:`\tau`) above their spacing records one state under several times
    (``[0, 10, 10, ...]``).  (A constant storage or statistics interval below ``dt`` only
    records fewer rows, at the steps.)

    Parameters
    ----------
    dt : float
        Time step, in :math:`\tau`.
    t0, t1 : float
        Start and end of the run, in :math:`\tau`.
    projection_times : sequence of float
        Times of the recorded projections, in :math:`\tau`.
    name : str
        How the message names the time step.

    Raises
    ------
    ValueError
        Naming ``name``, its value and the largest accepted value.
    """
    spacings = {"the run's length": t1 - t0}
    proj = np.sort(np.asarray(projection_times, dtype=float))
    if proj.size >= 2:
        spacings["the spacing of the projection times"] = float(np.min(np.diff(proj)))
    what, finest = min(spacings.items(), key=lambda kv: kv[1])
    if dt > finest * (1 + 1e-9):
        raise ValueError(
            f"{name} = {dt:g} is above {what} ({finest:.4g} tau): the recorded times would "
            f"repeat; the valid range is (0, {finest:.4g}]"
        )


def _positive(name: str, value: Any) -> float:
    v = float(value)
    if not (math.isfinite(v) and v > 0):
        raise ValueError(f"{name} = {value!r} is outside the valid range (0, inf)")
    return v


def initial_state(
    grid: Any,
    kind: str = "noise",
    amplitude: float = 0.01,
    seed: int = 0,
) -> Any:
    r"""A start state :math:`A(\xi, \zeta, 0)` on ``grid`` (complex ``pde.ScalarField``).

    Parameters
    ----------
    grid : CartesianGrid
        Periodic 1D or 2D grid (scaled units).
    kind : {"noise", "white", "uniform"}
        ``noise``: smooth complex noise (wavenumbers :math:`\lvert k\rvert \le 4 \pi`) of rms
        ``amplitude``; ``white``: :math:`\text{amplitude} (X + i Y)` with independent standard
        normal ``X, Y`` per cell; ``uniform``: the constant ``amplitude``.
    amplitude : float
        Size of the state (dimensionless, > 0).
    seed : int
        Seed of the random generator (``numpy.random.default_rng``), >= 0.
    """
    import pde

    amplitude = _positive("amplitude", amplitude)
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed = {seed!r} must be an integer >= 0")
    if kind == "uniform":
        return pde.ScalarField(grid, amplitude, dtype=complex)
    rng = np.random.default_rng(seed)
    if kind == "white":
        data = amplitude * (rng.standard_normal(grid.shape) + 1j * rng.standard_normal(grid.shape))
        return pde.ScalarField(grid, data, dtype=complex)
    if kind != "noise":
        raise ValueError(f"kind = {kind!r} must be one of {', '.join(INITIAL_KINDS)}")
    noise = rng.normal(size=grid.shape) + 1j * rng.normal(size=grid.shape)
    spec = np.fft.fftn(noise)
    ks = np.meshgrid(*wavenumbers(grid), indexing="ij")
    k2 = sum(k**2 for k in ks)
    spec[k2 > (4 * np.pi) ** 2] = 0.0
    a = np.fft.ifftn(spec)
    a *= amplitude / np.sqrt(np.mean(np.abs(a) ** 2))
    return pde.ScalarField(grid, a, dtype=complex)


#: The logger py-pde's solver controller writes its warnings to ("Simulation aborted", ...).
SOLVER_LOGGER = "pde.solvers.controller"


@contextlib.contextmanager
def collect_solver_warnings() -> Iterator[list[str]]:
    """Collect py-pde's solver warnings instead of printing them.

    Inside the block, the warnings (and worse) of the :data:`SOLVER_LOGGER` logger are
    appended to the yielded list and not passed on to the root logger's handlers; a caller
    that reports a stopped run itself (one line, and in its result) shows them its own way.
    The logger's handlers and propagation are restored on exit.
    """
    messages: list[str] = []

    class _Collect(logging.Handler):
        def emit(self, record: logging.LogRecord) -> None:
            messages.append(record.getMessage())

    import pde.solvers.controller  # noqa: F401  # deferred: py-pde loads on use; makes the logger

    logger = logging.Logger.manager.loggerDict.get(SOLVER_LOGGER)  # by its public name
    if not isinstance(logger, logging.Logger):  # pragma: no cover - another py-pde layout
        yield messages
        return
    handler = _Collect(logging.WARNING)
    old = logger.propagate
    logger.addHandler(handler)
    logger.propagate = False
    try:
        yield messages
    finally:
        logger.removeHandler(handler)
        logger.propagate = old


def _time_range(t_range: Any) -> tuple[float, float]:
    if isinstance(t_range, (int, float, np.floating, np.integer)):
        t0, t1 = 0.0, float(t_range)
    else:
        try:
            t0, t1 = (float(v) for v in t_range)
        except (TypeError, ValueError):
            raise ValueError(f"t_range = {t_range!r} must be an end time or (start, end)") from None
    if not (math.isfinite(t0) and math.isfinite(t1) and t1 > t0):
        raise ValueError(
            f"t_range = {t_range!r}: need finite start < end (units tau); the end time "
            "is outside the valid range (start, inf)"
        )
    return t0, t1


def run_tdgl(
    coefficients: TDGLCoefficients,
    state: Any,
    *,
    t_range: float | tuple[float, float],
    dt: float,
    order: int | None = None,
    allow_unbounded: bool = False,
    solver: str = "etdrk4",
    solver_options: Mapping[str, Any] | None = None,
    statistics_interval: float | None = None,
    projection_times: Sequence[float] | None = None,
    storage_interrupts: Any = None,
    guard_interval: float | None = None,
    guard_bound: float = 1e3,
    out: str | os.PathLike | None = None,
    info: Mapping[str, Any] | None = None,
    progress: bool = False,
) -> TDGLRunResult:
    r"""Solve the hybrid TDGL from ``state`` and collect statistics, storage and verdict.

    Parameters
    ----------
    coefficients : TDGLCoefficients
        The coefficients (scaled units).
    state : pde.ScalarField
        Finite complex start state on a periodic 1D/2D grid (see :func:`initial_state`).
    t_range : float or (float, float)
        End time, or ``(start, end)`` (units ``tau``; finite).
    dt : float
        Time step (initial step if adaptive), units ``tau``.
    order : {3, 5}, optional
        Eq. (hybrid_GL3_red) or Eq. (hybrid_GL5_red); default the equation the
        coefficients' regime calls for (:meth:`TDGLCoefficients.default_order`: 3 if
        supercritical, 5 if subcritical; a "neither" record needs an explicit order).
    allow_unbounded : bool
        Run even without a bounded solution (see :meth:`TDGLCoefficients.check_bounded`).
    solver : str
        ``"etdrk4"`` or any py-pde solver name.
    solver_options : mapping, optional
        Passed to the solver (e.g. ``symbols``, ``adaptive``, ``tolerance``).
    statistics_interval : float, optional
        Interval of the statistics rows (default: 1/100 of the run).
    projection_times : sequence of float, optional
        Times of the zeta-projections (Eq. (Abarbar)).
    storage_interrupts : optional
        When states are stored (py-pde interrupt spec: an interval or a list of times;
        default the statistics interval).
    guard_interval : float, optional
        Interval of the guard's checks (default the statistics interval).
    guard_bound : float
        Largest admissible :math:`\max \lvert A\rvert`.
    out : path, optional
        Write a py-pde ``FileStorage`` there (atomically; the statistics as the HDF5 group
        ``tdgl_statistics``); the caller checks that it may be written
        (:func:`shearband.io.check_output`).  Without it states are kept in memory.
    info : mapping, optional
        Extra info of the FileStorage (JSON-safe).
    progress : bool
        Show py-pde's progress bar (its ``ProgressTracker``, updated at the statistics
        times, so that showing it leaves every number of the run unchanged: py-pde's
        default once-a-second bar would break the fixed steps at wall-clock-dependent
        times); off by default.

    Returns
    -------
    TDGLRunResult

    Raises
    ------
    ValueError, TypeError
        Bad input (named), including a start state that already fails the guard (NaN or
        :math:`\max\rvert A\rvert > \mathtt{guard\_bound}`): then nothing is written.
    UnboundedEquationError
        The equation has no bounded solution and ``allow_unbounded`` is false, or no order
        is given and the regime is "neither".
    """
    import pde

    if order is None:  # a non-record is refused by name by the equation class
        order = coefficients.default_order() if isinstance(coefficients, TDGLCoefficients) else 3
    eq = equation_class(order)(coefficients, allow_unbounded=allow_unbounded)
    check_state(state, finite=True)
    check_grid_size(state.grid.shape)
    t0, t1 = _time_range(t_range)
    for label in ("D1", "D2"):
        getattr(coefficients, label).check_range(t0, t1, label)
    dt = _positive("dt", dt)
    interval = (
        (t1 - t0) / 100
        if statistics_interval is None
        else _positive("statistics_interval", statistics_interval)
    )
    g_interval = interval if guard_interval is None else _positive("guard_interval", guard_interval)
    _positive("guard_bound", guard_bound)
    proj = [float(p) for p in projection_times or ()]
    if any(not math.isfinite(p) for p in proj):
        raise ValueError(f"projection_times = {proj!r} must be finite")
    check_dt_resolves(dt, t0, t1, proj)
    check_tdgl_run(
        state.grid.shape, t1 - t0, dt, projection_values=len(proj) * state.grid.shape[-1]
    )
    amax = float(np.max(np.abs(state.data)))
    if amax > guard_bound:
        raise ValueError(
            f"the start state has max|A| = {amax:.3g}, above the guard bound {guard_bound:g}: "
            "the run would stop at once"
        )
    check_solver(solver)
    opts = dict(solver_options or {})
    store_at = interval if storage_interrupts is None else storage_interrupts

    def solve(storage: Any) -> tuple[Any, AmplitudeStatisticsTracker, GuardTracker, dict, Any]:
        stats = AmplitudeStatisticsTracker(interval, projection_times=proj or None)
        guard = GuardTracker(g_interval, bound=guard_bound, dt=dt)
        trackers: list[Any] = [guard, storage.tracker(store_at), stats]
        if progress:  # at the statistics times: a bar never moves the steps' break points
            from pde.trackers import ProgressTracker

            trackers.append(ProgressTracker(interrupts=interval))
        stopped = None
        try:
            result, diag = eq.solve(
                state,
                t_range=(t0, t1),
                dt=dt,
                solver=solver,
                tracker=trackers,
                ret_info=True,
                **opts,
            )
        except TDGLInstabilityError as exc:
            stopped = str(exc)
            result, diag = guard.last_clean_state, dict(eq.diagnostics)
        return result, stats, guard, diag, stopped

    if out is None:
        memory = pde.MemoryStorage()
        final, stats, guard, diag, stopped = solve(memory)
        return TDGLRunResult(eq, final, stats, memory, stopped, info=diag, guard=guard)

    out = Path(out)
    stores = len(store_at) if isinstance(store_at, (list, tuple)) else (t1 - t0) / store_at + 1
    rows = (t1 - t0) / interval + 1 + len(proj)
    need = stores * state.data.nbytes + rows * (state.data.nbytes // max(1, state.grid.shape[0]))
    check_free_space(out, need, "the TDGL states")
    outcome: dict[str, Any] = {}
    info = dict(info or {})
    if coefficients.kelvin != "none" and state.grid.num_axes == 2:
        from .frames import FRAME_INFO

        info = {**FRAME_INFO, "eps": coefficients.eps, "kelvin": coefficients.kelvin, **info}
    metadata = FieldMetadata(
        ("A",),
        (QUANTITY_UNITS["A"],),
        source=str(info.get("source", "shearband.tdgl.run_tdgl")),
        coordinates=TDGL_COORDINATES,
    )
    try:
        with atomic_output(out) as tmp:
            storage: Any = open_field_storage(tmp, metadata, info)
            try:  # an interrupt (KeyboardInterrupt) leaves no file: atomic_output drops tmp
                final, stats, guard, diag, stopped = solve(storage)
            finally:
                storage.close()
            stats.to_hdf5(tmp, "tdgl_statistics")
            outcome.update(final=final, stats=stats, diag=diag, stopped=stopped, guard=guard)
            if stopped is not None:
                part = stopped_name(out)
                os.replace(tmp, part)
                raise _Stopped(stopped)
    except _Stopped:
        read = pde.FileStorage(part, write_mode="readonly")
        o = outcome
        return TDGLRunResult(
            eq, o["final"], o["stats"], read, o["stopped"], None, part, o["diag"], o["guard"]
        )
    read = pde.FileStorage(out, write_mode="readonly")
    o = outcome
    return TDGLRunResult(eq, o["final"], o["stats"], read, None, out, None, o["diag"], o["guard"])
