"""Cloth–cloth and self collision: a spatial hash of triangles and vertex–triangle repulsion.

A vertex closer than the cloth thickness (metres) to a triangle it is not part of (nor sewn to) is
pushed back to the side of the triangle it was on at the start of the substep, and its tangential
motion relative to the triangle is damped by Coulomb friction; the triangle's vertices take the
opposite share by barycentric weight and inverse mass. Corrections are averaged
per vertex and left in ``dp`` / ``count`` for the solver to apply.
"""


import numpy as np
import taichi as ti

from physics.cloth.model import ClothModel

V3 = ti.types.ndarray(dtype=ti.math.vec3, ndim=1)
I3 = ti.types.ndarray(dtype=ti.types.vector(3, ti.i32), ndim=1)
F1 = ti.types.ndarray(dtype=ti.f32, ndim=1)
I1 = ti.types.ndarray(dtype=ti.i32, ndim=1)


@ti.func
def cell_of(p, inv_cell):
    return ti.cast(ti.floor(p * inv_cell), ti.i32)


@ti.func
def bucket_of(c, size):
    h = (c[0] * 73856093) ^ (c[1] * 19349663) ^ (c[2] * 83492791)
    return (h % size + size) % size


@ti.kernel
def _build(x: V3, tri: I3, n_tri: ti.i32, inv_cell: ti.f32, start: I1, count: I1, cursor: I1, entries: I1):
    size = count.shape[0]
    for h in range(size):
        count[h] = 0
        cursor[h] = 0
    for t in range(n_tri):
        c = (x[tri[t][0]] + x[tri[t][1]] + x[tri[t][2]]) / 3.0
        ti.atomic_add(count[bucket_of(cell_of(c, inv_cell), size)], 1)
    ti.loop_config(serialize=True)
    for h in range(size):
        start[h + 1] = start[h] + count[h]
    for t in range(n_tri):
        c = (x[tri[t][0]] + x[tri[t][1]] + x[tri[t][2]]) / 3.0
        h = bucket_of(cell_of(c, inv_cell), size)
        entries[start[h] + ti.atomic_add(cursor[h], 1)] = t


@ti.kernel
def _contacts(x: V3, x_prev: V3, inv_mass: F1, tri: I3, partner: I1, inv_cell: ti.f32,
              start: I1, count: I1, entries: I1, thickness: ti.f32, reach: ti.f32, friction: ti.f32,
              dp: V3, hits: F1):
    size = count.shape[0]
    for i in range(x.shape[0]):
        dp[i] = ti.math.vec3(0.0)
        hits[i] = 0.0
    for i in range(x.shape[0]):
        p, p0, home = x[i], x_prev[i], cell_of(x[i], inv_cell)
        for dx, dy, dz in ti.ndrange((-1, 2), (-1, 2), (-1, 2)):
            h = bucket_of(home + ti.math.ivec3(dx, dy, dz), size)
            for k in range(start[h], start[h] + count[h]):
                t = tri[entries[k]]
                if t[0] == i or t[1] == i or t[2] == i or t[0] == partner[i] or t[1] == partner[i] \
                        or t[2] == partner[i]:
                    continue
                a, b, c = x[t[0]], x[t[1]], x[t[2]]
                nrm = ti.math.cross(b - a, c - a)
                nrm0 = ti.math.cross(x_prev[t[1]] - x_prev[t[0]], x_prev[t[2]] - x_prev[t[0]])
                if nrm.norm() < 1e-12 or nrm0.norm() < 1e-12:
                    continue
                nrm = nrm.normalized()
                side = 1.0 if (p0 - x_prev[t[0]]).dot(nrm0) >= 0.0 else -1.0
                d = side * (p - a).dot(nrm)
                if d >= thickness or d < -reach:
                    continue
                q = p - (p - a).dot(nrm) * nrm  # projection onto the triangle's plane
                v0, v1, v2 = b - a, c - a, q - a
                d00, d01, d11 = v0.dot(v0), v0.dot(v1), v1.dot(v1)
                d20, d21 = v2.dot(v0), v2.dot(v1)
                den = d00 * d11 - d01 * d01
                bb = (d11 * d20 - d01 * d21) / den
                bc = (d00 * d21 - d01 * d20) / den
                ba = 1.0 - bb - bc
                if ba < 0.0 or bb < 0.0 or bc < 0.0:
                    continue
                wa, wb, wc = inv_mass[t[0]], inv_mass[t[1]], inv_mass[t[2]]
                depth = thickness - d
                # friction: cancel the relative tangential motion, up to friction * depth
                rel = (p - p0) - (ba * (a - x_prev[t[0]]) + bb * (b - x_prev[t[1]]) + bc * (c - x_prev[t[2]]))
                tang = rel - rel.dot(nrm) * nrm
                tl = tang.norm()
                corr = side * depth * nrm
                if tl > 1e-12:
                    corr -= tang * ti.min(1.0, friction * depth / tl)
                push = corr / (inv_mass[i] + ba * ba * wa + bb * bb * wb + bc * bc * wc)
                ti.atomic_add(dp[i], inv_mass[i] * push)
                ti.atomic_add(dp[t[0]], -ba * wa * push)
                ti.atomic_add(dp[t[1]], -bb * wb * push)
                ti.atomic_add(dp[t[2]], -bc * wc * push)
                ti.atomic_add(hits[i], 1.0)
                ti.atomic_add(hits[t[0]], 1.0)
                ti.atomic_add(hits[t[1]], 1.0)
                ti.atomic_add(hits[t[2]], 1.0)


class SpatialHash:
    """Vertex–triangle contacts of one model through a hash grid of triangle centroids."""

    def __init__(self, model: ClothModel):
        self.model = model
        x, t = model.vertices, model.triangles
        reach = np.linalg.norm(x[t] - x[t].mean(axis=1, keepdims=True), axis=2).max()
        # a triangle's points lie within `reach` of its centroid; 1.5 allows for stretch
        self.reach = float(1.5 * reach)
        self.inv_cell = 1.0 / max(self.reach + model.thickness, 2.0 * model.thickness)
        size = int(2 ** np.ceil(np.log2(2 * len(t) + 1)))
        self.start = ti.ndarray(ti.i32, shape=size + 1)
        self.start.fill(0)
        self.count = ti.ndarray(ti.i32, shape=size)
        self.cursor = ti.ndarray(ti.i32, shape=size)
        self.entries = ti.ndarray(ti.i32, shape=len(t))
        self.dp = ti.Vector.ndarray(3, ti.f32, shape=model.n)
        self.hits = ti.ndarray(ti.f32, shape=model.n)

    def build(self, x: ti.Ndarray) -> None:
        """Hash the triangles at positions ``x`` (it stays valid while they move less than a cell)."""
        m = self.model
        _build(x, m.tri, len(m.triangles), self.inv_cell, self.start, self.count, self.cursor, self.entries)

    def contacts(self, x: ti.Ndarray, x_prev: ti.Ndarray, friction: float) -> None:
        """Leave the summed contact corrections at ``x`` in ``dp`` and their count in ``hits``;
        ``friction`` is the Coulomb coefficient (apply it once per substep, the motion is since ``x_prev``)."""
        m = self.model
        _contacts(x, x_prev, m.inv_mass, m.tri, m.partner, self.inv_cell, self.start, self.count,
                  self.entries, m.thickness, self.reach, friction, self.dp, self.hits)
