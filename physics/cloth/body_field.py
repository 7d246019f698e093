"""The body's signed distance field as kernels sample it: a grid of ``spacing`` metres from ``origin``,
negative inside, passed to kernels as a 3D ndarray (``GRID``) with ``origin`` and ``1 / spacing``."""

import taichi as ti

GRID = ti.types.ndarray(dtype=ti.f32, ndim=3)


@ti.func
def body_distance(grid: ti.template(), origin, inv_h, p):
    """Trilinear signed distance (m) and its gradient at ``p``, as ``vec4(gradient, distance)``."""
    res = ti.math.ivec3(grid.shape[0], grid.shape[1], grid.shape[2])
    u = (p - origin) * inv_h
    inside = ti.math.clamp(u, 0.0, ti.cast(res - 1, ti.f32))
    base = ti.math.clamp(ti.cast(ti.floor(inside), ti.i32), 0, res - 2)
    f = inside - ti.cast(base, ti.f32)
    d = 0.0
    g = ti.math.vec3(0.0)
    for ox, oy, oz in ti.static(ti.ndrange(2, 2, 2)):
        wx = f[0] if ox else 1.0 - f[0]
        wy = f[1] if oy else 1.0 - f[1]
        wz = f[2] if oz else 1.0 - f[2]
        c = grid[base[0] + ox, base[1] + oy, base[2] + oz]
        d += wx * wy * wz * c
        g += c * ti.math.vec3((1.0 if ox else -1.0) * wy * wz, (1.0 if oy else -1.0) * wx * wz,
                              (1.0 if oz else -1.0) * wx * wy)
    return ti.math.vec4(g * inv_h, d + (u - inside).norm() / inv_h)
