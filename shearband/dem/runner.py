"""The run loop of a DEM run: frames, observables, checkpoints, and the files it owns.

:func:`execute` carries out the :class:`~shearband.dem.plan.RunPlan` of a simulation (fresh
or resumed from a checkpoint):

* it holds an exclusive lock (:class:`shearband.io.ExclusiveLock`) on the trajectory and on
  the checkpoint for the whole run, so a second process refuses at once;
* the trajectory grows under its partial name (``.NAME.partial-RUNID.h5``, beside the final
  name) and is renamed onto the final name only when the run has ended; a run that fails
  (a blow-up, a kill) leaves it there, and the error says where;
* snapshot frames are written at their steps, observables every ``observables_every`` steps
  (:mod:`shearband.dem.observables`, the hook), and a checkpoint at the start, every
  ``checkpoint_every_s`` seconds of wall time (at a step boundary, after flushing the
  trajectory) and at the end;
* a resume reopens the partial trajectory only if it carries the run's identity, and cuts it
  back to the frames and observable rows its checkpoint counted (they are rewritten
  identically); the final file is never replaced if another run wrote it after this run
  started.

Observables only read the state, and the kernels' arithmetic is independent of how the run
is split into calls, so the trajectory is bit-identical with or without observables,
checkpoints and resumes.
"""

from __future__ import annotations

import contextlib
import logging
import sys
import time
from pathlib import Path
from typing import Any, Protocol

from ..io import (
    ExclusiveLock,
    Frame,
    TrajectoryError,
    commit_partial,
    open_trajectory,
)
from ..io.h5md import H5MDWriter
from .observables import DEMState, ObservableBase, make_observables
from .plan import RunPlan, RunProgress, file_identity

logger = logging.getLogger(__name__)

__all__ = ["Runnable", "execute", "finalize", "where_is_the_output"]


class Runnable(DEMState, Protocol):
    """What the run loop needs of a simulation (a :class:`shearband.dem.Simulation`)."""

    plan: RunPlan | None
    progress: RunProgress | None

    @property
    def t(self) -> float: ...

    @property
    def tau(self) -> float: ...

    def advance(self, nsteps: int) -> None: ...

    def frame(self, sample_group: int = -1) -> Frame: ...

    def parameters(self) -> dict[str, Any]: ...

    def save_checkpoint(self, path: str) -> Path: ...


def _locks(plan: RunPlan) -> list[ExclusiveLock]:
    locks = []
    if plan.path is not None:
        locks.append(ExclusiveLock(plan.path, "DEM trajectory"))
    if plan.checkpoint_path is not None:
        locks.append(ExclusiveLock(plan.checkpoint_path, "DEM checkpoint"))
    return locks


def _run_id_of(path: Path) -> str | None:
    try:
        with open_trajectory(path) as tr:
            return tr.run_id
    except (OSError, ValueError):
        return None


def _check_final(plan: RunPlan) -> None:
    """Refuse if the final trajectory name now holds a file this run may not replace."""
    if plan.path is None or plan.run_id is None or plan.partial_path == plan.path:
        return
    final = Path(plan.path)
    ident = file_identity(final)
    if ident is None or ident == plan.replaces:
        return
    other = _run_id_of(final)
    if other == plan.run_id:
        return
    who = f"run id {other}" if other else "not a trajectory of this run"
    raise TrajectoryError(
        f"{final} was written after this run started ({who}); the run would replace it at its "
        "end: move that file away first"
    )


def _open_writer(sim: Runnable, plan: RunPlan, progress: RunProgress, resume: bool) -> Any:
    if plan.path is None or plan.partial_path is None:
        return None
    partial = Path(plan.partial_path)
    n, L = sim.box.n, sim.box.box_length
    if resume and partial.exists():
        return H5MDWriter.reopen(
            partial,
            run_id=plan.run_id,
            frames=progress.frames_written,
            observables=progress.observable_rows,
        )
    if resume and (progress.frames_written > 0 or any(progress.observable_rows.values())):
        raise FileNotFoundError(
            f"trajectory {partial} named by checkpoint {plan.checkpoint_path} is missing (it "
            f"held the run's first {progress.frames_written} frames); start the run anew"
        )
    return H5MDWriter(partial, n, L, sim.parameters(), run_id=plan.run_id)


def _save(sim: Runnable, writer: Any, plan: RunPlan, progress: RunProgress) -> None:
    if plan.checkpoint_path is None:
        return
    if writer is not None:
        writer.flush()  # the file holds at least what the checkpoint counts
        progress.observable_rows = writer.observable_rows
    sim.save_checkpoint(plan.checkpoint_path)


def _where(plan: RunPlan, step: int) -> str:
    if plan.path is None:
        return f"the run stopped at step {step}"
    text = f"the run stopped at step {step}; its partial trajectory is kept in {plan.partial_path}"
    if plan.checkpoint_path is not None:
        return text + f" (continue with --resume {plan.checkpoint_path})"
    return text + " (no checkpoint: it cannot be resumed)"


def _commit(plan: RunPlan) -> None:
    if plan.path is None or plan.partial_path is None or plan.partial_path == plan.path:
        return
    partial = Path(plan.partial_path)
    if not partial.exists():
        return
    _check_final(plan)
    commit_partial(partial, plan.path)


