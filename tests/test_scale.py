"""Signature-batched classification equals one monolithic HermiT run over the same ABox.

On 120 garments the monolithic run is made in the test. On 500 it takes 10 to 20 minutes here
(HermiT's time over the closed modules grows with about the third power of the collection: 120
garments 14 s, 150 garments 33 s), so its result is recorded in ``reference/monolithic_hermit_500.json`` with the
digest of the TBox it ran on; ``SEAMANTIC_SLOW=1`` makes the run live, and
``python tests/test_scale.py`` records it again after a TBox change.
"""

import hashlib
import json
import os
import random
import sys
from pathlib import Path

import pytest

from kb.namespaces import Graphs
from kb.store import GarmentStore, ontology_path
from reasoning.classify import classify
from test_classify import add_garment

GARMENTS, SEED = 120, 6
"""The live comparison's collection; with this seed its garments fall in every garment class."""
REFERENCE = Path(__file__).parent / "reference" / "monolithic_hermit_500.json"
HULLS = ["neck", "leftArm", "rightArm", "torso", "leftLeg", "rightLeg", "bothLegs", "torsoAndLegs", None]


def varied_store(n: int, seed: int = 7) -> GarmentStore:
    """``n`` garments of 1-2 patterns with random hull profiles (a pattern on no hull, or on two,
    now and then), sewn together or not.

    Few patterns per garment keep the monolithic reference feasible: HermiT's time over the closed
    modules grows with about the 2.3th power of the pattern count (500 garments of 4 patterns: 293 s).
    """
    rng = random.Random(seed)
    store = GarmentStore(None)
    for k in range(n):
        patterns = {}
        for i in range(rng.randint(1, 2)):
            hulls = {rng.choice(HULLS) for _ in range(1 if rng.random() < 0.9 else 2)} - {None}
            patterns[f"p{i}"] = sorted(hulls)
        names = list(patterns)
        seams = [(a, b) for a, b in zip(names, names[1:]) if rng.random() < 0.8]
        add_garment(store, f"g{k}", patterns, seams=seams)
    return store


def test_signature_batches_match_monolithic_hermit():
    store = varied_store(GARMENTS, SEED)
    fast = classify(store, "hermit")
    whole = classify(store, "hermit", modules="whole", property_values=False)
    assert [(e["iri"], e["classes"]) for e in fast.garments] == [(e["iri"], e["classes"]) for e in whole.garments]
    assert [(p["iri"], p["classes"]) for p in fast.patterns] == [(p["iri"], p["classes"]) for p in whole.patterns]
    assert len(fast.patterns) > 170
    assert {e["classes"][0] for e in fast.garments} >= {"Trousers", "Skirt", "Dress", "Jumpsuit", "Pullover", "Shirt",
                                                         "UpperGarment", "Garment"}


def _classes(report) -> dict:
    return {"garments": [[e["iri"], e["classes"]] for e in report.garments],
            "patterns": [[p["iri"], p["classes"]] for p in report.patterns]}


def _tbox_digest() -> str:
    return hashlib.sha256(ontology_path().read_bytes()).hexdigest()


def record_reference(n: int = 500) -> dict:
    """One monolithic HermiT run over ``varied_store(n)``: every garment's and pattern's classes."""
    whole = classify(varied_store(n), "hermit", modules="whole", property_values=False)
    return {"garments_in_collection": n, "tbox_sha256": _tbox_digest(), "seconds": round(whole.seconds, 1),
            **_classes(whole)}


def test_signature_batches_match_the_recorded_monolithic_hermit_run_on_500():
    reference = json.loads(REFERENCE.read_text())
    assert reference["tbox_sha256"] == _tbox_digest(), "the TBox changed: record again (python tests/test_scale.py)"
    fast = classify(varied_store(reference["garments_in_collection"]), "hermit")
    assert len(fast.garments) == 500 and len(fast.patterns) > 700
    assert _classes(fast) == {k: reference[k] for k in ("garments", "patterns")}


@pytest.mark.skipif(not os.environ.get("SEAMANTIC_SLOW"), reason="10 to 20 minutes: set SEAMANTIC_SLOW=1")
def test_signature_batches_match_a_live_monolithic_hermit_run_on_500():
    fast = classify(varied_store(500), "hermit")
    assert _classes(fast) == {k: v for k, v in record_reference().items() if k in ("garments", "patterns")}


def test_is_sewed_with_matches_hermit_property_values():
    store = varied_store(80, seed=3)
    fast = classify(store, "hermit")
    fast_graph = set(store.graph_triples(Graphs.INFERRED))
    whole = classify(store, "hermit", modules="whole")  # HermiT -Y: isSewedWith inferred by HermiT
    assert [e["classes"] for e in fast.garments] == [e["classes"] for e in whole.garments]
    whole_graph = set(store.graph_triples(Graphs.INFERRED))
    assert fast_graph == whole_graph
    assert sum(1 for t in whole_graph if t.predicate.value.endswith("isSewedWith")) > 100


if __name__ == "__main__":  # record the monolithic reference
    REFERENCE.parent.mkdir(exist_ok=True)
    REFERENCE.write_text(json.dumps(record_reference(), indent=0) + "\n")
    print(f"wrote {REFERENCE}", file=sys.stderr)
