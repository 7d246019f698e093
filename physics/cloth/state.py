"""The per-step cloth state: positions, velocities and the positions at the start of the substep.

Units: metres and metres per second. Arrays are Taichi ndarrays of ``vec3``.
"""

from __future__ import annotations

import numpy as np
import taichi as ti

from physics.cloth.model import ClothModel


class ClothState:
    """Positions ``x``, velocities ``v`` and previous positions ``x_prev`` of a model's vertices."""

    def __init__(self, model: ClothModel, positions: np.ndarray | None = None,
                 velocities: np.ndarray | None = None):
        n = model.n
        self.x = ti.Vector.ndarray(3, ti.f32, shape=n)
        self.v = ti.Vector.ndarray(3, ti.f32, shape=n)
        self.x_prev = ti.Vector.ndarray(3, ti.f32, shape=n)
        x = model.vertices if positions is None else np.asarray(positions)
        self.x.from_numpy(x.astype(np.float32))
        self.x_prev.from_numpy(x.astype(np.float32))
        self.v.from_numpy(np.zeros((n, 3), np.float32) if velocities is None else np.asarray(velocities, np.float32))

    def positions(self) -> np.ndarray:
        """(n, 3) positions, metres."""
        return self.x.to_numpy().astype(np.float64)

    def velocities(self) -> np.ndarray:
        """(n, 3) velocities, m/s."""
        return self.v.to_numpy().astype(np.float64)
