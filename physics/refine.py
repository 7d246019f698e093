"""Coarse to fine: a drape carried from one mesh of a garment's patterns onto a finer mesh of the same.

A drape at a coarse edge length settles the large motion (the seams closing, the fall under gravity)
on a fraction of the vertices; the fine mesh then starts from it and only has to settle its own
detail. Every fine vertex has its point in its panel's 2D frame (``PanelMesh.vertices2d``), and takes
the coarse drape's value (position, velocity) at that pattern point: the barycentric blend of the
coarse triangle of the same panel that holds it. A fine outline point on a curved edge lies outside
the coarse mesh's chords by their sagitta; it takes the coarse triangle it lies least outside of,
extrapolated, so that both sides of a seam, sampled at the same arc-length shares, land together.
A coarse mesh keeps a thicker cloth from the body and between layers (``seamantic.dress.thickness``);
``thinned`` brings the carried layers in to the fine mesh's thickness, so that they do not fall there.
Units: metres.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from kb.errors import InputError
from physics.meshing import GarmentMesh
from physics.sdf import SDF

CANDIDATES = 12
"""Coarse triangles, by nearest centroid, tried for each fine vertex."""


def barycentric(corners: np.ndarray, points: np.ndarray) -> np.ndarray:
    """(n, k, 3) barycentric coordinates of ``points`` (n, 2) in the triangles ``corners`` (n, k, 3, 2)."""
    a, b, c = corners[..., 0, :], corners[..., 1, :], corners[..., 2, :]
    v0, v1, v2 = b - a, c - a, points[:, None, :] - a
    det = v0[..., 0] * v1[..., 1] - v1[..., 0] * v0[..., 1]
    det = np.where(np.abs(det) > 1e-18, det, 1e-18)
    l1 = (v2[..., 0] * v1[..., 1] - v1[..., 0] * v2[..., 1]) / det
    l2 = (v0[..., 0] * v2[..., 1] - v2[..., 0] * v0[..., 1]) / det
    return np.stack([1.0 - l1 - l2, l1, l2], axis=-1)


def pattern_map(coarse: GarmentMesh, fine: GarmentMesh) -> tuple[np.ndarray, np.ndarray]:
    """For each vertex of ``fine``: the ``coarse`` triangle holding its pattern point, as (n, 3)
    global coarse vertex ids, and its (n, 3) barycentric weights there (summing to 1)."""
    ids, weights = np.zeros((len(fine.vertices2d), 3), np.int64), np.zeros((len(fine.vertices2d), 3))
    for name, panel in fine.panels.items():
        if name not in coarse.panels:
            raise InputError(f"panel {name!r} is not in the coarse mesh to refine from")
        low = coarse.panels[name]
        k = min(CANDIDATES, len(low.faces))
        corners = low.vertices2d[low.faces]
        _, near = cKDTree(corners.mean(axis=1)).query(panel.vertices2d, k=k)
        near = near.reshape(len(panel.vertices2d), k)
        bary = barycentric(corners[near], panel.vertices2d)
        best = np.argmax(bary.min(axis=2), axis=1)  # the one it lies in, or least outside of
        rows = np.arange(len(panel.vertices2d))
        span = slice(fine.offsets[name], fine.offsets[name] + len(panel.vertices2d))
        ids[span] = low.faces[near[rows, best]] + coarse.offsets[name]
        weights[span] = bary[rows, best]
    return ids, weights


def refine(values: np.ndarray, ids: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """Coarse per-vertex ``values`` (m, ...) at the fine vertices mapped by ``pattern_map``."""
    return np.einsum("nk,nk...->n...", weights, values[ids])


def thinned(points: np.ndarray, sdf: SDF, thick: float, thin: float, reach: float) -> np.ndarray:
    """Points (n, 3) of cloth kept ``thick`` m from the body and between its layers, moved along the
    body normal to keep ``thin`` m instead: a point at body distance ``d`` up to ``reach`` m goes to
    ``d * thin / thick``, and the move tapers off linearly to none at twice ``reach``, so that the
    order of the points' distances, and with it the layers', is kept. Points inside the body stay."""
    d = np.maximum(sdf.distance(points), 0.0)
    move = (1.0 - thin / thick) * np.where(d <= reach, d, np.clip(2.0 * reach - d, 0.0, None))
    return points - move[:, None] * sdf.gradient(points)
