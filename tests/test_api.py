"""Each package names its public API, and naming it costs no heavy import."""

import importlib
import subprocess
import sys

import pytest


@pytest.mark.parametrize("package", ["kb", "reasoning", "physics", "queries"])
def test_every_public_name_resolves(package):
    module = importlib.import_module(package)
    assert module.__all__
    for name in module.__all__:
        assert getattr(module, name) is not None
    with pytest.raises(AttributeError):
        getattr(module, "no_such_name")


def test_importing_the_packages_loads_neither_taichi_nor_owlready2():
    code = ("import sys, kb, reasoning, physics, queries; "
            "print(sorted(m for m in ('taichi', 'owlready2') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
