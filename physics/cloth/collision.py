"""Cloth–cloth and self collision: hash grids of vertices, edges and triangles, vertex–triangle and
edge–edge repulsion.

Contact: a vertex closer than the cloth thickness (metres) to a triangle it is not part of (nor sewn
to), on the side of the triangle it was on at the start of the substep or at most ``depth`` metres
past it, is pushed back to that side, ``thickness`` away, and its tangential motion relative to the
triangle is damped by Coulomb friction; the triangle's vertices take the opposite share by barycentric
weight and inverse mass. Corrections are summed per vertex in ``dp`` / ``hits`` for the solver to
average and apply.

Edge–edge contact: two edges that share no vertex (nor have ends sewn together, ``edges.sewn``) whose
closest points are closer than the thickness, with the same side rule (the side is that of the
closest points at the start of the substep, so edges that passed through each other in it are pushed
back, up to ``depth`` past), are pushed apart along the line between the closest points, the four
ends sharing the push by their weights on the segments and inverse mass, with the same friction.
Seams running edge through edge (two folds crossing, no vertex near the other's triangles) are seen
only by these.

Layered sides (``SpatialHash.layered``, ``LAYERED``): a contact between two layers whose normal faces
the body's takes its side from the layers, the higher one outside, so that a crossing within ``depth``
is pushed into the layers' order rather than kept. It is off by default (purely geometric contacts).
The pipeline's semantic handling takes it for the contacts between cloth whose layers do not
interleave there (``layers_apart``: each vertex's span of its garment's layers within
``model.LAYER_REACH`` along the cloth); near a seam between two layers the start of the substep knows
the side better (a collar sewn to a shirt's neckline rises from under what lies over the shirt there,
and layered sides would push it through). Once the dressing order changes, the sides the cloth had
are the old order's, and the pipeline takes it for every contact between layers. A vertex marked
``tangled`` (``physics.untangle``: on the wrong side of another layer's cloth it crosses) takes the
layers' side in every contact with another layer, whatever the normals, to twice the contact band, so
that the contacts pull the crossing back through instead of holding it.

The grids (``physics.cloth.grid``) hash cubic cells of ``cell`` metres (a typical triangle's box plus
the contact band) into buckets, and keep the cells' lists in one array by a counting sort.

- Candidates: the vertices are binned (one entry each; a vertex's own cell is checked from its
  position, so that cells sharing a bucket stay apart); each triangle then lists the
  vertices within ``near_reach`` of it, the contact band ``max(thickness, depth)`` plus twice
  ``near_slack``, from the cells its grown box overlaps; each edge likewise lists the checked edges
  within it, and each interior edge the crossing ones (``physics.cloth.edges``). The lists hold until
  a vertex has moved more than ``near_slack`` since they were made (the crossings' per vertex): until
  then no pair can come within the band unlisted, so every contact pass checks only the listed pairs.
- Features (``build``, for the layering pass): every triangle is listed, under its layer, in each cell
  its box, grown by ``slack`` metres, overlaps (one bucket per cell and layer, ``layer_key``), and
  each cell's bucket keeps a mask of the layers listed there (``layers``), so that a search for other
  layers' features reads only their lists. The lists are
  rebuilt once a vertex has moved more than ``slack`` since the last build, so a listed triangle
  always lies within the cells that list it, and once the layers changed. The entries buffer grows
  when a build needs more (stretched triangles span more cells).

Triangles that are not finite or span more than ``MAX_SPAN`` cells (a cloth that blew up) are left
out, with a warning.
"""


import warnings

import numpy as np
import taichi as ti

from kb.errors import InputError
from physics.cloth.body_field import GRID, ORIGIN, body_distance
from physics.cloth.edges import EDGE_CELLS, Crossings, EdgeLists, closest_on_segments, near_edges
from physics.cloth.grid import MAX_SPAN, Pairs, bin_vertices, bucket_of, cell_of, cells_of, most_moved, table
from physics.cloth.launch import kernel
from physics.cloth.model import ClothModel
from physics.cloth.ndarrays import F1, I1, I2, I3, V3

