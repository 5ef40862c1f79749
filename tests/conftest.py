"""Shared fixtures of the test suite."""

from pathlib import Path

import pytest

#: The CI-sized seeded scene of the scene tests.
TINY_SCENE = Path(__file__).resolve().parent / "scenes" / "tiny.toml"


@pytest.fixture
def tiny_scene_file(tmp_path):
    """The CI-sized seeded scene (tests/scenes/tiny.toml), copied to a temporary file."""
    path = tmp_path / "tiny.toml"
    path.write_text(TINY_SCENE.read_text())
    return path
