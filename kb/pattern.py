"""Sewing patterns as data: panels (cloth patterns) with curved outline edges, stitches, anchors.

All lengths are in metres; 2D pattern coordinates are the panel's own frame (GarmentCode's, scaled).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

CURVATURES = ("straight", "quadratic", "cubic", "circle")


@dataclass(frozen=True)
class Curvature:
    """How an edge bends between its endpoints.

    ``quadratic``/``cubic``: control points relative to the edge (GarmentCode's ``relative`` coords:
    x along the edge, y across it to the left, both as fractions of the edge length).
    ``circle``: ``(radius_m, large_arc, right)`` as in GarmentCode (SVG arc flags).
    """

    kind: str = "straight"
    params: tuple = ()


@dataclass(frozen=True)
class Edge:
    """One outline edge from vertex ``start`` to vertex ``end``."""

    start: int
    end: int
    curvature: Curvature = Curvature()
    label: str | None = None

    def control_points(self, vertices: np.ndarray) -> np.ndarray:
        """Bezier control polygon (2, 3 or 4 points, metres) or, for a circle, (start, mid, end)."""
        a, b = vertices[self.start], vertices[self.end]
        d = b - a
        perp = np.array([-d[1], d[0]])
        kind, params = self.curvature.kind, self.curvature.params
        if kind in ("quadratic", "cubic"):
            inner = [a + x * d + y * perp for x, y in params]
            return np.array([a, *inner, b])
        if kind == "circle":
            radius, large_arc, right = params
            chord = float(np.linalg.norm(d))
            centre = np.sqrt(max(radius * radius - chord * chord / 4.0, 0.0))
            height = (radius + centre) if large_arc else (radius - centre)
            height = -height if right else height
            return np.array([a, a + 0.5 * d + (height / chord) * perp, b])
        return np.array([a, b])

    def points(self, vertices: np.ndarray, n: int) -> np.ndarray:
        """``n + 1`` points along the edge (start and end included), evenly spaced in parameter."""
        t = np.linspace(0.0, 1.0, n + 1)[:, None]
        c = self.control_points(vertices)
        kind = self.curvature.kind
        if kind == "circle":
            return _arc_points(c[0], c[1], c[2], t[:, 0])
        if kind == "quadratic":
            return (1 - t) ** 2 * c[0] + 2 * (1 - t) * t * c[1] + t**2 * c[2]
        if kind == "cubic":
            return ((1 - t) ** 3 * c[0] + 3 * (1 - t) ** 2 * t * c[1]
                    + 3 * (1 - t) * t**2 * c[2] + t**3 * c[3])
        return (1 - t) * c[0] + t * c[1]

    def length(self, vertices: np.ndarray, n: int = 64) -> float:
        """Arc length in metres."""
        p = self.points(vertices, n)
        return float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum())


def _arc_points(a: np.ndarray, m: np.ndarray, b: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Points on the circular arc from ``a`` through ``m`` to ``b``, at parameters ``t`` in [0, 1]."""
    ax, ay = a
    mx, my = m
    bx, by = b
    den = 2.0 * (ax * (my - by) + mx * (by - ay) + bx * (ay - my))
    if abs(den) < 1e-15:
        return (1 - t)[:, None] * a + t[:, None] * b
    sa, sm, sb = ax * ax + ay * ay, mx * mx + my * my, bx * bx + by * by
    centre = np.array([(sa * (my - by) + sm * (by - ay) + sb * (ay - my)) / den,
                       (sa * (bx - mx) + sm * (ax - bx) + sb * (mx - ax)) / den])
    r = np.linalg.norm(a - centre)
    ang = [np.arctan2(*(p - centre)[::-1]) for p in (a, m, b)]
    sweep = (ang[2] - ang[0]) % (2 * np.pi)
    if (ang[1] - ang[0]) % (2 * np.pi) > sweep:  # the mid point is on the other way round
        sweep -= 2 * np.pi
    theta = ang[0] + t * sweep
    return centre + r * np.stack([np.cos(theta), np.sin(theta)], axis=1)


@dataclass(frozen=True)
class Anchor:
    """The paper's anchor: a feature point's 2D position on the pattern and an up-vector.

    ``position`` is in metres in the panel frame; ``up`` is a unit 2D vector pointing along the
    principal axis of ``segment`` (a body segment hull name, e.g. ``torso``).
    """

    feature_point: str
    position: tuple[float, float]
    up: tuple[float, float]
    segment: str


@dataclass
class Panel:
    """A cloth pattern: a closed outline of edges, with GarmentCode's 3D placement.

    ``translation`` is in metres; ``rotation`` is intrinsic XYZ Euler angles in degrees.
    """

    name: str
    vertices: np.ndarray
    edges: list[Edge]
    translation: np.ndarray = field(default_factory=lambda: np.zeros(3))
    rotation: np.ndarray = field(default_factory=lambda: np.zeros(3))
    label: str | None = None
    anchor: Anchor | None = None

    def outline(self, spacing: float = 0.01) -> np.ndarray:
        """The closed outline as a polyline (last point omitted), about ``spacing`` metres apart."""
        parts = []
        for e in self.edges:
            n = max(1, int(np.ceil(e.length(self.vertices) / spacing)))
            parts.append(e.points(self.vertices, n)[:-1])
        return np.concatenate(parts)

    def to_world(self, points: np.ndarray) -> np.ndarray:
        """Panel-frame 2D points to 3D world points (metres) through the panel's placement."""
        p = np.column_stack([points, np.zeros(len(points))])
        return p @ euler_xyz(self.rotation).T + self.translation


def euler_xyz(degrees: np.ndarray) -> np.ndarray:
    """Rotation matrix of intrinsic XYZ Euler angles in degrees (GarmentCode's panel rotation)."""
    x, y, z = np.radians(degrees)
    rx = np.array([[1, 0, 0], [0, np.cos(x), -np.sin(x)], [0, np.sin(x), np.cos(x)]])
    ry = np.array([[np.cos(y), 0, np.sin(y)], [0, 1, 0], [-np.sin(y), 0, np.cos(y)]])
    rz = np.array([[np.cos(z), -np.sin(z), 0], [np.sin(z), np.cos(z), 0], [0, 0, 1]])
    return rx @ ry @ rz


@dataclass(frozen=True)
class Stitch:
    """A seam: edge ``a`` of one panel sewn to edge ``b`` of another, each ``(panel, edge index)``."""

    a: tuple[str, int]
    b: tuple[str, int]
    right_wrong: bool = False


@dataclass
class Garment:
    """A set of panels sewn together (a connected component of the stitch graph)."""

    name: str
    panels: list[str]
    type: str | None = None


@dataclass
class GarmentFile:
    """What one garment file holds: panels, stitches, and the garments they form."""

    path: str
    source: str
    panels: dict[str, Panel]
    stitches: list[Stitch]
    garments: list[Garment]
