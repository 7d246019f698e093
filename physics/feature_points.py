"""The paper's 11 body feature points, found on an A-pose body from its girth profile.

Heights come from tape-measure girths (the perimeter of the convex hull of a horizontal slab of the
trunk): the neck base is where the neck widens into the shoulders, the bust is the chest's girth
maximum, the waist the narrowest girth between bust and hips, the hips the widest below the waist.
Each point is the mesh vertex farthest out in its direction (front, back, left, right) at its height.
"""

from __future__ import annotations

import numpy as np
import trimesh
from scipy.spatial import ConvexHull

from kb.anatomy import FEATURE_POINTS
from kb.errors import InputError


PARTS = ("body", "left_arm", "right_arm", "left_leg", "right_leg")
"""The parts of a GarmentCode segmentation; ``body`` is the trunk with neck and head."""

SLAB = 0.0075
"""Half thickness of a horizontal slab of vertices, metres."""

STEP = 0.005
"""Height step of the girth profile, metres."""

NECK_WIDENING = 1.2
"""The neck base is where the girth below the neck's narrowest point exceeds this factor."""

_FRONT, _BACK, _LEFT, _RIGHT = (0.0, 1.0), (0.0, -1.0), (1.0, 0.0), (-1.0, 0.0)  # (x, z) directions


def trunk_vertices(segments: dict[str, np.ndarray]) -> np.ndarray:
    """Vertex ids of the trunk: body and legs, without the head (and without the arms)."""
    ids = np.concatenate([segments["body"], segments["left_leg"], segments["right_leg"]])
    return np.setdiff1d(ids, segments.get("head", np.empty(0, np.int64)))


def head_vertices(vertices: np.ndarray, segmentation: dict[str, np.ndarray]) -> np.ndarray:
    """The face (``face_internal``) and the ``body`` vertices at or above the chin (its lowest point)."""
    face = segmentation.get("face_internal")
    if face is None or face.size == 0:
        raise InputError("the body segmentation has no 'face_internal' part (needed to find the chin)")
    body = segmentation["body"]
    return np.union1d(face, body[vertices[body, 1] >= vertices[face, 1].min()])


def girth(vertices: np.ndarray, ids: np.ndarray, y: float) -> float:
    """Tape-measure girth at height ``y`` (m): perimeter of the convex hull of the slab's (x, z)."""
    xz = vertices[ids[np.abs(vertices[ids, 1] - y) < SLAB]][:, [0, 2]]
    return float(ConvexHull(xz).area) if len(xz) >= 3 else 0.0


def _profile(vertices, ids, low, high) -> tuple[np.ndarray, np.ndarray]:
    ys = np.arange(low, high, STEP)
    return ys, np.array([girth(vertices, ids, y) for y in ys])


def _slab(vertices, ids, y) -> tuple[np.ndarray, np.ndarray]:
    """The slab's vertex ids at height ``y`` and their (x, z) relative to the slab's centre."""
    slab = ids[np.abs(vertices[ids, 1] - y) < SLAB]
    xz = vertices[slab][:, [0, 2]]
    return slab, xz - (xz.min(0) + xz.max(0)) / 2


def _extreme(vertices, ids, y, direction) -> np.ndarray:
    """The slab vertex farthest out along ``direction`` (x, z), near the slab's centre line."""
    slab, xz = _slab(vertices, ids, y)
    d = np.asarray(direction)
    across = xz @ np.array([d[1], -d[0]])
    return vertices[slab[np.argmax(xz @ d - 2.0 * np.abs(across))]].copy()


def _front_on_side(vertices, ids, y, side: float, offset: float) -> np.ndarray:
    """The front-most slab vertex at least ``offset`` (m) to the ``side`` (+1 left, -1 right)."""
    slab, xz = _slab(vertices, ids, y)
    keep = xz[:, 0] * side >= offset
    return vertices[slab[keep][np.argmax(xz[keep, 1])]].copy()


