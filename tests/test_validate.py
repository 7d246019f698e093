"""SHACL validation (kb/ontology/shapes.ttl, reasoning.validate) and ``seamantic validate``.

A small, complete outfit is written straight into an in-memory store; each test breaks one fact and
checks the exact results (focus, path, message, severity)."""

import json

import pyoxigraph as ox
import pytest

from kb.importer import import_paths
from kb.namespaces import GARMENT, RDF, RDFS, Graphs, g, instance
from kb.store import GarmentStore
from reasoning.validate import validate
from seamantic.cli import main

TYPE, LABEL = ox.NamedNode(RDF + "type"), ox.NamedNode(RDFS + "label")
SHIRT, TROUSERS = instance("test", "shirt"), instance("test", "trousers")
FRONT, BACK = instance("test", "shirt", "front"), instance("test", "shirt", "back")
LEG_L, LEG_R = instance("test", "trousers", "legL"), instance("test", "trousers", "legR")
OUTFIT = instance("outfit", "test")


def edge(pattern: ox.NamedNode, i: int) -> ox.NamedNode:
    return ox.NamedNode(f"{pattern.value}/edge/{i}")


def anchor(pattern: ox.NamedNode) -> ox.NamedNode:
    return ox.NamedNode(f"{pattern.value}/anchor")


def lit(value) -> ox.Literal:
    return ox.Literal(value)


def pattern_quads(garment, pattern, hull, point=None) -> set[ox.Quad]:
    """A triangle pattern of ``garment`` lying on ``hull``, anchored at ``point`` if given."""
    a = Graphs.ASSERTED
    quads = {ox.Quad(pattern, TYPE, g("ClothPattern"), a), ox.Quad(garment, g("hasPart"), pattern, a),
             ox.Quad(pattern, g("vertexCount"), lit(3), a),
             ox.Quad(pattern, g("isLyingOn"), g(hull), Graphs.GEOMETRY)}
    for i in range(3):
        e = edge(pattern, i)
        quads |= {ox.Quad(pattern, g("hasEdge"), e, a), ox.Quad(e, TYPE, g("Edge"), a),
                  ox.Quad(e, g("edgeIndex"), lit(i), a), ox.Quad(e, g("startVertex"), lit(i), a),
                  ox.Quad(e, g("endVertex"), lit((i + 1) % 3), a),
                  ox.Quad(e, g("curvature"), lit("straight"), a), ox.Quad(e, g("length"), lit(0.25), a)}
    if point:
        an = anchor(pattern)
        quads |= {ox.Quad(pattern, g("hasAnchor"), an, a), ox.Quad(an, TYPE, g("Anchor"), a),
                  ox.Quad(an, g("anchorFeaturePoint"), g(point), a),
                  ox.Quad(an, g("anchorSegment"), g(hull), a),
                  ox.Quad(an, g("anchorU"), lit(0.1), a), ox.Quad(an, g("anchorV"), lit(0.2), a),
                  ox.Quad(an, g("upU"), lit(0.0), a), ox.Quad(an, g("upV"), lit(1.0), a)}
    return quads


def seam_quads(k: int, side1, side2) -> set[ox.Quad]:
    seam, a = instance("test", "seam", str(k)), Graphs.ASSERTED
    return {ox.Quad(seam, TYPE, g("Seam"), a), ox.Quad(seam, g("seamSide"), side1, a),
            ox.Quad(seam, g("seamSide"), side2, a)}


