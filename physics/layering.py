"""Semantic-based collision detection (the paper's section 3.2.1): keep the garment layers in order.

Every mesh element carries the layer number of its pattern (``model.layer``, 0 = innermost; a
triangle's layer is that of its first vertex, a triangle lies within one pattern). The body is
static during a substep and is the reference surface through its SDF. After the standard contact
response the pass checks each vertex ``v``: it finds the closest feature ``v_s`` (closest point on
a triangle) on the meshes of the OTHER layers within ``radius`` metres, and compares the body
distances ``d(v)`` and ``d(v_s)`` (trilinear SDF, metres). With ``t`` the cloth thickness:

- ``v`` on a lower layer than ``v_s`` must lie ``t`` below it: wrong if ``d(v) > d(v_s) - t``;
- ``v`` on a higher layer than ``v_s`` must lie ``t`` above it: wrong if ``d(v) < d(v_s) + t``.

The second case is the first seen from the other side, so both are corrected by the same rule:
the pair is separated along the body normal (the SDF gradient) until the lower one is ``t`` closer
to the body. ``mode`` picks what moves:

=========  ====================================================  ==========================================
mode       ``v`` on the lower layer (too far out)                ``v`` on the higher layer (too far in)
=========  ====================================================  ==========================================
vertex     ``v`` moves toward the body, along −∇d (the paper's)  ``v`` moves away from the body, along +∇d
feature    ``v_s``'s triangle moves out, along +∇d               ``v_s``'s triangle moves in, along −∇d
both       each moves half of the gap                            each moves half of the gap
=========  ====================================================  ==========================================

Edge pairs: every vertex of a cloth can lie beyond ``radius`` of the other layers while one of its
edges passes through them (a shirt's side seam rising out through a waistband just under its top
edge). So the same rule holds at the closest points of the pairs of edges of two layers that the
contacts list (``SpatialHash.near["edges"]``: the outline edges against every edge, within the
contact band, as the substep's contacts last found them; found here only if they have found none): a
wrong pair's points move half the gap each along the body normal, whatever the mode.
Only pairs whose layers do not interleave there take it (every layer of one's cloth within
``LAYER_REACH`` along it below every layer of the other's, ``ClothModel.layer_span``): a garment with a
part over another and a part under it (a shirt whose collar lies over a pullover) rises from under it
near the seam between its parts, and this rule would tear it there. Such pairs are left to the
vertices' rule. A solver without cloth contacts lists no edges, and this rule
is off.

Corrections are averaged per vertex (Jacobi), pinned vertices (zero inverse mass) stay, and every
moved vertex is kept out of the body as in the contact pass. Since the check reads ``model.layer``
each time, a :meth:`~physics.cloth.ClothModel.set_layer` between steps takes effect at once (the
paper's Fig. 8: the dressing order changes during the simulation and the pass reorders the cloth).
Features come from the solver's spatial hash of triangles, rebuilt at the current positions;
triangles holding ``v`` or its seam partner are skipped, as in the contact pass.

Known limit: a garment that is both partly covered and covering (a shirt hanging out over trousers
while tucked in elsewhere) cannot be ordered with one layer per garment. The pass works per vertex,
so per-pattern (per-region) layers, as pattern-level order overrides give them, go beyond that:
pass such a layer array and each region is kept in its own place.
"""

import math

import taichi as ti

from kb.errors import InputError
from physics.cloth import ClothModel, ClothState
from physics.cloth.body_field import GRID, ORIGIN, body_distance
from physics.cloth.collision import SpatialHash, closest_on_triangle, layers_apart
from physics.cloth.edges import closest_on_segments
from physics.cloth.grid import box_cells, bucket_of
from physics.cloth.launch import kernel
from physics.cloth.ndarrays import F1, F4, I1, I2, I3, V3
from physics.cloth.solver import ClothSolver

MODES = {"vertex": 1.0, "feature": 0.0, "both": 0.5}
"""Each mode's share of the correction taken by the checked vertex (the rest goes to its feature)."""


