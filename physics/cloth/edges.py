"""Edge–edge contact candidates: edges listed by the cells their boxes overlap, the checked (outline)
edges' search against every edge, and the crossings of two garments' interior edges found per moved
vertex. Lengths are in metres.

- Edge candidates: the checked edges (``edge_edge="outline"``: the panels' outline edges, seams and
  hems; ``"all"``: every edge) are listed in each cell of their box, with the cell's key and the
  edge's ends (so that a search reads them in the list's order), in a grid of ``EDGE_CELLS`` times
  coarser cells (1 for all edges); every edge then checks the listed edges of
  the cells its grown box overlaps. A pair is taken once: in the one cell holding the low corner of
  the overlap of the two boxes (the querying one grown), and by the lower edge when both are listed.
  An outline edge is thus checked against every edge: a crossing of two outlines, or of an outline
  with the inside of a panel, is seen; two panels' insides that cross edge through edge (no vertex
  near the other's triangles) are not, unless ``"all"`` (some 3 times the cost of the vertex–triangle
  contacts) or, for the panels of different garments, ``"garments"``.
- Crossings (``edge_edge="garments"``, ``Crossings``): two garments' insides crossing in a crease (an
  armpit) while every vertex stays outside the band. The interior edges are also listed, in contact
  cells, by cell and garment; each interior edge then checks those of the higher garments in the cells
  its grown box overlaps; of these pairs the contacts take those whose closest points lie inside both
  edges (the edges cross, seen along the line between them; the vertex–triangle contacts hold the
  rest). The crossings' candidates hold per vertex: a search finds anew only those of the edges with an
  end moved past the slack since its last, until such ends are ``DIRTY_FRACTION`` of the vertices (a few
  jittering vertices, at a collar sewn under another garment, would otherwise have all found anew at
  nearly every contact pass). A garment's own folds are left to the vertex–triangle and outline
  contacts. Where two garments lie on each other everywhere (a pullover over a shirt), a search of all
  crossings costs about twice the others, and one of a few moved vertices' a small part of it.
"""

import numpy as np
import taichi as ti

from physics.cloth.grid import Pairs, box_cells, bucket_of, key_of, table
from physics.cloth.launch import kernel
from physics.cloth.model import ClothModel
from physics.cloth.ndarrays import I1, I2, L1, V3

EDGE_CELLS = 2.0
"""The outline edges' grid cells, in the contact cells' side: those edges are few, so coarse cells keep
the lookups few."""
DIRTY_FRACTION = 0.05
"""The share of the vertices that may have moved past the slack since the crossings' lists were made,
each one's crossings found anew on its own, before the lists are made anew."""


@ti.func
def sewn(i, j, cd, partner: ti.template()):
    """Whether vertex ``i`` (seam partner ``j``) is an end of edge ``cd``, or sewn to one: partners either
    way, or sewn to the same vertex (where three panels meet)."""
    out = False
    for k in ti.static(range(2)):
        c = cd[k]
        out = out or i == c or j == c or partner[c] == i or (j >= 0 and partner[c] == j)
    return out


@ti.func
def closest_on_segments(p1, q1, p2, q2):
    """Parameters ``(s, t)`` of the closest points ``p1 + s (q1 - p1)`` and ``p2 + t (q2 - p2)`` of two
    segments of non-zero length (Ericson, Real-Time Collision Detection, 5.1.9)."""
    d1, d2, r = q1 - p1, q2 - p2, p1 - p2
    a, e, f = d1.dot(d1), d2.dot(d2), d2.dot(r)
    b, c = d1.dot(d2), d1.dot(r)
    den = a * e - b * b  # ≥ 0, 0 when parallel
    s = 0.0
    if den > 1e-6 * a * e:
        s = ti.math.clamp((b * f - c * e) / den, 0.0, 1.0)
    t = (b * s + f) / e
    if t < 0.0:
        t, s = 0.0, ti.math.clamp(-c / a, 0.0, 1.0)
    elif t > 1.0:
        t, s = 1.0, ti.math.clamp((b - c) / a, 0.0, 1.0)
    return ti.math.vec2(s, t)


