"""isLyingOn from GarmentCode's own 3D placement around the mean body."""

import pytest
import yaml

from kb.garmentcode import load_garment_file
from physics.body import load_body
from physics.lying_on import garmentcode_lying_on

EDGE = 0.05


@pytest.fixture(scope="module")
def bodies(shared_data):
    gc = shared_data / "garmentcode"
    return {"mean_all": load_body(gc / "mean_all.obj"), "mean_all_apart": load_body(gc / "mean_all_apart.obj")}


def _hulls(shared_data, bodies, design):
    folder = shared_data / "garmentcode-samples" / design
    pose = yaml.safe_load((folder / "labels.yaml").read_text())["body"]
    return garmentcode_lying_on(load_garment_file(folder / f"{design}_specification.json"), bodies[pose], EDGE)


def test_shirt_sleeves_on_arms(shared_data, bodies):
    h = _hulls(shared_data, bodies, "gc_0736zxn2")
    assert h["left_sleeve_f"] == h["left_sleeve_b"] == h["sl_left_cuff_skirt_f"] == "leftArm"
    assert h["right_sleeve_f"] == h["right_sleeve_b"] == "rightArm"
    assert h["left_btorso"] == h["right_ftorso"] == "torso"


def test_pants_legs_on_legs_and_waistband_on_both(shared_data, bodies):
    h = _hulls(shared_data, bodies, "gc_0fgz4hsj")
    assert h["pant_f_l"] == h["pant_b_l"] == h["pant_l_cuff_f"] == "leftLeg"
    assert h["pant_f_r"] == h["pant_b_r"] == h["pant_r_cuff_b"] == "rightLeg"
    assert h["wb_front"] == h["wb_back"] == "bothLegs"


def test_skirt_panels_and_godets_on_both_legs(shared_data, bodies):
    h = _hulls(shared_data, bodies, "gc_0ff391em")
    assert h["skirt_front"] == h["skirt_back"] == "bothLegs"
    assert h["ins_skirt_front_0"] == h["ins_skirt_back_4"] == "bothLegs"


def test_jumpsuit_and_hoody_files(shared_data, bodies):
    gc = shared_data / "garmentcode"
    js = garmentcode_lying_on(load_garment_file(gc / "js_mean_all_specification.json"), bodies["mean_all_apart"], EDGE)
    assert js["pant_f_l"] == "leftLeg" and js["pant_b_r"] == "rightLeg" and js["left_ftorso"] == "torso"
    hoody = garmentcode_lying_on(load_garment_file(gc / "hoody_mean_specification.json"), bodies["mean_all"], EDGE)
    assert hoody["left_hood"] == hoody["right_hood"] == "torso"  # a hood is not a collar
