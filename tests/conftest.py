"""Shared fixtures and collection rules of the test suite.

Tests that need an optional extra (docutils from ``docs``, mpi4py/numba-mpi from ``mpi``,
lammps, distributed from ``dask``) skip without it: they call ``pytest.importorskip`` or carry
a ``skipif`` whose reason says "not installed".  Such tests get the ``extras`` marker at
collection, so that a venv holding the extras runs exactly them with ``python -m pytest -m
extras``; with ``SHEARBAND_REQUIRE_EXTRAS=1`` (CI's second step) a skip of an ``extras`` test
is a failure, so an extra that fails to install or import cannot pass as a skip.
"""

from __future__ import annotations

import inspect
import os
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


def pytest_configure(config):
    config.addinivalue_line(
        "markers",
        "extras: needs an optional extra (set at collection; `pytest -m extras` runs them)",
    )


def needs_an_extra(item: pytest.Item) -> bool:
    """Whether the test can skip for a missing optional package (see the module docstring)."""
    for mark in item.iter_markers("skipif"):
        if "not installed" in str(mark.kwargs.get("reason", "")):
            return True
    func = getattr(item, "function", None)
    try:
        source = inspect.getsource(func) if func is not None else ""
    except (OSError, TypeError):
        return False
    return "importorskip(" in source


def pytest_collection_modifyitems(config, items):
    for item in items:
        if needs_an_extra(item):
            item.add_marker(pytest.mark.extras)


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    report = outcome.get_result()
    if (
        report.skipped
        and os.environ.get("SHEARBAND_REQUIRE_EXTRAS") == "1"
        and item.get_closest_marker("extras") is not None
    ):
        report.outcome = "failed"
        report.longrepr = (
            f"skipped although SHEARBAND_REQUIRE_EXTRAS=1 (an extra is missing): {report.longrepr}"
        )