@kernel
def _list_edges(x: V3, edge: I2, which: I1, n_edge: ti.i32, garment: I1, inv_cell: ti.f32, start: I1,
                count: I1, cursor: I1, ids: I1, keys: L1, end_a: V3, end_b: V3, fill: ti.template(),
                by_garment: ti.template()) -> ti.i32:
    """Counting sort of the edges ``which[:n_edge]`` into the buckets of the cells their boxes overlap
    (``by_garment``: of their garment in those cells). Without ``fill``: entries per bucket into
    ``count``, their offsets into ``start``, and the entries returned; with ``fill``: each edge's id,
    with the cell's key and the edge's ends, into ``ids`` / ``keys`` / ``end_a`` / ``end_b`` (a search
    reads the ends in the entries' order, not across the cloth)."""
    size = count.shape[0]
    if ti.static(not fill):
        for h in range(size):
            count[h], cursor[h] = 0, 0
    for q in range(n_edge):
        e = which[q]
        a, b = x[edge[e][0]], x[edge[e][1]]
        lo, hi, ok = box_cells(ti.min(a, b), ti.max(a, b), 0.0, inv_cell)
        g = garment[edge[e][0]] if ti.static(by_garment) else 0
        if ok:
            for cx in range(lo[0], hi[0] + 1):
                for cy in range(lo[1], hi[1] + 1):
                    for cz in range(lo[2], hi[2] + 1):
                        cell = ti.math.ivec3(cx, cy, cz)
                        h = bucket_of(cell, size, g)
                        if ti.static(fill):
                            k = start[h] + ti.atomic_add(cursor[h], 1)
                            ids[k], keys[k], end_a[k], end_b[k] = e, key_of(cell), a, b
                        else:
                            ti.atomic_add(count[h], 1)
    if ti.static(not fill):
        ti.loop_config(serialize=True)
        for h in range(size):
            start[h + 1] = start[h] + count[h]
    return start[size]


@ti.func
def _listed_near(keys: ti.template(), end_a: ti.template(), end_b: ti.template(), k, key, grown_lo, grown_hi, cell,
                 inv_cell):
    """Whether list entry ``k`` is of ``cell`` (``key``) and its edge's box overlaps the box
    ``grown_lo..grown_hi`` with the low corner of the overlap in ``cell`` (so that a pair of edges listed
    in several cells is taken once); and the edge's ends."""
    ok, pc, pd = False, ti.math.vec3(0.0), ti.math.vec3(0.0)
    if keys[k] == key:
        pc, pd = end_a[k], end_b[k]
        lo2, hi2 = ti.min(pc, pd), ti.max(pc, pd)
        if not ((lo2 > grown_hi).any() or (grown_lo > hi2).any()):
            ok = (ti.cast(ti.floor(ti.max(grown_lo, lo2) * inv_cell), ti.i32) == cell).all()
    return ok, pc, pd


@ti.func
def _edges_near(pa, pb, pc, pd, reach):
    """Whether segments ``pa-pb`` and ``pc-pd`` have closest points within ``reach`` (m)."""
    st = closest_on_segments(pa, pb, pc, pd)
    return not ((pa + st[0] * (pb - pa)) - (pc + st[1] * (pd - pc))).norm() > reach  # NaN kept


