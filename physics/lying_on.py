"""isLyingOn from geometry: the body segment hull each placed pattern mostly lies on.

Each triangle of a placed pattern faces the body zone nearest to its centroid (the zone of the
nearest body vertex: see ``ZONES``; the body's landmarks split the trunk into torso, hips and neck).
A pattern's hull follows from its area shares; seams then settle what geometry alone cannot:

- a pattern mostly on the head (a hood) is not a collar: it takes the hull of the patterns it is
  sewn to (the torso);
- a band on the hips (lower than ``BAND_HEIGHT``) sewn to a bodice is a dress's, jumpsuit's or
  top's waistband: torso; a band or hip pattern not sewn to a bodice (a skirt's or trousers'
  waistband, a mini skirt) lies on bothLegs, so that it does not turn a skirt into a dress;
- a one-leg pattern sewn to a larger bothLegs pattern (a godet) lies on bothLegs as well.

Lengths are in metres.
"""

from __future__ import annotations

from collections import defaultdict

import numpy as np
from scipy.spatial import cKDTree
from scipy.spatial.transform import Rotation

from kb.pattern import GarmentFile, Stitch
from physics.feature_points import landmark_heights
from physics.meshing import mesh_panel

ZONES = ("torso", "neck", "head", "left_arm", "right_arm", "left_hip", "right_hip", "left_leg",
         "right_leg")
"""Body zones: the trunk above the waist, neck, head, arms, the hips (waist to crotch, by side), legs."""
BOTH_LEGS_SHARE = 0.2
"""A pattern whose smaller side has at least this share of its lower-body area spans both legs."""
TORSO_AND_LEGS_SHARE = 0.3
"""A pattern with at least this share of its area on the torso and below the crotch covers both."""
CHEST_MARGIN = 0.02
"""How far (m) above the nipples an upper pattern reaches at least."""
BAND_HEIGHT = 0.3
"""A pattern on the hips lower than this (m) and sewn to a bodice is the bodice's waistband."""


def vertex_zones(body) -> np.ndarray:
    """The zone (index into ``ZONES``) of every body vertex, from its segments and landmarks."""
    v, fp = body.vertices, body.feature_points
    crotch = landmark_heights(body.vertices, body.faces, body.segments)["crotch"]
    waist = fp["waistGirthPoint"][1]
    neck = np.mean([fp[k][1] for k in ("neckFront", "neckBack", "leftNeck", "rightNeck")])
    zones = np.zeros(len(v), dtype=np.int64)
    lower = np.concatenate([body.segments[k] for k in ("body", "left_leg", "right_leg")])
    hips = lower[(v[lower, 1] < waist) & (v[lower, 1] >= crotch)]
    zones[body.segments["left_leg"]] = 7
    zones[body.segments["right_leg"]] = 8
    zones[hips] = np.where(v[hips, 0] >= 0.0, 5, 6)
    trunk = body.segments["body"]
    zones[trunk[v[trunk, 1] >= neck]] = 1
    zones[body.segments["head"]] = 2
    zones[body.segments["left_arm"]] = 3
    zones[body.segments["right_arm"]] = 4
    return zones


def upper_chest(body) -> float:
    """Height (m) just above the nipples: upper patterns (bodices) reach above it, skirts do not."""
    fp = body.feature_points
    return float((fp["leftNipple"][1] + fp["rightNipple"][1]) / 2 + CHEST_MARGIN)


def zone_shares(points: np.ndarray, faces: np.ndarray, tree: cKDTree, zones: np.ndarray) -> np.ndarray:
    """Area share (summing to 1) of a triangle mesh per zone, by each centroid's nearest body vertex."""
    a, b, c = (points[faces[:, k]] for k in range(3))
    area = _triangle_areas(points, faces)
    zone = zones[tree.query((a + b + c) / 3.0)[1]]
    shares = np.bincount(zone, weights=area, minlength=len(ZONES))
    return shares / max(shares.sum(), 1e-12)


def hull_from_shares(s: np.ndarray, upper: bool) -> str:
    """The hull name (or ``head``) that a pattern with zone area shares ``s`` mostly lies on.

    The hips count with the torso for an ``upper`` pattern (one reaching the shoulders: a shirt's
    hem) and with the legs for one that does not (a skirt, trousers); ``hips`` is returned for a
    lower pattern mostly on the hips of both sides (a band), which its seams settle.
    """
    torso, neck, head, larm, rarm, lhip, rhip, lleg, rleg = s
    legs, hips = lleg + rleg, lhip + rhip
    if upper and torso >= TORSO_AND_LEGS_SHARE and legs >= TORSO_AND_LEGS_SHARE:
        return "torsoAndLegs"
    left, right = (lleg, rleg) if upper else (lleg + lhip, rleg + rhip)
    both = min(left, right) >= BOTH_LEGS_SHARE * (left + right)
    best = int(np.argmax([torso + hips if upper else torso, neck + head, larm, rarm, left + right]))
    if best == 1:
        return "neck" if neck >= head else "head"
    if best in (2, 3):
        return ("leftArm", "rightArm")[best - 2]
    if best == 4:
        if not upper and legs < hips and both:
            return "hips"
        if both:
            return "bothLegs"
        return "leftLeg" if left >= right else "rightLeg"
    return "torso"