EDGE_MODES = (False, None, "outline", "garments", "all")
"""``SpatialHash``'s ``edge_edge``: no edge–edge contacts, or those of the outline edges, of the outline
edges and the crossings of different garments' interior edges, or of all edges."""
NEAR_SLACK = 0.5
"""How far the vertices may move, in cloth thicknesses, before the contact candidates are found anew."""
LAYERED = {"off": 0, "apart": 1, "all": 2}
"""``SpatialHash.layered``: no contact takes its side from the layers; those between cloth whose layers
do not interleave there (``layers_apart``) do; every contact between two layers does (once the
dressing order changed, the sides the cloth had are the old order's)."""
FACING = 0.5
"""With layered sides, the least |cos| between a contact's normal and the body's normal for its side to
follow the layers (below it, a fold standing off the body, the side stays the substep's start)."""


@ti.func
def layer_key(layer):
    """A layer's key in the feature lists and its bit in a bucket's ``layers`` mask: layers from 30
    on share 30."""
    return ti.min(layer, 30)


@kernel
def _count(x: V3, tri: I3, n_tri: ti.i32, tri_layer: I1, pad: ti.f32, inv_cell: ti.f32, start: I1, x_build: V3,
           count: I1, cursor: I1, layers: I1) -> ti.math.ivec2:
    """Keep the positions; entries per bucket of (cell, layer) of the triangles' grown boxes into
    ``count``, their offsets into ``start``; ``layers`` cleared. Returns (entries, triangles left out)."""
    size = count.shape[0]
    for h in range(size):
        count[h], cursor[h], layers[h] = 0, 0, 0
    for i in range(x.shape[0]):
        x_build[i] = x[i]
    left_out = 0
    for t in range(n_tri):
        lo, hi, ok = cells_of(x, tri[t], pad, inv_cell)
        if not ok:
            left_out += 1
            continue
        key = layer_key(tri_layer[t])
        for cx in range(lo[0], hi[0] + 1):  # nested ranges: a ti.ndrange with runtime bounds is far slower
            for cy in range(lo[1], hi[1] + 1):
                for cz in range(lo[2], hi[2] + 1):
                    ti.atomic_add(count[bucket_of(ti.math.ivec3(cx, cy, cz), size, key)], 1)
    ti.loop_config(serialize=True)
    for h in range(size):
        start[h + 1] = start[h] + count[h]
    return ti.math.ivec2(start[size], left_out)


@kernel
def _fill(x: V3, tri: I3, n_tri: ti.i32, tri_layer: I1, pad: ti.f32, inv_cell: ti.f32, start: I1, cursor: I1,
          entries: I1, layers: I1):
    """Each triangle's id into the lists of the buckets of (cell, its layer) for the cells its grown box
    overlaps, and its layer's bit (``1 << layer_key``) into those cells' buckets of ``layers``."""
    size = cursor.shape[0]
    for t in range(n_tri):
        lo, hi, ok = cells_of(x, tri[t], pad, inv_cell)
        if ok:
            key = layer_key(tri_layer[t])
            for cx in range(lo[0], hi[0] + 1):
                for cy in range(lo[1], hi[1] + 1):
                    for cz in range(lo[2], hi[2] + 1):
                        c = ti.math.ivec3(cx, cy, cz)
                        h = bucket_of(c, size, key)
                        entries[start[h] + ti.atomic_add(cursor[h], 1)] = t
                        ti.atomic_or(layers[bucket_of(c, size)], 1 << key)


