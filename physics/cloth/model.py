"""The static cloth model: topology, rest shape, masses, constraints, seams, layers and the body SDF.

Everything here is fixed during a run except the per-vertex ``layer`` (see :meth:`ClothModel.set_layer`).
Arrays live in Taichi ndarrays, so the solver's kernels compile once for every model.
Units: metres, kilograms.
"""

from __future__ import annotations

import numpy as np
import taichi as ti
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from kb.errors import InputError
from physics.cloth import init
from physics.cloth.body_field import lipschitz
from physics.materials import Material, material as preset


def _ndarray(values: np.ndarray, dtype, vec: int = 0) -> ti.Ndarray:
    """A Taichi ndarray holding ``values`` (at least one row, so that empty sets stay valid)."""
    rows = max(len(values), 1)
    arr = ti.Vector.ndarray(vec, dtype, shape=rows) if vec else ti.ndarray(dtype, shape=(rows,) + values.shape[1:])
    if len(values):
        padded = np.zeros((rows,) + values.shape[1:], dtype=values.dtype)
        padded[: len(values)] = values
        arr.from_numpy(padded)
    return arr


def _csr(vertex: np.ndarray, payload: list[np.ndarray], n: int) -> tuple[np.ndarray, list[np.ndarray]]:
    """Group entries by vertex: row pointers (n + 1,) and the payload arrays in that order."""
    order = np.argsort(vertex, kind="stable")
    ptr = np.concatenate([[0], np.cumsum(np.bincount(vertex, minlength=n))]).astype(np.int32)
    return ptr, [p[order] for p in payload]


def bending_stencils(triangles: np.ndarray) -> np.ndarray:
    """(b, 4) vertex ids ``(x0, x1, x2, x3)`` of each interior edge ``x0-x1`` shared by exactly two
    triangles, with ``x2`` and ``x3`` the opposite vertices."""
    t = triangles
    half = np.concatenate([t[:, [0, 1, 2]], t[:, [1, 2, 0]], t[:, [2, 0, 1]]])
    key = np.sort(half[:, :2], axis=1)
    _, inverse, counts = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    inverse = inverse.ravel()
    order = np.argsort(inverse, kind="stable")
    interior = counts[inverse[order]] == 2
    pairs = order[interior].reshape(-1, 2)
    return np.column_stack([half[pairs[:, 0], 0], half[pairs[:, 0], 1],
                            half[pairs[:, 0], 2], half[pairs[:, 1], 2]]).astype(np.int32)


MIN_BEND_ANGLE = 5.0
"""Degrees: a bending stencil with a rest angle under this (or over 180 minus this) at an end of its
edge is left out. Such slivers (an outline edge far shorter than the mesh's, kept as the file has it)
have cotangent weights that blow up and, with the sliver's tiny mass, make the constraint rigid, so
that the Jacobi sweeps overshoot and diverge; the sliver's edges still hold it."""
LAYER_REACH = 0.04
"""Metres along the cloth (through its seams) from a pattern of another layer of the same garment
within which a vertex's layer span takes that layer too (``ClothModel.layer_span``): a collar sewn to a
shirt's neckline rises past what lies over the shirt there."""