@kernel
def near_edges(x: V3, edge: I2, n_edge: ti.i32, checked: I1, partner: I1, inv_cell: ti.f32, start: I1,
                ids: I1, keys: L1, end_a: V3, end_b: V3, reach: ti.f32, left_out: I1, pairs: I2,
                n_pairs: I1) -> ti.i32:
    """Each edge's binned (``checked``) edges within ``reach`` (m), sharing no vertex nor sewn to it, as
    (edge, edge) into ``pairs`` after the first ``n_pairs[0]`` while there is room; returns how many there
    are. A pair of two checked
    edges is taken by the lower one, and each pair in the one cell holding the low corner of the overlap
    of the querying edge's box grown by ``reach`` and the binned one's box (``_listed_near``). Edges left
    out are counted into ``left_out[1]``."""
    size = start.shape[0] - 1
    for e in range(n_edge):
        ab = edge[e]
        pa, pb = x[ab[0]], x[ab[1]]
        lo, hi = ti.min(pa, pb), ti.max(pa, pb)
        clo, chi, ok = box_cells(lo, hi, reach, inv_cell)
        if not ok:
            ti.atomic_add(left_out[1], 1)
            continue
        ja, jb, mine = partner[ab[0]], partner[ab[1]], checked[e]
        grown_lo, grown_hi = lo - reach, hi + reach
        for cx in range(clo[0], chi[0] + 1):
            for cy in range(clo[1], chi[1] + 1):
                for cz in range(clo[2], chi[2] + 1):
                    cell = ti.math.ivec3(cx, cy, cz)
                    key, h = key_of(cell), bucket_of(cell, size)
                    for k in range(start[h], start[h + 1]):
                        ok, pc, pd = _listed_near(keys, end_a, end_b, k, key, grown_lo, grown_hi, cell, inv_cell)
                        if not ok:
                            continue
                        f = ids[k]
                        if f == e or (mine and f < e):
                            continue
                        cd = edge[f]
                        if sewn(ab[0], ja, cd, partner) or sewn(ab[1], jb, cd, partner):
                            continue
                        if _edges_near(pa, pb, pc, pd, reach):
                            q = ti.atomic_add(n_pairs[0], 1)
                            if q < pairs.shape[0]:
                                pairs[q] = ti.math.ivec2(e, f)
    return n_pairs[0]


ALL, CLEAN, DIRTY = 0, 1, 2
"""``_near_crossings``' lists: of every interior edge (the higher garments' taken), or, for the edges with a
moved end, of the edges not moved since the lists were made (the other garments'), or of those moved since."""


@kernel
def _near_crossings(x: V3, edge: I2, which: I1, n_which: ti.i32, garment: I1, n_garment: ti.i32, partner: I1,
                    inv_cell: ti.f32, start: I1, ids: I1, keys: L1, end_a: V3, end_b: V3, reach: ti.f32,
                    listed: ti.template(), dirty: I1, moved: I1, pairs: I2, n_pairs: I1) -> ti.i32:
    """For each of the edges ``which[:n_which]``, the edges listed by cell and garment (``_list_edges``) of
    the higher garments (``listed``: ``ALL``), or of the other garments (``CLEAN``: those with no ``dirty``
    end; ``DIRTY``: a pair of two edges with a ``moved`` end taken by the lower garment's), within
    ``reach`` (m) (``_edges_near``), sharing no vertex nor sewn to it, as (edge, edge) into
    ``pairs`` after the first ``n_pairs[0]`` while there is room; returns how many there are."""
    size = start.shape[0] - 1
    for q in range(n_which):
        e = which[q]
        ab, own = edge[e], garment[edge[e][0]]
        pa, pb = x[ab[0]], x[ab[1]]
        lo, hi = ti.min(pa, pb), ti.max(pa, pb)
        clo, chi, ok = box_cells(lo, hi, reach, inv_cell)
        if not ok:  # left out: counted by the outline search
            continue
        ja, jb, grown_lo, grown_hi = partner[ab[0]], partner[ab[1]], lo - reach, hi + reach
        for cx in range(clo[0], chi[0] + 1):
            for cy in range(clo[1], chi[1] + 1):
                for cz in range(clo[2], chi[2] + 1):
                    cell = ti.math.ivec3(cx, cy, cz)
                    key = key_of(cell)
                    for g in range(own + 1 if ti.static(listed == ALL) else 0, n_garment):
                        if g == own:
                            continue
                        h = bucket_of(cell, size, g)
                        for k in range(start[h], start[h + 1]):
                            ok, pc, pd = _listed_near(keys, end_a, end_b, k, key, grown_lo, grown_hi, cell, inv_cell)
                            if not ok:
                                continue
                            if not _edges_near(pa, pb, pc, pd, reach):
                                continue
                            f = ids[k]
                            cd = edge[f]
                            if garment[cd[0]] != g or sewn(ab[0], ja, cd, partner) or sewn(ab[1], jb, cd, partner):
                                continue  # another garment's list in the same bucket, or sewn
                            if ti.static(listed == CLEAN):
                                if dirty[cd[0]] + dirty[cd[1]] > 0:  # listed where it was
                                    continue
                            if ti.static(listed == DIRTY):
                                if g < own and moved[cd[0]] + moved[cd[1]] > 0:  # found from its side
                                    continue
                            r = ti.atomic_add(n_pairs[0], 1)
                            if r < pairs.shape[0]:
                                pairs[r] = ti.math.ivec2(e, f)
    return n_pairs[0]