@kernel
def _find_features(x: V3, tri: I3, layer: I1, tri_layer: I1, partner: I1, start: I1, entries: I1,
                   layers: I1, inv_cell: ti.f32, reach: ti.f32, radius: ti.f32, thickness: ti.f32,
                   max_move: ti.f32, grid: GRID, origin: ORIGIN, inv_h: ti.f32, sphere: F4, feature: I1, bary: V3,
                   shift: F1):
    """Per vertex: the closest other-layer feature within ``radius`` (triangle id, barycentrics) and
    the signed move (m, + = away from the body, at most ``max_move``) toward putting ``v`` on its side of it.
    Each triangle's bounding sphere (``sphere``: centre, radius) first rules out those no closer than
    the best so far, at one read instead of the triangle's three corners."""
    size, cell = start.shape[0] - 1, 1.0 / inv_cell
    for t in range(tri.shape[0]):
        a, b, c = x[tri[t][0]], x[tri[t][1]], x[tri[t][2]]
        mid = (a + b + c) / 3.0
        sphere[t] = ti.math.vec4(mid, ti.max((a - mid).norm(), (b - mid).norm(), (c - mid).norm()))
    for i in range(x.shape[0]):
        p, li = x[i], layer[i]
        own = (1 << li) if li < 30 else 0  # the layers whose lists p passes over
        best, best_t, best_b = radius, -1, ti.math.vec3(0.0)
        c_lo, c_hi, ok = box_cells(p, p, radius + reach, inv_cell)  # the cells a feature may be listed in (none: p not finite)
        for cx in range(c_lo[0], c_hi[0] + 1 if ok else c_lo[0]):
            for cy in range(c_lo[1], c_hi[1] + 1):
                for cz in range(c_lo[2], c_hi[2] + 1):
                    c = ti.math.ivec3(cx, cy, cz)
                    lo = ti.cast(c, ti.f32) * cell
                    if ti.max(lo - p, 0.0, p - lo - cell).norm() > radius + reach:
                        continue  # no triangle listed there can reach p
                    others = layers[bucket_of(c, size)] & ~own  # 0: only p's layer listed there, or none
                    key = 0
                    while key <= 30 and (others >> key) != 0:
                        if (others >> key) & 1:
                            h = bucket_of(c, size, key)
                            for k in range(start[h], start[h + 1]):
                                t = entries[k]
                                s = sphere[t]
                                if (p - s.xyz).norm() - s.w >= best or tri_layer[t] == li:
                                    continue  # no closer than the best, or p's layer (sharing the bucket)
                                ids = tri[t]
                                if (ids == i).any() or (ids == partner[i]).any():
                                    continue
                                ta, tb, tc = x[ids[0]], x[ids[1]], x[ids[2]]
                                b = closest_on_triangle(p, ta, tb, tc)
                                d = (p - (b[0] * ta + b[1] * tb + b[2] * tc)).norm()
                                if d < best:
                                    best, best_t, best_b = d, t, b
                        key += 1
        feature[i], bary[i], shift[i] = best_t, best_b, 0.0
        if best_t >= 0:
            ids = tri[best_t]
            q = best_b[0] * x[ids[0]] + best_b[1] * x[ids[1]] + best_b[2] * x[ids[2]]
            dv = body_distance(grid, origin, inv_h, p).w
            dq = body_distance(grid, origin, inv_h, q).w
            if li < layer[ids[0]] and dv > dq - thickness:
                shift[i] = ti.max(dq - thickness - dv, -max_move)
            elif li > layer[ids[0]] and dv < dq + thickness:
                shift[i] = ti.min(dq + thickness - dv, max_move)