@ti.func
def closest_on_triangle(p, a, b, c):
    """Barycentric coordinates of the point of triangle ``abc`` closest to ``p`` (Ericson 5.1.5)."""
    ab, ac, ap = b - a, c - a, p - a
    d1, d2 = ab.dot(ap), ac.dot(ap)
    bp = p - b
    d3, d4 = ab.dot(bp), ac.dot(bp)
    cp = p - c
    d5, d6 = ab.dot(cp), ac.dot(cp)
    va, vb, vc = d3 * d6 - d5 * d4, d5 * d2 - d1 * d6, d1 * d4 - d3 * d2
    out = ti.math.vec3(0.0)
    if d1 <= 0.0 and d2 <= 0.0:
        out = ti.math.vec3(1.0, 0.0, 0.0)
    elif d3 >= 0.0 and d4 <= d3:
        out = ti.math.vec3(0.0, 1.0, 0.0)
    elif d6 >= 0.0 and d5 <= d6:
        out = ti.math.vec3(0.0, 0.0, 1.0)
    elif vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        s = d1 / (d1 - d3)
        out = ti.math.vec3(1.0 - s, s, 0.0)
    elif vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        s = d2 / (d2 - d6)
        out = ti.math.vec3(1.0 - s, 0.0, s)
    elif va <= 0.0 and (d4 - d3) >= 0.0 and (d5 - d6) >= 0.0:
        s = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        out = ti.math.vec3(0.0, 1.0 - s, s)
    else:
        den = 1.0 / (va + vb + vc)
        out = ti.math.vec3(1.0 - (vb + vc) * den, vb * den, vc * den)
    return out


@kernel
def _near_triangles(x: V3, tri: I3, n_tri: ti.i32, partner: I1, inv_cell: ti.f32, start: I1, ids: I1, reach: ti.f32,
                    left_out: I1, pairs: I2, n_pairs: I1) -> ti.i32:
    """The binned vertices within ``reach`` (m) of a triangle they are not part of (nor sewn to), as
    (vertex, triangle) into ``pairs`` after the first ``n_pairs[0]`` while there is room; returns how many
    there are. Triangles left out
    are counted into ``left_out[0]``."""
    size = start.shape[0] - 1
    for f in range(n_tri):
        t = tri[f]
        lo, hi, ok = cells_of(x, t, reach, inv_cell)
        if not ok:
            ti.atomic_add(left_out[0], 1)
            continue
        a, b, c = x[t[0]], x[t[1]], x[t[2]]
        box_lo, box_hi = ti.min(a, b, c) - reach, ti.max(a, b, c) + reach
        nrm = ti.math.cross(b - a, c - a)
        nrm /= ti.max(nrm.norm(), 1e-30)  # a degenerate triangle's plane test passes all
        for cx in range(lo[0], hi[0] + 1):
            for cy in range(lo[1], hi[1] + 1):
                for cz in range(lo[2], hi[2] + 1):
                    cell = ti.math.ivec3(cx, cy, cz)
                    h = bucket_of(cell, size)
                    for k in range(start[h], start[h + 1]):
                        i = ids[k]
                        p = x[i]
                        if (cell_of(p, inv_cell) != cell).any():  # another cell's, in the same bucket
                            continue
                        if (p < box_lo).any() or (p > box_hi).any() or ti.abs((p - a).dot(nrm)) > reach:
                            continue
                        j = partner[i]
                        if (t == i).any() or (t == j).any():
                            continue
                        w = closest_on_triangle(p, a, b, c)
                        if not (p - (w[0] * a + w[1] * b + w[2] * c)).norm() > reach:  # NaN: degenerate, kept
                            q = ti.atomic_add(n_pairs[0], 1)
                            if q < pairs.shape[0]:
                                pairs[q] = ti.math.ivec2(i, f)
    return n_pairs[0]


@ti.func
def layers_apart(span: ti.template(), i, j):
    """Whether the cloth around vertices ``i`` and ``j`` has layers that do not interleave: every layer
    of one below every layer of the other (``span``: each vertex's lowest and highest layer of its
    garment's cloth nearby, ``ClothModel.layer_span``)."""
    return span[i][1] < span[j][0] or span[j][1] < span[i][0]


@ti.func
def takes_layers(layered, layer: ti.template(), span: ti.template(), i, j):
    """Whether a contact between vertex ``i``'s element and vertex ``j``'s takes its side from the
    layers (``LAYERED``)."""
    return layer[i] != layer[j] and (layered == 2 or (layered == 1 and layers_apart(span, i, j)))