@kernel
def _moved_past(x: V3, x_ref: V3, slack: ti.f32, moved: I1, dirty: I1) -> ti.math.ivec2:
    """Flag in ``moved`` the vertices more than ``slack`` (m) from their reference position ``x_ref``,
    and in ``dirty`` (kept until cleared); their reference becomes ``x``. Returns (moved, newly dirty)."""
    n_moved, n_new = 0, 0
    for i in range(x.shape[0]):
        moved[i] = 0
        if (x[i] - x_ref[i]).norm() > slack:
            moved[i] = 1
            x_ref[i] = x[i]
            n_moved += 1
            if dirty[i] == 0:
                dirty[i] = 1
                n_new += 1
    return ti.math.ivec2(n_moved, n_new)


@kernel
def _flagged_edges(which: I1, n_which: ti.i32, edge: I2, dirty: I1, moved: I1, out_dirty: I1, out_moved: I1,
                   counter: I1) -> ti.math.ivec2:
    """The edges of ``which[:n_which]`` with a ``dirty`` end into ``out_dirty``, those with a ``moved`` end
    into ``out_moved``; returns how many of each."""
    counter[0], counter[1] = 0, 0
    for q in range(n_which):
        e = which[q]
        ab = edge[e]
        if dirty[ab[0]] + dirty[ab[1]] > 0:
            out_dirty[ti.atomic_add(counter[0], 1)] = e
        if moved[ab[0]] + moved[ab[1]] > 0:
            out_moved[ti.atomic_add(counter[1], 1)] = e
    return ti.math.ivec2(counter[0], counter[1])


@kernel
def _drop_moved(pairs: I2, n_pairs: ti.i32, edge: I2, moved: I1) -> ti.i32:
    """Drop the (edge, edge) pairs of ``pairs[:n_pairs]`` with a ``moved`` end, keeping the others in order;
    returns how many are kept."""
    kept = 0
    ti.loop_config(serialize=True)
    for q in range(n_pairs):
        ab, cd = edge[pairs[q][0]], edge[pairs[q][1]]
        if moved[ab[0]] + moved[ab[1]] + moved[cd[0]] + moved[cd[1]] == 0:
            pairs[kept] = pairs[q]
            kept += 1
    return kept


class EdgeLists:
    """Edges listed in the buckets of the cells of ``inv_cell`` (1/m) their boxes overlap (``by_garment``:
    buckets by cell and garment), ``_list_edges``."""

    def __init__(self, which: np.ndarray, inv_cell: float, by_garment: bool = False):
        self.n, self.inv_cell, self.by_garment = len(which), inv_cell, by_garment
        self.which = ti.ndarray(ti.i32, shape=max(self.n, 1))
        self.which.from_numpy(np.resize(which.astype(np.int32), max(self.n, 1)))
        self.start, self.count, self.cursor = table(self.n)
        self._room(4 * max(self.n, 1))

    def _room(self, size: int) -> None:
        self.ids, self.keys = ti.ndarray(ti.i32, shape=size), ti.ndarray(ti.i64, shape=size)
        self.end_a, self.end_b = ti.Vector.ndarray(3, ti.f32, shape=size), ti.Vector.ndarray(3, ti.f32, shape=size)

    def fill(self, x: ti.Ndarray, edge: ti.Ndarray, garment: ti.Ndarray) -> None:
        """List the edges at positions ``x``."""
        if self.n:
            args = (x, edge, self.which, self.n, garment, self.inv_cell, self.start, self.count, self.cursor)
            needed = int(_list_edges(*args, self.ids, self.keys, self.end_a, self.end_b, False, self.by_garment))
            if needed > self.ids.shape[0]:
                self._room(int(1.25 * needed))
            _list_edges(*args, self.ids, self.keys, self.end_a, self.end_b, True, self.by_garment)

    def entries(self) -> tuple:
        """The lists as a search takes them: ``inv_cell``, ``start``, ``ids``, ``keys``, ``end_a``, ``end_b``."""
        return self.inv_cell, self.start, self.ids, self.keys, self.end_a, self.end_b


