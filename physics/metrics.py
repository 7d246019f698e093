"""Drape quality per frame: kinetic energy, body penetration, seam gaps, NaN, edges through the body.

Penetration follows HOOD: a vertex whose signed distance to the body is below 1 mm counts.
Edges through the body follow GarmentCode's failure test: both endpoints outside but the edge
dipping inside, found with the SDF along the edge and confirmed by an exact ray test on the mesh.
Units: metres in, millimetres for the seam gap, joules for energy.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
import trimesh

from physics.cloth import ClothModel, ClothState
from physics.sdf import SDF


def kinetic_energy(velocities: np.ndarray, masses: np.ndarray) -> float:
    """Total kinetic energy, J (velocities m/s, masses kg)."""
    return float(0.5 * np.sum(masses * np.einsum("ij,ij->i", velocities, velocities)))


def penetration_percent(positions: np.ndarray, sdf: SDF, threshold: float = 1e-3) -> float:
    """Percentage of vertices whose signed distance to the body is below ``threshold`` metres."""
    return float(100.0 * np.mean(sdf.distance(positions) < threshold))


def seam_gap_p95(positions: np.ndarray, seam_pairs: np.ndarray) -> float:
    """95th percentile of the distances between sewn vertices, mm (0 without seams)."""
    if len(seam_pairs) == 0:
        return 0.0
    gaps = np.linalg.norm(positions[seam_pairs[:, 0]] - positions[seam_pairs[:, 1]], axis=1)
    return float(1000.0 * np.percentile(gaps, 95))


def has_nan(positions: np.ndarray) -> bool:
    """Whether any coordinate is NaN or infinite."""
    return not bool(np.isfinite(positions).all())


def body_piercing_edges(positions: np.ndarray, edges: np.ndarray, sdf: SDF,
                        body_mesh: trimesh.Trimesh | None = None, samples: int = 8) -> np.ndarray:
    """Indices of the cloth edges with both endpoints outside the body that pass through it: the
    SDF at ``samples`` interior points finds the suspects, an exact ray test on ``body_mesh`` (if
    given) confirms them."""
    a, b = positions[edges[:, 0]], positions[edges[:, 1]]
    outside = (sdf.distance(a) > 0) & (sdf.distance(b) > 0)
    t = np.linspace(0.0, 1.0, samples + 2)[1:-1]
    inner = a[:, None, :] + t[None, :, None] * (b - a)[:, None, :]
    dips = sdf.distance(inner.reshape(-1, 3)).reshape(len(edges), samples).min(axis=1) < 0
    suspects = np.flatnonzero(outside & dips)
    if body_mesh is None or len(suspects) == 0:
        return suspects
    d = b[suspects] - a[suspects]
    length = np.linalg.norm(d, axis=1)
    locations, ray, _ = body_mesh.ray.intersects_location(a[suspects], d / length[:, None])
    hit = np.linalg.norm(locations - a[suspects][ray], axis=1) <= length[ray]
    return suspects[np.unique(ray[hit])]


def edges_through_body(positions: np.ndarray, edges: np.ndarray, sdf: SDF,
                       body_mesh: trimesh.Trimesh | None = None, samples: int = 8) -> int:
    """How many cloth edges pass through the body (``body_piercing_edges``)."""
    return len(body_piercing_edges(positions, edges, sdf, body_mesh, samples))


@dataclass
class FrameMetrics:
    """One frame's drape quality (units in the field names)."""

    kinetic_energy_j: float
    penetrating_percent: float
    seam_gap_p95_mm: float
    nan: bool
    edges_through_body: int

    def as_dict(self) -> dict:
        return asdict(self)


def measure(model: ClothModel, state: ClothState, body_mesh: trimesh.Trimesh | None = None) -> FrameMetrics:
    """All metrics of ``state`` against the model's body SDF (and ``body_mesh`` for the ray test)."""
    x = state.positions()
    if has_nan(x):
        return FrameMetrics(float("nan"), float("nan"), float("nan"), True, -1)
    return FrameMetrics(kinetic_energy(state.velocities(), model.mass), penetration_percent(x, model.sdf),
                        seam_gap_p95(x, model.seam_pairs), False,
                        edges_through_body(x, model.edges, model.sdf, body_mesh))
