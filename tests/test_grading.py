"""Pattern grading (``physics.grading``): identity on GarmentCode's mean body, XL patterns wider by
the body's girth ratio and as long as the height ratio, anchors moving with the outline, sleeves
following their armholes; ``seamantic dress`` grades by default and reports it."""

import numpy as np
import pytest

from physics import body_from_spec, grade_factors, grade_garment, segment_hulls
from physics.mannequin import PRESETS
from seamantic.cli import main
from seamantic.dress import dress
from seamantic.pipeline import DEFAULT_BODY, load_outfit, lying_on, with_anchors


@pytest.fixture(scope="module")
def reference():
    return body_from_spec(DEFAULT_BODY)


@pytest.fixture(scope="module")
def shirt():
    return with_anchors(load_outfit("shirt").garments["shirt"])


def graded(gf, spec, reference):
    body = body_from_spec(spec)
    grade = grade_factors(body, reference)
    return grade, *grade_garment(gf, grade, lying_on(gf), segment_hulls(body))


def test_the_mean_body_grades_to_identity(shirt, reference, shared_data):
    grade, gf, girth = graded(shirt, str(shared_data / "garmentcode" / "mean_all.obj"), reference)
    assert grade.length == 1.0 and set(grade.girth.values()) == {1.0} and set(girth.values()) == {1.0}
    for name, panel in shirt.panels.items():
        np.testing.assert_allclose(gf.panels[name].outline(), panel.outline(), atol=1e-9)
        assert gf.panels[name].anchor == panel.anchor


def test_xl_widens_a_torso_pattern_by_the_girth_ratio_and_keeps_the_height_ratio(shirt, reference):
    xl, mean = PRESETS["XL"], PRESETS["mean"]
    grade, gf, girth = graded(shirt, "mannequin:XL", reference)
    assert grade.length == pytest.approx(xl.height / mean.height, abs=0.01)
    assert grade.girth["torso"] == pytest.approx(max(xl.bust / mean.bust, xl.waist / mean.waist), rel=0.02)
    for name in ("front", "back"):  # anchored with up (0, 1), and unanchored upright
        before, after = shirt.panels[name].outline(), gf.panels[name].outline()
        assert girth[name] == grade.girth["torso"]
        assert np.ptp(after[:, 0]) == pytest.approx(grade.girth["torso"] * np.ptp(before[:, 0]), rel=1e-3)
        assert np.ptp(after[:, 1]) == pytest.approx(grade.length * np.ptp(before[:, 1]), rel=1e-3)
    before, after = shirt.panels["front"], gf.panels["front"]
    corner = [(p.anchor.position - p.vertices.min(0)) / np.ptp(p.vertices, axis=0) for p in (before, after)]
    np.testing.assert_allclose(corner[1], corner[0], atol=1e-9)  # the anchor moves with the outline


def test_a_sleeve_follows_its_armhole(shirt, reference):
    _, gf, girth = graded(shirt, "mannequin:S", reference)
    stitch = next(s for s in shirt.stitches if s.a[0] == "left_sleeve_front" and s.b[0] == "front")

    def ratio(g):
        (pa, ea), (pb, eb) = stitch.a, stitch.b
        return (g.panels[pa].edges[ea].length(g.panels[pa].vertices)
                / g.panels[pb].edges[eb].length(g.panels[pb].vertices))

    assert ratio(gf) == pytest.approx(ratio(shirt), rel=0.02)  # cap and armhole still match
    assert girth["front"] < girth["left_sleeve_front"] < 1.0


def test_dress_grades_by_default_and_reports_the_factors(capsys, tmp_path):
    result = dress("skirt", "mannequin:XL", edge_length=0.06, max_steps=1, self_collision=False)
    reference, xl = body_from_spec(DEFAULT_BODY), body_from_spec("mannequin:XL")
    expected = grade_factors(xl, reference)
    assert result.summary()["grade"] == {"length": expected.length,
                                         "girth": {"skirt/front": expected.girth["bothLegs"],
                                                   "skirt/back": expected.girth["bothLegs"]}}
    out = tmp_path / "out"
    assert main(["dress", "skirt", "--no-grade", "--edge-length", "0.06", "--max-steps", "1", "--out", str(out)]) == 0
    assert "graded:" not in capsys.readouterr().out
    assert dress("skirt", edge_length=0.06, max_steps=1, self_collision=False, grade=False).grade is None
