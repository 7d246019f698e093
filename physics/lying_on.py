"""isLyingOn from geometry: the body segment hull each placed pattern mostly lies on.

Each triangle of a placed pattern faces the body zone of the body vertex nearest to its centroid
(``ZONES``): the trunk (legs included), the neck, the head or an arm. A pattern facing the trunk
is then told apart by how it hangs from the patterns it is sewn to (``q`` hangs from ``p`` when
``q``'s middle is below ``p``'s lowest point), as a garment maker reads a pattern:

- a top's pattern (a bodice) reaches above the underbust line (halfway from the waist to the
  bust; a bottom is worn from the waist down) and hangs from no pattern ending below that line
  (it may hang from a collar): torso, however long it is
  (GarmentCode makes a dress of a top and a skirt, so a long shirt stays a top);
- a top's band hangs from a bodice, nothing hangs from it, and it is lower than ``BAND_HEIGHT``:
  torso. In GarmentCode's flat layout a straight mini skirt sewn to a bodice looks just like such
  a band, so there the panel's ``label`` (``leg`` or ``body``) decides when the file has one;
- every other trunk pattern is a bottom's (a skirt, trousers, their waistbands) and lies on the
  legs; a pattern hanging from a bottom's is a bottom's too, whatever it faces (a wide skirt tier
  may face an arm). Trousers' legs are tubes (two patterns over the same x-range sewn along two seams, reaching
  below the crotch) side by side: the one further to +x is the left leg, and a cuff hung from one
  leg lies on it. A one-sided pattern sewn into a skirt without forming such a tube (a gore, a
  godet) or spanning the body's mid-plane (x = 0) lies on bothLegs; an unsewn one-sided pattern
  (smaller side under ``BOTH_LEGS_SHARE`` of its area) lies on its side's leg;
- a pattern facing the head (a hood) is not a collar: it takes the hull of the largest pattern it
  is sewn to.

Lengths are in metres.
"""

from __future__ import annotations

from collections import Counter, defaultdict

import numpy as np
from scipy.spatial import cKDTree

from kb.pattern import GarmentFile, Stitch, euler_xyz
from physics.meshing import mesh_panel

ZONES = ("trunk", "neck", "head", "leftArm", "rightArm")
"""Body zones: trunk and legs, the neck above the neck base, the head above the chin, the arms."""
BOTH_LEGS_SHARE = 0.2
"""A bottom's pattern with at least this share of its area on each side of x = 0 spans both legs."""
BAND_HEIGHT = 0.3
"""A pattern hung from a bodice, with nothing hung from it and lower than this (m), is its band."""


def vertex_zones(body, neck: float) -> np.ndarray:
    """The zone (index into ``ZONES``) of every body vertex, from its segments and the neck base
    height ``neck`` (m)."""
    zones = np.zeros(len(body.vertices), dtype=np.int64)
    trunk = body.segments["body"]
    zones[trunk[body.vertices[trunk, 1] >= neck]] = 1
    zones[body.segments["head"]] = 2
    zones[body.segments["left_arm"]] = 3
    zones[body.segments["right_arm"]] = 4
    return zones


def facing_zone(points: np.ndarray, faces: np.ndarray, tree: cKDTree, zones: np.ndarray) -> str:
    """The zone (a name of ``ZONES``) facing most of a triangle mesh's area, by each triangle's
    nearest body vertex in ``tree``; neck and head count together against the trunk and arms."""
    centroids = points[faces].mean(axis=1)
    area = np.bincount(zones[tree.query(centroids)[1]], weights=_triangle_areas(points, faces),
                       minlength=len(ZONES))
    trunk, neck, head, left, right = area
    best = int(np.argmax([trunk, neck + head, left, right]))
    return ("trunk", "neck" if neck >= head else "head", "leftArm", "rightArm")[best]


def lying_on(placed: dict[str, np.ndarray], faces: dict[str, np.ndarray], body,
             stitches: list[Stitch] | None = None) -> dict[str, str]:
    """The hull each placed pattern mostly lies on.

    ``placed[panel]`` are the pattern's 3D vertices (metres) and ``faces[panel]`` its triangles;
    ``stitches`` (optional) let seams tell tops, bands, skirts and trousers apart (module docstring).
    """
    heights = body.heights
    tree, zones = cKDTree(body.vertices), vertex_zones(body, heights["neck"])
    facing = {p: facing_zone(placed[p], faces[p], tree, zones) for p in placed}
    return settle_by_seams(facing, placed, faces, heights, stitches or [])


def garmentcode_lying_on(gf: GarmentFile, body, edge_length: float = 0.03) -> dict[str, str]:
    """isLyingOn of a GarmentCode file's panels from their own 3D placement (``Panel.to_world``).

    GarmentCode's flat arrangement keeps panels well off the body, so each panel faces the body
    along its own normal: body vertices are projected into the panel plane and each triangle takes
    the zone of the nearest projected vertex. Panel labels serve only as the band hint (module
    docstring). ``edge_length`` (m) is the meshing resolution.
    """
    heights = body.heights
    zones = vertex_zones(body, heights["neck"])
    facing, placed, faces = {}, {}, {}
    for name, panel in gf.panels.items():
        mesh = mesh_panel(panel, edge_length)
        placed[name], faces[name] = panel.to_world(mesh.vertices2d), mesh.faces
        flat = ((body.vertices - panel.translation) @ euler_xyz(panel.rotation))[:, :2]
        facing[name] = facing_zone(mesh.vertices2d, mesh.faces, cKDTree(flat), zones)
    labels = {name: panel.label for name, panel in gf.panels.items() if panel.label}
    return settle_by_seams(facing, placed, faces, heights, gf.stitches, labels)


