"""Independent tasks on a local process pool or a Dask cluster: the package's one task farm.

:func:`map_tasks` runs ``func(*args)`` for every argument tuple, in worker processes, and
returns the results in the order of the tasks.  Scene sweeps (:func:`shearband.sweep.run_sweep`),
DEM replicas and steady-shear scans all go through it, so that every parallel workload of the
package uses both cores the same way and can be moved onto a Dask cluster by one argument.

Local workers are started with ``spawn`` by default: numba's OpenMP threading layer aborts a
child forked from a process that has run parallel kernels ("fork() called from a process
already using GNU OpenMP").  ``func`` must be picklable (a module-level function, or a
``"module:function"`` string resolved in the worker).

Interrupts stop the farm: on Ctrl-C or SIGTERM in the calling process (see
:func:`shearband.interrupts.sigterm_raises`) queued tasks are cancelled and the workers are
sent SIGTERM, which raises in their task (so its clean-up runs, a nested farm included);
whatever still lives after :data:`STOP_GRACE` seconds is killed, with its descendants.
Workers ignore SIGINT themselves (the terminal sends Ctrl-C to the whole process group; the
caller decides).  Worker interpreters start with ``PYTHONSAFEPATH=1`` so that nothing is
imported from the working directory (Python >= 3.11).
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import importlib
import logging
import multiprocessing.context
import os
import signal
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from multiprocessing.popen_spawn_posix import Popen as _SpawnPopen
from pathlib import Path
from typing import Any

from .interrupts import Terminated

logger = logging.getLogger(__name__)

__all__ = [
    "default_workers",
    "makespan",
    "map_tasks",
    "require_distributed",
    "resolve_callable",
    "start_order",
    "stop_pool",
]


def resolve_callable(func: str | Callable) -> Callable:
    """``func`` itself, or the function named by a ``"module:function"`` string."""
    if callable(func):
        return func
    mod, _, name = func.partition(":")
    if not mod or not name:
        raise ValueError(f"{func!r} is not a callable nor a 'module:function' name")
    return getattr(importlib.import_module(mod), name)


def _call(func: str | Callable, args: tuple) -> Any:
    return resolve_callable(func)(*args)


#: Seconds the workers of an interrupted farm get to clean up after SIGTERM before SIGKILL.
STOP_GRACE = 5.0

_ENV_LOCK = threading.RLock()


@contextlib.contextmanager
def _safe_path() -> Iterator[None]:
    """``PYTHONSAFEPATH=1`` in this process's environment while workers (and the resource
    tracker or forkserver of multiprocessing, which start as ``python -c`` too) are started.
    """
    with _ENV_LOCK:
        old = os.environ.get("PYTHONSAFEPATH")
        os.environ["PYTHONSAFEPATH"] = "1"
        try:
            yield
        finally:
            if old is None:
                del os.environ["PYTHONSAFEPATH"]
            else:
                os.environ["PYTHONSAFEPATH"] = old


class _SafeSpawnProcess(multiprocessing.context.SpawnProcess):
    """A spawned process whose interpreter does not import from the working directory."""

    @staticmethod
    def _Popen(process_obj: Any) -> Any:
        with _safe_path():
            return _SpawnPopen(process_obj)


class _SafeSpawnContext(multiprocessing.context.SpawnContext):
    Process = _SafeSpawnProcess


def _context(method: str) -> Any:
    """The multiprocessing context of the workers (``spawn``: a safe-path one)."""
    if method == "spawn":
        return _SafeSpawnContext()
    return multiprocessing.get_context(method)


#: In a pool worker process: a task is running / SIGTERM arrived.
_IN_TASK = False
_STOPPING = False


def _worker_sigterm(signum: int, frame: object) -> None:
    """SIGTERM in a pool worker: raise in the task (its clean-up runs and the task fails;
    tasks already queued to this worker then fail at once), or end an idle worker quietly
    (``SystemExit``: its exit handlers run).
    """
    global _STOPPING
    _STOPPING = True
    if _IN_TASK:
        raise Terminated(f"signal {signum} (SIGTERM)")
    raise SystemExit(128 + signum)


def _init_worker() -> None:
    """Pool worker start: leave Ctrl-C to the calling process (it stops the farm); SIGTERM
    as :func:`_worker_sigterm`.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, _worker_sigterm)


def _call_in_worker(func: str | Callable, args: tuple) -> Any:
    """Run one task in a pool worker (see :func:`_worker_sigterm`)."""
    global _IN_TASK
    if _STOPPING:
        raise Terminated("the task farm is stopping")
    _IN_TASK = True
    try:
        return _call(func, args)
    finally:
        _IN_TASK = False