def _bending_weights(rest: np.ndarray, stencils: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Isometric bending (Bergou et al. 2006): ``C = sqrt(3/(A0+A1)) * sum_j K_j x_j`` is the
    edge's mean-curvature vector, zero on the flat rest shape. Returns the kept (b, 4) stencils (see
    ``MIN_BEND_ANGLE``) and their (b, 4) coefficients."""
    x0, x1, x2, x3 = (rest[stencils[:, k]] for k in range(4))

    def cot(a, b):
        return np.einsum("ij,ij->i", a, b) / np.maximum(np.linalg.norm(np.cross(a, b), axis=1), 1e-12)

    e0, e1, e2, e3, e4 = x1 - x0, x2 - x0, x3 - x0, x2 - x1, x3 - x1
    c01, c02, c03, c04 = cot(e0, e1), cot(e0, e2), cot(-e0, e3), cot(-e0, e4)
    limit = 1.0 / np.tan(np.radians(MIN_BEND_ANGLE))
    keep = np.abs(np.column_stack([c01, c02, c03, c04])).max(axis=1) <= limit
    k = np.column_stack([c03 + c04, c01 + c02, -c01 - c03, -c02 - c04])
    area = 0.5 * (np.linalg.norm(np.cross(e0, e1), axis=1) + np.linalg.norm(np.cross(e0, e2), axis=1))
    return stencils[keep], (k * np.sqrt(3.0 / np.maximum(area, 1e-12))[:, None])[keep]


class ClothModel:
    """The static description of the cloth(s) and the body.

    Args:
        vertices: (n, 3) initial positions, metres (the pre-positioned garments).
        triangles: (m, 3) vertex ids.
        seam_pairs: (k, 2) vertex ids sewn together; their gap closes over the solver's seam ramp, in
            sewing stages: a seam's stage is its higher end's initial layer's rank among the seams'
            (``seam_stages`` of them), the lowest layer's seams first.
        garment_id: (n,) which garment each vertex belongs to.
        layer: (n,) layer number per vertex (0 = innermost); updatable with :meth:`set_layer`.
        sdf: the body's signed distance grid (``physics.sdf.SDF``: ``origin`` (3,), ``spacing`` m,
            ``values`` (nx, ny, nz), negative inside).
        material: a :class:`Material` or a preset name.
        rest: (n, 2) or (n, 3) flat rest shape (the 2D sewing patterns); defaults to ``vertices``.
        thickness: cloth thickness in metres, kept between the cloth and the body and between layers.
        layer_reach: metres along the cloth over which a seam between two layers widens the vertices'
            layer spans (``layer_span``, ``LAYER_REACH``).
        name: names the input in error messages.
    """

    def __init__(self, vertices: np.ndarray, triangles: np.ndarray, seam_pairs: np.ndarray,
                 garment_id: np.ndarray, layer: np.ndarray, sdf, material: Material | str = "cotton",
                 rest: np.ndarray | None = None, thickness: float = 0.003,
                 layer_reach: float = LAYER_REACH, name: str = "cloth"):
        init()
        self.material = preset(material) if isinstance(material, str) else material
        self.thickness = float(thickness)
        self.layer_reach = float(layer_reach)
        self.sdf = sdf
        self.vertices = np.asarray(vertices, dtype=np.float64)
        self.triangles = np.asarray(triangles, dtype=np.int32).reshape(-1, 3)
        self.seam_pairs = np.asarray(seam_pairs, dtype=np.int32).reshape(-1, 2)
        self.garment_id = np.asarray(garment_id, dtype=np.int32)
        n = self.n = len(self.vertices)
        rest = self.vertices if rest is None else np.asarray(rest, dtype=np.float64)
        if rest.ndim == 2 and rest.shape[1] == 2:
            rest = np.column_stack([rest, np.zeros(len(rest))])
        self._check(name, rest, np.asarray(layer))

        edges, faces = np.unique(np.sort(np.concatenate(
            [self.triangles[:, [0, 1]], self.triangles[:, [1, 2]], self.triangles[:, [2, 0]]]), axis=1), axis=0,
            return_counts=True)
        self.edges = edges.astype(np.int32)
        self.outline = np.flatnonzero(faces == 1).astype(np.int32)
        """Indices into ``edges`` of the panels' outline edges (one triangle each: seams and hems)."""
        stencils, coef = _bending_weights(rest, bending_stencils(self.triangles))

        area = 0.5 * np.linalg.norm(np.cross(rest[self.triangles[:, 1]] - rest[self.triangles[:, 0]],
                                             rest[self.triangles[:, 2]] - rest[self.triangles[:, 0]]), axis=1)
        self.mass = np.bincount(self.triangles.ravel(), np.repeat(area / 3.0, 3), minlength=n) * self.material.density
        if np.any(self.mass <= 0):
            raise InputError(f"{name}: vertex {int(np.argmin(self.mass))} belongs to no triangle of non-zero area")
        w = 1.0 / self.mass

        # distance constraints: cloth edges (stretch/shear) then seams (rest = initial gap, ramped to 0)
        dist = np.concatenate([self.edges, self.seam_pairs]).astype(np.int32)
        self.n_dist, self.n_bend = len(dist), len(stencils)
        rest_len = np.concatenate([np.linalg.norm(rest[edges[:, 0]] - rest[edges[:, 1]], axis=1),
                                   np.linalg.norm(self.vertices[self.seam_pairs[:, 0]]
                                                  - self.vertices[self.seam_pairs[:, 1]], axis=1)])
        # dist_seam: 0 for a cloth edge, 1 + its sewing stage for a seam
        seam_layer = np.asarray(layer)[self.seam_pairs].max(axis=1)
        stages, stage = np.unique(seam_layer, return_inverse=True)
        self.seam_stages = max(len(stages), 1)
        is_seam = np.r_[np.zeros(len(edges)), 1 + stage.ravel()].astype(np.int32)
        alpha = np.where(is_seam > 0, 0.0, self.material.stretch_compliance)
        # Jacobi with mass splitting: a constraint sees a vertex's mass divided by the number of
        # constraints of its kind (distance or bending) at that vertex
        dist_wsum = (np.bincount(dist.ravel(), minlength=n) * w)[dist].sum(axis=1)
        bend_wsum = ((np.bincount(stencils.ravel(), minlength=n) * w)[stencils] * coef**2).sum(axis=1)

        vd_ptr, (vd_con, vd_sign) = _csr(dist.T.ravel(), [np.tile(np.arange(len(dist), dtype=np.int32), 2),
                                                          np.repeat([1.0, -1.0], len(dist)).astype(np.float32)], n)
        vb_ptr, (vb_con, vb_coef) = _csr(stencils.T.ravel(), [np.tile(np.arange(len(stencils), dtype=np.int32), 4),
                                                              coef.T.ravel().astype(np.float32)], n)
        partner = np.full(n, -1, dtype=np.int32)
        partner[self.seam_pairs[:, 0]], partner[self.seam_pairs[:, 1]] = self.seam_pairs[:, 1], self.seam_pairs[:, 0]
        self.seam_partner = partner
        ends = np.concatenate([self.edges, self.seam_pairs])
        length = np.r_[rest_len[: len(self.edges)], np.full(len(self.seam_pairs), 1e-9)]  # 0 would be no edge
        within = self.garment_id[ends[:, 0]] == self.garment_id[ends[:, 1]]
        self._cloth = coo_matrix((length[within], ends[within].T), shape=(n, n)).tocsr()
        """The cloth's edges and seams as a graph, rest lengths (m) as weights (``layer_span``)."""

        f32, i32 = np.float32, np.int32
        self.inv_mass = _ndarray(w.astype(f32), ti.f32)
        self.dist_idx = _ndarray(dist, ti.i32, vec=2)
        self.dist_rest = _ndarray(rest_len.astype(f32), ti.f32)
        self.dist_alpha = _ndarray(alpha.astype(f32), ti.f32)
        self.dist_seam = _ndarray(is_seam, ti.i32)
        self.dist_wsum = _ndarray(dist_wsum.astype(f32), ti.f32)
        self.bend_idx = _ndarray(stencils, ti.i32, vec=4)
        self.bend_coef = _ndarray(coef.astype(f32), ti.f32, vec=4)
        self.bend_wsum = _ndarray(bend_wsum.astype(f32), ti.f32)
        self.bend_alpha = 1.0 / self.material.bending_stiffness
        self.vd_ptr, self.vd_con, self.vd_sign = _ndarray(vd_ptr, ti.i32), _ndarray(vd_con, ti.i32), _ndarray(vd_sign, ti.f32)
        self.vb_ptr, self.vb_con, self.vb_coef = _ndarray(vb_ptr, ti.i32), _ndarray(vb_con, ti.i32), _ndarray(vb_coef, ti.f32)
        self.tri = _ndarray(self.triangles, ti.i32, vec=3)
        self.partner = _ndarray(partner, ti.i32)
        self.layer = _ndarray(np.zeros(n, dtype=i32), ti.i32)
        self.tri_layer = _ndarray(np.zeros(len(self.triangles), dtype=i32), ti.i32)
        """Each triangle's layer: that of its first vertex (a triangle lies within one pattern)."""
        self.layer_span = _ndarray(np.zeros((n, 2), dtype=i32), ti.i32, vec=2)
        """Each vertex's lowest and highest layer of its garment's cloth within ``layer_reach`` of it
        along the cloth: they differ near a seam between two layers (where a pattern-level order puts
        a collar over a pullover, the collar's rows by its seam and the shirt's by its neckline)."""
        self.garment = _ndarray(self.garment_id, ti.i32)
        self.layer_version = -1
        """How many times ``set_layer`` changed the layers since the first."""
        self.set_layer(layer)

        values = np.asarray(sdf.values, dtype=f32)
        self.sdf_values = ti.ndarray(ti.f32, shape=values.shape)
        self.sdf_values.from_numpy(values)
        self.sdf_origin = _ndarray(np.asarray(sdf.origin, dtype=f32).reshape(1, 3), ti.f32, vec=3)
        """The grid's first sample point (m), one ``vec3`` (``body_field.ORIGIN``)."""
        self.sdf_spacing = float(sdf.spacing)
        self.sdf_lipschitz = lipschitz(values, self.sdf_spacing)
        """How much the sampled body distance changes at most per metre (``body_field.lipschitz``)."""

    def _check(self, name: str, rest: np.ndarray, layer: np.ndarray) -> None:
        n = self.n
        if self.vertices.ndim != 2 or self.vertices.shape[1] != 3 or n == 0:
            raise InputError(f"{name}: vertices must be a non-empty (n, 3) array, got {self.vertices.shape}")
        if not np.isfinite(self.vertices).all() or not np.isfinite(rest).all():
            raise InputError(f"{name}: vertices contain NaN or infinity")
        if rest.shape != (n, 3):
            raise InputError(f"{name}: rest shape has {rest.shape}, expected ({n}, 2) or ({n}, 3)")
        for what, ids in (("triangle", self.triangles), ("seam pair", self.seam_pairs)):
            bad = np.flatnonzero(((ids < 0) | (ids >= n)).any(axis=1))
            if len(bad):
                raise InputError(f"{name}: {what} {int(bad[0])} has a vertex id out of range ({n} vertices)")
        if self.garment_id.shape != (n,) or layer.shape != (n,):
            raise InputError(f"{name}: garment_id and layer need one entry per vertex ({n})")
        if self.thickness <= 0:
            raise InputError(f"{name}: thickness must be positive, got {self.thickness}")
        if not self.layer_reach >= 0:
            raise InputError(f"{name}: layer reach must be at least 0, got {self.layer_reach}")

    def set_layer(self, layer: np.ndarray) -> None:
        """Replace the per-vertex layer numbers (0 = innermost); allowed between steps."""
        layer = np.asarray(layer, dtype=np.int32)
        if layer.shape != (self.n,):
            raise InputError(f"layer needs one entry per vertex ({self.n}), got shape {layer.shape}")
        self.layer.from_numpy(layer)
        self.layer_span.from_numpy(self._spans(layer))
        self.layer_version += 1
        if len(self.triangles):
            self.tri_layer.from_numpy(layer[self.triangles[:, 0]])

    def _spans(self, layer: np.ndarray) -> np.ndarray:
        """(n, 2) ``layer_span``: for each layer of a garment that has several, the vertices within
        ``layer_reach`` of it along the cloth take it into their span."""
        low, high = layer.copy(), layer.copy()
        size = self.garment_id.max(initial=0) + 1
        first, last = np.full(size, np.iinfo(np.int32).max), np.full(size, -1)
        np.minimum.at(first, self.garment_id, layer)
        np.maximum.at(last, self.garment_id, layer)
        several = (first < last)[self.garment_id]
        for value in np.unique(layer[several]):
            near = dijkstra(self._cloth, directed=False, indices=np.flatnonzero(several & (layer == value)),
                            limit=self.layer_reach, min_only=True) <= self.layer_reach
            low[near], high[near] = np.minimum(low[near], value), np.maximum(high[near], value)
        return np.column_stack([low, high])

    def layers(self) -> np.ndarray:
        """The current per-vertex layer numbers."""
        return self.layer.to_numpy()
