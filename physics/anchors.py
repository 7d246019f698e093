"""Anchors from GarmentCode's 3D placement: one anchored pattern per hull a garment covers.

GarmentCode files carry no anchors but place each panel around the GarmentCode mean body
(``Panel.to_world``). For each hull, the pattern lying on it that comes closest to one of the
hull's Table-1 feature points, among the patterns whose +z side faces away from the hull axis (an
anchored pattern is wrapped with +z out; GarmentCode places back patterns seen from the inside) and
among those that face the point (+z within 60 degrees of the point's direction from the axis), gets
that point as its anchor: the point projected onto the panel plane, in the panel's 2D frame
(metres), and the hull axis in that frame as the up-vector.
"""

from __future__ import annotations

import numpy as np
from shapely.geometry import Point, Polygon

from kb.anatomy import FEATURE_POINTS_ON_SEGMENT
from kb.pattern import Anchor, GarmentFile, euler_xyz
from physics.body import Body
from physics.hull import SegmentHull
from physics.placement import outer_sense

FACING = 0.5
"""Least cosine between a panel's outer normal and a feature point's direction from the hull axis."""


def derive_anchors(gf: GarmentFile, body: Body, hulls: dict[str, SegmentHull],
                   lying: dict[str, str]) -> dict[str, Anchor]:
    """Panel -> anchor, one per hull in ``lying`` (panel -> hull it lies on; other values such as
    ``head`` are ignored). The chosen (panel, feature point) pair is, among outward patterns and
    then facing pairs if any, the one with the smallest 3D distance from the point to the placed
    panel: its distance to the panel plane combined with how far its projection falls outside the
    outline."""
    anchors = {}
    for hull in sorted(set(lying.values()) & set(FEATURE_POINTS_ON_SEGMENT)):
        axis, origin = hulls[hull].axis, hulls[hull].origin
        candidates = []
        for name in (p for p, h in lying.items() if h == hull):
            panel = gf.panels[name]
            inward = outer_sense(panel, hulls[hull]) < 0
            rotation = euler_xyz(panel.rotation)
            outline = Polygon(panel.outline())
            for point in FEATURE_POINTS_ON_SEGMENT[hull]:
                world = body.feature_points[point]
                radial = (world - origin) - ((world - origin) @ axis) * axis
                facing = rotation[:, 2] @ radial >= FACING * np.linalg.norm(radial)
                local = rotation.T @ (world - panel.translation)
                flat = Point(local[:2])
                outside = 0.0 if outline.covers(flat) else outline.exterior.distance(flat)
                candidates.append((inward, not facing, float(np.hypot(local[2], outside)), name, point, local[:2],
                                   rotation))
        *_, name, point, position, rotation = min(candidates, key=lambda c: c[:3])
        up = (rotation.T @ axis)[:2]
        anchors[name] = Anchor(point, (float(position[0]), float(position[1])),
                               tuple(float(c) for c in up / np.linalg.norm(up)), hull)
    return anchors