def _descendants(pids: Sequence[int]) -> list[int]:
    """Every process below ``pids`` (not ``pids`` themselves), from the parent ids in
    ``/proc/PID/stat`` (Linux; empty where there is no ``/proc``).
    """
    children: dict[int, list[int]] = {}
    try:
        entries = [d for d in os.listdir("/proc") if d.isdigit()]
    except OSError:
        return []
    for d in entries:
        try:
            stat = Path(f"/proc/{d}/stat").read_text()
        except OSError:
            continue  # ended meanwhile
        ppid = int(stat[stat.rindex(")") + 2 :].split()[1])
        children.setdefault(ppid, []).append(int(d))
    out: list[int] = []
    todo = list(pids)
    while todo:
        kids = children.get(todo.pop(), [])
        out += kids
        todo += kids
    return out


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except OSError:
        return False
    return True


def stop_pool(pool: cf.ProcessPoolExecutor) -> None:
    """Stop an interrupted pool: cancel its queued tasks, SIGTERM the workers, wait at most
    :data:`STOP_GRACE` seconds, then SIGKILL the workers and their descendants still alive.

    SIGINT and SIGTERM are held off in the calling thread meanwhile (a second Ctrl-C does not
    leave workers behind).
    """
    blocked = {signal.SIGINT, signal.SIGTERM}
    old_mask = signal.pthread_sigmask(signal.SIG_BLOCK, blocked)
    try:
        procs = list((getattr(pool, "_processes", None) or {}).values())  # before shutdown
        manager = getattr(pool, "_executor_manager_thread", None)
        pool.shutdown(wait=False, cancel_futures=True)  # the pool's own thread cancels
        tree = set(_descendants([p.pid for p in procs if p.pid]))
        deadline = time.monotonic() + STOP_GRACE
        while True:  # SIGTERM again every second: compiled code may have swallowed one
            for p in procs:
                if p.is_alive():
                    with contextlib.suppress(Exception):
                        p.terminate()
            again = min(deadline, time.monotonic() + 1.0)
            for p in procs:
                p.join(max(0.0, again - time.monotonic()))
            if time.monotonic() >= deadline or not any(p.is_alive() for p in procs):
                break
        tree |= set(_descendants([p.pid for p in procs if p.pid and p.is_alive()]))
        late = [p for p in procs if p.is_alive()]
        if late:
            logger.info(
                "%d worker(s) still busy %.0f s after SIGTERM: killed", len(late), STOP_GRACE
            )
        for p in late:
            with contextlib.suppress(Exception):
                p.kill()
        for pid in tree:
            if _alive(pid):
                with contextlib.suppress(OSError):
                    os.kill(pid, signal.SIGKILL)
        for p in procs:
            p.join(1.0)
        if manager is not None:
            manager.join(STOP_GRACE)  # it releases the pool's queues (and their semaphores)
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old_mask)


def default_workers(n_tasks: int, workers: int | None = None) -> int:
    r"""Worker count: ``workers`` (default ``os.cpu_count()``), at most ``n_tasks``, at least 1.

    Parameters
    ----------
    n_tasks : int
        Number of tasks to run (the count is capped at it).
    workers : int, optional
        Requested worker processes (>= 1); ``None`` means ``os.cpu_count()``.

    Returns
    -------
    int
        Worker processes to start, :math:`\max(1, \min(\text{workers}, n_\text{tasks}))`.

    Raises
    ------
    ValueError
        If ``workers`` is given and smaller than 1 (or a bool).
    """
    if workers is not None and (isinstance(workers, bool) or int(workers) < 1):
        raise ValueError(f"workers = {workers!r} must be >= 1")
    return max(1, min(int(workers or os.cpu_count() or 1), int(n_tasks)))


def start_order(n_tasks: int, costs: Sequence[float] | None = None) -> list[int]:
    """The order in which :func:`map_tasks` starts its tasks: most costly first.

    Parameters
    ----------
    n_tasks : int
        Number of tasks.
    costs : sequence of float, optional
        Expected cost of each task (any unit); None keeps the task order.

    Returns
    -------
    list of int
        Task indices in start order (ties keep the task order).

    Raises
    ------
    ValueError
        If ``costs`` does not have ``n_tasks`` entries.
    """
    if costs is None:
        return list(range(n_tasks))
    if len(costs) != n_tasks:
        raise ValueError(f"costs has {len(costs)} entries for {n_tasks} tasks")
    return sorted(range(n_tasks), key=lambda i: -costs[i])


