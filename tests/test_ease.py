"""Girth ease between layers (``physics.ease``): the library's Fig. 6 pullover has room over the shirt
for the cloth's thickness on S, M and XL at the scenarios' 3 cm; cut with the shirt's cuffs 2 cm
narrower, as it was when its sleeves crossed the shirt's in the drape, it is found too tight there."""

import json

import pytest

from kb.library import library_garments, library_outfits
from physics.ease import tight_layers
from physics.placement import place_outfit
from seamantic.dress import body_scene, dressed_garments, thickness
from seamantic.pipeline import load_outfit, outfit_layers

EDGE = 0.03


def placed(outfit: str, spec: str):
    """The outfit pre-positioned on ``spec`` as ``dress`` places it at 3 cm, and the body's hulls."""
    person, hulls, sdf = body_scene(spec)
    loaded = load_outfit(outfit)
    garments, _ = dressed_garments(loaded, spec)
    return place_outfit(garments, person, hulls, outfit_layers(loaded), edge_length=EDGE, sdf=sdf), hulls


@pytest.fixture(scope="module")
def narrow_cuffs(tmp_path_factory):
    """Fig. 6 with the pullover's sleeves 12.5 cm wide at the cuff (14.5 in the library)."""
    folder = tmp_path_factory.mktemp("narrow")
    pullover = json.loads(library_garments()["pullover"].read_text())
    for name, panel in pullover["pattern"]["panels"].items():
        if "sleeve" in name:
            panel["vertices"] = [[x, -12.5 if y == -14.5 else y] for x, y in panel["vertices"]]
    (folder / "pullover.json").write_text(json.dumps(pullover))
    fig6 = json.loads(library_outfits()["fig6"].read_text())
    fig6["seamantic"]["outfit"]["garments"]["pullover"] = "pullover.json"
    (folder / "fig6.json").write_text(json.dumps(fig6))
    return str(folder / "fig6.json")


@pytest.mark.parametrize("spec", ["mannequin:S", "mannequin:M", "mannequin:XL"])
def test_the_library_pullover_has_room_over_the_shirt(spec):
    assert tight_layers(*placed("fig6", spec), thickness(EDGE)) == []


def test_narrow_cuffs_are_too_tight_over_the_shirt_sleeves(narrow_cuffs):
    garments, hulls = placed(narrow_cuffs, "mannequin:M")
    found = tight_layers(garments, hulls, thickness(EDGE))
    assert sorted(t.hull for t in found) == ["leftArm", "rightArm"]
    for t in found:
        assert (t.outer, t.inner) == ("pullover", "shirt")
        assert 0.015 < t.ease < t.needed and t.needed == pytest.approx(0.035, abs=1e-3)
        assert t.height < 0.3  # near the cuff: the arms' hulls run from the wrist up
        assert f"{t.ease * 100:.1f} cm of girth ease" in str(t)
    assert tight_layers(garments, hulls, thickness(0.01)) == []  # 3 mm apart: 1.9 cm is enough
