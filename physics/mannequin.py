"""A parametric A-pose mannequin built from body measurements.

The body is an implicit surface: an elliptic sweep for the torso (its horizontal sections are ellipses
whose girths follow the measurements), round cones for neck, arms and legs, an ellipsoid for the head,
joined with a smooth minimum and meshed by marching cubes into one watertight surface. Each vertex
belongs to the part whose field is lowest there (the legs also take the pelvis below the hips), and the feature points sit at the construction
heights. Proportions (landmark heights, cross-section shapes, limb radii) follow GarmentCode's mean
body ``mean_all.obj``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.interpolate import PchipInterpolator
from skimage.measure import marching_cubes

from kb.errors import InputError
from physics.body import Body
from physics.feature_points import feature_points_at

SPACING = 0.0105
"""Marching-cubes grid spacing, metres (about 20k vertices for the default body)."""


@dataclass(frozen=True)
class Measurements:
    """Body measurements: lengths and girths in metres, angles in degrees.

    ``inseam`` is the crotch height, ``arm_length`` runs from the shoulder to the wrist,
    ``arm_angle`` is the arms' angle from the vertical, ``leg_spread`` each leg's angle from the
    vertical, ``neck_girth`` the girth at the neck's narrowest, ``head_length`` from the crown to the
    neck base, ``bust_points`` the distance between the nipples.
    """

    height: float
    bust: float
    waist: float
    hips: float
    inseam: float
    arm_length: float
    arm_angle: float = 45.0
    leg_spread: float = 0.0
    neck_girth: float = 0.40
    shoulder_width: float = 0.365
    head_length: float = 0.263
    bust_points: float = 0.17


_MEAN = Measurements(  # mean_all.yaml (cm -> m); inseam = height - head_l - waist_line - hips_line - crotch_hip_diff
    height=1.7199, bust=0.998407, waist=0.843338, hips=1.03478,
    inseam=1.7199 - 0.263262 - 0.368913 - 0.234837 - 0.0881363, arm_length=0.539697, arm_angle=45.483,
    neck_girth=0.417,  # not in the yaml: the narrowest girth of mean_all.obj's neck
    shoulder_width=0.364568, head_length=0.263262, bust_points=0.169463,
)

PRESETS: dict[str, Measurements] = {
    "S": Measurements(height=1.64, bust=0.86, waist=0.68, hips=0.92, inseam=0.74, arm_length=0.52,
                      neck_girth=0.37, shoulder_width=0.345, head_length=0.255, bust_points=0.16),
    "M": Measurements(height=1.70, bust=0.94, waist=0.76, hips=1.00, inseam=0.76, arm_length=0.54,
                      neck_girth=0.40, shoulder_width=0.36, head_length=0.26, bust_points=0.17),
    "XL": Measurements(height=1.72, bust=1.12, waist=0.96, hips=1.18, inseam=0.76, arm_length=0.55,
                       neck_girth=0.45, shoulder_width=0.40, head_length=0.265, bust_points=0.20),
    "mean": _MEAN,
    "mean_apart": Measurements(**{**_MEAN.__dict__, "leg_spread": 5.0}),
}
"""Named measurement sets: S, M, XL, GarmentCode's mean body, and the same with the legs apart."""

# Torso landmarks as fractions of crotch -> neck base.
_HIPS, _WAIST, _BUST = 0.11, 0.5, 0.69


def _ellipse(girth: float, ratio: float) -> tuple[float, float]:
    """Semi-axes (a, b = ratio * a) of the ellipse with this perimeter (Ramanujan)."""
    unit = np.pi * (3 * (1 + ratio) - np.sqrt((3 + ratio) * (1 + 3 * ratio)))
    return girth / unit, ratio * girth / unit


def _torso_keys(m: Measurements) -> np.ndarray:
    """Rows (u, a, b, c): height fraction, half width, half depth, depth centre (m)."""
    sw, sb, neck_r = m.shoulder_width, m.bust / _MEAN.bust, m.neck_girth / (2 * np.pi)
    rows = [
        (0.0, *_ellipse(0.93 * m.hips, 0.56), 0.0),
        (_HIPS, *_ellipse(m.hips, 0.656), -0.005),
        (0.28, *_ellipse(m.hips - 0.32 * (m.hips - m.waist), 0.755), 0.004),
        (_WAIST, *_ellipse(m.waist, 0.79), 0.018),
        (0.62, *_ellipse((m.waist + m.bust) / 2, 0.745), 0.004),
        (_BUST, *_ellipse(m.bust, 0.74), 0.001),
        (0.76, 0.5 * sw, 0.12 * sb, -0.011),
        (0.85, 0.49 * sw, 0.10 * sb, -0.025),
        (0.94, 0.47 * sw, 0.075 * sb, -0.027),
        (0.97, 0.36 * sw, 0.07 * sb, -0.017),
        (1.0, 1.35 * neck_r, 1.05 * neck_r, -0.003),
        (1.03, neck_r, neck_r, 0.0),
    ]
    return np.array(rows)


