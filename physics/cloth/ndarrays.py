"""The Taichi ndarray argument types of the cloth kernels (one row per vertex, element or pair)."""

import taichi as ti

F1 = ti.types.ndarray(dtype=ti.f32, ndim=1)
I1 = ti.types.ndarray(dtype=ti.i32, ndim=1)
L1 = ti.types.ndarray(dtype=ti.i64, ndim=1)
V3 = ti.types.ndarray(dtype=ti.math.vec3, ndim=1)
F4 = ti.types.ndarray(dtype=ti.math.vec4, ndim=1)
I2 = ti.types.ndarray(dtype=ti.types.vector(2, ti.i32), ndim=1)
"""Edges and (element, element) pairs."""
I3 = ti.types.ndarray(dtype=ti.types.vector(3, ti.i32), ndim=1)
"""Triangles."""
I4 = ti.types.ndarray(dtype=ti.types.vector(4, ti.i32), ndim=1)
"""Bending stencils (two triangles' four vertices)."""
