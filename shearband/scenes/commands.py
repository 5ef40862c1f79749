"""``shearband run [SCENE | path.toml] --out DIR``: run a scene end to end.

Default scene ``quick``; default output directory ``~/shearband-runs/<scene>`` (or
``$SHEARBAND_RUNS/<scene>``), outside the repository wherever the command is started;
pass ``--out`` to choose.  Only the stages the scene's outputs need run; finished stages
are reused (content-hashed, see :mod:`shearband.scenes.planner`); an interrupted DEM
resumes from its checkpoint.  The report (``report.md``, ``report.json``) and the
figures (``figures/*.png``) are copied to the top of the output directory.
"""

from __future__ import annotations

import argparse
import shutil
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..io import atomic_output, read_json, write_json

if TYPE_CHECKING:
    from .loader import Scene
    from .planner import StageResult


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``run`` and ``scenes`` commands."""
    p = subparsers.add_parser(
        "run",
        help="run a scene end to end (DEM, coarse graining, theory, TDGL, comparison, report)",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument(
        "scene",
        nargs="?",
        default="quick",
        help="packaged scene name or path to a .toml (default: quick)",
    )
    p.add_argument(
        "--out",
        default=None,
        help="output directory (default: $SHEARBAND_RUNS/<scene>, else ~/shearband-runs/<scene>)",
    )
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a scene key, e.g. --set dem.until_tau=2 (TOML value)",
    )
    force_help = "share an output directory that holds another scene's run"
    p.add_argument("--force", action="store_true", help=force_help)
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    p.add_argument(
        "--plan",
        action="store_true",
        help="print the planned stages, each cached (in --out) or to run, and exit",
    )
    p.set_defaults(func=run_command)
    q = subparsers.add_parser("scenes", help="list the packaged scenes or print the reference")
    q.add_argument(
        "--reference", action="store_true", help="print the scene-file reference (Markdown)"
    )
    q.set_defaults(func=scenes_command)


def _parse_overrides(items: list[str]) -> dict:
    from .loader import tomllib

    out = {}
    for item in items:
        if "=" not in item:
            raise ValueError(f"--set {item!r}: expected KEY=VALUE (e.g. dem.until_tau=2)")
        key, value = item.split("=", 1)
        try:
            out[key.strip()] = tomllib.loads(f"v = {value}")["v"]
        except tomllib.TOMLDecodeError:
            out[key.strip()] = value
        except RecursionError:
            raise ValueError(f"--set {key.strip()}: the value nests too deep") from None
    return out


def scenes_command(args: argparse.Namespace) -> int:
    from .loader import load_scene, packaged_scenes
    from .schema import scene_reference

    if args.reference:
        print(scene_reference())
        return 0
    for name in packaged_scenes():
        s = load_scene(name)
        b = s.box()
        print(
            f"{name:14s} N = {b.n:5d}  L = {b.L:7.2f}  nu_0 = {b.nu0:.3f}  "
            f"{s.dem.initial:7s} until tau = {s.until_tau():g}  "
            f"{s.scene.description}"
        )
    return 0


def default_run_dir(scene_name: str) -> Path:
    """Default output directory of a scene: ``$SHEARBAND_RUNS/<scene>`` if that variable
    is set, else ``~/shearband-runs/<scene>``: outside the repository, wherever the
    command is started."""
    import os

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
    """
    from .graph import build_stages, targets
    from .planner import check_run_dir, open_run_dir, plan, run_lock, run_plan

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
    """
    from .stages.report import field_entries
    from .storage import UNITS

    files = field_entries(results, out)
    return {"units": UNITS, "open_with": "pde.FileStorage(path)", "files": files}


def _copy(src: Path, dst: Path) -> None:
    with atomic_output(dst) as tmp:
        shutil.copyfile(src, tmp)


def run_command(args: argparse.Namespace) -> int:
    from .graph import build_stages, targets
    from .loader import load_scene
    from .planner import plan

    scene = load_scene(args.scene, _parse_overrides(args.set))
    out = Path(args.out) if args.out else default_run_dir(scene.name)
    if args.plan:
        print(plan_text(build_stages(scene), plan(build_stages(scene), targets(scene)), out))
        return 0
    print(f"shearband run: scene {scene.name!r} -> {out}")
    t0 = time.perf_counter()
    results = run_scene(scene, out, force=args.force, progress=not args.no_progress)
    ran = [k for k, r in results.items() if not r.cached]
    print(
        f"done in {time.perf_counter() - t0:.0f} s: {len(ran)} stage(s) ran, "
        f"{len(results) - len(ran)} reused; report: {out / 'report.md'}"
    )
    if "report" in results:
        print(read_json(results["report"].value.report_json, "report").get("summary", ""))
    return 0


def plan_text(stages: Mapping[str, Any], order: list[str], out: Path) -> str:
    """The planned stages, one per line, each saying whether ``out`` holds it finished.

    A stage is "cached" when ``out`` holds its finished result with the same content hash
    (it will be reused), "to run" otherwise.
    """
    from .planner import stage_dir, stage_hashes

    hashes = stage_hashes(stages)
    lines = [f"plan of {len(order)} stage(s) in {out}:"]
    for name in order:
        marker = stage_dir(out, name, hashes[name]) / "stage.json"
        state = "cached" if marker.is_file() else "to run"
        lines.append(f"  {name:28s} {state}  ({hashes[name][:12]})")
    n_cached = sum(line.split()[1] == "cached" for line in lines[1:])
    lines.append(f"{n_cached} cached, {len(order) - n_cached} to run")
    return "\n".join(lines)


def run_scene_variant(scene: str, overrides: Mapping[str, Any], out_dir: str) -> dict[str, Any]:
    """Run one sweep variant: ``scene`` with dotted-key ``overrides`` into ``out_dir``.

    The default runner of :func:`shearband.sweep.run_sweep`; returns the variant's
    ``report.json`` content (empty if the scene asks for no report).
    """
    from .loader import load_scene

    sc = load_scene(scene, overrides)
    out = Path(out_dir)
    run_scene(sc, out, progress=False, say=lambda *a, **k: None)
    rep = out / "report.json"
    return read_json(rep, "report") if rep.exists() else {}
