"""Run a scene end to end into a run directory, and one sweep variant of a scene.

:func:`run_scene` plans the stages a scene's outputs need, runs them (finished stages are
reused: content-hashed, see :mod:`shearband.scenes.planner`; an interrupted DEM resumes from
its checkpoint) and copies the report (``report.md``, ``report.json``) and the figures
(``figures/*.png``) to the top of the run directory.  :func:`run_scene_variant` is the
default runner of :func:`shearband.sweep.run_sweep`.  ``shearband run`` calls these.
"""

from __future__ import annotations

import os
import shutil
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..io import atomic_output, read_json, write_json
from .loader import load_scene
from .planner import check_run_dir, open_run_dir, plan, run_lock, run_plan

if TYPE_CHECKING:
    from .loader import Scene
    from .planner import StageResult

__all__ = ["default_run_dir", "field_index", "run_scene", "run_scene_variant"]


def default_run_dir(scene_name: str) -> Path:
    """Default output directory of a scene: ``$SHEARBAND_RUNS/<scene>`` if that variable
    is set, else ``~/shearband-runs/<scene>``: outside the repository, wherever the
    command is started.
    """
    base = os.environ.get("SHEARBAND_RUNS")
    return (Path(base) if base else Path.home() / "shearband-runs") / scene_name


def run_scene(
    scene: Scene,
    out: str | Path,
    *,
    force: bool = False,
    progress: bool = True,
    say: Callable[[str], object] = print,
) -> dict[str, StageResult]:
    """Run ``scene`` into the run directory ``out``; return ``{stage: StageResult}``.

    The directory is locked for the whole run (:func:`~shearband.scenes.planner.run_lock`):
    a second process that asks for it is refused at once, naming the holder's pid.
    ``say`` receives one line per stage (and the notes about the directory).

    Parameters
    ----------
    scene : Scene
        The validated scene.
    out : str or Path
        The run directory.
    force : bool
        Accept a directory that holds a run of another scene.
    progress : bool
        Show the per-stage progress bars.
    say : callable
        Receives one line per stage and the directory notes.

    Examples
    --------
    The stages a scene runs, in order (what ``shearband run --plan`` lists).  The run itself
    takes minutes even for the quick scene (a DEM of 1024 disks, four replicas, then the
    TDGL runs), so it is not run here:

    >>> from shearband.scenes import load_scene
    >>> from shearband.scenes.graph import build_stages, targets
    >>> from shearband.scenes.planner import plan
    >>> from shearband.scenes.run import run_scene
    >>> scene = load_scene("quick")
    >>> plan(build_stages(scene, progress=False), targets(scene))[:4]
    ['dem', 'coarse', 'theory', 'history']
    >>> results = run_scene(scene, "quick-run", progress=False)  # doctest: +SKIP
    >>> sorted(results)[:3]  # doctest: +SKIP
    ['calibrate', 'coarse', 'compare']
    """
    from .graph import build_stages, targets  # deferred: the stages load the theory, scipy

    out = Path(out)
    stages = build_stages(scene, progress=progress, say=say)
    order = plan(stages, targets(scene))
    check_run_dir(out, scene.name, force=force)  # before the lock creates anything in it
    with run_lock(out):
        for note in open_run_dir(out, scene.name, scene.to_dict(), force=force):
            say(f"note: {note}")
        t0 = time.perf_counter()
        results = run_plan(stages, order, out, progress=say)
        total = time.perf_counter() - t0
        _publish(out, results, scene.name, total)
    return results


def _publish(out: Path, results: Mapping[str, StageResult], scene_name: str, total: float) -> None:
    """Copy the report and figures to the top of the run directory; write stages.json."""
    if "plots" in results:
        for rel in results["plots"].value.figures:
            _copy(results["plots"].workdir / rel, out / "figures" / Path(rel).name)
    if "report" in results:
        rep = results["report"].value
        for src in (rep.report_md, rep.report_json):
            _copy(src, out / src.name)
    summary = {
        "scene": scene_name,
        "stages": {
            k: {"seconds": r.seconds, "cached": r.cached, "hash": r.hash}
            for k, r in results.items()
        },
        "wall_seconds_this_run": total,
    }
    write_json(out / "stages.json", summary)
    write_json(out / "fields.json", field_index(out, results))


def field_index(out: Path, results: Mapping[str, StageResult]) -> dict[str, Any]:
    """The index of the run's field files (``DIR/fields.json``): every py-pde storage file.

    Each entry names the stage, the file (relative to the run directory) and the quantity
    its info states; ``pde.FileStorage(DIR / path)`` opens it.

    Parameters
    ----------
    out : Path
        The run directory.
    results : mapping of str to StageResult
        The finished stages' results.
    """
    from .stages.report import field_entries  # deferred: loads the stages' libraries
    from .storage import UNITS  # deferred: loads py-pde

    files = field_entries(results, out)
    return {"units": UNITS, "open_with": "pde.FileStorage(path)", "files": files}


def _copy(src: Path, dst: Path) -> None:
    with atomic_output(dst) as tmp:
        shutil.copyfile(src, tmp)


def run_scene_variant(scene: str, overrides: Mapping[str, Any], out_dir: str) -> dict[str, Any]:
    """Run one sweep variant: ``scene`` with dotted-key ``overrides`` into ``out_dir``.

    The default runner of :func:`shearband.sweep.run_sweep`; returns the variant's
    ``report.json`` content (empty if the scene asks for no report).

    Parameters
    ----------
    scene : str
        A packaged scene's name or a scene file.
    overrides : mapping
        Dotted keys and their values (``{"dem.seed": 3}``).
    out_dir : str
        The variant's run directory.
    """
    sc = load_scene(scene, overrides)
    out = Path(out_dir)
    run_scene(sc, out, progress=False, say=lambda *a, **k: None)
    rep = out / "report.json"
    return read_json(rep, "report") if rep.exists() else {}
