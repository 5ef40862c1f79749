"""Independent tasks on a local process pool or a Dask cluster: the package's one task farm.

:func:`map_tasks` runs ``func(*args)`` for every argument tuple, in worker processes, and
returns the results in the order of the tasks.  Scene sweeps (:func:`shearband.sweep.run_sweep`),
DEM replicas and steady-shear scans all go through it, so that every parallel workload of the
package uses both cores the same way and can be moved onto a Dask cluster by one argument.

Local workers are started with ``spawn`` by default: numba's OpenMP threading layer aborts a
child forked from a process that has run parallel kernels ("fork() called from a process
already using GNU OpenMP").  ``func`` must be picklable (a module-level function, or a
``"module:function"`` string resolved in the worker).
"""

from __future__ import annotations

import concurrent.futures as cf
import importlib
import multiprocessing
import os
from collections.abc import Callable, Sequence
from typing import Any

__all__ = ["map_tasks", "require_distributed", "resolve_callable", "default_workers"]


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


def default_workers(n_tasks: int, workers: int | None = None) -> int:
    """Worker count: ``workers`` (default ``os.cpu_count()``), at most ``n_tasks``, >= 1."""
    if workers is not None and (isinstance(workers, bool) or int(workers) < 1):
        raise ValueError(f"workers = {workers!r} must be >= 1")
    return max(1, min(int(workers or os.cpu_count() or 1), int(n_tasks)))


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
    if costs is not None and len(costs) != len(tasks):
        raise ValueError(f"costs has {len(costs)} entries for {len(tasks)} tasks")
    order = (
        sorted(range(len(tasks)), key=lambda i: -costs[i])
        if costs is not None
        else range(len(tasks))
    )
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

        ctx = multiprocessing.get_context(mp_context)
        with cf.ProcessPoolExecutor(max_workers=n, mp_context=ctx) as pool:
            pool_futs = {pool.submit(_call, func, tasks[i]): i for i in order}
            for pfut in cf.as_completed(pool_futs):
                results[pool_futs[pfut]] = pfut.result()
                bar.update()
        return results
    finally:
        bar.close()
