"""The bundled garment library and the paper's scenario outfits, read with the real parser.

Checks that each garment is sewable (stitched edges of similar length, one connected garment),
anchored as the paper's Table 1 allows, and placed around the GarmentCode mean body.
"""

import json
from pathlib import Path

import numpy as np
import pytest
import trimesh
from shapely import contains_xy
from shapely.geometry import LineString, Point, Polygon

from kb.garmentcode import load_garment_file
from kb.library import library_garments, library_outfits
from kb.outfit import load_outfit_file

GARMENTS = library_garments()
OUTFITS = library_outfits()

TABLE_1 = {
    "neck": {"neckBack", "neckFront", "rightNeck", "leftNeck"},
    "leftArm": {"leftUpperArm"},
    "rightArm": {"rightUpperArm"},
    "torso": {"neckBack", "neckFront", "leftNipple", "rightNipple", "waistGirthPoint",
              "waistToHipPointRight", "waistToHipPointLeft"},
    "leftLeg": {"waistToHipPointLeft"},
    "rightLeg": {"waistToHipPointRight"},
    "bothLegs": {"waistToHipPointLeft", "waistToHipPointRight", "waistGirthPoint"},
}
TABLE_1["torsoAndLegs"] = TABLE_1["torso"]
"""The paper's Table 1: feature points on each body segment hull."""

EXPECTED = {  # garment: (patterns, stitches, hulls it is anchored on)
    "trousers": (4, 14, {"leftLeg", "rightLeg"}),
    "shirt": (7, 15, {"torso", "leftArm", "rightArm", "neck"}),
    "pullover": (6, 12, {"torso", "leftArm", "rightArm"}),
    "dress": (2, 8, {"torsoAndLegs"}),
    "skirt": (2, 4, {"bothLegs"}),
    "jacket": (8, 15, {"torso", "leftArm", "rightArm", "neck"}),
}


def anchors(gf) -> dict:
    return {name: p.anchor for name, p in gf.panels.items() if p.anchor is not None}


def world_outline(panel, spacing=0.01) -> np.ndarray:
    return panel.to_world(panel.outline(spacing))


def interior(panel, step: float = 0.02) -> np.ndarray:
    """Panel-frame points of a ``step``-metre grid inside the outline."""
    outline = Polygon(panel.outline())
    x0, y0, x1, y1 = outline.bounds
    xs, ys = np.meshgrid(np.arange(x0, x1, step), np.arange(y0, y1, step))
    grid = np.column_stack([xs.ravel(), ys.ravel()])
    return grid[contains_xy(outline, grid[:, 0], grid[:, 1])]


@pytest.fixture(scope="module")
def body(shared_data) -> trimesh.Trimesh:
    return trimesh.load(shared_data / "garmentcode" / "mean_all.obj", process=False)


def test_library_holds_the_garments_and_outfits():
    assert set(GARMENTS) == set(EXPECTED)
    assert set(OUTFITS) == {"fig4", "fig5", "fig6", "fig7", "fig8", "sleeves"}


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_garment_loads_as_one_garment(name):
    raw = json.loads(GARMENTS[name].read_text())["pattern"]
    gf = load_garment_file(GARMENTS[name])
    patterns, stitches, _ = EXPECTED[name]
    assert sorted(gf.panels) == sorted(raw["panels"]) and len(gf.panels) == patterns
    assert len(gf.stitches) == len(raw["stitches"]) == stitches
    assert [(g.name, sorted(g.panels)) for g in gf.garments] == [(name, sorted(gf.panels))]


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_stitches_join_edges_of_similar_length(name):
    gf = load_garment_file(GARMENTS[name])
    for s in gf.stitches:
        (pa, ea), (pb, eb) = s.a, s.b
        la = gf.panels[pa].edges[ea].length(gf.panels[pa].vertices)
        lb = gf.panels[pb].edges[eb].length(gf.panels[pb].vertices)
        assert 0.7 <= la / lb <= 1.43, f"{name}: {pa}[{ea}] {la:.3f} m vs {pb}[{eb}] {lb:.3f} m"


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_one_anchor_per_hull_on_its_panel(name):
    gf = load_garment_file(GARMENTS[name])
    found = anchors(gf)
    segments = [a.segment for a in found.values()]
    assert sorted(segments) == sorted(EXPECTED[name][2])
    for panel_name, a in found.items():
        panel = gf.panels[panel_name]
        assert a.feature_point in TABLE_1[a.segment], (panel_name, a)
        outline = Polygon(panel.outline(0.005))
        assert outline.exterior.is_ccw, f"{panel_name}: anchored outlines run CCW (front at +z)"
        assert outline.distance(Point(a.position)) < 1e-3, f"{panel_name}: anchor off the pattern"
        up = panel.to_world(np.array([a.position, np.add(a.position, a.up)]))
        up = (up[1] - up[0]) / np.linalg.norm(up[1] - up[0])
        if a.segment in ("leftArm", "rightArm"):  # along the A-pose arm, toward the shoulder
            side = 1 if a.segment == "leftArm" else -1
            assert up[1] > 0.5 and side * up[0] < -0.5, (panel_name, up)
        else:
            assert up[1] > 0.99, (panel_name, up)


def test_anchors_named_in_the_paper():
    def anchor(garment, panel):
        a = load_garment_file(GARMENTS[garment]).panels[panel].anchor
        return a.feature_point, a.segment

    assert anchor("shirt", "front") == ("neckFront", "torso")
    assert anchor("shirt", "collar") == ("neckBack", "neck")
    assert anchor("shirt", "left_sleeve_front") == ("leftUpperArm", "leftArm")
    assert anchor("trousers", "left_front") == ("waistToHipPointLeft", "leftLeg")
    assert anchor("skirt", "front") == ("waistGirthPoint", "bothLegs")
    assert anchor("dress", "front") == ("waistToHipPointLeft", "torsoAndLegs")


