"""Body segment hulls (the paper's bsh): a convex cylinder around each body segment.

As the paper builds them: the segment's principal axis (PCA of its vertices), the segment's points
projected along it onto the normal plane, and the 2D convex hull of those, swept along the axis.
Beyond the paper, each hull also keeps its cross-section ``profile``: the convex hull of the points
near each height, and of the body attached there (the pelvis, at the top of a leg), so
that a pattern can be wrapped close round an ankle and not at the thigh's width.
Coordinates on a hull are cylindrical: ``t`` along the axis from its lower end (m), ``angle`` in the
normal plane (rad, 0 toward the body's front, pi/2 toward ``basis[1]``) and ``r`` from the axis (m).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull, cKDTree

from kb.anatomy import FEATURE_POINTS_ON_SEGMENT
from physics.body import Body


SLAB = 0.02
"""Spacing (m) of the cross-sections of a hull's ``profile`` along its axis."""
SLAB_REACH = 0.03
"""Each cross-section is the convex hull of the segment's points within this (m) of its height."""
PROFILE_ANGLES = 180
"""Directions sampled round each cross-section, evenly from angle 0 (the front)."""
ATTACHED = 0.05
"""Body points of other segments within this (m) of a segment, and within its hull, count in its profile."""
_CORE = 0.01
"""Radius (m) of a disc round the axis that every cross-section contains, so that it encloses the axis."""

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
    profile: np.ndarray
    """(T, PROFILE_ANGLES) radii (m) of the cross-sections at t = 0, SLAB, 2 SLAB, ... in the directions
    ``2 pi j / PROFILE_ANGLES``; each is within the hull's ``radius``. Every hull has one, as a property of its
    segment; pre-positioning fits rings to the legs' only (``physics.rings.LEGS``)."""

    def radius(self, angle: np.ndarray) -> np.ndarray:
        """Distance (m) from the axis to the hull boundary in each direction ``angle`` (rad)."""
        return polygon_radius(self.polygon, angle)

    def to_cylindrical(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(t, angle, r) of points (N, 3): metres along the axis, radians, metres from the axis."""
        rel = np.asarray(points, dtype=np.float64) - self.origin
        u, v = rel @ self.basis[0], rel @ self.basis[1]
        return rel @ self.axis, np.arctan2(v, u), np.hypot(u, v)

    def surface_point(self, t: np.ndarray, angle: np.ndarray, offset: float = 0.0) -> np.ndarray:
        """The hull surface point at (t, angle), moved ``offset`` metres further out radially."""
        return self.point(t, angle, self.radius(angle) + offset)

    def point(self, t: np.ndarray, angle: np.ndarray, r: np.ndarray) -> np.ndarray:
        """World points (..., 3) at cylindrical coordinates (t, angle, r): metres, radians, metres."""
        t, angle, r = (np.asarray(v, dtype=np.float64) for v in (t, angle, r))
        radial = np.cos(angle)[..., None] * self.basis[0] + np.sin(angle)[..., None] * self.basis[1]
        return self.origin + t[..., None] * self.axis + r[..., None] * radial

    def project(self, points: np.ndarray) -> np.ndarray:
        """Points (N, 3) moved radially onto the hull's side, ``t`` clamped to the hull's extent."""
        t, angle, _ = self.to_cylindrical(points)
        return self.surface_point(np.clip(t, 0.0, self.length), angle)


def polygon_radius(polygon: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Distance (m) from the origin to the boundary of a convex CCW ``polygon`` (K, 2) that contains
    it, in each direction ``angle`` (rad)."""
    angle = np.asarray(angle, dtype=np.float64)
    d = np.stack([np.cos(angle), np.sin(angle)], axis=-1)
    edge = np.roll(polygon, -1, axis=0) - polygon
    normal = np.stack([edge[:, 1], -edge[:, 0]], axis=1)  # outward for a CCW polygon
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    support = np.einsum("kj,kj->k", normal, polygon)  # > 0: the origin is inside
    facing = d @ normal.T
    with np.errstate(divide="ignore"):
        hits = np.where(facing > 1e-12, support / facing, np.inf)
    return hits.min(axis=-1)


def _profile(t: np.ndarray, flat: np.ndarray, length: float) -> np.ndarray:
    """Cross-section radii (see ``SegmentHull.profile``) of points at heights ``t`` (N,) with normal-plane
    coordinates ``flat`` (N, 2)."""
    angle = 2 * np.pi * np.arange(PROFILE_ANGLES) / PROFILE_ANGLES
    core = _CORE * np.column_stack([np.cos(angle[::15]), np.sin(angle[::15])])
    rows = []
    for height in np.arange(0.0, length + SLAB, SLAB):
        near = np.vstack([flat[np.abs(t - height) <= SLAB_REACH], core])
        rows.append(polygon_radius(near[ConvexHull(near).vertices], angle))
    return np.array(rows)


def hull_of(name: str, points: np.ndarray, direction: np.ndarray, body: np.ndarray | None = None) -> SegmentHull:
    """The hull of points (N, 3) around the principal axis closest to ``direction`` (oriented along it).
    The cross-sections of its ``profile`` also enclose the points of ``body`` (M, 3; the whole body's
    vertices) that lie within the hull and within ``ATTACHED`` of the segment: where a leg joins the
    pelvis, the leg's cross-section takes in the hip."""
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
    bottom, length = float(t.min()), float(np.ptp(t))
    if body is not None:
        bt, bflat = (body - centre) @ axis, (body - centre) @ basis.T
        within = (bt >= bottom) & (bt <= bottom + length)
        within &= np.linalg.norm(bflat, axis=1) <= polygon_radius(polygon, np.arctan2(bflat[:, 1], bflat[:, 0]))
        near = np.isfinite(cKDTree(points).query(body[within], distance_upper_bound=ATTACHED)[0])
        t, flat = np.concatenate([t, bt[within][near]]), np.vstack([flat, bflat[within][near]])
    return SegmentHull(name, centre + bottom * axis, axis, length, basis, polygon,
                       _profile(t - bottom, flat, length))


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
        hulls[name] = hull_of(name, body.vertices[ids], direction, body.vertices)
    return hulls


def projected_feature_points(body: Body, hulls: dict[str, SegmentHull]) -> dict[tuple[str, str], np.ndarray]:
    """(feature point, hull) -> the point's projection onto that hull's surface, for Table 1's pairs."""
    return {
        (point, hull): hulls[hull].project(body.feature_points[point][None])[0]
        for hull, points in FEATURE_POINTS_ON_SEGMENT.items() for point in points
    }