def makespan(durations: Sequence[float], workers: int, order: Sequence[int] | None = None) -> float:
    """Time a farm of ``workers`` idle workers needs for tasks of known durations.

    The tasks start in ``order``, each on the first worker that is free (what
    :func:`map_tasks` does with its pool): from the tasks' CPU times this is the wall time
    the same farm would take on ``workers`` otherwise idle cores.

    Parameters
    ----------
    durations : sequence of float
        Duration of each task (s), e.g. its CPU time.
    workers : int
        Worker processes (>= 1).
    order : sequence of int, optional
        Start order of the tasks (default: the task order; :func:`start_order` gives the
        farm's).

    Returns
    -------
    float
        The time at which the last task ends (s; 0 without tasks).

    Raises
    ------
    ValueError
        If ``workers`` is smaller than 1.

    Examples
    --------
    One long run and five short ones on two workers, longest first:

    >>> from shearband.farm import makespan, start_order
    >>> cpu = [40.0] * 5 + [200.0]
    >>> makespan(cpu, 2, start_order(6, cpu))
    200.0
    >>> makespan(cpu, 2)  # short ones first: the long one ends alone
    280.0
    """
    if workers < 1:
        raise ValueError(f"workers = {workers!r} must be >= 1")
    free = [0.0] * int(workers)
    for i in range(len(durations)) if order is None else order:
        k = free.index(min(free))
        free[k] += float(durations[i])
    return max(free)


def require_distributed() -> None:
    """Refuse a Dask run, in one line naming the extra, when ``distributed`` is missing."""
    try:
        import distributed  # noqa: F401
    except ImportError:
        raise ValueError(
            "--dask needs the 'distributed' package, which is not installed: "
            "pip install 'shearband[dask]'"
        ) from None


def map_tasks(
    func: str | Callable,
    tasks: Sequence[tuple],
    *,
    workers: int | None = None,
    dask: str | Any | None = None,
    progress: bool = True,
    desc: str = "tasks",
    unit: str = "task",
    mp_context: str = "spawn",
    costs: Sequence[float] | None = None,
) -> list[Any]:
    """Run ``func(*args)`` for every ``args`` in ``tasks``; results in task order.

    Parameters
    ----------
    func : callable or str
        A picklable function, or ``"module:function"``.  It should not raise for an
        expected failure (return a record saying so instead): an exception propagates
        after the other running tasks finish.
    tasks : sequence of tuple
        Positional arguments of each call.
    workers : int, optional
        Local worker processes (default ``os.cpu_count()``, at most ``len(tasks)``); with
        ``workers=1`` and no Dask the tasks run in this process, one after the other.
    dask : str or distributed.Client, optional
        Scheduler address (``tcp://host:8786``) or a client: run on that cluster instead.
    progress : bool
        A tqdm bar over finished tasks.
    desc, unit : str
        Label and unit of the bar.
    mp_context : {"spawn", "forkserver", "fork"}
        Start method of local workers (see the module docstring).
    costs : sequence of float, optional
        Expected cost of each task: tasks are started most costly first (the long runs do
        not end up last on an otherwise idle pool); results stay in task order.

    Returns
    -------
    list
        ``[func(*args) for args in tasks]``.
    """
    from tqdm.auto import tqdm  # deferred: tqdm is heavy, loaded on first use

    tasks = [tuple(t) for t in tasks]
    results: list[Any] = [None] * len(tasks)
    if not tasks:
        return results
    order = start_order(len(tasks), costs)
    bar = tqdm(total=len(tasks), desc=desc, unit=unit, disable=not progress)
    try:
        if dask is not None:
            require_distributed()
            from distributed import (  # deferred: optional (the dask extra)
                Client,
                as_completed,
            )

            client = dask if isinstance(dask, Client) else Client(dask)
            try:
                futs = {client.submit(_call, func, tasks[i], pure=False): i for i in order}
                for fut in as_completed(futs):
                    results[futs[fut]] = fut.result()
                    bar.update()
            finally:
                if not isinstance(dask, Client):
                    client.close()
            return results
        n = default_workers(len(tasks), workers)
        if n == 1:
            f = resolve_callable(func)
            for i in order:
                results[i] = f(*tasks[i])
                bar.update()
            return results
        pool_futs: dict[cf.Future, int] = {}
        with _safe_path():  # the resource tracker, a forkserver and the workers start here
            pool = cf.ProcessPoolExecutor(
                max_workers=n, mp_context=_context(mp_context), initializer=_init_worker
            )
        try:
            with _safe_path():
                for i in order:
                    pool_futs[pool.submit(_call_in_worker, func, tasks[i])] = i
            for pfut in cf.as_completed(pool_futs):
                results[pool_futs[pfut]] = pfut.result()
                bar.update()
        except Exception:
            pool.shutdown(wait=True)  # a failed task: the running ones finish
            raise
        except BaseException:
            stop_pool(pool)  # Ctrl-C, SIGTERM: stop everything now
            raise
        pool.shutdown(wait=True)
        return results
    finally:
        bar.close()
