"""Body segment hulls on the default mannequin and on GarmentCode's mean body."""

import numpy as np
import pytest

from kb.anatomy import FEATURE_POINTS_ON_SEGMENT, HULLS
from physics.body import body_from_spec, load_body
from physics.hull import (
    PROFILE_ANGLES,
    SLAB,
    hull_of,
    projected_feature_points,
    segment_hulls,
    segment_points,
)

TOL = 1e-9


@pytest.fixture(scope="module", params=["mannequin:M", "mean_all"])
def body(request, shared_data):
    if request.param == "mean_all":
        return load_body(shared_data / "garmentcode" / "mean_all.obj")
    return body_from_spec(request.param)


@pytest.fixture(scope="module")
def hulls(body):
    return segment_hulls(body)


def test_all_eight_hulls_with_oriented_frames(body, hulls):
    assert tuple(hulls) == HULLS
    for name, h in hulls.items():
        assert np.linalg.norm(h.axis) == pytest.approx(1.0)
        assert np.allclose(h.basis @ h.basis.T, np.eye(2), atol=1e-9)
        assert np.allclose(h.basis @ h.axis, 0.0, atol=1e-9)
        assert np.allclose(h.basis[1], np.cross(h.axis, h.basis[0]))
        assert h.basis[0][2] > 0.9, name  # toward the body's front
        assert h.length > 0.03
    for name in ("neck", "torso", "leftLeg", "rightLeg", "bothLegs", "torsoAndLegs"):
        assert hulls[name].axis[1] > 0.95, name
    for name, shoulder, side in (("leftArm", "leftUpperArm", 1), ("rightArm", "rightUpperArm", -1)):
        h = hulls[name]
        assert h.axis[1] > 0.5 and side * h.axis[0] < -0.5  # from the wrist up and in to the shoulder
        assert (body.feature_points[shoulder] - h.origin) @ h.axis > 0.9 * h.length
    # Left is +x.
    assert hulls["leftArm"].origin[0] > 0.3 > -0.3 > hulls["rightArm"].origin[0]
    assert hulls["leftLeg"].origin[0] > 0.05 > -0.05 > hulls["rightLeg"].origin[0]
    # The neck sits on the torso, the torso on the legs.
    assert hulls["neck"].origin[1] == pytest.approx(hulls["torso"].origin[1] + hulls["torso"].length, abs=0.02)
    assert hulls["torsoAndLegs"].length > hulls["torso"].length + 0.6


def test_profile_follows_the_segment_within_the_hull(body, hulls):
    """Each cross-section encloses the segment's points at its height and lies within the paper's
    hull; round an ankle it is less than half the hull's width."""
    angle = 2 * np.pi * np.arange(PROFILE_ANGLES) / PROFILE_ANGLES
    for name, ids in segment_points(body).items():
        h = hulls[name]
        assert h.profile.shape[1] == PROFILE_ANGLES and (len(h.profile) - 1) * SLAB >= h.length - 1e-9, name
        assert np.all(h.profile <= h.radius(angle) + 1e-6), name
        t, a, r = h.to_cylindrical(body.vertices[ids])
        row = np.rint(t / SLAB).astype(int)
        on = (np.abs(t - row * SLAB) < 1e-3) & (row < len(h.profile))
        x = np.mod(a[on], 2 * np.pi) / angle[1]
        j, f = np.floor(x).astype(int), x - np.floor(x)
        between = (1 - f) * h.profile[row[on], j % PROFILE_ANGLES] + f * h.profile[row[on], (j + 1) % PROFILE_ANGLES]
        assert np.all(r[on] <= between + 0.005), name  # directions 2 degrees apart: a corner falls between
    for leg in ("leftLeg", "rightLeg"):
        h = hulls[leg]
        ankle = int(0.1 / SLAB)
        assert h.profile[ankle].mean() < 0.5 * h.radius(angle).mean(), leg


def test_every_segment_vertex_is_inside_its_hull(body, hulls):
    for name, ids in segment_points(body).items():
        h = hulls[name]
        t, angle, r = h.to_cylindrical(body.vertices[ids])
        assert np.all(r <= h.radius(angle) + TOL), name
        assert t.min() >= -TOL and t.max() <= h.length + TOL
        assert np.max(r - h.radius(angle)) > -1e-6  # the hull touches its points


def test_projected_feature_points_lie_on_the_hulls(body, hulls):
    projected = projected_feature_points(body, hulls)
    assert set(projected) == {(p, h) for h, ps in FEATURE_POINTS_ON_SEGMENT.items() for p in ps}
    for (point, name), q in projected.items():
        h = hulls[name]
        t, angle, r = h.to_cylindrical(q[None])
        assert r[0] == pytest.approx(h.radius(angle)[0], abs=1e-9), (point, name)
        assert -TOL <= t[0] <= h.length + TOL
        # Within a few centimetres of the body point it stands for (hulls are convex, so a bit out).
        assert np.linalg.norm(q - body.feature_points[point]) < 0.12, (point, name)
    assert projected[("leftNipple", "torso")][0] > 0 > projected[("rightNipple", "torso")][0]
    assert projected[("neckFront", "neck")][2] > projected[("neckBack", "neck")][2]


def test_hull_of_a_cylinder():
    angle = np.linspace(0, 2 * np.pi, 64, endpoint=False)
    ring = np.stack([0.1 * np.cos(angle), np.zeros_like(angle), 0.1 * np.sin(angle)], 1)
    points = np.vstack([ring + [1.0, y, 0.0] for y in (0.0, 0.5)])
    h = hull_of("neck", points, np.array([0.0, 1.0, 0.0]))
    assert np.allclose(h.origin, [1.0, 0.0, 0.0]) and h.length == pytest.approx(0.5)
    assert np.allclose(h.radius(np.linspace(-np.pi, np.pi, 100)), 0.1, atol=0.0005)
    q = h.surface_point(np.array([0.25]), np.array([0.0]), offset=0.02)[0]
    assert np.allclose(q, [1.0, 0.25, 0.12])  # angle 0 is the front (+z), offset along it
    t, a, r = h.to_cylindrical(q[None])
    assert (t[0], a[0], r[0]) == pytest.approx((0.25, 0.0, 0.12))
    assert np.allclose(h.project(np.array([[1.0, 0.9, 0.05]]))[0], [1.0, 0.5, 0.1])
