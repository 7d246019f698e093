"""The body's signed distance field as kernels sample it: a grid of ``spacing`` metres from ``origin``,
negative inside, passed to kernels as a 3D ndarray (``GRID``) with ``origin`` (a one-element ndarray
of ``vec3``, ``ORIGIN``: a vector argument costs a kernel launch several times an array's) and
``1 / spacing``.

A vertex's last look-up (``vec4(point, distance)``) bounds its distance until the next one: the field
changes by at most its Lipschitz constant (``lipschitz``) per metre, so a vertex that is certainly
clear of the body skips the grid (``clear_of_body``)."""

import numpy as np
import taichi as ti

GRID = ti.types.ndarray(dtype=ti.f32, ndim=3)
ORIGIN = ti.types.ndarray(dtype=ti.math.vec3, ndim=1)


def lipschitz(values: np.ndarray, spacing: float) -> float:
    """A Lipschitz constant of the trilinear field over ``values`` (grid step ``spacing`` m) and its
    extension beyond the grid, ``sqrt(L² + 1)``: on the grid each gradient component is an average of
    neighbour differences over ``spacing`` (so ``L`` bounds the gradient), and beyond it the field is
    the value at the nearest grid point plus the distance to it. A move ``p → q`` splits into the
    nearest points' move ``a`` and the offsets' change ``b`` with ``a² + b² <= |p - q|²`` (the nearest
    point of a box is a firmly nonexpansive map), so the field changes by at most ``L a + b``."""
    steps = [float(np.abs(np.diff(values, axis=k)).max(initial=0.0)) / spacing for k in range(3)]
    # 1.0001: a margin for the kernels' float32 rounding of the distances compared
    return float(np.sqrt(sum(s * s for s in steps) + 1.0)) * 1.0001


@ti.func
def clear_of_body(ref, lip, p, reach):
    """Whether ``p`` is certainly at least ``reach`` (m) from the body, from ``ref`` = an earlier
    look-up ``vec4(point, distance)`` and the field's Lipschitz constant ``lip``."""
    return ref.w - lip * (p - ref.xyz).norm() >= reach


@ti.func
def body_distance(grid: ti.template(), origin: ti.template(), inv_h, p):
    """Trilinear signed distance (m) and its gradient at ``p``, as ``vec4(gradient, distance)``."""
    res = ti.math.ivec3(grid.shape[0], grid.shape[1], grid.shape[2])
    u = (p - origin[0]) * inv_h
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


@ti.func
def project_out(grid: ti.template(), origin: ti.template(), inv_h, lip, thickness, near: ti.template(), i, p):
    """Vertex ``i`` at ``p`` moved out of the body to ``thickness`` along the SDF gradient; ``w`` = the
    push (m). The grid is read only where ``near[i]``, the vertex's last look-up, leaves it in doubt."""
    out = ti.math.vec4(p, 0.0)
    if not clear_of_body(near[i], lip, p, thickness):
        s = body_distance(grid, origin, inv_h, p)
        near[i] = ti.math.vec4(p, s.w)
        gn = s.xyz.norm()
        if s.w < thickness and gn > 1e-9:
            push = thickness - s.w
            out = ti.math.vec4(p + push * s.xyz / gn, push)
    return out


@ti.func
def settle(x: ti.template(), dp: ti.template(), hits: ti.template(), push: ti.template(), grid: ti.template(),
           origin: ti.template(), inv_h, lip, near: ti.template(), thickness):
    """Each vertex with ``hits`` moved by the mean ``dp / hits`` of its summed corrections, then out of
    the body (``project_out``), the push added to its pushes this substep in ``push`` (up to ``thickness``)."""
    for i in range(x.shape[0]):
        if hits[i] > 0.0:
            out = project_out(grid, origin, inv_h, lip, thickness, near, i, x[i] + dp[i] / hits[i])
            x[i] = out.xyz
            push[i] = ti.min(push[i] + out.w, thickness)
