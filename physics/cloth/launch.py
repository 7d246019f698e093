"""Kernel launches that set their array arguments up once, on the CPU.

Taichi's Python launch path checks and sets every argument anew on each call, some 9 µs per ndarray on
this machine: a drape's substep launches a dozen kernels of up to 30 arrays each, and at 3 cm their
launches took about as long as their work. :func:`kernel` is ``ti.kernel`` with a cache in front: the
first call with a set of arrays goes through Taichi (its type checks, compilation, offline cache); later
calls with the same arrays, by identity, set only the scalar arguments and launch the compiled kernel
with the launch context kept from that first call. Its arrays are bound by their memory address, which
the kernel may use directly on the CPU backend only; on any other arch every call goes through Taichi.
"""

from __future__ import annotations

import weakref
from typing import Any, Callable

import numpy as np
import taichi as ti
from taichi.lang import impl
from taichi.lang._ndarray import Ndarray
from taichi.lang.util import cook_dtype
from taichi.types import primitive_types
from taichi.types.utils import is_signed

CACHED = 8
"""Argument sets kept per kernel (oldest dropped first): a solver binds one per kernel, a few more
where buffers grow."""


class _Bound:
    """One argument set: the launch context with the arrays in it, and which slots take scalars."""

    def __init__(self, primal, args: tuple):
        self.arrays = [weakref.ref(a) for a in args if isinstance(a, Ndarray)]
        key = primal.ensure_compiled(*args)
        prog = impl.get_runtime().prog
        t_kernel = primal.compiled_kernels[key]
        self.data = prog.compile_kernel(prog.config(), prog.get_device_caps(), t_kernel)
        self.ctx = t_kernel.make_launch_context()
        self.scalars: list[tuple[int, tuple[int], Callable, type]] = []
        """(argument, slot, setter, cast) of each scalar argument."""
        slot = 0
        for i, (arg, value) in enumerate(zip(primal.arguments, args)):
            if isinstance(arg.annotation, ti.template):
                continue
            if isinstance(value, Ndarray):
                arr = value.arr
                self.ctx.set_arg_external_array_with_shape(
                    (slot,), prog.get_ndarray_data_ptr_as_int(arr), arr.nelement() * arr.element_size(),
                    tuple(value.shape), 0)
            else:
                real = id(arg.annotation) in primitive_types.real_type_ids
                signed = id(arg.annotation) in primitive_types.integer_type_ids and is_signed(cook_dtype(arg.annotation))
                if not (real or signed):
                    raise TypeError(f"{arg.name}: only real and signed integer scalars are bound")
                self.scalars.append((i, (slot,), self.ctx.set_arg_float if real else self.ctx.set_arg_int,
                                     float if real else int))
            slot += 1

    def alive(self, args: tuple) -> bool:
        arrays = (a for a in args if isinstance(a, Ndarray))
        return all(ref() is a for ref, a in zip(self.arrays, arrays))


class FastKernel:
    """A Taichi kernel whose launches reuse their argument set-up (see the module's docstring)."""

    def __init__(self, fn: Callable):
        self._wrapped = ti.kernel(fn)
        self._primal = self._wrapped._primal
        self._templates = [i for i, a in enumerate(self._primal.arguments) if isinstance(a.annotation, ti.template)]
        self._bound: dict[tuple, _Bound] = {}
        self._plain = False
        self.reused = 0
        """Launches that reused an argument set-up."""
        self.__doc__, self.__name__ = fn.__doc__, fn.__name__

    def __call__(self, *args: Any) -> Any:
        if self._plain or impl.current_cfg().arch not in (ti.x64, ti.arm64) or not all(
                isinstance(a, (Ndarray, int, float, np.integer, np.floating)) for a in args):
            return self._wrapped(*args)
        key = tuple(id(a) if isinstance(a, Ndarray) else None for a in args) + \
            tuple(args[i] for i in self._templates)
        bound = self._bound.get(key)
        if bound is None or not bound.alive(args):
            result = self._wrapped(*args)  # Taichi's own checks and compilation, once per argument set
            if len(self._bound) >= CACHED:
                del self._bound[next(iter(self._bound))]
            try:
                self._bound[key] = _Bound(self._primal, args)
            except TypeError:  # an argument kind it does not bind: Taichi launches it every time
                self._plain = True
            return result
        for i, slot, setter, cast in bound.scalars:
            setter(slot, cast(args[i]))
        impl.get_runtime().prog.launch_kernel(bound.data, bound.ctx)
        self.reused += 1
        returns = self._primal.return_type
        if not returns:
            return None
        values = [self._primal.construct_kernel_ret(bound.ctx, t, (k,)) for k, t in enumerate(returns)]
        return values[0] if len(values) == 1 else values


def kernel(fn: Callable) -> FastKernel:
    """``ti.kernel``, its launches on the CPU setting their arrays up once per set of arrays."""
    return FastKernel(fn)