def _sweep(p: np.ndarray, y0: float, y1: float, keys: np.ndarray) -> np.ndarray:
    """Field of the elliptic sweep between heights y0 and y1 (flat caps), about a distance in m."""
    y = np.clip(p[:, 1], y0 + 1e-9, y0 + keys[-1, 0] * (y1 - y0))
    u = (y - y0) / (y1 - y0)
    a, b, c = (PchipInterpolator(keys[:, 0], keys[:, i])(u) for i in (1, 2, 3))
    side = (np.hypot(p[:, 0] / a, (p[:, 2] - c) / b) - 1) * np.minimum(a, b)
    return np.maximum(side, np.maximum(y0 - p[:, 1], p[:, 1] - (y0 + keys[-1, 0] * (y1 - y0))))


def _round_cone(p: np.ndarray, a, b, r1: float, r2: float) -> np.ndarray:
    """Exact distance (m) to the round cone from sphere (a, r1) to sphere (b, r2)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    ba = b - a
    l2 = ba @ ba
    rr = r1 - r2
    a2 = l2 - rr * rr
    pa = p - a
    y = pa @ ba
    z = y - l2
    x2 = np.sum((pa * l2 - np.outer(y, ba)) ** 2, axis=1)
    y2, z2 = y * y * l2, z * z * l2
    k = np.sign(rr) * rr * rr * x2
    return np.where(np.sign(z) * a2 * z2 > k, np.sqrt(x2 + z2) / l2 - r2,
                    np.where(np.sign(y) * a2 * y2 < k, np.sqrt(x2 + y2) / l2 - r1,
                             (np.sqrt(x2 * a2 / l2) + y * rr) / l2 - r1))


def _chain(p: np.ndarray, joints: list[tuple[np.ndarray, float]]) -> np.ndarray:
    """Union of round cones through consecutive (centre, radius) joints."""
    return np.min([_round_cone(p, c0, c1, r0, r1) for (c0, r0), (c1, r1) in zip(joints, joints[1:])], axis=0)


def _smooth_min(a: np.ndarray, b: np.ndarray, k: float) -> np.ndarray:
    h = np.maximum(k - np.abs(a - b), 0.0) / k
    return np.minimum(a, b) - h * h * k / 4


def _parts(m: Measurements, p: np.ndarray) -> dict[str, np.ndarray]:
    """The field of each part at points p (N, 3)."""
    crotch, neck = m.inseam, m.height - m.head_length
    sb, sh, hs = np.sqrt(m.bust / _MEAN.bust), m.hips / _MEAN.hips, m.head_length / _MEAN.head_length
    neck_r = m.neck_girth / (2 * np.pi)
    fields = {
        "torso": _sweep(p, crotch, neck, _torso_keys(m)),
        "neck": _round_cone(p, [0, neck - 0.03, -0.005], [0, neck + 0.08 * hs, 0.015], neck_r, 0.95 * neck_r),
        "head": np.linalg.norm((p - [0, m.height - 0.11 * hs, 0.03]) / (np.array([0.085, 0.11, 0.108]) * hs),
                               axis=1) * 0.085 * hs - 0.085 * hs,
    }
    alpha = np.radians(m.arm_angle)
    for side, name in ((1, "left_arm"), (-1, "right_arm")):
        d = np.array([side * np.sin(alpha), -np.cos(alpha), 0.0])
        shoulder = np.array([side * (m.shoulder_width / 2 - 0.02), neck - 0.085, -0.02])
        elbow, wrist = shoulder + 0.52 * m.arm_length * d, shoulder + m.arm_length * d
        fields[name] = _chain(p, [(shoulder, 0.05 * sb), (elbow, 0.036 * sb), (wrist, 0.026 * sb),
                                  (wrist + 0.17 * hs * d, 0.02 * sb)])
    spread = np.radians(m.leg_spread)
    for side, name in ((1, "left_leg"), (-1, "right_leg")):
        hip = np.array([side * 0.097 * sh, crotch + 0.03, 0.0])
        c, s = np.cos(side * spread), np.sin(side * spread)
        turn = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
        joints = [([0, 0.63 * crotch, 0], 0.052 * sh), ([0, 0.43 * crotch, -0.01], 0.057 * sh),
                  ([0, 0.105 * crotch, -0.04], 0.034), ([0, 0.04, -0.065], 0.04), ([0, 0.025, 0.13], 0.025)]
        joints = [(hip, 0.095 * sh)] + [(hip + turn @ (np.array(j) - [0, hip[1], 0]), r) for j, r in joints]
        lift = min(j[1] - r for j, r in joints)  # the spread leg's foot back onto y = 0
        fields[name] = _chain(p, [(j - [0, lift, 0], r) for j, r in joints])
    return fields


def _field(fields: dict[str, np.ndarray]) -> np.ndarray:
    body = _smooth_min(_smooth_min(fields["torso"], fields["neck"], 0.02), fields["head"], 0.015)
    for arm in ("left_arm", "right_arm"):
        body = _smooth_min(body, fields[arm], 0.01)
    for leg in ("left_leg", "right_leg"):
        body = _smooth_min(body, fields[leg], 0.015)
    return body


def _volume(m: Measurements, lo: np.ndarray, shape: np.ndarray, coarse: int = 4) -> np.ndarray:
    """The field on the grid: exact within a band around the surface, else from a coarse grid."""
    index = np.stack(np.meshgrid(*[np.arange(0, n + coarse, coarse) for n in shape], indexing="ij"), -1)
    rough = _field(_parts(m, lo + SPACING * index.reshape(-1, 3))).reshape(index.shape[:3])
    near = [np.minimum((np.arange(n) + coarse // 2) // coarse, rough.shape[i] - 1) for i, n in enumerate(shape)]
    volume = rough[np.ix_(*near)]
    band = np.nonzero(np.abs(volume) < 3 * coarse * SPACING)
    volume[band] = _field(_parts(m, lo + SPACING * np.stack(band, -1)))
    return volume


@lru_cache(maxsize=8)
def _build(m: Measurements) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
    reach = m.shoulder_width / 2 + (m.arm_length + 0.2) * np.sin(np.radians(m.arm_angle)) + 0.05
    lo = np.array([-reach, -0.03, -0.2])
    shape = np.ceil((np.array([reach, m.height + 0.03, 0.25]) - lo) / SPACING).astype(int) + 1
    volume = _volume(m, lo, shape)
    verts, faces, _, _ = marching_cubes(volume, 0.0, spacing=(SPACING,) * 3)
    verts = verts + lo
    fields = _parts(m, verts)
    names = list(fields)
    owner = np.argmin(np.stack([fields[n] for n in names]), axis=0)
    # As in GarmentCode's segmentation, the legs take the pelvis up to a little above the hips.
    crotch, neck = m.inseam, m.height - m.head_length
    pelvis = (owner == names.index("torso")) & (verts[:, 1] < crotch + (_HIPS + 0.1) * (neck - crotch))
    owner[pelvis] = np.where(verts[pelvis, 0] > 0, names.index("left_leg"), names.index("right_leg"))
    ids = {n: np.nonzero(owner == i)[0] for i, n in enumerate(names)}
    segments = {
        "body": np.concatenate([ids["torso"], ids["neck"], ids["head"]]),
        "left_arm": ids["left_arm"], "right_arm": ids["right_arm"],
        "left_leg": ids["left_leg"], "right_leg": ids["right_leg"],
        "head": ids["head"],
    }
    return verts.astype(np.float64), faces.astype(np.int64), segments


def mannequin(measurements: Measurements | str = "M") -> Body:
    """The mannequin for a measurement set or a preset name (S, M, XL, mean, mean_apart)."""
    if isinstance(measurements, str):
        if measurements not in PRESETS:
            raise InputError(f"mannequin:{measurements}: unknown preset (one of {', '.join(PRESETS)})")
        name, m = f"mannequin:{measurements}", PRESETS[measurements]
    else:
        name, m = "mannequin", measurements
    verts, faces, segments = _build(m)
    crotch, neck = m.inseam, m.height - m.head_length
    bust, waist, waist_to_hip = (crotch + u * (neck - crotch) for u in (_BUST, _WAIST, (_WAIST + _HIPS) / 2))
    points = feature_points_at(verts, segments, neck, bust, waist, waist_to_hip, nipple_offset=m.bust_points / 2)
    return Body(name, verts.copy(), faces.copy(), {k: v.copy() for k, v in segments.items()}, points)