def good() -> set[ox.Quad]:
    """A shirt dressed after trousers in one outfit, with one order override; everything anchored."""
    a = Graphs.ASSERTED
    quads = pattern_quads(SHIRT, FRONT, "torso", "neckFront") | pattern_quads(SHIRT, BACK, "torso")
    quads |= pattern_quads(TROUSERS, LEG_L, "leftLeg", "waistToHipPointLeft")
    quads |= pattern_quads(TROUSERS, LEG_R, "rightLeg", "waistToHipPointRight")
    quads |= seam_quads(0, edge(FRONT, 1), edge(BACK, 1)) | seam_quads(1, edge(LEG_L, 0), edge(LEG_R, 0))
    override = instance("outfit", "test", "override", "0")
    for garment, kind, name in [(SHIRT, "Shirt", "shirt"), (TROUSERS, "Trousers", "trousers")]:
        quads |= {ox.Quad(garment, TYPE, g("Garment"), a), ox.Quad(garment, TYPE, g(kind), a),
                  ox.Quad(garment, LABEL, lit(name), a), ox.Quad(garment, g("sourceFile"), lit("test.json"), a),
                  ox.Quad(OUTFIT, g("hasGarment"), garment, a)}
    quads |= {ox.Quad(OUTFIT, TYPE, g("Outfit"), a), ox.Quad(OUTFIT, LABEL, lit("test"), a),
              ox.Quad(OUTFIT, g("body"), lit("mannequin:mean"), a),
              ox.Quad(SHIRT, g("isDressedAfter"), TROUSERS, a),
              ox.Quad(override, TYPE, g("OrderOverride"), a), ox.Quad(override, g("afterPattern"), LEG_L, a),
              ox.Quad(override, g("beforePattern"), BACK, a), ox.Quad(override, g("inOutfit"), OUTFIT, a)}
    return quads


def results(quads: set[ox.Quad]) -> tuple[bool, list[tuple[str, str | None, str, str]]]:
    store = GarmentStore(None)
    store.add(quads)
    report = validate(store)
    return report.conforms, [(r["focus"], r["path"], r["message"], r["severity"]) for r in report.results]


def quad(s, p, o, graph=Graphs.ASSERTED) -> ox.Quad:
    return ox.Quad(s, g(p) if isinstance(p, str) else p, o, graph)


def test_good_data_conforms_without_any_result():
    assert results(good()) == (True, [])


def test_pattern_needs_a_vertex_count():
    conforms, got = results(good() - {quad(FRONT, "vertexCount", lit(3))})
    assert not conforms
    assert got == [(FRONT.value, GARMENT + "vertexCount",
                    "A cloth pattern needs one integer vertexCount of at least 3.", "Violation")]


def test_pattern_needs_one_edge_per_vertex():
    data = good() - {quad(FRONT, "vertexCount", lit(3))} | {quad(FRONT, "vertexCount", lit(4))}
    assert results(data) == (False, [(FRONT.value, GARMENT + "hasEdge",
                                      "The pattern has 3 edges but 4 vertices (an outline has one edge per vertex).",
                                      "Violation")])


def test_pattern_outline_must_be_closed():
    e2 = edge(FRONT, 2)
    data = good() - {quad(e2, "endVertex", lit(0))} | {quad(e2, "endVertex", lit(1))}
    message = "The outline is not closed at vertex {}: {} edges start and {} edges end there (needs one of each)."
    assert results(data) == (False, [(FRONT.value, GARMENT + "hasEdge", message.format(0, 1, 0), "Violation"),
                                     (FRONT.value, GARMENT + "hasEdge", message.format(1, 1, 2), "Violation")])


def test_edge_needs_a_known_curvature():
    e0 = edge(BACK, 0)
    data = good() - {quad(e0, "curvature", lit("straight"))} | {quad(e0, "curvature", lit("wavy"))}
    assert results(data) == (False, [(e0.value, GARMENT + "curvature",
                                      'An edge needs exactly one curvature: "straight", "quadratic", "cubic" or "circle".',
                                      "Violation")])


def test_seam_needs_two_sides():
    seam = instance("test", "seam", "0")
    data = good() - {quad(seam, "seamSide", edge(BACK, 1))}
    assert results(data) == (False, [(seam.value, GARMENT + "seamSide",
                                      "A seam needs exactly two different sides, not 1.", "Violation")])


def test_seam_side_must_be_an_edge_of_a_pattern():
    seam, stray = instance("test", "seam", "0"), instance("test", "nowhere")
    data = good() - {quad(seam, "seamSide", edge(BACK, 1))} | {quad(seam, "seamSide", stray)}
    assert results(data) == (False, [(seam.value, GARMENT + "seamSide",
                                      "A seam side must be an edge of some cloth pattern (g:Edge with ^g:hasEdge), and "
                                      f"{stray.value} is none.",
                                      "Violation")])


