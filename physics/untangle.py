"""Untangling: two garments' cloth pulled back through where they cross, the sides taken from their
layers (after Baraff, Witkin and Kass 2003, "Untangling cloth").

The cloth contacts keep each vertex on the side of a triangle it was on at the start of a substep, so a
crossing that gets through them (an edge pushed out through another garment's waistband while the
seams close) is then held where it is. Where two triangles of different garments and layers intersect,
an edge of one passes through the other. The lower layer belongs inside, nearer the body: of an edge of
the lower cloth through a triangle of the higher one, the end on that triangle's outer side is on the
wrong side, and of an edge of the higher cloth through a triangle of the lower one, the end on its
inner side. A triangle's outer side is the one its normal points to once turned away from the body
(the SDF gradient at its centre). :class:`Untangling` marks those ends in ``SpatialHash.tangled``; every
contact between two layers at a marked vertex then takes the layers' side, within twice the contact
band, so that the crossing is pulled back through instead of held. The limit: an end farther than that
from the cloth it went through (a coarse mesh's edge across a tight waistband's top) is marked, but no
contact reaches it.

The triangles that may intersect come from the spatial hash's feature lists (``SpatialHash.build``):
every triangle is listed in each cell its box overlaps, so two that intersect share a cell. Each triangle
reads the lists of the higher layers in its cells; the edge–triangle tests are the signed-volume ones
of ``physics.intersections``, in float32.
"""

import taichi as ti

from physics.cloth import ClothModel, ClothState
from physics.cloth.body_field import GRID, ORIGIN, body_distance
from physics.cloth.collision import layer_key
from physics.cloth.grid import box_cells, bucket_of, cell_of
from physics.cloth.launch import kernel
from physics.cloth.ndarrays import I1, I3, V3
from physics.cloth.solver import ClothSolver


@ti.func
def _volume(a, b, c, d):
    return (b - a).dot((c - a).cross(d - a))


@ti.func
def _through(p, q, a, b, c):
    """Whether segment ``p``-``q`` passes strictly through triangle ``abc``."""
    sides = _volume(a, b, c, p) * _volume(a, b, c, q) < 0.0
    u, v, w = _volume(p, q, a, b), _volume(p, q, b, c), _volume(p, q, c, a)
    return sides and ((u > 0.0 and v > 0.0 and w > 0.0) or (u < 0.0 and v < 0.0 and w < 0.0))


@ti.func
def _mark_ends(x: ti.template(), edges_of, through, wrong_outside, grid: ti.template(), origin: ti.template(), inv_h,
               tangled: ti.template()):
    """Mark the wrong-side end of each edge of triangle ``edges_of`` that passes through ``through``: the
    end on its outer side (``wrong_outside``) or on its inner side."""
    a, b, c = x[through[0]], x[through[1]], x[through[2]]
    for k in ti.static(range(3)):
        i, j = edges_of[k], edges_of[(k + 1) % 3]
        if _through(x[i], x[j], a, b, c):
            n = (b - a).cross(c - a)
            if n.dot(body_distance(grid, origin, inv_h, (a + b + c) / 3.0).xyz) < 0.0:
                n = -n  # turned away from the body
            tangled[i if ((x[i] - a).dot(n) > 0.0) == wrong_outside else j] = 1


@kernel
def _mark(x: V3, tri: I3, tri_layer: I1, garment: I1, start: I1, entries: I1, layers: I1, inv_cell: ti.f32,
          grid: GRID, origin: ORIGIN, inv_h: ti.f32, tangled: I1) -> ti.i32:
    """Mark in ``tangled`` the wrong-side ends of the edges through other garments' triangles of other
    layers (module docstring), from the feature lists ``start`` / ``entries`` / ``layers``: each pair of
    triangles whose boxes overlap is taken by the lower one, in the cell holding the overlap's low
    corner. Returns how many vertices are marked."""
    for i in range(x.shape[0]):
        tangled[i] = 0
    size = start.shape[0] - 1
    for f in range(tri.shape[0]):
        lower, own, t = tri_layer[f], garment[tri[f][0]], tri[f]
        a, b, c = x[t[0]], x[t[1]], x[t[2]]
        f_lo, f_hi = ti.min(a, b, c), ti.max(a, b, c)
        lo, hi, ok = box_cells(f_lo, f_hi, 0.0, inv_cell)
        if not ok:
            continue
        above = ~((2 << layer_key(lower)) - 1)  # the lists' bits of the layers over it
        for cx in range(lo[0], hi[0] + 1):
            for cy in range(lo[1], hi[1] + 1):
                for cz in range(lo[2], hi[2] + 1):
                    cell = ti.math.ivec3(cx, cy, cz)
                    others = layers[bucket_of(cell, size)] & above
                    key = 0
                    while key <= 30 and (others >> key) != 0:
                        if (others >> key) & 1:
                            h = bucket_of(cell, size, key)
                            for k in range(start[h], start[h + 1]):
                                u = entries[k]
                                if tri_layer[u] <= lower or garment[tri[u][0]] == own:
                                    continue
                                ua, ub, uc = x[tri[u][0]], x[tri[u][1]], x[tri[u][2]]
                                u_lo, u_hi = ti.min(ua, ub, uc), ti.max(ua, ub, uc)
                                if (u_lo > f_hi).any() or (f_lo > u_hi).any():
                                    continue
                                if (cell_of(ti.max(f_lo, u_lo), inv_cell) != cell).any():
                                    continue  # taken in another cell
                                _mark_ends(x, t, tri[u], True, grid, origin, inv_h, tangled)
                                _mark_ends(x, tri[u], t, False, grid, origin, inv_h, tangled)
                        key += 1
    marked = 0
    for i in range(x.shape[0]):
        marked += tangled[i]
    return marked


class Untangling:
    """A post-collision pass (``ClothSolver.post_collision_passes``) that marks the tangled vertices
    (module docstring) for the solver's cloth contacts every ``every`` substeps; ``tangled`` is how many
    the last look marked. A solver without cloth contacts has nothing to mark them for."""

    def __init__(self, model: ClothModel, every: int = 2):
        self.model, self.every = model, max(int(every), 1)
        self.tangled = 0
        self._substeps = 0

    def __call__(self, solver: ClothSolver, state: ClothState) -> None:
        self._substeps += 1
        hashed = solver.hash
        if hashed is None or self._substeps % self.every:
            return
        m = self.model
        hashed.build(state.x)
        self.tangled = int(_mark(state.x, m.tri, m.tri_layer, m.garment, hashed.start, hashed.entries, hashed.layers,
                                 hashed.inv_cell, m.sdf_values, m.sdf_origin, 1.0 / m.sdf_spacing, hashed.tangled))
