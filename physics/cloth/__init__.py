"""The cloth solver (the paper's "end positioning"): XPBD on Taichi, Model / State / Solver apart.

Call :func:`init` once per process before building a model (``ClothModel`` calls it with the
default CPU arch if nobody has).
"""

from __future__ import annotations

import taichi as ti

from kb.errors import InputError

_ARCHS = {"cpu": ti.cpu, "cuda": ti.cuda}
_arch: str | None = None


def init(arch: str = "cpu") -> None:
    """Initialise Taichi once for this process (``"cpu"`` or ``"cuda"``), offline cache on."""
    global _arch
    if arch not in _ARCHS:
        raise InputError(f"unknown Taichi arch {arch!r}; use one of {', '.join(_ARCHS)}")
    if _arch is None:
        ti.init(arch=_ARCHS[arch], offline_cache=True, default_fp=ti.f32, log_level=ti.WARN)
        _arch = arch
    elif _arch != arch:
        raise InputError(f"Taichi is already initialised for {_arch!r}, cannot switch to {arch!r}")


from physics.materials import MATERIALS, Material, material  # noqa: E402
from physics.cloth.model import ClothModel  # noqa: E402
from physics.cloth.solver import ClothSolver, DrapeResult  # noqa: E402
from physics.cloth.state import ClothState  # noqa: E402

__all__ = ["init", "Material", "MATERIALS", "material", "ClothModel", "ClothState", "ClothSolver",
           "DrapeResult"]
