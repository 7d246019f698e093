"""A signed distance field of a closed mesh on a regular grid, with trilinear look-ups and normals.

Near the surface (a band of a few cells) the distance is exact: point-to-triangle distances to the
triangles with the nearest centres, signed by the interpolated vertex normal
at the closest point. Farther out it is the band's width plus the grid distance to the band (a
lower bound within a cell), signed by a flood fill from the grid's border. Grids are cached on disk by a hash of the mesh and the grid settings, under
``$SEAMANTIC_CACHE/sdf`` (default ``~/.cache/seamantic/sdf``).
"""

from __future__ import annotations

import hashlib
import os
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np
import trimesh
from scipy import ndimage
from scipy.spatial import cKDTree

BAND = 3.0
"""Half width of the exact band, in grid cells."""

CANDIDATES = 8
"""Triangles (by nearest centre) tested for each point in the band."""


def cache_dir() -> Path:
    """Where grids are cached: ``$SEAMANTIC_CACHE/sdf``, by default ``~/.cache/seamantic/sdf``."""
    return Path(os.environ.get("SEAMANTIC_CACHE", Path.home() / ".cache" / "seamantic")) / "sdf"


def _exact(mesh: trimesh.Trimesh, centres: cKDTree, points: np.ndarray) -> np.ndarray:
    """Signed distance (m) of points near the surface: to the triangles of the nearest centres."""
    _, faces = centres.query(points, k=CANDIDATES, workers=-1)  # (N, k) triangle ids
    pairs = np.repeat(points, CANDIDATES, axis=0)
    triangles = mesh.triangles[faces.ravel()]
    closest = trimesh.triangles.closest_point(triangles, pairs)
    dist = np.linalg.norm(pairs - closest, axis=1).reshape(-1, CANDIDATES)
    best = np.argmin(dist, axis=1)
    rows = np.arange(len(points)) * CANDIDATES + best
    bary = trimesh.triangles.points_to_barycentric(triangles[rows], closest[rows])
    normal = np.einsum("ni,nij->nj", bary, mesh.vertex_normals[mesh.faces[faces.ravel()[rows]]])
    outside = np.einsum("nj,nj->n", points - closest[rows], normal) >= 0
    return np.where(outside, 1.0, -1.0) * dist[np.arange(len(points)), best]


@dataclass
class SDF:
    """Signed distance (m, negative inside) on the grid ``origin + spacing * (i, j, k)``."""

    origin: np.ndarray
    spacing: float
    values: np.ndarray

    @classmethod
    def from_mesh(cls, mesh: trimesh.Trimesh, spacing: float = 0.01, padding: float = 0.1,
                  cache: bool = True) -> "SDF":
        """The field of a watertight mesh on a grid of ``spacing`` m, ``padding`` m beyond its bounds."""
        key = hashlib.sha1(np.ascontiguousarray(mesh.vertices, np.float64).tobytes()
                           + np.ascontiguousarray(mesh.faces, np.int64).tobytes()
                           + np.array([spacing, padding]).tobytes()).hexdigest()
        path = cache_dir() / f"{key}.npz"
        if cache and path.is_file():
            with np.load(path) as saved:
                return cls(saved["origin"], float(saved["spacing"]), saved["values"])
        sdf = cls._build(mesh, spacing, padding)
        if cache:
            path.parent.mkdir(parents=True, exist_ok=True)
            partial = path.with_suffix(f".{os.getpid()}.npz")
            np.savez(partial, origin=sdf.origin, spacing=sdf.spacing, values=sdf.values)
            partial.replace(path)
        return sdf

    @classmethod
    def _build(cls, mesh: trimesh.Trimesh, spacing: float, padding: float) -> "SDF":
        origin = mesh.bounds[0] - padding
        shape = np.ceil((mesh.bounds[1] + padding - origin) / spacing).astype(int) + 1
        tree = cKDTree(mesh.triangles_center)
        # The band: grid points within BAND cells of a cell that holds a triangle's centre.
        far = np.ones(shape, bool)
        far[tuple(np.round((mesh.triangles_center - origin) / spacing).astype(int).T)] = False
        far = ndimage.distance_transform_edt(far) > BAND
        # Off the band: the band's width plus the distance to it; the sign from a flood fill.
        labels, _ = ndimage.label(far)
        border = np.unique(np.concatenate([labels[[0, -1]].ravel(), labels[:, [0, -1]].ravel(),
                                           labels[:, :, [0, -1]].ravel()]))
        inside = ~np.isin(labels, border[border > 0])
        values = (BAND + ndimage.distance_transform_edt(far)) * spacing * np.where(inside, -1.0, 1.0)
        band = np.nonzero(~far)
        points = origin + spacing * np.stack(band, axis=1)
        values[band] = _exact(mesh, tree, points)
        return cls(origin, float(spacing), values.astype(np.float32))

    def _grid_coords(self, points: np.ndarray) -> np.ndarray:
        return ((np.asarray(points, dtype=np.float64) - self.origin) / self.spacing).T

    def distance(self, points: np.ndarray) -> np.ndarray:
        """Trilinear signed distance (m) at points (N, 3); points off the grid get the border's value."""
        return ndimage.map_coordinates(self.values, self._grid_coords(points), order=1, mode="nearest")

    @cached_property
    def _gradient(self) -> list[np.ndarray]:
        return np.gradient(self.values, self.spacing)

    def gradient(self, points: np.ndarray) -> np.ndarray:
        """Unit outward normals (N, 3) at points: trilinear central differences of the grid."""
        coords = self._grid_coords(points)
        g = np.stack([ndimage.map_coordinates(c, coords, order=1, mode="nearest") for c in self._gradient], 1)
        return g / np.maximum(np.linalg.norm(g, axis=1, keepdims=True), 1e-12)
