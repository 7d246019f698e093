"""Classification by HermiT and Pellet with closure axioms (reasoning.classify, seamantic classify)."""

import json

import pyoxigraph as ox
import pytest

from kb.namespaces import RDF, RDFS, Graphs, g, instance
from kb.store import GarmentStore
from reasoning.classify import InconsistentError, classify
from seamantic.cli import main

TYPE, LABEL = ox.NamedNode(RDF + "type"), ox.NamedNode(RDFS + "label")


def add_garment(store: GarmentStore, name: str, patterns: dict[str, list[str]], types=(), seams=(),
                source: str = "t") -> None:
    """Write a garment: ``patterns`` maps pattern name → hulls (into graph/geometry); ``seams`` are
    pattern-name pairs (isDirectlySewedWith); ``types`` asserted garment classes."""
    gi = instance(source, name)
    quads = [ox.Quad(gi, TYPE, g("Garment"), Graphs.ASSERTED), ox.Quad(gi, LABEL, ox.Literal(name), Graphs.ASSERTED)]
    quads += [ox.Quad(gi, TYPE, g(t), Graphs.ASSERTED) for t in types]
    for p, hulls in patterns.items():
        pi = instance(source, name, p)
        quads += [ox.Quad(pi, TYPE, g("ClothPattern"), Graphs.ASSERTED), ox.Quad(gi, g("hasPart"), pi, Graphs.ASSERTED),
                  ox.Quad(pi, LABEL, ox.Literal(p), Graphs.ASSERTED)]
        quads += [ox.Quad(pi, g("isLyingOn"), g(h), Graphs.GEOMETRY) for h in hulls]
    for a, b in seams:
        x, y = instance(source, name, a), instance(source, name, b)
        quads += [ox.Quad(x, g("isDirectlySewedWith"), y, Graphs.ASSERTED),
                  ox.Quad(y, g("isDirectlySewedWith"), x, Graphs.ASSERTED)]
    store.add(quads)


KINDS = {
    "trousers": ({"left_leg_f": ["leftLeg"], "right_leg_f": ["rightLeg"], "waist": []}, [("left_leg_f", "waist")]),
    "skirt": ({"front": ["bothLegs"], "back": ["bothLegs"]}, [("front", "back")]),
    "dress": ({"top": ["torso"], "skirt": ["bothLegs"]}, [("top", "skirt")]),
    "sheath": ({"body": ["torsoAndLegs"]}, []),
    "jumpsuit": ({"top": ["torso"], "left": ["leftLeg"], "right": ["rightLeg"]}, [("top", "left"), ("top", "right")]),
    "shirt": ({"front": ["torso"], "collar": ["neck"], "sleeve_l": ["leftArm"]}, [("front", "collar"), ("front", "sleeve_l")]),
    "pullover": ({"front": ["torso"], "sleeve_r": ["rightArm"]}, [("front", "sleeve_r")]),
    "vest": ({"front": ["torso"]}, []),
    "loose": ({"piece": []}, []),
}
EXPECTED = {"trousers": "Trousers", "skirt": "Skirt", "dress": "Dress", "sheath": "Dress", "jumpsuit": "Jumpsuit",
            "shirt": "Shirt", "pullover": "Pullover", "vest": "UpperGarment", "loose": "Garment"}


@pytest.fixture(scope="module")
def kinds() -> GarmentStore:
    store = GarmentStore(None)
    for name, (patterns, seams) in KINDS.items():
        add_garment(store, name, patterns, seams=seams)
    return store


@pytest.fixture(scope="module")
def hermit(kinds):
    return classify(kinds, "hermit")


