"""isLyingOn from GarmentCode's own 3D placement around the mean body (and the mannequin)."""

from collections import Counter

import pytest
import yaml

from kb.garmentcode import load_garment_file
from physics.body import load_body
from physics.lying_on import garmentcode_lying_on
from physics.mannequin import mannequin

EDGE = 0.05
MANNEQUIN = {"mean_all": "mean", "mean_all_apart": "mean_apart"}
_BODIES = {}


def _body(shared_data, pose: str, kind: str):
    """The real mean body (``mesh``) or its mannequin, built once per module."""
    if (pose, kind) not in _BODIES:
        _BODIES[pose, kind] = (load_body(shared_data / "garmentcode" / f"{pose}.obj") if kind == "mesh"
                               else mannequin(MANNEQUIN[pose]))
    return _BODIES[pose, kind]


def _sample(shared_data, design):
    folder = shared_data / "garmentcode-samples" / design
    labels = yaml.safe_load((folder / "labels.yaml").read_text())
    gf = load_garment_file(folder / f"{design}_specification.json")
    return labels, garmentcode_lying_on(gf, _body(shared_data, labels["body"], "mesh"), EDGE)


def garment_class(hulls) -> str:
    """The garment class of a hull profile: a test helper mirroring the OWL definitions; the real
    classification is the reasoner's (``reasoning.classify``)."""
    h, legs = set(hulls), {"leftLeg", "rightLeg"}
    torso, any_leg = bool(h & {"torso", "torsoAndLegs"}), bool(h & legs)
    if legs <= h:
        return "Jumpsuit" if torso else "Trousers"
    if not any_leg and ("torsoAndLegs" in h or {"torso", "bothLegs"} <= h):
        return "Dress"
    if "bothLegs" in h and not any_leg and not torso:
        return "Skirt"
    if "torso" in h and not h & (legs | {"bothLegs", "torsoAndLegs"}):
        return "UpperGarment"
    return "none"


def test_shirt_sleeves_on_arms(shared_data):
    h = _sample(shared_data, "gc_0736zxn2")[1]
    assert h["left_sleeve_f"] == h["left_sleeve_b"] == h["sl_left_cuff_skirt_f"] == "leftArm"
    assert h["right_sleeve_f"] == h["right_sleeve_b"] == "rightArm"
    assert h["left_btorso"] == h["right_ftorso"] == "torso"


def test_pants_legs_on_legs_and_waistband_on_both(shared_data):
    h = _sample(shared_data, "gc_0fgz4hsj")[1]
    assert h["pant_f_l"] == h["pant_b_l"] == h["pant_l_cuff_f"] == "leftLeg"
    assert h["pant_f_r"] == h["pant_b_r"] == h["pant_r_cuff_b"] == "rightLeg"
    assert h["wb_front"] == h["wb_back"] == "bothLegs"


def test_skirt_panels_and_godets_on_both_legs(shared_data):
    h = _sample(shared_data, "gc_0ff391em")[1]
    assert h["skirt_front"] == h["skirt_back"] == "bothLegs"
    assert h["ins_skirt_front_0"] == h["ins_skirt_back_4"] == "bothLegs"


def test_gores_of_a_many_panel_skirt_on_both_legs(shared_data):
    h = _sample(shared_data, "gc_khtt1fk6")[1]
    assert {h[p] for p in h if p.startswith("skirt_panel")} == {"bothLegs"}
    assert h["left_ftorso"] == "torso"


def test_mini_skirt_under_a_bodice_is_not_its_band(shared_data):
    mini = _sample(shared_data, "gc_q4u5kggn")[1]  # a 0.26 m circle skirt sewn to the bodice
    assert mini["skirt_front"] == mini["skirt_back"] == "bothLegs"
    band = _sample(shared_data, "gc_xy8srswv")[1]  # a shirt with a waistband and no bottom
    assert band["wb_front"] == band["wb_back"] == "torso"


def test_long_shirt_and_strapless_top_on_torso(shared_data):
    assert set(_sample(shared_data, "gc_5kzbw03h")[1].values()) == {"torso", "leftArm", "rightArm"}
    assert set(_sample(shared_data, "gc_zue9oxo7")[1].values()) == {"torso"}


@pytest.mark.parametrize("kind", ["mesh", "mannequin"])
def test_shared_files(shared_data, kind):
    gc = shared_data / "garmentcode"
    expected = {"dress_pencil": ("mean_all", "Dress"), "hoody_mean": ("mean_all", "UpperGarment"),
                "js_mean_all": ("mean_all_apart", "Jumpsuit"), "shirt_mean": ("mean_all", "UpperGarment")}
    for name, (pose, cls) in expected.items():
        h = garmentcode_lying_on(load_garment_file(gc / f"{name}_specification.json"),
                                 _body(shared_data, pose, kind), EDGE)
        assert garment_class(h.values()) == cls, name
        if name == "hoody_mean":
            assert h["left_hood"] == h["right_hood"] == "torso"  # a hood is not a collar


def test_samples_hull_profiles(shared_data):
    """All 200 labelled designs: the hull profile's class (test helper) matches ``expected_class``
    for at least 98 % of them, on the real mean body. (On the mannequin, ``tests/test_pipeline.py``
    checks the same designs through HermiT.)"""
    designs = sorted(p.name for p in (shared_data / "garmentcode-samples").iterdir() if p.is_dir())
    confusion, misses = Counter(), []
    for design in designs:
        labels, hulls = _sample(shared_data, design)
        got = garment_class(hulls.values())
        confusion[labels["expected_class"], got] += 1
        if got != labels["expected_class"]:
            misses.append(f"{design}: {labels['expected_class']} -> {got}")
    right = sum(n for (want, got), n in confusion.items() if want == got)
    print(f"\nmean body: {right}/{len(designs)}")
    for (want, got), n in sorted(confusion.items()):
        print(f"  {want:>13} -> {got:<13} {n}")
    print("\n".join(misses))
    assert len(designs) == 200
    assert right >= 0.98 * len(designs), misses