class Crossings:
    """The crossings' candidates of the interior edges ``which`` of a model of several garments, found
    per moved vertex (module docstring) into ``found``. ``slack`` (m): how far a vertex may move before
    its edges' crossings are found anew; ``reach`` (m): the candidates' distance. ``rebuilds`` counts
    the searches of all crossings."""

    def __init__(self, model: ClothModel, which: np.ndarray, inv_cell: float, slack: float, reach: float):
        self.model, self.slack, self.reach = model, slack, reach
        self.n_garment = int(model.garment_id.max()) + 1
        self.lists = EdgeLists(which, inv_cell, by_garment=True)
        self.since = EdgeLists(which, inv_cell, by_garment=True)
        """The edges moved since the lists were made (``dirty``), listed anew each search."""
        self.x_ref = ti.Vector.ndarray(3, ti.f32, shape=model.n)
        """Each vertex's position at the last search for it."""
        self.moved, self.dirty = ti.ndarray(ti.i32, shape=model.n), ti.ndarray(ti.i32, shape=model.n)
        self.moved_edges = ti.ndarray(ti.i32, shape=max(self.lists.n, 1))
        self.counter = ti.ndarray(ti.i32, shape=2)
        self.found = Pairs(1)
        self.n_dirty = self.rebuilds = 0

    def find(self, x: ti.Ndarray) -> None:
        """Find the crossings of the edges with an end moved past ``slack`` since the last search for it
        (``x_ref``); of all edges once those ends are more than ``DIRTY_FRACTION`` of the vertices since
        the lists were made (``dirty``)."""
        m, c, since, found = self.model, self.lists, self.since, self.found
        n_moved, n_new = 1, 0
        if self.rebuilds:
            n_moved, n_new = (int(v) for v in _moved_past(x, self.x_ref, self.slack, self.moved, self.dirty))
        if n_moved == 0:
            return
        if not self.rebuilds or self.n_dirty + n_new > DIRTY_FRACTION * m.n:
            self.rebuilds += 1
            self.x_ref.copy_from(x)
            self.dirty.fill(0)
            self.n_dirty = 0
            c.fill(x, m.dist_idx, m.garment)
            found.find(_near_crossings, x, m.dist_idx, c.which, c.n, m.garment, self.n_garment, m.partner,
                       *c.entries(), self.reach, ALL, self.dirty, self.moved)
            return
        self.n_dirty += n_new
        kept = int(_drop_moved(found.pairs, found.n, m.dist_idx, self.moved))
        since.n, n = (int(v) for v in _flagged_edges(c.which, c.n, m.dist_idx, self.dirty, self.moved, since.which,
                                                     self.moved_edges, self.counter))
        since.fill(self.x_ref, m.dist_idx, m.garment)
        args = (self.x_ref, m.dist_idx, self.moved_edges, n, m.garment, self.n_garment, m.partner)
        found.find(_near_crossings, *args, *c.entries(), self.reach, CLEAN, self.dirty, self.moved, keep=kept)
        found.find(_near_crossings, *args, *since.entries(), self.reach, DIRTY, self.dirty, self.moved,
                   keep=found.n)