def test_dress_anchor_on_the_left_side_seam():
    front = load_garment_file(GARMENTS["dress"]).panels["front"]
    outline = front.outline(0.005)
    u, v = front.anchor.position
    at_height = LineString([(-1, v), (1, v)]).intersection(Polygon(outline))
    assert u == pytest.approx(at_height.bounds[2], abs=1e-3)  # the +u (body's left) side edge
    x, y, _ = front.to_world(np.array([front.anchor.position]))[0]
    assert x > 0.2 and 0.9 < y < 1.05  # between the mean body's hips (0.85 m) and waist (1.11 m)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_placed_around_the_body(name, body):
    gf = load_garment_file(GARMENTS[name])
    points = []
    for panel_name, panel in gf.panels.items():
        world = world_outline(panel)
        normal = np.cross(world, np.roll(world, -1, axis=0)).sum(axis=0)  # front side (CCW)
        if "front" in panel_name:
            assert world[:, 2].min() > 0 and normal[2] > 0, panel_name
        else:  # backs, back sleeve halves and collars lie behind, front side facing back
            assert world[:, 2].max() < 0 and normal[2] < 0, panel_name
        points += [world, panel.to_world(panel.vertices), panel.to_world(interior(panel))]
    points = np.concatenate(points)
    inside = body.contains(points)
    assert not inside.any(), f"{name}: {inside.sum()} pattern points inside the body"



def girth(gf, y: float) -> float:
    """Total width (m) of the torso panels cut at world height ``y``."""
    line = LineString([(-2, y), (2, y)])
    return sum(Polygon(world_outline(p)[:, :2]).intersection(line).length
               for p in gf.panels.values() if p.label == "body" and p.name != "collar")


def test_layers_grow_outward():
    shirt, pullover, jacket = (load_garment_file(GARMENTS[n])
                               for n in ("shirt", "pullover", "jacket"))
    for y in (0.8, 0.95, 1.1, 1.15):  # hem to just below the deepest armhole
        assert girth(shirt, y) < girth(pullover, y) < girth(jacket, y)


@pytest.mark.parametrize("name, bottom, top", [
    ("trousers", (0.0, 0.12), (1.0, 1.12)),
    ("skirt", (0.42, 0.55), (1.0, 1.12)),
    ("dress", (0.3, 0.45), (1.38, 1.5)),
])
def test_lower_garment_lengths(name, bottom, top):
    gf = load_garment_file(GARMENTS[name])
    heights = np.concatenate([world_outline(p)[:, 1] for p in gf.panels.values()])
    assert bottom[0] < heights.min() < bottom[1] and top[0] < heights.max() < top[1]


@pytest.mark.parametrize("name", sorted(OUTFITS))
def test_outfit_loads_library_garments(name):
    outfit = load_outfit_file(OUTFITS[name])
    assert outfit.name == name and outfit.body == "mannequin:M"
    for gf in outfit.garments.values():
        assert Path(gf.path) in GARMENTS.values()
        assert set(gf.panels) == set(load_garment_file(gf.path).panels)
        segments = [a.segment for a in anchors(gf).values()]
        assert sorted(segments) == sorted(EXPECTED[Path(gf.path).stem][2])
        assert all(a.feature_point in TABLE_1[a.segment] for a in anchors(gf).values())


def test_fig4_fig5_reverse_the_order():
    fig4, fig5 = load_outfit_file(OUTFITS["fig4"]), load_outfit_file(OUTFITS["fig5"])
    assert list(fig4.garments) == list(fig5.garments) == ["shirt", "trousers"]
    assert fig4.dressed_after == [("shirt", "trousers")]
    assert fig5.dressed_after == [("trousers", "shirt")]
    assert not fig4.overrides and not fig5.overrides and fig4.switch is None is fig5.switch


def test_fig6_collar_over_the_pullover():
    fig6 = load_outfit_file(OUTFITS["fig6"])
    assert fig6.dressed_after == [("trousers", "shirt"), ("pullover", "trousers")]
    assert {o.after for o in fig6.overrides} == {("shirt", "collar")}
    pullover = {("pullover", p) for p in fig6.garments["pullover"].panels}
    assert {o.before for o in fig6.overrides} == pullover


def test_fig7_only_switches_the_dress_front_anchor():
    fig7 = anchors(load_outfit_file(OUTFITS["fig7"]).garments["dress"])
    library = anchors(load_garment_file(GARMENTS["dress"]))
    assert library["front"].feature_point == "waistToHipPointLeft"
    assert fig7["front"].feature_point == "waistToHipPointRight"
    assert {**fig7, "front": library["front"]} == library  # position, up, segment unchanged


def test_sleeves_swap_the_arm_anchors():
    swapped = anchors(load_outfit_file(OUTFITS["sleeves"]).garments["jacket"])
    library = anchors(load_garment_file(GARMENTS["jacket"]))
    left, right = swapped["left_sleeve_front"], swapped["right_sleeve_front"]
    assert (left.feature_point, left.segment) == ("rightUpperArm", "rightArm")
    assert (right.feature_point, right.segment) == ("leftUpperArm", "leftArm")
    assert left.position == library["left_sleeve_front"].position
    assert {k: a for k, a in swapped.items() if "sleeve" not in k} == \
        {k: a for k, a in library.items() if "sleeve" not in k}


def test_fig8_switches_the_order_at_step_150():
    fig8 = load_outfit_file(OUTFITS["fig8"])
    assert fig8.dressed_after == [("shirt", "trousers")]
    assert fig8.switch.at_step == 150 and fig8.switch.dressed_after == [("trousers", "shirt")]
