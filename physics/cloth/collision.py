"""Cloth–cloth and self collision: hash grids of vertices and triangles, vertex–triangle repulsion.

Contact: a vertex closer than the cloth thickness (metres) to a triangle it is not part of (nor sewn
to), on the side of the triangle it was on at the start of the substep or at most ``depth`` metres
past it, is pushed back to that side, ``thickness`` away, and its tangential motion relative to the
triangle is damped by Coulomb friction; the triangle's vertices take the opposite share by barycentric
weight and inverse mass. Corrections are summed per vertex in ``dp`` / ``hits`` for the solver to
average and apply.

Both grids hash cubic cells of ``cell`` metres (a typical triangle's box plus the contact band) into
buckets, and keep the cells' lists in one array by a counting sort (``start`` / ``count``).

- Contacts: each pass bins the vertices at the current positions (one entry each, with its cell's
  exact key, so that cells sharing a bucket stay apart); each triangle then checks the vertices of
  the cells its box, grown by the contact band ``max(thickness, depth)``, overlaps. Every pair within
  the band is seen exactly once.
- Features (``build``, for the layering pass): every triangle is listed in each cell its box, grown
  by ``slack`` metres, overlaps. The lists are rebuilt only once a vertex has moved more than
  ``slack`` since the last build, so a listed triangle always lies within the cells that list it.
  The entries buffer grows when a build needs more (stretched triangles span more cells).

Triangles that are not finite or span more than ``MAX_SPAN`` cells (a cloth that blew up) are left
out, with a warning.
"""


import warnings

import numpy as np
import taichi as ti

from physics.cloth.model import ClothModel

V3 = ti.types.ndarray(dtype=ti.math.vec3, ndim=1)
I3 = ti.types.ndarray(dtype=ti.types.vector(3, ti.i32), ndim=1)
F1 = ti.types.ndarray(dtype=ti.f32, ndim=1)
I1 = ti.types.ndarray(dtype=ti.i32, ndim=1)
L1 = ti.types.ndarray(dtype=ti.i64, ndim=1)

MAX_SPAN = 256
"""Cells along an axis beyond which a triangle's box is left out (it blew up)."""
KEY_BITS = 21
"""Bits per axis of a cell's key: keys are exact within ±2**20 cells of the origin."""


@ti.func
def cell_of(p, inv_cell):
    return ti.cast(ti.floor(p * inv_cell), ti.i32)


@ti.func
def bucket_of(c, size):
    """Cell ``c``'s bucket among ``size``, a power of two."""
    return ((c[0] * 73856093) ^ (c[1] * 19349663) ^ (c[2] * 83492791)) & (size - 1)


@ti.func
def key_of(c):
    k = ti.cast(c, ti.i64) & ti.cast((1 << KEY_BITS) - 1, ti.i64)
    return (k[0] << (2 * KEY_BITS)) | (k[1] << KEY_BITS) | k[2]


@ti.func
def cells_of(x: ti.template(), t, pad, inv_cell):
    """The cells ``lo..hi`` (inclusive) that triangle ``t``'s box grown by ``pad`` (m) overlaps, and
    whether it is finite and within ``MAX_SPAN`` cells and the keys' range."""
    a, b, c = x[t[0]], x[t[1]], x[t[2]]
    lo, hi = (ti.min(a, b, c) - pad) * inv_cell, (ti.max(a, b, c) + pad) * inv_cell
    ok = (hi - lo).max() < MAX_SPAN and ti.max(-lo, hi).max() < (1 << (KEY_BITS - 1))  # false for NaN
    return ti.cast(ti.floor(lo), ti.i32), ti.cast(ti.floor(hi), ti.i32), ok


@ti.kernel
def _bin(x: V3, inv_cell: ti.f32, start: I1, count: I1, cursor: I1, ids: I1, keys: L1):
    """Counting sort of the vertices by the bucket of their cell, with each cell's key."""
    size = count.shape[0]
    for h in range(size):
        count[h], cursor[h] = 0, 0
    for i in range(x.shape[0]):
        ti.atomic_add(count[bucket_of(cell_of(x[i], inv_cell), size)], 1)
    ti.loop_config(serialize=True)
    for h in range(size):  # bucket h's list begins at start[h]
        start[h + 1] = start[h] + count[h]
    for i in range(x.shape[0]):
        c = cell_of(x[i], inv_cell)
        h = bucket_of(c, size)
        k = start[h] + ti.atomic_add(cursor[h], 1)
        ids[k], keys[k] = i, key_of(c)


