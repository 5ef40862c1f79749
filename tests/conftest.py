"""Shared fixtures of the test suite."""

import importlib.util
from pathlib import Path

import pytest


@pytest.fixture
def tiny_scene_file(tmp_path):
    """The CI-sized seeded scene of tests/scenes/test_run_end_to_end.py, written to a file."""
    src = Path(__file__).resolve().parent / "scenes" / "test_run_end_to_end.py"
    spec = importlib.util.spec_from_file_location("_tiny_scene", src)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    path = tmp_path / "tiny.toml"
    path.write_text(mod.TINY)
    return path