def test_edge_is_in_at_most_one_seam():
    shared = edge(FRONT, 1)
    data = good() | seam_quads(2, shared, edge(BACK, 0))
    assert results(data) == (False, [(shared.value, None, "An edge is a side of at most one seam, not 2.",
                                      "Violation")])


def test_unanchored_segment_is_a_warning_only():
    data = {q for q in good() if anchor(LEG_R).value not in (q.subject.value, q.object.value)}
    assert results(data) == (True, [(
        TROUSERS.value, None,
        "Incomplete placement: the garment covers the right leg hull, where 0 of its patterns have an anchor (needs one).",
        "Warning")])


def test_segment_anchored_twice_is_a_warning():
    data = good() | pattern_quads(SHIRT, BACK, "torso", "neckBack")
    assert results(data) == (True, [(
        SHIRT.value, None,
        "Incomplete placement: the garment covers the torso hull, where 2 of its patterns have an anchor (needs one).",
        "Warning")])


def test_anchor_feature_point_must_be_on_its_segment():
    an = anchor(FRONT)
    data = good() - {quad(an, "anchorFeaturePoint", g("neckFront"))} | {
        quad(an, "anchorFeaturePoint", g("leftUpperArm"))}
    assert results(data) == (False, [(
        an.value, GARMENT + "anchorFeaturePoint", "The anchor's feature point left upper arm is not on its segment torso (Table 1).",
        "Violation")])


def test_anchor_up_vector_must_be_a_unit_vector():
    an = anchor(LEG_L)
    data = good() - {quad(an, "upV", lit(1.0))} | {quad(an, "upV", lit(2.0))}
    assert results(data) == (False, [(an.value, None, "The anchor's up-vector (0.0, 2.0) is not a unit vector.",
                                      "Violation")])


def test_garment_is_not_dressed_after_itself():
    assert results(good() | {quad(TROUSERS, "isDressedAfter", TROUSERS)}) == (False, [(
        TROUSERS.value, GARMENT + "isDressedAfter", "A garment cannot be dressed after itself.", "Violation")])


def test_dressing_order_stays_within_an_outfit():
    data = good() - {quad(OUTFIT, "hasGarment", TROUSERS)}
    other = instance("outfit", "other")
    data |= {quad(other, TYPE, g("Outfit")), quad(other, LABEL, lit("other")),
             quad(other, "hasGarment", TROUSERS)}
    assert results(data) == (False, [(
        SHIRT.value, GARMENT + "isDressedAfter",
        f"The garment is dressed after {TROUSERS.value}, but no outfit has both.", "Violation")])


def test_dressing_order_relates_garments():
    conforms, got = results(good() | {quad(SHIRT, "isDressedAfter", LEG_L)})
    assert not conforms
    assert (SHIRT.value, GARMENT + "isDressedAfter", "A garment can only be dressed after another garment.",
            "Violation") in got
    assert {r[2] for r in got} == {"A garment can only be dressed after another garment.",
                                   f"The garment is dressed after {LEG_L.value}, but no outfit has both."}


def test_garment_needs_a_label():
    assert results(good() - {quad(SHIRT, LABEL, lit("shirt"))}) == (False, [(
        SHIRT.value, RDFS + "label", "A garment needs a label (its name in the file).", "Violation")])


def test_garment_needs_a_part():
    empty = instance("test", "empty")
    data = good() | {quad(empty, TYPE, g("Skirt")), quad(empty, LABEL, lit("empty"))}
    assert results(data) == (False, [(
        empty.value, f"({GARMENT}hasPart|^{GARMENT}isPartOf)",
        "A garment needs at least one part, and its parts are cloth patterns.", "Violation")])


def test_parts_may_be_stated_as_is_part_of():
    data = {q for q in good() if q.predicate != g("hasPart")}
    data |= {quad(q.object, "isPartOf", q.subject) for q in good() if q.predicate == g("hasPart")}
    assert results(data) == (True, [])


