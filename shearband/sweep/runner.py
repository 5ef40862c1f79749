"""Run scene variants on a local process pool or a Dask cluster and collect their reports.

Each variant runs in its own sub-directory of the sweep directory with the scene
runner (:func:`shearband.scenes.run.run_scene_variant` unless another is given); the variants are
independent, so they are farmed out by :func:`shearband.farm.map_tasks` (a local process pool,
or ``dask.distributed`` when a scheduler address or a ``Client`` is given).  The collected
table (``sweep.json``, ``sweep.csv``) has one row per variant: its label, overrides, status
and the scalar entries of its report.
"""

from __future__ import annotations

import csv
import logging
import os
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from ..farm import default_workers, map_tasks, require_distributed, resolve_callable
from ..io import atomic_output, check_output, save_figure, write_json
from .variants import Variant

logger = logging.getLogger(__name__)

#: Default scene runner, ``module:function`` taking (scene, overrides, out_dir).
DEFAULT_RUNNER = "shearband.scenes.run:run_scene_variant"

#: The tables a sweep writes into its directory.
TABLE_FILES: tuple[str, ...] = ("sweep.json", "sweep.csv")


def _flatten(report: Any, prefix: str = "") -> dict[str, Any]:
    """Scalar leaves of a nested report, keys joined with dots."""
    out: dict[str, Any] = {}
    if isinstance(report, dict):
        for k, v in report.items():
            out.update(_flatten(v, f"{prefix}{k}."))
    elif isinstance(report, (int, float, str, bool)) or report is None:
        out[prefix[:-1]] = report
    return out


def _run_one(runner: str | Callable, scene: str, variant: Variant, out_dir: str) -> dict:
    """Run one variant (in a worker); never raises, failures become a row."""
    t0 = time.perf_counter()
    try:
        report = resolve_callable(runner)(scene, variant.overrides, out_dir)
        status, error = "ok", None
    except Exception as exc:
        report, status, error = {}, "failed", f"{type(exc).__name__}: {exc}"
    return {
        "label": variant.label,
        "overrides": variant.overrides,
        "status": status,
        "error": error,
        "seconds": time.perf_counter() - t0,
        "out_dir": out_dir,
        "report": report,
    }


def run_sweep(
    scene: str,
    variants: Sequence[Variant],
    out_dir: str | os.PathLike,
    *,
    runner: str | Callable = DEFAULT_RUNNER,
    workers: int | None = None,
    dask: str | Any | None = None,
    progress: bool = True,
    mp_context: str = "spawn",
    force: bool = False,
) -> list[dict]:
    """Run every variant and write the collected table.

    Parameters
    ----------
    scene : str
        Packaged scene name or path of a scene file.
    variants : sequence of Variant
        From :func:`shearband.sweep.variants.expand_variants`.
    out_dir : path
        Sweep directory; variant ``i`` runs in ``out_dir/<label>``.
    runner : str or callable
        ``module:function`` (or a picklable function) called as
        ``runner(scene, overrides, variant_dir)`` and returning the report dict.
    workers : int, optional
        Local worker processes (default: ``os.cpu_count()``, at most the number of
        variants).
    dask : str or distributed.Client, optional
        Scheduler address (``tcp://host:8786``) or a client: run on that cluster instead.
    progress : bool
        Show a tqdm bar over variants.
    mp_context : {"spawn", "forkserver", "fork"}
        Start method of the local workers.  The default ``spawn`` is the safe one: numba's
        OpenMP threading layer aborts a child forked from a process that has run parallel
        kernels ("fork() called from a process already using GNU OpenMP"); ``fork`` is only
        safe for runners that never run parallel numba code.
    force : bool
        Replace the tables of an earlier sweep in ``out_dir`` (else they are refused before
        any variant runs).  Variant directories are run directories: finished stages in
        them are reused either way.

    Returns
    -------
    list of dict
        One row per variant, in the order of ``variants``.
    """
    if not variants:
        raise ValueError("variants is empty: nothing to sweep")
    labels = [v.label for v in variants]
    if len(set(labels)) != len(labels):
        raise ValueError(f"variant labels repeat: {labels}")
    if dask is not None:
        require_distributed()
    out = check_output(out_dir, directory=True, option="--out")
    for name in TABLE_FILES:
        check_output(out / name, force=force, option="--out")
    if workers is not None:
        default_workers(len(variants), workers)  # validates, before --out is made
    out.mkdir(parents=True, exist_ok=True)
    dirs = [str(out / v.label) for v in variants]
    rows = map_tasks(
        _run_one,
        [(runner, scene, v, d) for v, d in zip(variants, dirs)],
        workers=workers,
        dask=dask,
        progress=progress,
        desc="sweep",
        unit="variant",
        mp_context=mp_context,
    )
    table = [r for r in rows if r is not None]
    write_table(table, out)
    failed = [r["label"] for r in table if r["status"] != "ok"]
    if failed:
        logger.warning("%d of %d variants failed: %s", len(failed), len(table), failed)
    return table


def write_table(rows: list[dict], out_dir: Path) -> tuple[Path, Path]:
    """Write ``sweep.json`` (full rows) and ``sweep.csv`` (scalar columns) atomically.

    Parameters
    ----------
    rows : list of dict
        One row per variant (``label``, ``status``, ``seconds``, ``overrides``, ``report``).
    out_dir : pathlib.Path
        Directory of the two files.

    Returns
    -------
    tuple of pathlib.Path
        The paths of ``sweep.json`` and ``sweep.csv``.
    """
    js = write_json(Path(out_dir) / "sweep.json", rows, indent=2)
    flat = []
    for r in rows:
        row = {"label": r["label"], "status": r["status"], "seconds": r["seconds"]}
        row.update({f"set.{k}": v for k, v in r["overrides"].items()})
        row.update(_flatten(r["report"]))
        flat.append(row)
    cols: list[str] = []
    for row in flat:
        cols += [c for c in row if c not in cols]
    cs = Path(out_dir) / "sweep.csv"
    with atomic_output(cs) as tmp, open(tmp, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=cols)
        w.writeheader()
        w.writerows(flat)
    return js, cs


def plot_sweep(rows: list[dict], x: str, ys: Sequence[str], path: str | os.PathLike) -> Path:
    """Plot report quantities ``ys`` against the override ``x`` (mean and spread over seeds).

    Parameters
    ----------
    rows : list of dict
        The table returned by :func:`run_sweep`.
    x : str
        Dotted override key on the horizontal axis (e.g. ``dem.area_fraction``).
    ys : sequence of str
        Dotted report keys to plot (e.g. ``dem.band_amplitude_final``).
    path : path
        PNG to write.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    fig, ax = plt.subplots(figsize=(5, 3.5))
    for y in ys:
        pts: dict[float, list[float]] = {}
        for r in rows:
            if r["status"] != "ok" or x not in r["overrides"]:
                continue
            val = _flatten(r["report"]).get(y)
            if isinstance(val, (int, float)) and not isinstance(val, bool):
                pts.setdefault(float(r["overrides"][x]), []).append(float(val))
        if not pts:
            continue
        xs = np.array(sorted(pts))
        mean = np.array([np.mean(pts[k]) for k in xs])
        err = np.array([np.std(pts[k]) / max(1, len(pts[k]) - 1) ** 0.5 for k in xs])
        ax.errorbar(xs, mean, yerr=err, marker="o", capsize=3, label=y)
    ax.set_xlabel(x)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return save_figure(fig, path, dpi=100)
