"""Pre-positioning from anchors and seams, anchors from GarmentCode placement, ``seamantic place``."""

import dataclasses
import json

import numpy as np
import pytest
from scipy.spatial import cKDTree
from shapely.geometry import Point, Polygon

from kb.anatomy import FEATURE_POINTS_ON_SEGMENT
from kb.errors import InputError
from kb.garmentcode import load_garment_file
from kb.library import library_garments, library_outfits
from kb.outfit import load_outfit_file
from physics.anchors import derive_anchors
from physics.body import load_body
from physics.hull import segment_hulls
from physics.intersections import cloth_intersections
from physics.lying_on import garmentcode_lying_on
from physics.mannequin import mannequin
from physics.placement import place_garment, place_outfit
from physics.sdf import SDF
from seamantic.cli import main

EDGE = 0.03


@pytest.fixture(scope="module")
def bodies(shared_data):
    """Body, hulls and SDF of the S, M and XL mannequins and GarmentCode's mean body."""
    found = {name: mannequin(name) for name in ("S", "M", "XL")}
    found["mean_all"] = load_body(shared_data / "garmentcode" / "mean_all.obj")
    return {name: (b, segment_hulls(b), SDF.from_mesh(b.mesh, 0.01)) for name, b in found.items()}


def _place(gf, bodies, name="M", **kw):
    body, hulls, sdf = bodies[name]
    return place_garment(gf, body, hulls, edge_length=EDGE, sdf=sdf, **kw)


def _outfit(name):
    return load_outfit_file(library_outfits()[name])


@pytest.mark.parametrize("size", ["S", "M", "XL", "mean_all"])
def test_library_garments_on_every_size_stay_outside_the_body(bodies, size):
    _, hulls, sdf = bodies[size]
    for name, path in library_garments().items():
        gf = load_garment_file(path)
        placed = _place(gf, bodies, size)
        assert sdf.distance(placed.positions).min() > 0, (size, name)
        for panel in gf.panels.values():
            if panel.anchor is not None:
                assert placed.hull[panel.name] == panel.anchor.segment


@pytest.mark.parametrize("size", ["S", "M", "XL"])
def test_trouser_hems_wrap_close_round_the_ankles(bodies, size):
    """The rings follow the legs' cross-sections: the hems lie within 7 cm of the ankles, where the
    paper's hull (as wide as the hips' top of the leg) leaves them 10-11 cm away; the skirt, looser
    than the body, keeps its panels apart."""
    _, _, sdf = bodies[size]
    trousers = _place(load_garment_file(library_garments()["trousers"]), bodies, size)
    hem = trousers.positions[trousers.positions[:, 1] < 0.15]
    assert len(hem) > 20 and sdf.distance(hem).max() < 0.07
    skirt = _place(load_garment_file(library_garments()["skirt"]), bodies, size)
    panels = np.unique(skirt.mesh.panel_of_vertex, return_inverse=True)[1]
    assert cloth_intersections(skirt.positions, skirt.mesh.faces, panels) == 0


def test_anchor_lands_on_the_projected_feature_point(bodies):
    body, hulls, _ = bodies["M"]
    gf = load_garment_file(library_garments()["trousers"])
    placed = _place(gf, bodies, clearance=0.02)
    panel = gf.panels["left_front"]
    corner = placed.panel_positions("left_front")[np.argmin(np.linalg.norm(
        placed.mesh.panels["left_front"].vertices2d - panel.anchor.position, axis=1))]
    point = body.feature_points["waistToHipPointLeft"]
    t, angle, _ = hulls["leftLeg"].to_cylindrical(point[None])
    assert t[0] > hulls["leftLeg"].length  # above the leg hull: the anchor keeps the point's height
    target = hulls["leftLeg"].surface_point(t, angle)[0]
    assert np.linalg.norm(corner - target) < 0.04  # 2 cm clearance plus the push out of the body


def test_unanchored_patterns_follow_their_seams(bodies):
    shirt = _place(load_garment_file(library_garments()["shirt"]), bodies)
    assert shirt.hull["back"] == "torso" and shirt.panel_positions("back")[:, 2].mean() < 0
    assert shirt.hull["left_sleeve_back"] == "leftArm" and shirt.hull["right_sleeve_back"] == "rightArm"
    trousers = _place(load_garment_file(library_garments()["trousers"]), bodies)
    assert trousers.hull["left_back"] == "leftLeg" and trousers.hull["right_back"] == "rightLeg"
    assert trousers.panel_positions("left_back")[:, 2].mean() < trousers.panel_positions("left_front")[:, 2].mean()