@ti.func
def layered_side(side, nrm, p, lower_first, facing, grid: ti.template(), origin: ti.template(), inv_h):
    """The side of a contact between two layers whose normal ``nrm`` (at ``p``) faces the body's normal
    within ``facing`` (the least |cos|): the higher layer outside (``lower_first``: the contact's first
    element is on the lower layer); else ``side``."""
    g = body_distance(grid, origin, inv_h, p).xyz
    gn = g.norm()
    out = side
    if gn > 1e-9 and ti.abs(nrm.dot(g)) >= facing * gn:
        out = (1.0 if nrm.dot(g) > 0.0 else -1.0) * (-1.0 if lower_first else 1.0)
    return out


@kernel
def _contacts(x: V3, x_prev: V3, inv_mass: F1, tri: I3, pairs: I2, n_pairs: ti.i32, edge: I2, edge_pairs: I2,
              n_edge_pairs: ti.i32, cross_pairs: I2, n_cross: ti.i32, thickness: ti.f32, depth: ti.f32,
              friction: ti.f32, layer: I1, span: I2, layered: ti.i32, tangled: I1, grid: GRID, origin: ORIGIN,
              inv_h: ti.f32, dp: V3, hits: F1):
    """Sum the corrections of the candidate (vertex, triangle) pairs' contacts, then of the first
    ``n_edge_pairs`` candidate (edge, edge) pairs' and ``n_cross`` crossings', into ``dp`` / ``hits``; per
    ``layered`` (``LAYERED``), elements of different layers take their side from the layers
    (``layered_side``); so do those at a ``tangled`` vertex (``physics.untangle``), within twice the band."""
    band = ti.max(thickness, depth)
    for i in range(x.shape[0]):
        dp[i] = ti.math.vec3(0.0)
        hits[i] = 0.0
    for q in range(n_pairs):
        i, t = pairs[q][0], tri[pairs[q][1]]
        a, b, c = x[t[0]], x[t[1]], x[t[2]]
        a0, b0, c0 = x_prev[t[0]], x_prev[t[1]], x_prev[t[2]]
        v0, v1 = b - a, c - a
        d00, d01, d11 = v0.dot(v0), v0.dot(v1), v1.dot(v1)
        den = d00 * d11 - d01 * d01  # |v0 x v1|², (twice the area)²
        nrm0 = ti.math.cross(b0 - a0, c0 - a0)
        if den < 1e-24 or nrm0.norm() < 1e-12:
            continue
        nrm = ti.math.cross(v0, v1) / ti.sqrt(den)
        p = x[i]
        v2 = p - a
        d20, d21 = v2.dot(v0), v2.dot(v1)
        bb, bc = d11 * d20 - d01 * d21, d00 * d21 - d01 * d20  # barycentrics of p's projection × den
        s = v2.dot(nrm)  # signed distance to the triangle's plane
        pulled = layer[i] != layer[t[0]] and tangled[i] + tangled[t[0]] + tangled[t[1]] + tangled[t[2]] > 0
        reach = 2.0 * band if pulled else band
        if bb < 0.0 or bc < 0.0 or bb + bc > den or ti.abs(s) > reach:
            continue
        p0 = x_prev[i]
        side = 1.0 if (p0 - a0).dot(nrm0) >= 0.0 else -1.0
        if pulled or takes_layers(layered, layer, span, i, t[0]):
            side = layered_side(side, nrm, p, layer[i] < layer[t[0]], 0.0 if pulled else FACING, grid, origin, inv_h)
        d = side * s
        if d >= thickness or d < -(reach if pulled else depth):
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
        wa, wb, wc = inv_mass[t[0]], inv_mass[t[1]], inv_mass[t[2]]
        push = corr / (inv_mass[i] + ba * ba * wa + bb * bb * wb + bc * bc * wc)
        ti.atomic_add(dp[i], inv_mass[i] * push)
        ti.atomic_add(dp[t[0]], -ba * wa * push)
        ti.atomic_add(dp[t[1]], -bb * wb * push)
        ti.atomic_add(dp[t[2]], -bc * wc * push)
        ti.atomic_add(hits[i], 1.0)
        ti.atomic_add(hits[t[0]], 1.0)
        ti.atomic_add(hits[t[1]], 1.0)
        ti.atomic_add(hits[t[2]], 1.0)
    for q in range(n_edge_pairs + n_cross):
        pair = edge_pairs[q] if q < n_edge_pairs else cross_pairs[q - n_edge_pairs]
        ab, cd = edge[pair[0]], edge[pair[1]]
        if (x[ab[1]] - x[ab[0]]).norm() >= 1e-8 and (x[cd[1]] - x[cd[0]]).norm() >= 1e-8:
            _edge_contact(x, x_prev, inv_mass, ab, cd, q >= n_edge_pairs, thickness, depth, friction, layered, layer,
                          span, tangled, grid, origin, inv_h, dp, hits)


