"""Body segment hulls (the paper's bsh): a convex cylinder around each body segment.

As the paper builds them: the segment's principal axis (PCA of its vertices), the segment's points
projected along it onto the normal plane, and the 2D convex hull of those, swept along the axis.
Coordinates on a hull are cylindrical: ``t`` along the axis from its lower end (m), ``angle`` in the
normal plane (rad, 0 toward the body's front, pi/2 toward ``basis[1]``) and ``r`` from the axis (m).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull

from kb.anatomy import FEATURE_POINTS_ON_SEGMENT
from physics.body import Body


_UP = np.array([0.0, 1.0, 0.0])
_FRONT = np.array([0.0, 0.0, 1.0])


@dataclass
class SegmentHull:
    """A convex cylinder: ``polygon`` (K, 2, CCW, metres, in ``basis`` coordinates) swept from
    ``origin`` along the unit ``axis`` for ``length`` metres. ``basis[0]`` points to the body's front,
    ``basis[1] = axis x basis[0]``."""

    name: str
    origin: np.ndarray
    axis: np.ndarray
    length: float
    basis: np.ndarray
    polygon: np.ndarray

    def radius(self, angle: np.ndarray) -> np.ndarray:
        """Distance (m) from the axis to the hull boundary in each direction ``angle`` (rad)."""
        angle = np.asarray(angle, dtype=np.float64)
        d = np.stack([np.cos(angle), np.sin(angle)], axis=-1)
        edge = np.roll(self.polygon, -1, axis=0) - self.polygon
        normal = np.stack([edge[:, 1], -edge[:, 0]], axis=1)  # outward for a CCW polygon
        normal /= np.linalg.norm(normal, axis=1, keepdims=True)
        support = np.einsum("kj,kj->k", normal, self.polygon)  # > 0: the axis is inside
        facing = d @ normal.T
        with np.errstate(divide="ignore"):
            hits = np.where(facing > 1e-12, support / facing, np.inf)
        return hits.min(axis=-1)

    def to_cylindrical(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(t, angle, r) of points (N, 3): metres along the axis, radians, metres from the axis."""
        rel = np.asarray(points, dtype=np.float64) - self.origin
        u, v = rel @ self.basis[0], rel @ self.basis[1]
        return rel @ self.axis, np.arctan2(v, u), np.hypot(u, v)

    def surface_point(self, t: np.ndarray, angle: np.ndarray, offset: float = 0.0) -> np.ndarray:
        """The hull surface point at (t, angle), moved ``offset`` metres further out radially."""
        t, angle = np.asarray(t, dtype=np.float64), np.asarray(angle, dtype=np.float64)
        r = self.radius(angle) + offset
        radial = np.cos(angle)[..., None] * self.basis[0] + np.sin(angle)[..., None] * self.basis[1]
        return self.origin + t[..., None] * self.axis + r[..., None] * radial

    def project(self, points: np.ndarray) -> np.ndarray:
        """Points (N, 3) moved radially onto the hull's side, ``t`` clamped to the hull's extent."""
        t, angle, _ = self.to_cylindrical(points)
        return self.surface_point(np.clip(t, 0.0, self.length), angle)


def hull_of(name: str, points: np.ndarray, direction: np.ndarray) -> SegmentHull:
    """The hull of points (N, 3) around the principal axis closest to ``direction`` (oriented along it)."""
    centre = points.mean(axis=0)
    _, _, components = np.linalg.svd(points - centre, full_matrices=False)
    axis = components[np.argmax(np.abs(components @ direction))]
    axis = axis if axis @ direction > 0 else -axis
    front = _FRONT - (_FRONT @ axis) * axis
    front /= np.linalg.norm(front)
    basis = np.stack([front, np.cross(axis, front)])
    t = (points - centre) @ axis
    flat = (points - centre) @ basis.T
    polygon = flat[ConvexHull(flat).vertices]  # scipy orders 2D hull vertices counter-clockwise
    return SegmentHull(name, centre + t.min() * axis, axis, float(np.ptp(t)), basis, polygon)


def segment_points(body: Body) -> dict[str, np.ndarray]:
    """Vertex ids of each hull's segment.

    neck: the body between the neck base (the neck feature points' mean height) and the chin;
    torso: the body below the neck base (arms and legs are parts of their own); bothLegs: the legs
    and the body below the waist point; torsoAndLegs: torso and legs.
    """
    y = body.vertices[:, 1]
    s = body.segments
    trunk = np.setdiff1d(s["body"], s["head"])
    neck_base = np.mean([body.feature_points[p][1] for p in FEATURE_POINTS_ON_SEGMENT["neck"]])
    torso = trunk[y[trunk] < neck_base]
    legs = np.concatenate([s["left_leg"], s["right_leg"]])
    pelvis = trunk[y[trunk] < body.feature_points["waistGirthPoint"][1]]
    return {
        "neck": trunk[y[trunk] >= neck_base],
        "leftArm": s["left_arm"],
        "rightArm": s["right_arm"],
        "torso": torso,
        "leftLeg": s["left_leg"],
        "rightLeg": s["right_leg"],
        "bothLegs": np.concatenate([legs, pelvis]),
        "torsoAndLegs": np.concatenate([torso, legs]),
    }


def segment_hulls(body: Body) -> dict[str, SegmentHull]:
    """All 8 hulls of a body. Axes point up; an arm's axis points from the wrist to the shoulder."""
    hulls = {}
    for name, ids in segment_points(body).items():
        direction = _UP
        if name in ("leftArm", "rightArm"):
            shoulder = body.feature_points["leftUpperArm" if name == "leftArm" else "rightUpperArm"]
            direction = shoulder - body.vertices[ids].mean(axis=0)
            direction /= np.linalg.norm(direction)
        hulls[name] = hull_of(name, body.vertices[ids], direction)
    return hulls


def projected_feature_points(body: Body, hulls: dict[str, SegmentHull]) -> dict[tuple[str, str], np.ndarray]:
    """(feature point, hull) -> the point's projection onto that hull's surface, for Table 1's pairs."""
    return {
        (point, hull): hulls[hull].project(body.feature_points[point][None])[0]
        for hull, points in FEATURE_POINTS_ON_SEGMENT.items() for point in points
    }
