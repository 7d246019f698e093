"""The pipeline end to end: garment files → isLyingOn from geometry → HermiT/Pellet classes."""

from collections import Counter

import pytest
import yaml

from kb.namespaces import GARMENT, Graphs, instance
from kb.store import GarmentStore
from reasoning.classify import classify
from seamantic.pipeline import import_with_geometry

pytestmark = pytest.mark.xdist_group("pipeline")
"""One worker imports the stores once (see conftest.py)."""

MAIN = ("Dress", "Jumpsuit", "Skirt", "Trousers", "UpperGarment")
LIBRARY = {"trousers": "Trousers", "shirt": "Shirt", "pullover": "Pullover", "dress": "Dress",
           "skirt": "Skirt", "jacket": "Jacket"}
SHARED = {"dress_pencil": "Dress", "hoody_mean": "UpperGarment", "js_mean_all": "Jumpsuit",
          "shirt_mean": "UpperGarment"}


@pytest.fixture(scope="module")
def library_store():
    store = GarmentStore(None)
    import_with_geometry(store, ["library"])
    return store


@pytest.fixture(scope="module")
def shared_store(shared_data):
    store = GarmentStore(None)
    import_with_geometry(store, [shared_data / "garmentcode", shared_data / "gpg",
                                 shared_data / "garmentcode-samples"])
    return store


def _classes(report) -> dict[str, list[str]]:
    return {g["iri"]: g["classes"] for g in report.garments}


@pytest.mark.parametrize("reasoner", ["hermit", "pellet"])
def test_every_library_garment_gets_its_class(library_store, reasoner):
    classes = _classes(classify(library_store, reasoner))
    for name, expected in LIBRARY.items():
        assert classes[instance(name, name).value][0] == expected, name


def _hull(store, iri: str) -> str:
    rows = list(store.query("SELECT ?p ?g ?h WHERE { GRAPH ?g { ?p g:isLyingOn ?h } }",
                            {"p": instance(*iri.split("/")), "g": Graphs.GEOMETRY}))
    return rows[0]["h"].value[len(GARMENT):]


def test_islyingon_follows_the_anchors(library_store):
    assert _hull(library_store, "dress/dress/front") == "torsoAndLegs"
    assert _hull(library_store, "jacket/jacket/left_sleeve_front") == "leftArm"
    assert _hull(library_store, "sleeves/jacket/left_sleeve_front") == "rightArm"
    assert _hull(library_store, "sleeves/jacket/right_sleeve_back") == "leftArm"


def test_garmentcode_samples_classify_as_labelled(shared_store, shared_data, capsys):
    report = classify(shared_store, "hermit")
    confusion = Counter()
    for g in report.garments:
        folder = shared_data / "garmentcode-samples" / g["name"]
        if (folder / "labels.yaml").is_file():
            expected = yaml.safe_load((folder / "labels.yaml").read_text())["expected_class"]
            got = next((c for c in g["classes"] if c in MAIN), "none")
            confusion[expected, got] += 1
        elif g["name"] in SHARED:
            assert SHARED[g["name"]] in g["classes"], g["name"]
    with capsys.disabled():
        print("\nexpected -> classified: count")
        for (expected, got), n in sorted(confusion.items()):
            print(f"  {expected:>12} -> {got:<12} {n}")
    right = sum(n for (expected, got), n in confusion.items() if expected == got)
    assert sum(confusion.values()) == 200
    assert right >= 196


def test_hermit_and_pellet_agree_on_all_shared_data(shared_store):
    hermit = _classes(classify(shared_store, "hermit"))
    pellet = _classes(classify(shared_store, "pellet"))
    assert len(hermit) == 227
    assert hermit == pellet