def test_fig7_moved_anchor_puts_the_dress_front_on_the_back(bodies):
    library = _place(load_garment_file(library_garments()["dress"]), bodies)
    fig7 = _place(_outfit("fig7").garments["dress"], bodies)
    assert library.panel_positions("front")[:, 2].mean() > 0
    assert fig7.panel_positions("front")[:, 2].mean() < 0
    assert fig7.panel_positions("back")[:, 2].mean() > 0


def test_swapped_sleeve_anchors_put_the_left_sleeve_on_the_right_arm(bodies):
    library = _place(load_garment_file(library_garments()["jacket"]), bodies)
    swapped = _place(_outfit("sleeves").garments["jacket"], bodies)
    for half in ("left_sleeve_front", "left_sleeve_back"):
        assert library.hull[half] == "leftArm" and library.panel_positions(half)[:, 0].mean() > 0.2
        assert swapped.hull[half] == "rightArm" and swapped.panel_positions(half)[:, 0].mean() < -0.2


def test_higher_layer_sits_farther_out_where_garments_overlap(bodies):
    body, hulls, sdf = bodies["M"]
    fig4 = _outfit("fig4")
    layers = {(g, p): int(g == "shirt") for g, gf in fig4.garments.items() for p in gf.panels}
    placed = place_outfit(fig4.garments, body, hulls, layers, edge_length=EDGE, sdf=sdf)
    shirt, trousers = placed["shirt"].positions, placed["trousers"].positions
    dist, idx = cKDTree(trousers).query(shirt, distance_upper_bound=0.03)
    over = np.isfinite(dist)
    assert over.sum() > 100
    lift = sdf.distance(shirt[over]) - sdf.distance(trousers[idx[over]])
    assert lift.min() > 0 and np.median(lift) >= 0.009
    assert sdf.distance(np.concatenate([shirt, trousers])).min() > 0


def test_pattern_without_anchor_or_seam_is_an_input_error(bodies):
    gf = load_garment_file(library_garments()["shirt"])
    gf.panels = {n: dataclasses.replace(p, anchor=None) for n, p in gf.panels.items()}
    with pytest.raises(InputError, match="shirt.json: no pattern has an anchor"):
        _place(gf, bodies)


def test_derived_anchors_for_garmentcode_files(shared_data):
    body = mannequin("mean")
    hulls = segment_hulls(body)
    for path in sorted((shared_data / "garmentcode").glob("*_specification.json")):
        gf = load_garment_file(path)
        lying = garmentcode_lying_on(gf, body)
        anchors = derive_anchors(gf, body, hulls, lying)
        covered = set(lying.values()) & set(FEATURE_POINTS_ON_SEGMENT)
        assert sorted(a.segment for a in anchors.values()) == sorted(covered), path.name
        for panel, anchor in anchors.items():
            assert lying[panel] == anchor.segment
            assert anchor.feature_point in FEATURE_POINTS_ON_SEGMENT[anchor.segment]
            assert np.isclose(np.linalg.norm(anchor.up), 1.0)
            gap = Polygon(gf.panels[panel].outline()).distance(Point(anchor.position))
            # GarmentCode lays sleeves and skirts out off the body: their points lie beside them
            assert gap < (0.01 if anchor.segment == "torso" else 0.35), (path.name, panel, gap)


def test_place_command_writes_meshes_and_picture(tmp_path, capsys):
    assert main(["place", "fig4", "--out", str(tmp_path), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["body"] == "mannequin:M"
    hulls = {(g["garment"], p["pattern"]): (p["hull"], p["layer"]) for g in report["garments"] for p in g["patterns"]}
    assert hulls["shirt", "front"] == ("torso", 1) and hulls["trousers", "left_front"] == ("leftLeg", 0)
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["placement.png", "shirt.glb", "shirt.obj", "trousers.glb", "trousers.obj"]


def test_place_command_derives_anchors_for_a_garmentcode_file(tmp_path, capsys, shared_data):
    spec = shared_data / "garmentcode" / "shirt_mean_specification.json"
    assert main(["place", str(spec), "--out", str(tmp_path), "--json"]) == 0
    hulls = {p["pattern"]: p["hull"] for g in json.loads(capsys.readouterr().out)["garments"] for p in g["patterns"]}
    assert hulls["left_sleeve_f"] == "leftArm" and hulls["right_sleeve_b"] == "rightArm"


@pytest.mark.parametrize("argv", [["nope"], ["fig4", "--body", "mannequin:Q"]])
def test_place_command_bad_input_writes_nothing(tmp_path, capsys, argv):
    out = tmp_path / "out"
    assert main(["place", *argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("seamantic: error:")
    assert not out.exists()