def settle_by_seams(facing: dict[str, str], placed: dict[str, np.ndarray], faces: dict[str, np.ndarray],
                    heights: dict[str, float], stitches: list[Stitch],
                    labels: dict[str, str] | None = None) -> dict[str, str]:
    """Hulls from the zones the patterns face and how they hang from each other (module docstring).

    ``heights`` are the body's ``landmark_heights`` (m); ``labels`` (optional) are GarmentCode
    panel labels, used only to tell a band from a mini skirt.
    """
    underbust = (heights["waist"] + heights["bust"]) / 2
    labels = labels or {}
    partners, seams = defaultdict(set), Counter()
    for st in stitches:
        p, q = st.a[0], st.b[0]
        if p != q and p in facing and q in facing:
            partners[p].add(q)
            partners[q].add(p)
            seams[frozenset((p, q))] += 1
    low = {p: float(v[:, 1].min()) for p, v in placed.items()}
    high = {p: float(v[:, 1].max()) for p, v in placed.items()}
    hangs_from = {q: {p for p in partners[q] if (low[q] + high[q]) / 2 < low[p]} for q in placed}
    hung = {p for q in placed for p in hangs_from[q]}
    trunk = {p for p, z in facing.items() if z == "trunk"}
    tops = {p for p in trunk if high[p] >= underbust and all(low[q] >= underbust for q in hangs_from[p] & trunk)}

    def band(p: str) -> bool:
        if p in hung or not hangs_from[p] & tops:
            return False
        if labels.get(p) in ("body", "leg"):
            return labels[p] == "body"
        return high[p] - low[p] < BAND_HEIGHT

    hull = {p: "torso" for p in trunk if p in tops or band(p)}
    bottoms = trunk - set(hull)
    grown = True
    while grown:  # patterns hung from a bottom's pattern are a bottom's
        grown = {q for q in placed if q not in bottoms and hangs_from[q] & bottoms}
        bottoms |= grown
    hull.update(_leg_hulls(bottoms, placed, faces, partners, seams, hangs_from, heights["crotch"]))
    for p, z in facing.items():
        hull.setdefault(p, z)
    for p in [p for p, h in hull.items() if h == "head"]:
        sewn = [q for q in partners[p] if hull[q] != "head"]
        hull[p] = hull[max(sewn, key=lambda q: _area(placed[q], faces[q]))] if sewn else "torso"
    return hull


def _leg_hulls(bottoms: set[str], placed, faces, partners, seams: Counter,
               hangs_from: dict[str, set[str]], crotch: float) -> dict[str, str]:
    """bothLegs, leftLeg or rightLeg for each bottom's pattern (module docstring)."""
    xs = {p: (float(placed[p][:, 0].min()), float(placed[p][:, 0].max())) for p in bottoms}
    ys = {p: (float(placed[p][:, 1].min()), float(placed[p][:, 1].max())) for p in bottoms}
    tubes = [t for t in _groups({p for p in bottoms if ys[p][0] < crotch}, lambda p: {
        q for q in partners[p] & bottoms if ys[q][0] < crotch and seams[frozenset((p, q))] >= 2
        and _overlap(xs[p], xs[q], max) > 0.5})
        if len(t) > 1]
    span = {t: (min(xs[p][0] for p in t), max(xs[p][1] for p in t)) for t in tubes}
    height = {t: (min(ys[p][0] for p in t), max(ys[p][1] for p in t)) for t in tubes}
    hull = {}
    for t in tubes:
        beside = [u for u in tubes if u is not t and _overlap(span[t], span[u]) < 0.5
                  and _overlap(height[t], height[u]) > 0]
        if beside:
            centre = np.mean([sum(span[u]) / 2 for u in beside])
            hull.update(dict.fromkeys(t, "leftLeg" if sum(span[t]) / 2 > centre else "rightLeg"))
    grown = True
    while grown:  # a cuff hung from one leg's patterns lies on that leg
        legs = {p: {hull[q] for q in hangs_from[p] if q in hull} for p in bottoms - set(hull)}
        grown = {p: next(iter(h)) for p, h in legs.items() if len(h) == 1}
        hull.update(grown)
    for p in bottoms - set(hull):
        area = _triangle_areas(placed[p], faces[p])
        left = float(area[placed[p][faces[p]].mean(axis=1)[:, 0] > 0].sum() / max(area.sum(), 1e-12))
        one_sided = min(left, 1 - left) < BOTH_LEGS_SHARE and not partners[p] & bottoms
        hull[p] = ("leftLeg" if left > 0.5 else "rightLeg") if one_sided else "bothLegs"
    return hull


def _overlap(a: tuple[float, float], b: tuple[float, float], of=min) -> float:
    """Length shared by intervals ``a`` and ``b``, as a share of the shorter one (``of=max``: the longer)."""
    shared = min(a[1], b[1]) - max(a[0], b[0])
    return max(shared, 0.0) / max(of(a[1] - a[0], b[1] - b[0]), 1e-12)


def _groups(members: set[str], linked) -> list[frozenset[str]]:
    """Connected groups of ``members``, ``linked(p)`` giving each one's neighbours."""
    seen, groups = set(), []
    for start in members:
        if start in seen:
            continue
        group, todo = set(), [start]
        while todo:
            p = todo.pop()
            if p not in group:
                group.add(p)
                todo.extend(q for q in linked(p) if q in members)
        seen |= group
        groups.append(frozenset(group))
    return groups


def _triangle_areas(points: np.ndarray, faces: np.ndarray) -> np.ndarray:
    p = np.pad(points, ((0, 0), (0, 3 - points.shape[1])))
    a, b, c = (p[faces[:, k]] for k in range(3))
    return 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)


def _area(points: np.ndarray, faces: np.ndarray) -> float:
    return float(_triangle_areas(points, faces).sum())