@ti.func
def _edge_contact(x: ti.template(), x_prev: ti.template(), inv_mass: ti.template(), ab, cd, crossing, thickness,
                  depth, friction, layered, layer: ti.template(), span: ti.template(), tangled: ti.template(),
                  grid: ti.template(), origin: ti.template(), inv_h, dp: ti.template(), hits: ti.template()):
    """Edges ``ab`` and ``cd``'s contact correction (module docstring) added to ``dp`` / ``hits`` (a
    ``crossing``: only where their closest points lie inside both); per ``layered`` (``LAYERED``), edges of
    different layers take their side from the layers (``layered_side``), as do those with a ``tangled`` end,
    within twice the band."""
    pa, pb, pc, pd = x[ab[0]], x[ab[1]], x[cd[0]], x[cd[1]]
    pulled = layer[ab[0]] != layer[cd[0]] and tangled[ab[0]] + tangled[ab[1]] + tangled[cd[0]] + tangled[cd[1]] > 0
    reach = (2.0 if pulled else 1.0) * ti.max(thickness, depth)
    u, v = pb - pa, pd - pc
    st = closest_on_segments(pa, pb, pc, pd)
    s, t = st[0], st[1]
    sep = (pa + s * u) - (pc + t * v)  # from the second edge's closest point to the first's
    dist = sep.norm()
    if dist < reach and (not crossing or (st.min() > 0.0 and st.max() < 1.0)):
        pa0, pb0, pc0, pd0 = x_prev[ab[0]], x_prev[ab[1]], x_prev[cd[0]], x_prev[cd[1]]
        sep0 = (pa0 + s * (pb0 - pa0)) - (pc0 + t * (pd0 - pc0))
        nrm = sep / dist if dist > 1e-9 else sep0 / ti.max(sep0.norm(), 1e-12)
        side = 1.0 if sep0.dot(nrm) >= 0.0 else -1.0  # the side the pair was on at the substep's start
        if pulled or takes_layers(layered, layer, span, ab[0], cd[0]):
            side = layered_side(side, nrm, pc + t * v, layer[ab[0]] < layer[cd[0]], 0.0 if pulled else FACING, grid,
                                origin, inv_h)
        d = side * dist
        if nrm.norm() > 0.5 and d < thickness and d >= -(reach if pulled else depth):
            gap = thickness - d
            # friction: cancel the relative tangential motion of the closest points, up to friction * gap
            rel = ((1.0 - s) * (pa - pa0) + s * (pb - pb0)) - ((1.0 - t) * (pc - pc0) + t * (pd - pd0))
            tang = rel - rel.dot(nrm) * nrm
            tl = tang.norm()
            corr = side * gap * nrm
            if tl > 1e-12:
                corr -= tang * ti.min(1.0, friction * gap / tl)
            wa, wb = (1.0 - s) * inv_mass[ab[0]], s * inv_mass[ab[1]]
            wc, wd = (1.0 - t) * inv_mass[cd[0]], t * inv_mass[cd[1]]
            w = (1.0 - s) * wa + s * wb + (1.0 - t) * wc + t * wd
            if w > 0.0:
                push = corr / w
                ti.atomic_add(dp[ab[0]], wa * push)
                ti.atomic_add(dp[ab[1]], wb * push)
                ti.atomic_add(dp[cd[0]], -wc * push)
                ti.atomic_add(dp[cd[1]], -wd * push)
                ti.atomic_add(hits[ab[0]], 1.0)
                ti.atomic_add(hits[ab[1]], 1.0)
                ti.atomic_add(hits[cd[0]], 1.0)
                ti.atomic_add(hits[cd[1]], 1.0)


