"""Lazy public APIs for the packages: ``from physics import Body`` imports only ``physics.body``.

Each package's ``__init__`` names its public API as ``{name: module}``; nothing is imported until a
name is used, so the CLI does not pay for Taichi or the JVM when a command does not need them.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable


def lazy_api(package: str, api: dict[str, str]) -> tuple[list[str], Callable[[str], object]]:
    """``(__all__, __getattr__)`` for a package whose public names live in the given modules."""

    def getattr_(name: str) -> object:
        if name not in api:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        return getattr(importlib.import_module(api[name]), name)

    return sorted(api), getattr_
