"""Scenes: declarative experiments (TOML), their schema, loader, planner and stage cache.

>>> from shearband.scenes import load_scene
>>> scene = load_scene("supercritical")
>>> scene.dem.n, round(scene.box().area_fraction, 3)
(8192, 0.18)
"""

from .loader import Scene, SceneError, load_scene, packaged_scenes, validate
from .planner import Stage, StageResult, open_run_dir, plan, run_plan, stage_hashes
from .schema import FIELD_NAMES, FIGURE_NAMES, SCHEMA, Key, Section, scene_reference

__all__ = [
    "FIELD_NAMES",
    "FIGURE_NAMES",
    "SCHEMA",
    "Key",
    "Scene",
    "SceneError",
    "Section",
    "Stage",
    "StageResult",
    "load_scene",
    "open_run_dir",
    "packaged_scenes",
    "plan",
    "run_plan",
    "scene_reference",
    "stage_hashes",
    "validate",
]