def lying_on(placed: dict[str, np.ndarray], faces: dict[str, np.ndarray], body,
             stitches: list[Stitch] | None = None) -> dict[str, str]:
    """The hull each placed pattern mostly lies on.

    ``placed[panel]`` are the pattern's 3D vertices (metres) and ``faces[panel]`` its triangles;
    ``stitches`` (optional) lets seams settle hoods and waistbands (see the module docstring).
    """
    tree, zones = cKDTree(body.vertices), vertex_zones(body)
    top = upper_chest(body)
    hull = {p: hull_from_shares(zone_shares(placed[p], faces[p], tree, zones), placed[p][:, 1].max() >= top)
            for p in placed}
    area = {p: _area(placed[p], faces[p]) for p in placed}
    return settle_by_seams(hull, placed, area, stitches or [])


def settle_by_seams(hull: dict[str, str], placed: dict[str, np.ndarray], area: dict[str, float],
                    stitches: list[Stitch]) -> dict[str, str]:
    """Hoods, bands on the hips and skirt inserts settled from the seams (see the module docstring)."""
    hull = dict(hull)
    partners = defaultdict(set)
    for st in stitches:
        if st.a[0] != st.b[0] and st.a[0] in hull and st.b[0] in hull:
            partners[st.a[0]].add(st.b[0])
            partners[st.b[0]].add(st.a[0])
    for p in [p for p, h in hull.items() if h == "head"]:
        sewn = [q for q in partners[p] if hull[q] != "head"]
        hull[p] = hull[max(sewn, key=area.get)] if sewn else "torso"
    hips = {p for p, h in hull.items()
            if h == "hips" or (h == "bothLegs" and np.ptp(placed[p][:, 1]) < BAND_HEIGHT)}
    for group in _groups(hips, partners):
        upper = any(hull[q] in ("torso", "torsoAndLegs") for p in group for q in partners[p])
        for p in group:
            band = np.ptp(placed[p][:, 1]) < BAND_HEIGHT
            hull[p] = "torso" if upper and band else "bothLegs"
    changed = True
    while changed:  # inserts take the hull of the larger lower pattern they are sewn into
        changed = False
        for p, h in hull.items():
            if h in ("leftLeg", "rightLeg") and any(hull[q] == "bothLegs" and area[q] > area[p]
                                                    and q not in hips for q in partners[p]):
                hull[p], changed = "bothLegs", True
    return hull


def _groups(members: set[str], partners: dict[str, set]) -> list[set[str]]:
    """Connected groups of ``members`` through seams."""
    seen, groups = set(), []
    for start in members:
        if start in seen:
            continue
        group, todo = set(), [start]
        while todo:
            p = todo.pop()
            if p not in group:
                group.add(p)
                todo.extend(q for q in partners[p] if q in members)
        seen |= group
        groups.append(group)
    return groups


def _triangle_areas(points: np.ndarray, faces: np.ndarray) -> np.ndarray:
    p = np.pad(points, ((0, 0), (0, 3 - points.shape[1])))
    a, b, c = (p[faces[:, k]] for k in range(3))
    return 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)


def _area(points: np.ndarray, faces: np.ndarray) -> float:
    return float(_triangle_areas(points, faces).sum())


def garmentcode_lying_on(gf: GarmentFile, body, edge_length: float = 0.03) -> dict[str, str]:
    """isLyingOn of a GarmentCode file's panels from their own 3D placement (``Panel.to_world``).

    GarmentCode's flat arrangement keeps panels well off the body, so each panel faces the body
    along its own normal: body vertices are projected into the panel plane and each triangle takes
    the zone of the nearest projected vertex.
    """
    zones, top = vertex_zones(body), upper_chest(body)
    hull, area, placed = {}, {}, {}
    for name, panel in gf.panels.items():
        mesh = mesh_panel(panel, edge_length)
        placed[name] = panel.to_world(mesh.vertices2d)
        area[name] = _area(placed[name], mesh.faces)
        rot = Rotation.from_euler("XYZ", panel.rotation, degrees=True)
        flat = rot.inv().apply(body.vertices - panel.translation)[:, :2]
        shares = zone_shares(mesh.vertices2d, mesh.faces, cKDTree(flat), zones)
        hull[name] = hull_from_shares(shares, placed[name][:, 1].max() >= top)
    return settle_by_seams(hull, placed, area, gf.stitches)
