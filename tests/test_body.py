"""Bodies: the parametric mannequin, GarmentCode's mean body and their feature points."""

import json

import numpy as np
import pytest
import trimesh
import yaml

from kb.anatomy import FEATURE_POINTS
from kb.errors import InputError
from physics.body import body_from_spec, load_body
from physics.feature_points import girth, landmark_heights, trunk_vertices
from physics.mannequin import PRESETS, mannequin


@pytest.fixture(scope="module")
def mean_body(shared_data):
    return load_body(shared_data / "garmentcode" / "mean_all.obj")


@pytest.fixture(scope="module")
def yaml_cm(shared_data):
    return yaml.safe_load((shared_data / "garmentcode" / "mean_all.yaml").read_text())["body"]


def _landmarks(body):
    """Landmark heights (m) and the girths (m) at hips, waist, bust and neck base."""
    h = landmark_heights(body.vertices, body.faces, body.segments)
    trunk = trunk_vertices(body.segments)
    return h, {k: girth(body.vertices, trunk, h[k]) for k in ("hips", "waist", "bust", "neck")}


def _is_vertex(body, point):
    return np.min(np.linalg.norm(body.vertices - point, axis=1)) < 1e-12


def test_default_mannequin_is_a_watertight_segmented_body():
    body = body_from_spec("mannequin:M")
    assert body.mesh.is_watertight and body.mesh.volume > 0
    assert 15_000 < len(body.vertices) < 30_000
    parts = np.concatenate([body.segments[p] for p in ("body", "left_arm", "right_arm", "left_leg", "right_leg")])
    assert np.array_equal(np.sort(parts), np.arange(len(body.vertices)))  # every vertex in one part
    assert set(body.segments["head"]) <= set(body.segments["body"])
    assert body.vertices[:, 1].min() == pytest.approx(0.0, abs=0.005)
    assert body.vertices[:, 1].max() == pytest.approx(PRESETS["M"].height, abs=0.01)
    assert body.vertices[body.segments["left_arm"], 0].mean() > 0.3  # the body's left is +x
    assert set(body.feature_points) == set(FEATURE_POINTS)
    assert all(_is_vertex(body, p) for p in body.feature_points.values())


def test_mannequin_sizes_grow_in_girth():
    girths = {size: _landmarks(mannequin(size))[1] for size in ("S", "M", "XL")}
    print({s: {k: round(v, 3) for k, v in g.items()} for s, g in girths.items()})
    for key in ("bust", "waist", "hips"):
        assert girths["S"][key] < girths["M"][key] < girths["XL"][key]
        for size in ("S", "M", "XL"):
            assert girths[size][key] == pytest.approx(getattr(PRESETS[size], key), abs=0.03)


def test_mean_mannequin_matches_the_mean_body(mean_body):
    made, made_girths = _landmarks(mannequin("mean"))
    real, real_girths = _landmarks(mean_body)
    print({k: (round(made[k], 3), round(real[k], 3)) for k in real})
    print({k: (round(made_girths[k], 3), round(real_girths[k], 3)) for k in real_girths})
    for key in ("crotch", "hips", "waist", "bust", "neck"):
        assert made[key] == pytest.approx(real[key], abs=0.03), key
    for key in ("hips", "waist", "bust", "neck"):
        assert made_girths[key] == pytest.approx(real_girths[key], abs=0.03), key


def test_mean_apart_has_its_feet_apart():
    together, apart = mannequin("mean"), mannequin("mean_apart")
    feet = lambda b: b.vertices[b.segments["left_leg"]][b.vertices[b.segments["left_leg"], 1] < 0.1, 0].mean()  # noqa: E731
    assert feet(apart) > feet(together) + 0.04
    assert apart.vertices[:, 1].min() == pytest.approx(0.0, abs=0.005)


def test_feature_points_of_the_mean_body(mean_body, yaml_cm):
    fp, v = mean_body.feature_points, mean_body.vertices
    h, g = _landmarks(mean_body)
    cm = {k: x / 100 for k, x in yaml_cm.items()}
    assert all(_is_vertex(mean_body, p) for p in fp.values())
    # Neck base: the crown minus the head length; front/back/left/right around the neck.
    neck = cm["height"] - cm["head_l"]
    for name in ("neckFront", "neckBack", "leftNeck", "rightNeck"):
        assert fp[name][1] == pytest.approx(neck, abs=0.02), name
    assert fp["neckFront"][2] > 0.04 and fp["neckBack"][2] < -0.04
    assert fp["leftNeck"][0] > 0.04 and fp["rightNeck"][0] < -0.04
    # Upper arms: the top of each arm.
    for name, part, side in (("leftUpperArm", "left_arm", 1), ("rightUpperArm", "right_arm", -1)):
        assert fp[name][1] == pytest.approx(v[mean_body.segments[part], 1].max())
        assert side * fp[name][0] > 0.15
    # Bust: the chest's girth maximum, the yaml's bust girth, below the neck by about vert_bust_line.
    assert 1.22 < h["bust"] < 1.30
    assert g["bust"] == pytest.approx(cm["bust"], abs=0.015)
    assert neck - h["bust"] == pytest.approx(cm["vert_bust_line"], abs=0.01)
    assert fp["leftNipple"][1] == pytest.approx(h["bust"], abs=0.01)
    assert fp["leftNipple"][0] > 0.03 and fp["rightNipple"][0] < -0.03
    assert min(fp["leftNipple"][2], fp["rightNipple"][2]) > 0.1
    # Waist: the narrowest girth between bust and hips, the yaml's waist girth, at the front centre.
    trunk = trunk_vertices(mean_body.segments)
    assert 1.05 < h["waist"] < 1.13
    assert g["waist"] == pytest.approx(cm["waist"], abs=0.01)
    assert all(girth(v, trunk, h["waist"] + d) > g["waist"] for d in (-0.05, -0.1, 0.05, 0.1))
    assert fp["waistGirthPoint"][1] == pytest.approx(h["waist"], abs=0.01)
    assert abs(fp["waistGirthPoint"][0]) < 0.02 and fp["waistGirthPoint"][2] > 0.1
    # Hips: the yaml's hip girth; waist-to-hip points on the sides between waist and hips.
    assert g["hips"] == pytest.approx(cm["hips"], abs=0.015)
    for name, side in (("waistToHipPointLeft", 1), ("waistToHipPointRight", -1)):
        assert h["hips"] < fp[name][1] < h["waist"]
        assert side * fp[name][0] > 0.15 and abs(fp[name][2]) < 0.05


def test_body_spec_errors(tmp_path, shared_data):
    with pytest.raises(InputError, match="unknown preset"):
        body_from_spec("mannequin:XXL")
    with pytest.raises(InputError, match="not a body"):
        body_from_spec(str(tmp_path / "missing.obj"))
    box = tmp_path / "box.obj"
    trimesh.creation.box().export(box)
    with pytest.raises(InputError, match="no body segmentation"):
        body_from_spec(str(box))
    broken = tmp_path / "seg.json"
    broken.write_text(json.dumps({"body": [0, 1]}))
    with pytest.raises(InputError, match="lacks the parts"):
        load_body(shared_data / "garmentcode" / "mean_all.obj", broken)