def feature_points_at(vertices: np.ndarray, segments: dict[str, np.ndarray], neck: float, bust: float,
                      waist: float, waist_to_hip: float, nipple_offset: float = 0.0) -> dict[str, np.ndarray]:
    """The 11 points given the landmark heights (m). Nipples: the front-most vertex per side, at
    least ``nipple_offset`` (m) off the centre line; upper arms: the top vertex of each arm."""
    trunk = trunk_vertices(segments)
    points = {
        "neckFront": _extreme(vertices, trunk, neck, _FRONT),
        "neckBack": _extreme(vertices, trunk, neck, _BACK),
        "leftNeck": _extreme(vertices, trunk, neck, _LEFT),
        "rightNeck": _extreme(vertices, trunk, neck, _RIGHT),
        "leftNipple": _front_on_side(vertices, trunk, bust, 1.0, nipple_offset),
        "rightNipple": _front_on_side(vertices, trunk, bust, -1.0, nipple_offset),
        "waistGirthPoint": _extreme(vertices, trunk, waist, _FRONT),
        "waistToHipPointLeft": _extreme(vertices, trunk, waist_to_hip, _LEFT),
        "waistToHipPointRight": _extreme(vertices, trunk, waist_to_hip, _RIGHT),
    }
    for name, part in (("leftUpperArm", "left_arm"), ("rightUpperArm", "right_arm")):
        arm = segments[part]
        points[name] = vertices[arm[np.argmax(vertices[arm, 1])]].copy()
    return {k: points[k] for k in FEATURE_POINTS}


def _crotch(vertices, faces, segments) -> float:
    """Lowest height (m) at which a horizontal cut through legs and body is one loop."""
    ids = np.concatenate([segments["body"], segments["left_leg"], segments["right_leg"]])
    keep = np.zeros(len(vertices), bool)
    keep[ids] = True
    legs = trimesh.Trimesh(vertices, faces[keep[faces].all(1)], process=False)
    low, high = 0.2 * vertices[:, 1].max(), vertices[segments["body"], 1].min() + 0.05
    while high - low > 1e-3:
        mid = (low + high) / 2
        cut = legs.section([0.0, 1.0, 0.0], [0.0, mid, 0.0])
        loops = 0 if cut is None else len(cut.discrete)
        low, high = (mid, high) if loops >= 2 else (low, mid)
    return float(high)


def landmark_heights(vertices: np.ndarray, faces: np.ndarray, segments: dict[str, np.ndarray],
                     source: str = "body") -> dict[str, float]:
    """Heights (m) of crotch, hips, waist, bust, armpit, neck base and chin of an A-pose body."""
    trunk = trunk_vertices(segments)
    crotch = _crotch(vertices, faces, segments)
    chin = float(vertices[segments["head"], 1].min())
    arms = np.zeros(len(vertices), bool)
    arms[np.concatenate([segments["left_arm"], segments["right_arm"]])] = True
    body = np.zeros(len(vertices), bool)
    body[segments["body"]] = True
    shared = faces[arms[faces].any(1) & body[faces].any(1)].ravel()
    shared = shared[body[shared]]
    if shared.size == 0 or not crotch < chin:
        raise InputError(f"{source}: the arms do not join the body: is it an A-pose body with its segmentation?")
    armpit = float(vertices[shared, 1].min())

    ys, g = _profile(vertices, trunk, (armpit + chin) / 2, chin)
    narrowest = int(np.argmin(g))
    below = np.nonzero(g[:narrowest] > NECK_WIDENING * g[narrowest])[0]
    neck = float(ys[below[-1] + 1] if below.size else ys[0])
    ys, g = _profile(vertices, trunk, (crotch + armpit) / 2, armpit - 0.03)
    bust = float(ys[np.argmax(g)])
    ys, g = _profile(vertices, trunk, crotch + 0.02, bust)
    waist = float(ys[np.argmin(g)])
    ys, g = _profile(vertices, trunk, crotch + 0.02, waist)
    hips = float(ys[np.argmax(g)])
    return {"crotch": crotch, "hips": hips, "waist": waist, "bust": bust, "armpit": armpit,
            "neck": neck, "chin": chin}


def detect_feature_points(vertices: np.ndarray, segments: dict[str, np.ndarray],
                          heights: dict[str, float]) -> dict[str, np.ndarray]:
    """The 11 feature points of an A-pose body with a GarmentCode segmentation (plus ``head``), given
    its ``landmark_heights`` (m)."""
    neck, bust, waist, hips = (heights[k] for k in ("neck", "bust", "waist", "hips"))
    return feature_points_at(vertices, segments, neck, bust, waist, (waist + hips) / 2)