class SpatialHash:
    """Vertex–triangle and edge–edge contacts and triangle features of one model (module docstring).

    ``depth`` (m): how far past a triangle a vertex still counts as in contact (the most it crosses
    in a substep), the cloth thickness. ``near_slack`` (m): how far the vertices may move before the
    contact candidates are found anew; they are the pairs within ``near_reach``, the contact band plus
    twice that. ``cell`` (m): the median triangle box side plus twice the contact band. ``slack`` (m): how
    far the vertices may move before the feature lists are rebuilt. For the feature lists ``start`` /
    ``count`` / ``entries`` (triangle ids per bucket of a cell and layer, cells sharing a bucket mixed) ``reach`` (m) is how
    far a listed triangle may extend beyond the cells that list it: 0, every cell its box overlaps lists
    it. ``edge_edge`` (one of ``EDGE_MODES``): which edges the edge–edge contacts check (module
    docstring); the cloth edges are the first ``len(model.edges)`` distance constraints of
    ``model.dist_idx``. ``rebuilds`` counts the candidate searches; ``crossings``
    (``physics.cloth.edges.Crossings``; None where no two garments' interior edges are checked) finds the
    crossings' candidates. ``layered`` (one of ``LAYERED``,
    settable between steps): which contacts between layers take their side from ``model.layer``
    (``layered_side``) instead of the substep's start.
    """

    def __init__(self, model: ClothModel, edge_edge: str | None = "garments"):
        self.model = model
        x, t = model.vertices, model.triangles
        self.depth = model.thickness
        self.slack = model.thickness
        self.near_slack = NEAR_SLACK * model.thickness
        self.near_reach = max(model.thickness, self.depth) + 2.0 * self.near_slack
        side = (x[t].max(axis=1) - x[t].min(axis=1)).max(axis=1) if len(t) else np.zeros(1)
        self.cell = float(np.median(side)) + 2.0 * max(model.thickness, self.depth)
        self.inv_cell = 1.0 / self.cell
        self.reach = 0.0
        self.start, self.count, self.cursor = table(len(t))
        self.entries = ti.ndarray(ti.i32, shape=8 * max(len(t), 1))
        self.layers = ti.ndarray(ti.i32, shape=self.count.shape[0])
        self.x_build = ti.Vector.ndarray(3, ti.f32, shape=model.n)
        self.built = -1
        self.v_start, self.v_count, self.v_cursor = table(model.n)
        self.v_ids = ti.ndarray(ti.i32, shape=model.n)
        self.x_near = ti.Vector.ndarray(3, ti.f32, shape=model.n)
        self.near = {"triangles": Pairs(2 * model.n), "edges": Pairs(model.n), "crossings": Pairs(1)}
        self.rebuilds = 0
        self.layered = "off"
        self.dp = ti.Vector.ndarray(3, ti.f32, shape=model.n)
        self.hits = ti.ndarray(ti.f32, shape=model.n)
        self.left_out = ti.ndarray(ti.i32, shape=2)
        """Triangles and edges left out of the candidate searches since the last ``check``, counted on
        the device so that a search does not wait for it."""
        self.left_out.fill(0)
        self.tangled = ti.ndarray(ti.i32, shape=model.n)
        """Per vertex, 1 where it lies on the wrong side of another layer's cloth it crosses
        (``physics.untangle``): its contacts between layers take the layers' side."""
        self.tangled.fill(0)
        if edge_edge not in EDGE_MODES:
            raise InputError(f"unknown edge contacts {edge_edge!r}; use one of {', '.join(map(repr, EDGE_MODES))}")
        self.n_edge = len(model.edges) if edge_edge else 0
        self.checked, self.crossings = None, None
        if self.n_edge:
            outline = edge_edge in ("outline", "garments")
            check = model.outline if outline else np.arange(self.n_edge, dtype=np.int32)
            self.e_checked = ti.ndarray(ti.i32, shape=self.n_edge)
            self.e_checked.from_numpy(np.isin(np.arange(self.n_edge), check).astype(np.int32))
            self.checked = EdgeLists(check, self.inv_cell / (EDGE_CELLS if outline else 1.0))
            interior = np.setdiff1d(np.arange(self.n_edge, dtype=np.int32), check)
            if edge_edge == "garments" and len(np.unique(model.garment_id)) > 1 and len(interior):
                self.crossings = Crossings(model, interior, self.inv_cell, self.near_slack, self.near_reach)
                self.near["crossings"] = self.crossings.found

    @property
    def layered(self) -> str:
        """Which contacts between layers take their side from the layers (one of ``LAYERED``)."""
        return self._layered

    @layered.setter
    def layered(self, value: str) -> None:
        if value not in LAYERED:
            raise InputError(f"unknown layered sides {value!r}; use one of {', '.join(LAYERED)}")
        self._layered = value

    def build(self, x: ti.Ndarray) -> None:
        """Make the feature lists valid at positions ``x``: list each triangle in the cells its box,
        grown by ``slack``, overlaps, unless no vertex has moved more than ``slack`` since the last build."""
        m = self.model
        if self.built == m.layer_version and most_moved(x, self.x_build) <= self.slack:
            return
        args = (x, m.tri, len(m.triangles), m.tri_layer, self.slack, self.inv_cell, self.start)
        needed, left_out = (int(v) for v in _count(*args, self.x_build, self.count, self.cursor, self.layers))
        if needed > self.entries.shape[0]:
            self.entries = ti.ndarray(ti.i32, shape=int(1.25 * needed))
        self._warn(left_out, "triangles", "feature lists")
        _fill(*args, self.cursor, self.entries, self.layers)
        self.built = m.layer_version

    def contacts(self, x: ti.Ndarray, x_prev: ti.Ndarray, friction: float, edges: bool = True) -> None:
        """Leave the summed contact corrections at ``x`` in ``dp`` and their count in ``hits``;
        ``friction`` is the Coulomb coefficient (apply it once per substep, the motion is since ``x_prev``).
        ``edges``: add the edge–edge contacts (when the hash has them)."""
        m = self.model
        self.candidates(x)
        vt, ee, cross = self.near["triangles"], self.near["edges"], self.near["crossings"]
        _contacts(x, x_prev, m.inv_mass, m.tri, vt.pairs, vt.n, m.dist_idx, ee.pairs, ee.n if edges else 0,
                  cross.pairs, cross.n if edges else 0, m.thickness, self.depth, friction, m.layer, m.layer_span,
                  LAYERED[self._layered], self.tangled, m.sdf_values, m.sdf_origin, 1.0 / m.sdf_spacing, self.dp,
                  self.hits)

    def candidates(self, x: ti.Ndarray) -> None:
        """Find the contact candidates (``near``) at ``x`` anew, unless no vertex has moved more than
        ``near_slack`` since they were found."""
        m = self.model
        if self.rebuilds and most_moved(x, self.x_near) <= self.near_slack:
            return
        self.rebuilds += 1
        self.x_near.copy_from(x)
        bin_vertices(x, self.inv_cell, self.v_start, self.v_count, self.v_cursor, self.v_ids)
        self.near["triangles"].find(_near_triangles, x, m.tri, len(m.triangles), m.partner, self.inv_cell,
                                    self.v_start, self.v_ids, self.near_reach, self.left_out)
        if self.checked is not None and self.checked.n:
            c = self.checked
            c.fill(x, m.dist_idx, m.garment)
            self.near["edges"].find(near_edges, x, m.dist_idx, self.n_edge, self.e_checked, m.partner, *c.entries(),
                                    self.near_reach, self.left_out)
        if self.crossings is not None:
            self.crossings.find(x)

    def check(self) -> None:
        """Warn about the triangles and edges the contact passes left out since the last check (once
        per step: reading the count waits for the device)."""
        triangles, edges = (int(v) for v in self.left_out.to_numpy())
        if triangles or edges:
            self.left_out.fill(0)
            self._warn(triangles, "triangle checks", "cloth contacts")
            self._warn(edges, "edge checks", "edge contacts")

    def _warn(self, left_out: int, what: str, where: str) -> None:
        if left_out:
            warnings.warn(f"{left_out} {what} skipped in the {where} (not finite, or spanning over {MAX_SPAN} "
                          f"cells of {self.cell:.4f} m)", RuntimeWarning)