def _loop(
    sim: Runnable,
    plan: RunPlan,
    progress: RunProgress,
    writer: Any,
    observables: list[ObservableBase],
    show_progress: bool,
) -> None:
    from tqdm.auto import tqdm

    frames, groups, end = plan.frame_steps, plan.frame_groups, plan.end_step
    _save(sim, writer, plan, progress)
    last_ckpt = time.monotonic()
    bar = tqdm(
        total=end - sim.step,
        disable=not show_progress,
        unit="step",
        unit_scale=True,
        desc="DEM",
        dynamic_ncols=True,
    )
    chunk = 200
    compiling = _compilation_ahead(sim)
    with bar:
        while True:
            k = progress.frames_written
            while k < len(frames) and frames[k] == sim.step:
                writer.append_frame(sim.frame(groups[k]))
                k += 1
                progress.frames_written = k
            if (
                observables
                and plan.observable_due(sim.step)
                and sim.step > progress.last_observable_step
            ):
                for ob in observables:
                    writer.append_observable(ob.name, ob.compute(sim), sim.step, sim.t)
                progress.last_observable_step = sim.step
                progress.observable_rows = writer.observable_rows
            if sim.step >= end:
                break
            target = min(end, frames[k]) if k < len(frames) else end
            if observables:
                nxt = plan.next_observable_step(sim.step)
                if nxt is not None:
                    target = min(target, nxt)
            n = min(target - sim.step, chunk)
            if compiling is not None:  # the first call compiles: say so, keep it short
                n = min(n, 10)
                _say(bar, show_progress, f"DEM: compiling the kernels ({compiling}) ...")
            t0 = time.perf_counter()
            sim.advance(n)
            elapsed = time.perf_counter() - t0
            if compiling is not None:
                _say(bar, show_progress, f"DEM: kernels compiled in {elapsed:.1f} s")
                compiling = None
                bar.reset(total=end - sim.step)  # no rate (ETA) from the compilation time
                continue
            # aim at ~0.5 s per compiled call (progress / checkpoint granularity)
            rate = n / max(elapsed, 1e-6)
            chunk = int(min(max(0.5 * rate, 10), 1_000_000))
            bar.update(n)
            bar.set_postfix(tau=f"{sim.tau:.4g}", refresh=False)
            if (
                plan.checkpoint_path is not None
                and time.monotonic() - last_ckpt >= plan.checkpoint_every_s
            ):
                _save(sim, writer, plan, progress)
                last_ckpt = time.monotonic()


def _compilation_ahead(sim: Runnable) -> str | None:
    """Why the next stepping call will compile ("first run only"), or None if it will not.

    The kernel compiles on its first call in a process unless numba's cache on disk holds it
    (numba's private cache attributes are read; if they are missing, nothing is announced).
    """
    kernel_of = getattr(sim, "_kernel", None)
    if kernel_of is None:
        return None
    kernel = kernel_of()
    if getattr(kernel, "signatures", None):
        return None  # compiled in this process already
    try:
        index = Path(kernel._cache._cache_file._index_path)
    except AttributeError:
        return None
    return None if index.is_file() else "first run only; cached for later runs"


def _say(bar: Any, show_progress: bool, message: str) -> None:
    """One line above the progress bar (to the log when the bar is off)."""
    if show_progress:
        bar.write(message, file=sys.stderr)
    else:
        logger.info(message)


def execute(sim: Runnable, *, resume: bool, show_progress: bool = True) -> Path | None:
    """Carry out ``sim.plan`` from ``sim.progress`` (module docstring).

    Parameters
    ----------
    sim : Simulation
        A simulation with a plan and its progress (set by ``Simulation.run`` or restored from
        a checkpoint).
    resume : bool
        Continue the trajectory named in the plan (else create it).
    show_progress : bool
        Show a tqdm progress bar.

    Returns
    -------
    Path or None
        The trajectory (under its final name), or None if the run writes none.

    Raises
    ------
    LockedError
        If another process holds the trajectory or the checkpoint.
    TrajectoryError, FileNotFoundError
        If a resume finds the trajectory of another run, a damaged one, or none.
    DEMBlowUpError
        On a blow-up (the last checkpoint is left untouched; the error's notes, and the log,
        say where the partial trajectory is).
    """
    plan, progress = sim.plan, sim.progress
    if plan is None or progress is None:
        raise ValueError("the simulation has no run plan: call run() or resume()")
    with contextlib.ExitStack() as stack:
        for lock in _locks(plan):
            stack.enter_context(lock)
        _check_final(plan)
        observables = make_observables(plan.observables)
        writer = _open_writer(sim, plan, progress, resume)
        try:
            _loop(sim, plan, progress, writer, observables, show_progress)
        except BaseException as exc:
            if writer is not None:
                writer.close()
            note = _where(plan, sim.step)
            logger.info(note)
            if hasattr(exc, "add_note"):
                exc.add_note(note)
            raise
        if writer is not None:
            writer.close()
        progress.finished = True
        _save(sim, None, plan, progress)
        _commit(plan)
    return None if plan.path is None else Path(plan.path)


def finalize(sim: Runnable) -> Path | None:
    """Complete a finished run whose trajectory was not yet renamed (killed in between)."""
    plan = sim.plan
    if plan is None:
        return None
    with contextlib.ExitStack() as stack:
        for lock in _locks(plan):
            stack.enter_context(lock)
        if plan.partial_path is not None and Path(plan.partial_path).exists():
            if plan.run_id is not None and _run_id_of(Path(plan.partial_path)) != plan.run_id:
                raise TrajectoryError(
                    f"trajectory {plan.partial_path} belongs to another run; refusing to use it"
                )
            _commit(plan)
    return None if plan.path is None else Path(plan.path)


def where_is_the_output(sim: Runnable) -> str:
    """One sentence on where a stopped run's partial output is (for error messages)."""
    plan = sim.plan
    return "" if plan is None else _where(plan, sim.step)
