"""Layering quality of draped garments: exact cloth–cloth intersections and wrongly layered vertices.

``intersecting_pairs`` finds (and ``cloth_intersections`` counts) the triangle pairs of different
garments that cross, by an exact segment–triangle test on every edge of each (signed volumes in
float64; a pair of non-coplanar triangles crosses iff an edge of one passes through the other).
Touching and coplanar pairs do not count; nor do pairs that share a vertex. A triangle belongs to the
garment of its first vertex.

``layer_violation_pct`` measures what the semantic layering pass (``physics.layering``) enforces,
independently of its Taichi code. Units: metres in.
"""

from __future__ import annotations

import numpy as np
import trimesh
from scipy.spatial import cKDTree

from physics.sdf import SDF


def _reach(corners: np.ndarray) -> float:
    """The largest distance (m) from a triangle's centroid to its corners."""
    return float(np.linalg.norm(corners - corners.mean(axis=1, keepdims=True), axis=2).max(initial=0.0))


def _volume(a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Six times the signed volume of the tetrahedra ``abcd`` (rows)."""
    return np.einsum("ij,ij->i", b - a, np.cross(c - a, d - a))


def _edges_cross(edge: np.ndarray, other: np.ndarray) -> np.ndarray:
    """Whether any of the three edges of triangles ``edge`` (k, 3, 3) passes strictly through the
    matching triangle of ``other`` (k, 3, 3)."""
    a, b, c = other[:, 0], other[:, 1], other[:, 2]
    hit = np.zeros(len(edge), bool)
    for i, j in ((0, 1), (1, 2), (2, 0)):
        p, q = edge[:, i], edge[:, j]
        sides = np.sign(_volume(a, b, c, p)) * np.sign(_volume(a, b, c, q)) < 0
        turn = np.sign([_volume(p, q, a, b), _volume(p, q, b, c), _volume(p, q, c, a)])
        hit |= sides & (np.abs(turn.sum(axis=0)) == 3)
    return hit


def intersecting_pairs(positions: np.ndarray, triangles: np.ndarray, garment_id: np.ndarray) -> np.ndarray:
    """The intersecting triangle pairs between different garments, (k, 2) triangle ids.

    Args:
        positions: (n, 3) vertex positions, metres.
        triangles: (m, 3) vertex ids.
        garment_id: (n,) garment of each vertex.
    """
    x = np.asarray(positions, dtype=np.float64)
    t = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    corners = x[t]
    # broad phase: two garments' triangles whose centroids are close enough for them to meet, then
    # overlapping boxes
    garment = np.asarray(garment_id)[t[:, 0]]
    own = [np.flatnonzero(garment == g) for g in np.unique(garment)]
    trees = [cKDTree(corners[ids].mean(axis=1)) for ids in own]
    reach = [_reach(corners[ids]) for ids in own]
    pairs = [np.zeros((0, 2), np.int64)]
    for a in range(len(own)):
        for b in range(a + 1, len(own)):
            near = trees[a].sparse_distance_matrix(trees[b], reach[a] + reach[b], output_type="ndarray")
            pairs.append(np.column_stack([own[a][near["i"]], own[b][near["j"]]]))
    pairs = np.concatenate(pairs)
    lo, hi = corners.min(axis=1), corners.max(axis=1)
    pairs = pairs[((lo[pairs[:, 0]] <= hi[pairs[:, 1]]) & (lo[pairs[:, 1]] <= hi[pairs[:, 0]])).all(axis=1)]
    pairs = pairs[~(t[pairs[:, 0]][:, :, None] == t[pairs[:, 1]][:, None, :]).any(axis=(1, 2))]
    first, second = corners[pairs[:, 0]], corners[pairs[:, 1]]
    return pairs[_edges_cross(first, second) | _edges_cross(second, first)].reshape(-1, 2)


def cloth_intersections(positions: np.ndarray, triangles: np.ndarray, garment_id: np.ndarray) -> int:
    """The number of intersecting triangle pairs between different garments (``intersecting_pairs``)."""
    return len(intersecting_pairs(positions, triangles, garment_id))


def layer_violation_pct(positions: np.ndarray, triangles: np.ndarray, layer: np.ndarray, sdf: SDF,
                        radius: float, thickness: float, seam_partner: np.ndarray | None = None) -> float:
    """The share (%) of the vertices above the innermost layer that lie closer to the body than
    the nearest lower-layer surface within ``radius`` metres.

    A vertex ``v`` is wrong when ``d(v) < d(v_s) + thickness / 2``: ``v_s`` is the closest point
    on a triangle of a lower layer (a triangle has its first vertex's layer), ``d`` the body's
    signed distance, and ``thickness`` (m) the cloth's, so ``v`` is inside or under the lower
    cloth's outer face. Vertices with no lower-layer surface within ``radius`` are right. With
    ``seam_partner`` ((n,) the vertex each is sewn to, -1 for none) a triangle holding ``v``'s partner
    is no ``v_s``: a pattern sewn onto a lower layer (a collar on a neckline) meets it at the seam,
    as the layering pass and the contacts let it.
    """
    x = np.asarray(positions, dtype=np.float64)
    t = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    layer = np.asarray(layer)
    tri_layer = layer[t[:, 0]]
    upper = np.flatnonzero(layer > layer.min())
    if len(upper) == 0:
        return 0.0
    wrong = 0
    for level in np.unique(layer[upper]):
        below = np.flatnonzero(tri_layer < level)
        if len(below) == 0:
            continue
        corners = x[t[below]]
        vertices = np.flatnonzero(layer == level)
        near = cKDTree(corners.mean(axis=1)).query_ball_point(x[vertices], radius + _reach(corners))
        rows = np.repeat(np.arange(len(vertices)), [len(n) for n in near])
        cand = np.concatenate(near).astype(np.int64) if len(rows) else rows
        if seam_partner is not None:
            keep = ~(t[below[cand]] == np.asarray(seam_partner)[vertices[rows]][:, None]).any(axis=1)
            rows, cand = rows[keep], cand[keep]
        if len(rows) == 0:
            continue
        closest = trimesh.triangles.closest_point(corners[cand], x[vertices[rows]])
        dist = np.linalg.norm(closest - x[vertices[rows]], axis=1)
        # the nearest candidate per vertex: sort by (vertex, distance), keep each vertex's first
        order = np.lexsort((dist, rows))
        first = order[np.r_[True, rows[order][1:] != rows[order][:-1]]]
        first = first[dist[first] <= radius]
        v = vertices[rows[first]]
        wrong += int(np.count_nonzero(sdf.distance(x[v]) < sdf.distance(closest[first]) + 0.5 * thickness))
    return float(100.0 * wrong / len(upper))