def test_order_override_relates_two_different_patterns():
    override = instance("outfit", "test", "override", "0")
    data = good() - {quad(override, "beforePattern", BACK)} | {quad(override, "beforePattern", LEG_L)}
    assert results(data) == (False, [(
        override.value, GARMENT + "afterPattern",
        "An order override needs one afterPattern, a cloth pattern other than its beforePattern.", "Violation")])


@pytest.fixture()
def saved_store(tmp_path):
    def save(quads: set[ox.Quad]) -> str:
        store = GarmentStore(tmp_path / "store")
        store.add(quads)
        store.flush()
        del store
        return str(tmp_path / "store")
    return save


def test_cli_exit_codes_and_json(saved_store, capsys):
    path = saved_store(good())
    assert main(["validate", "--store", path]) == 0
    assert "conforms" in capsys.readouterr().out
    assert main(["validate", "--store", path, "--json"]) == 0
    assert json.loads(capsys.readouterr().out) == {"conforms": True, "results": []}


def test_cli_reports_violations_with_exit_1(saved_store, capsys):
    path = saved_store(good() - {quad(SHIRT, LABEL, lit("shirt"))})
    assert main(["validate", "--store", path, "--json"]) == 1
    out = json.loads(capsys.readouterr().out)
    assert out["conforms"] is False
    assert out["results"] == [{"focus": SHIRT.value, "path": RDFS + "label", "severity": "Violation",
                               "message": "A garment needs a label (its name in the file)."}]
    assert main(["validate", "--store", path]) == 1
    text = capsys.readouterr().out
    assert "Violation" in text and SHIRT.value in text and "1 violation" in text


def test_cli_missing_store_is_bad_input(tmp_path, capsys):
    assert main(["validate", "--store", str(tmp_path / "absent")]) == 2
    assert "absent" in capsys.readouterr().err


def test_imported_garmentcode_files_conform(shared_data):
    store = GarmentStore(None)
    import_paths(store, sorted((shared_data / "garmentcode").glob("*_specification.json")))
    report = validate(store)
    assert report.conforms
    assert all(r["severity"] == "Warning" and r["message"].startswith("Incomplete placement")
               for r in report.results)


def test_pattern_is_part_of_exactly_one_garment():
    data = good() | {quad(TROUSERS, "hasPart", FRONT)}
    assert results(data) == (False, [(FRONT.value, None,
                                      "A cloth pattern must be part of exactly one garment, not 2.", "Violation")])


def test_pattern_lies_only_on_hulls():
    data = good() | {quad(FRONT, "isLyingOn", g("leftNipple"), Graphs.GEOMETRY)}
    assert results(data) == (False, [(
        FRONT.value, GARMENT + "isLyingOn",
        f"A cloth pattern can only lie on a body segment hull, and {GARMENT}leftNipple is none.", "Violation")])


def test_edge_needs_each_field_once_with_its_type():
    e0, e1 = edge(LEG_L, 0), edge(LEG_L, 1)
    data = good() - {quad(e0, "length", lit(0.25)), quad(e1, "edgeIndex", lit(1))} | {
        quad(e1, "edgeIndex", lit("1"))}
    assert results(data) == (False, [
        (e0.value, GARMENT + "length", "An edge needs exactly one length: a positive xsd:double (metres).",
         "Violation"),
        (e1.value, GARMENT + "edgeIndex",
         "An edge needs exactly one edgeIndex: an integer of at least 0 (its position in the file).", "Violation")])


def test_anchor_needs_its_coordinates():
    an = anchor(LEG_L)
    assert results(good() - {quad(an, "anchorU", lit(0.1))}) == (False, [(
        an.value, GARMENT + "anchorU", "An anchor needs one xsd:double anchorU (metres).", "Violation")])


def test_outfit_needs_a_garment():
    empty = instance("outfit", "empty")
    data = good() | {quad(empty, TYPE, g("Outfit")), quad(empty, LABEL, lit("empty"))}
    assert results(data) == (False, [(
        empty.value, GARMENT + "hasGarment",
        "An outfit needs at least one garment, and its garments are g:Garment.", "Violation")])