def test_hermit_classifies_each_kind_with_reasons(hermit):
    report = hermit
    got = {e["name"]: e for e in report.garments}
    assert {n: e["classes"][0] for n, e in got.items()} == EXPECTED
    assert got["trousers"]["classes"] == ["Trousers", "LowerGarment", "Garment"]
    assert got["trousers"]["because"] == ("pattern 'left_leg_f' lies on leftLeg; 'right_leg_f' lies on rightLeg; "
                                          "no pattern lies on torso or torsoAndLegs")
    assert "'collar' is a Collar" in got["shirt"]["because"]
    patterns = {(p["garment"].rsplit("/", 1)[-1], p["name"]): p["classes"][0] for p in report.patterns}
    assert patterns[("shirt", "collar")] == "Collar" and patterns[("pullover", "sleeve_r")] == "Sleeve"
    assert patterns[("trousers", "waist")] == "ClothPattern"
    assert report.reasoner == "hermit" and report.seconds > 0


def test_pellet_agrees_with_hermit(kinds, hermit):
    pellet = classify(kinds, "pellet")
    assert [e["classes"] for e in pellet.garments] == [e["classes"] for e in hermit.garments]
    assert [p["classes"] for p in pellet.patterns] == [p["classes"] for p in hermit.patterns]


def test_signature_modules_match_one_whole_hermit_run(kinds):
    fast = classify(kinds, "hermit")
    fast_graph = set(kinds.graph_triples(Graphs.INFERRED))
    n = len(fast_graph)
    fast_again = classify(kinds, "hermit")
    assert kinds.count(Graphs.INFERRED) == n and fast_again.garments == fast.garments
    whole = classify(kinds, "hermit", modules="whole")
    assert [e["classes"] for e in fast.garments] == [e["classes"] for e in whole.garments]
    assert set(kinds.graph_triples(Graphs.INFERRED)) == fast_graph


def test_inferred_graph_holds_types_and_sewing(kinds):
    classify(kinds)
    sewed = {(r["a"].value.rsplit("/", 1)[-1], r["b"].value.rsplit("/", 1)[-1]) for r in kinds.query(
        f"SELECT * WHERE {{ GRAPH <{Graphs.INFERRED.value}> {{ ?a g:isSewedWith ?b }} "
        f"?a g:isPartOf|^g:hasPart <{instance('t', 'shirt').value}> }}")}
    names = {"front", "collar", "sleeve_l"}
    assert sewed == {(a, b) for a in names for b in names}
    skirt = kinds.query(f"ASK {{ GRAPH <{Graphs.INFERRED.value}> {{ <{instance('t', 'skirt').value}> a g:LowerGarment }} }}")
    assert bool(skirt)


def test_asserted_skirt_with_leg_patterns_is_inconsistent():
    store = GarmentStore(None)
    add_garment(store, "vest", KINDS["vest"][0])
    add_garment(store, "x", {"front": ["bothLegs"], "y": ["leftLeg"]}, types=["Skirt"])
    for reasoner in ("hermit", "pellet"):
        with pytest.raises(InconsistentError) as err:
            classify(store, reasoner)
        assert str(err.value) == ("garment 'x' is asserted Skirt, but pattern 'y' lies on leftLeg; "
                                  "Skirt admits no pattern on leftLeg")


def test_cli_classify_json_and_inconsistency(tmp_path, capsys):
    store = GarmentStore(tmp_path / "store")
    add_garment(store, "trousers", KINDS["trousers"][0], seams=KINDS["trousers"][1])
    store.flush()
    del store
    assert main(["classify", "--store", str(tmp_path / "store"), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["reasoner"] == "hermit" and out["garments"][0]["classes"][0] == "Trousers"
    assert set(out["garments"][0]) == {"iri", "name", "classes", "because"}
    store = GarmentStore(tmp_path / "store")
    add_garment(store, "bad", {"front": ["torso"]}, types=["Skirt"])
    store.flush()
    del store
    assert main(["classify", "--store", str(tmp_path / "store"), "--format", "markdown"]) == 1
    err = capsys.readouterr().err
    assert "garment 'bad' is asserted Skirt, but" in err and "Exception" not in err