@ti.kernel
def _count(x: V3, tri: I3, n_tri: ti.i32, pad: ti.f32, inv_cell: ti.f32, x_build: V3, start: I1,
           count: I1, cursor: I1) -> ti.math.ivec2:
    """Keep the positions; entries per bucket of the triangles' grown boxes into ``count``, their
    offsets into ``start``. Returns (entries, triangles left out)."""
    size = count.shape[0]
    for h in range(size):
        count[h], cursor[h] = 0, 0
    for i in range(x.shape[0]):
        x_build[i] = x[i]
    left_out = 0
    for t in range(n_tri):
        lo, hi, ok = cells_of(x, tri[t], pad, inv_cell)
        if not ok:
            left_out += 1
            continue
        for cx in range(lo[0], hi[0] + 1):  # nested ranges: a ti.ndrange with runtime bounds is far slower
            for cy in range(lo[1], hi[1] + 1):
                for cz in range(lo[2], hi[2] + 1):
                    ti.atomic_add(count[bucket_of(ti.math.ivec3(cx, cy, cz), size)], 1)
    ti.loop_config(serialize=True)
    for h in range(size):
        start[h + 1] = start[h] + count[h]
    return ti.math.ivec2(start[size], left_out)


@ti.kernel
def _fill(x: V3, tri: I3, n_tri: ti.i32, pad: ti.f32, inv_cell: ti.f32, start: I1, cursor: I1, entries: I1):
    """Each triangle's id into the lists of the buckets its grown box overlaps."""
    size = cursor.shape[0]
    for t in range(n_tri):
        lo, hi, ok = cells_of(x, tri[t], pad, inv_cell)
        if ok:
            for cx in range(lo[0], hi[0] + 1):
                for cy in range(lo[1], hi[1] + 1):
                    for cz in range(lo[2], hi[2] + 1):
                        h = bucket_of(ti.math.ivec3(cx, cy, cz), size)
                        entries[start[h] + ti.atomic_add(cursor[h], 1)] = t


@ti.kernel
def _moved(x: V3, x_build: V3) -> ti.f32:
    """The largest distance (m) a vertex has moved since the build."""
    most = 0.0
    for i in range(x.shape[0]):
        ti.atomic_max(most, (x[i] - x_build[i]).norm())
    return most


@ti.kernel
def _contacts(x: V3, x_prev: V3, inv_mass: F1, tri: I3, n_tri: ti.i32, partner: I1, inv_cell: ti.f32,
              start: I1, count: I1, ids: I1, keys: L1, thickness: ti.f32, depth: ti.f32, friction: ti.f32,
              dp: V3, hits: F1) -> ti.i32:
    """Sum the corrections of the binned vertices' contacts into ``dp`` / ``hits``; returns the
    triangles left out."""
    size = count.shape[0]
    band = ti.max(thickness, depth)
    for i in range(x.shape[0]):
        dp[i] = ti.math.vec3(0.0)
        hits[i] = 0.0
    left_out = 0
    for f in range(n_tri):
        t = tri[f]
        a, b, c = x[t[0]], x[t[1]], x[t[2]]
        a0, b0, c0 = x_prev[t[0]], x_prev[t[1]], x_prev[t[2]]
        v0, v1 = b - a, c - a
        d00, d01, d11 = v0.dot(v0), v0.dot(v1), v1.dot(v1)
        den = d00 * d11 - d01 * d01  # |v0 x v1|², (twice the area)²
        nrm0 = ti.math.cross(b0 - a0, c0 - a0)
        if den < 1e-24 or nrm0.norm() < 1e-12:
            continue
        nrm = ti.math.cross(v0, v1) / ti.sqrt(den)
        wa, wb, wc = inv_mass[t[0]], inv_mass[t[1]], inv_mass[t[2]]
        lo, hi, ok = cells_of(x, t, band, inv_cell)
        if not ok:
            left_out += 1
            continue
        for cx in range(lo[0], hi[0] + 1):
            for cy in range(lo[1], hi[1] + 1):
                for cz in range(lo[2], hi[2] + 1):
                    cell = ti.math.ivec3(cx, cy, cz)
                    key, h = key_of(cell), bucket_of(cell, size)
                    for k in range(start[h], start[h] + count[h]):
                        i = ids[k]
                        if keys[k] != key or i == t[0] or i == t[1] or i == t[2]:
                            continue
                        p = x[i]
                        v2 = p - a
                        d20, d21 = v2.dot(v0), v2.dot(v1)
                        bb, bc = d11 * d20 - d01 * d21, d00 * d21 - d01 * d20  # barycentrics of p's projection × den
                        s = v2.dot(nrm)  # signed distance to the triangle's plane
                        if bb < 0.0 or bc < 0.0 or bb + bc > den or ti.abs(s) > band:
                            continue
                        j = partner[i]
                        if j == t[0] or j == t[1] or j == t[2]:
                            continue
                        p0 = x_prev[i]
                        side = 1.0 if (p0 - a0).dot(nrm0) >= 0.0 else -1.0
                        d = side * s
                        if d >= thickness or d < -depth:
                            continue
                        bb, bc = bb / den, bc / den
                        ba = 1.0 - bb - bc
                        gap = thickness - d
                        # friction: cancel the relative tangential motion, up to friction * gap
                        rel = (p - p0) - (ba * (a - a0) + bb * (b - b0) + bc * (c - c0))
                        tang = rel - rel.dot(nrm) * nrm
                        tl = tang.norm()
                        corr = side * gap * nrm
                        if tl > 1e-12:
                            corr -= tang * ti.min(1.0, friction * gap / tl)
                        push = corr / (inv_mass[i] + ba * ba * wa + bb * bb * wb + bc * bc * wc)
                        ti.atomic_add(dp[i], inv_mass[i] * push)
                        ti.atomic_add(dp[t[0]], -ba * wa * push)
                        ti.atomic_add(dp[t[1]], -bb * wb * push)
                        ti.atomic_add(dp[t[2]], -bc * wc * push)
                        ti.atomic_add(hits[i], 1.0)
                        ti.atomic_add(hits[t[0]], 1.0)
                        ti.atomic_add(hits[t[1]], 1.0)
                        ti.atomic_add(hits[t[2]], 1.0)
    return left_out


