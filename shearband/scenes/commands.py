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
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from ..cli_types import add_command
from ..io import read_json
from .run import default_run_dir, run_scene


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``run`` and ``scenes`` commands."""
    p = add_command(
        subparsers,
        "run",
        "run a scene end to end (DEM, coarse graining, theory, TDGL, comparison, report)\n\n"
        + (__doc__ or ""),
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
    q = add_command(subparsers, "scenes", "list the packaged scenes or print the reference")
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
    """``shearband scenes``: list the packaged scenes or print the scene-file reference."""
    from .loader import load_scene, packaged_scenes
    from .schema import scene_reference

    if args.reference:
        print(scene_reference())
        return 0
    for name in packaged_scenes():
        s = load_scene(name)
        b = s.box()
        print(
            f"{name:14s} N = {b.n:5d}  L = {b.box_length:7.2f}  nu_0 = {b.area_fraction:.3f}  "
            f"{s.dem.initial:7s} until tau = {s.until_tau():g}  "
            f"{s.scene.description}"
        )
    return 0


def run_command(args: argparse.Namespace) -> int:
    """``shearband run``: plan and run a scene's stages; returns the exit status."""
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

    Parameters
    ----------
    stages : mapping of str to Stage
        The stage graph (:func:`~shearband.scenes.graph.build_stages`).
    order : list of str
        The stages to run, in order (:func:`~shearband.scenes.planner.plan`).
    out : Path
        The run directory.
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