@kernel
def _corrections(x: V3, inv_mass: F1, tri: I3, feature: I1, bary: V3, shift: F1, share: ti.f32,
                 grid: GRID, origin: ORIGIN, inv_h: ti.f32, dp: V3, hits: F1) -> ti.i32:
    """Sum each wrong vertex's move (``share`` of it) and its feature's opposite move (the rest)
    into ``dp`` / ``hits``; returns how many vertices were wrong."""
    for i in range(x.shape[0]):
        dp[i] = ti.math.vec3(0.0)
        hits[i] = 0.0
    wrong = 0
    for i in range(x.shape[0]):
        s = shift[i]
        if s != 0.0:
            wrong += 1
            if share > 0.0 and inv_mass[i] > 0.0:
                g = body_distance(grid, origin, inv_h, x[i]).xyz
                if g.norm() > 1e-9:
                    ti.atomic_add(dp[i], share * s * g.normalized())
                    ti.atomic_add(hits[i], 1.0)
            if share < 1.0:
                ids, b = tri[feature[i]], bary[i]
                q = b[0] * x[ids[0]] + b[1] * x[ids[1]] + b[2] * x[ids[2]]
                g = body_distance(grid, origin, inv_h, q).xyz
                if g.norm() > 1e-9:
                    move = -(1.0 - share) * s * g.normalized()
                    for k in ti.static(range(3)):
                        if inv_mass[ids[k]] > 0.0:
                            ti.atomic_add(dp[ids[k]], move)
                            ti.atomic_add(hits[ids[k]], 1.0)
    return wrong


@kernel
def _edge_corrections(x: V3, inv_mass: F1, edge: I2, layer: I1, span: I2, pairs: I2, n_pairs: ti.i32,
                      radius: ti.f32, thickness: ti.f32, max_move: ti.f32, grid: GRID, origin: ORIGIN,
                      inv_h: ti.f32, dp: V3, hits: F1) -> ti.i32:
    """The rule for edge pairs of two layers (the contacts' candidates) whose closest points are within
    ``radius``, whose layers do not interleave (``span``: a vertex's lowest and highest layer of its
    garment's cloth nearby; the lower one's all below the higher's): the lower edge's point must lie
    ``thickness`` closer to the body than the higher's. Each wrong pair's points move half the gap
    apart (at most ``max_move`` in all) along the body normal, shared by the edges' ends by their
    weights and inverse masses, into ``dp`` / ``hits``; returns how many pairs were wrong."""
    wrong = 0
    for q in range(n_pairs):
        ab, cd = edge[pairs[q][0]], edge[pairs[q][1]]
        pa, pb, pc, pd = x[ab[0]], x[ab[1]], x[cd[0]], x[cd[1]]
        la, lc = layer[ab[0]], layer[cd[0]]
        if la == lc or not layers_apart(span, ab[0], cd[0]):
            continue
        if (pb - pa).norm() < 1e-8 or (pd - pc).norm() < 1e-8:
            continue
        st = closest_on_segments(pa, pb, pc, pd)
        s, t = st[0], st[1]
        p, r = pa + s * (pb - pa), pc + t * (pd - pc)
        if (p - r).norm() > radius:
            continue
        bp, br = body_distance(grid, origin, inv_h, p), body_distance(grid, origin, inv_h, r)
        sign = 1.0 if la < lc else -1.0  # +1: ab is the lower edge
        gap = sign * (bp.w - br.w) + thickness  # > 0: the lower point is less than thickness under the higher
        if gap <= 0.0 or bp.xyz.norm() < 1e-9 or br.xyz.norm() < 1e-9:
            continue
        wrong += 1
        move = 0.5 * ti.min(gap, max_move)
        ends = ti.Vector([ab[0], ab[1], cd[0], cd[1]])
        weight = ti.Vector([1.0 - s, s, 1.0 - t, t])
        for half in ti.static(range(2)):
            k0 = 2 * half
            w0, w1 = weight[k0] * inv_mass[ends[k0]], weight[k0 + 1] * inv_mass[ends[k0 + 1]]
            w = weight[k0] * w0 + weight[k0 + 1] * w1
            if w > 0.0:  # the lower edge's point moves in, the higher's out
                g = (bp if half == 0 else br).xyz.normalized()
                out = (-sign if half == 0 else sign) * move * g / w
                ti.atomic_add(dp[ends[k0]], w0 * out)
                ti.atomic_add(dp[ends[k0 + 1]], w1 * out)
                ti.atomic_add(hits[ends[k0]], 1.0)
                ti.atomic_add(hits[ends[k0 + 1]], 1.0)
    return wrong


