"""Shared fixtures: the third-party data in ../shared/data, read in place; and the order of the tests.

The suite runs on two workers (pytest-xdist, ``--dist loadgroup``, see pyproject.toml): the tests of a
costly module-wide fixture are kept on one worker (``pytest.mark.xdist_group``), the others are
spread one by one. Those modules are collected first, so that the longest groups (the scenario
drapes, two of some 5 minutes each) start at once, one on each worker, and the rest fill in.

Each worker runs Taichi reproducibly (one thread, IEEE arithmetic: ``physics.cloth.init``), so a test of
a drape's outcome passes or fails the same way on every run."""

import os
from pathlib import Path

import pytest

from physics.cloth import init

ROOT = Path(__file__).resolve().parents[1]
SHARED_DATA = Path(os.environ.get("SEAMANTIC_SHARED_DATA", ROOT.parent / "shared" / "data"))


@pytest.fixture(scope="session")
def shared_data() -> Path:
    if not SHARED_DATA.is_dir():
        pytest.fail(f"shared test data not found at {SHARED_DATA}")
    return SHARED_DATA


FIRST = ("test_scenarios.py", "test_pipeline.py")
"""Modules with a costly module-wide fixture, longest first."""


def pytest_configure(config: pytest.Config) -> None:
    init("cpu", reproducible=True)


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    rank = {name: k for k, name in enumerate(FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(FIRST)))