def _table(n: int) -> tuple[ti.Ndarray, ti.Ndarray, ti.Ndarray]:
    """``start`` (buckets + 1, zeroed), ``count`` and ``cursor`` for a power of two ≥ 2n buckets."""
    size = int(2 ** np.ceil(np.log2(2 * max(n, 1) + 1)))
    start = ti.ndarray(ti.i32, shape=size + 1)
    start.fill(0)
    return start, ti.ndarray(ti.i32, shape=size), ti.ndarray(ti.i32, shape=size)


class SpatialHash:
    """Vertex–triangle contacts and triangle features of one model (module docstring).

    ``depth`` (m): how far past a triangle a vertex still counts as in contact (the most it crosses
    in a substep), the cloth thickness. ``cell`` (m): the median triangle box side plus twice the
    contact band. ``slack`` (m): how far the vertices may move before the feature lists are rebuilt.
    For the feature lists ``start`` / ``count`` / ``entries`` (triangle ids per bucket, cells sharing
    a bucket mixed) ``reach`` (m) is how far a listed triangle may extend beyond the cells that list
    it: 0, every cell its box overlaps lists it.
    """

    def __init__(self, model: ClothModel):
        self.model = model
        x, t = model.vertices, model.triangles
        self.depth = model.thickness
        self.slack = model.thickness
        side = (x[t].max(axis=1) - x[t].min(axis=1)).max(axis=1) if len(t) else np.zeros(1)
        self.cell = float(np.median(side)) + 2.0 * max(model.thickness, self.depth)
        self.inv_cell = 1.0 / self.cell
        self.reach = 0.0
        self.start, self.count, self.cursor = _table(len(t))
        self.entries = ti.ndarray(ti.i32, shape=8 * max(len(t), 1))
        self.x_build = ti.Vector.ndarray(3, ti.f32, shape=model.n)
        self.built = False
        self.v_start, self.v_count, self.v_cursor = _table(model.n)
        self.v_ids, self.v_keys = ti.ndarray(ti.i32, shape=model.n), ti.ndarray(ti.i64, shape=model.n)
        self.dp = ti.Vector.ndarray(3, ti.f32, shape=model.n)
        self.hits = ti.ndarray(ti.f32, shape=model.n)

    def build(self, x: ti.Ndarray) -> None:
        """Make the feature lists valid at positions ``x``: list each triangle in the cells its box,
        grown by ``slack``, overlaps, unless no vertex has moved more than ``slack`` since the last build."""
        if self.built and _moved(x, self.x_build) <= self.slack:
            return
        m = self.model
        args = (x, m.tri, len(m.triangles), self.slack, self.inv_cell)
        needed, left_out = (int(v) for v in _count(*args, self.x_build, self.start, self.count, self.cursor))
        if needed > self.entries.shape[0]:
            self.entries = ti.ndarray(ti.i32, shape=int(1.25 * needed))
        self._warn(left_out)
        _fill(*args, self.start, self.cursor, self.entries)
        self.built = True

    def contacts(self, x: ti.Ndarray, x_prev: ti.Ndarray, friction: float) -> None:
        """Leave the summed contact corrections at ``x`` in ``dp`` and their count in ``hits``;
        ``friction`` is the Coulomb coefficient (apply it once per substep, the motion is since ``x_prev``)."""
        m = self.model
        _bin(x, self.inv_cell, self.v_start, self.v_count, self.v_cursor, self.v_ids, self.v_keys)
        self._warn(_contacts(x, x_prev, m.inv_mass, m.tri, len(m.triangles), m.partner, self.inv_cell,
                             self.v_start, self.v_count, self.v_ids, self.v_keys, m.thickness, self.depth,
                             friction, self.dp, self.hits))

    def _warn(self, left_out: int) -> None:
        if left_out:
            warnings.warn(f"{left_out} triangles are not finite or span over {MAX_SPAN} cells of {self.cell:.4f} m: "
                          "they are left out of the cloth contacts and features", RuntimeWarning)