class SemanticLayering:
    """The layering pass, for ``ClothSolver.post_collision_passes``.

    Args:
        model: the cloth model whose per-vertex ``layer`` orders the cloth.
        radius: search radius for the closest other-layer feature, metres (default 2.5 × the
            model's thickness).
        mode: "vertex", "feature" or "both": what moves to correct a wrong layering (module docstring).
        every: run on every ``every``-th substep.
        clean_every: while the last run found no wrong layering, run on every ``clean_every``-th
            substep instead (default ``every``); a wrong layering found brings back ``every``.

    ``max_move`` (m, settable; default no limit, the paper's) is the most a run moves a vertex. With
    the contacts' layered sides on (``SpatialHash.layered``), a limit within their depth undoes a wrong
    layering over several runs that the contacts follow, carrying the neighbouring cloth along rather
    than letting an edge jump through it. After each run ``corrected`` holds the number of vertices
    and edge pairs found in a wrong layering, and ``feature`` / ``bary`` (per-vertex device arrays)
    each vertex's closest other-layer triangle (-1: none within ``radius``) and the barycentric
    coordinates of its closest point.
    """

    def __init__(self, model: ClothModel, radius: float | None = None, mode: str = "vertex", every: int = 1,
                 clean_every: int | None = None):
        if mode not in MODES:
            raise InputError(f"unknown layering mode {mode!r}; use one of {', '.join(MODES)}")
        self.radius = 2.5 * model.thickness if radius is None else float(radius)
        if self.radius <= 0:
            raise InputError(f"layering radius must be positive, got {self.radius}")
        clean_every = every if clean_every is None else clean_every
        if int(every) < 1 or int(clean_every) < 1:
            raise InputError(f"layering 'every' and 'clean_every' must be at least 1, got {every}, {clean_every}")
        self.model, self.mode, self.every, self.clean_every = model, mode, int(every), int(clean_every)
        self.corrected = 0
        self.max_move = math.inf
        self._wait = 0
        self._hash: SpatialHash | None = None
        self.feature = ti.ndarray(ti.i32, shape=model.n)
        self.bary = ti.Vector.ndarray(3, ti.f32, shape=model.n)
        self.shift = ti.ndarray(ti.f32, shape=model.n)
        self.sphere = ti.Vector.ndarray(4, ti.f32, shape=max(len(model.triangles), 1))

    def __call__(self, solver: ClothSolver, state: ClothState) -> None:
        """Check and correct the layering of ``state`` (called by the solver every substep)."""
        if self._wait:
            self._wait -= 1
            return
        m = self.model
        if solver.model is not m:
            raise InputError("the layering pass belongs to another cloth model than this solver's")
        hashed = solver.hash or self._own_hash()
        hashed.build(state.x)  # the contacts are done with it (and its dp / hits) for this substep
        inv_h = 1.0 / m.sdf_spacing
        _find_features(state.x, m.tri, m.layer, m.tri_layer, m.partner, hashed.start, hashed.entries,
                       hashed.layers, hashed.inv_cell, hashed.reach, self.radius, m.thickness, self.max_move,
                       m.sdf_values, m.sdf_origin, inv_h, self.sphere, self.feature, self.bary, self.shift)
        body = (m.sdf_values, m.sdf_origin, inv_h)
        self.corrected = _corrections(state.x, m.inv_mass, m.tri, self.feature, self.bary, self.shift,
                                      MODES[self.mode], *body, hashed.dp, hashed.hits)
        if hashed.n_edge:
            if not hashed.rebuilds:  # else the contacts keep them: a search here would only add searches
                hashed.candidates(state.x)
            ee = hashed.near["edges"]
            self.corrected += _edge_corrections(state.x, m.inv_mass, m.dist_idx, m.layer, m.layer_span, ee.pairs,
                                                ee.n, self.radius, m.thickness, self.max_move, *body, hashed.dp,
                                                hashed.hits)
        if self.corrected:
            solver.correct(state, hashed.dp, hashed.hits)
        self._wait = (self.every if self.corrected else self.clean_every) - 1

    def _own_hash(self) -> SpatialHash:
        """A hash for solvers that run without cloth contacts."""
        if self._hash is None:
            self._hash = SpatialHash(self.model, edge_edge=None)
        return self._hash
