"""The cloth solver (the paper's "end positioning"): XPBD on Taichi, Model / State / Solver apart.

Call :func:`init` once per process before building a model (``ClothModel`` calls it with the
default CPU arch if nobody has).
"""

from __future__ import annotations

import taichi as ti

from kb.errors import InputError

_ARCHS = {"cpu": ti.cpu, "cuda": ti.cuda}
_arch: str | None = None
_reproducible = False


def init(arch: str = "cpu", reproducible: bool = False) -> None:
    """Initialise Taichi once for this process (``"cpu"`` or ``"cuda"``), offline cache on.

    ``reproducible`` (CPU only) runs the kernels on one thread with IEEE float arithmetic (no fast
    math): the atomics of the spatial hash, the contact lists and the constraint sums then happen in
    one order, and no instruction choice of the CPU changes a result, so a run is the same bit for bit
    on every x86-64 machine. By default the kernels use every core, and their atomics' order varies.
    A later call must ask for the same settings, or leave ``reproducible`` out.

    Taichi's CFG optimisation (store-to-load forwarding and dead-store elimination over each kernel's
    control-flow graph) is off: it took about half of the kernels' compile time (some 5 s of the 10 s
    that Fig. 4 at 3 cm compiles in, on this 2-core machine), and LLVM's own passes do the same for the
    kernels' locals, so that the compiled kernels run as fast without it (README, Dressing).
    """
    global _arch, _reproducible
    if arch not in _ARCHS:
        raise InputError(f"unknown Taichi arch {arch!r}; use one of {', '.join(_ARCHS)}")
    if reproducible and arch != "cpu":
        raise InputError(f"a reproducible run needs the cpu arch, not {arch!r}")
    if _arch is None:
        extra = {"cpu_max_num_threads": 1, "fast_math": False} if reproducible else {}
        ti.init(arch=_ARCHS[arch], offline_cache=True, default_fp=ti.f32, log_level=ti.WARN, cfg_optimization=False,
                **extra)
        _arch, _reproducible = arch, reproducible
    elif _arch != arch or (reproducible and not _reproducible):
        raise InputError(f"Taichi is already initialised for {_arch!r}{' (reproducible)' * _reproducible}, "
                         f"cannot switch to {arch!r}{' (reproducible)' * reproducible}")


from physics.materials import MATERIALS, Material, material  # noqa: E402
from physics.cloth.model import ClothModel  # noqa: E402
from physics.cloth.solver import ClothSolver, DrapeResult  # noqa: E402
from physics.cloth.state import ClothState  # noqa: E402

__all__ = ["init", "Material", "MATERIALS", "material", "ClothModel", "ClothState", "ClothSolver",
           "DrapeResult"]
