"""Signature-batched classification equals one monolithic HermiT run over the same ABox."""

import random

from kb.namespaces import Graphs
from kb.store import GarmentStore
from reasoning.classify import classify
from test_classify import add_garment

GARMENTS = 150
"""The issue asks for 500: one monolithic HermiT run over 500 such garments (~750 patterns) did not
finish within 10 minutes here (2 shared cores), nor over 500 garments of ~4 patterns (293 s, alone)."""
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
    store = varied_store(GARMENTS)
    fast = classify(store, "hermit")
    whole = classify(store, "hermit", modules="whole", property_values=False)
    assert [(e["iri"], e["classes"]) for e in fast.garments] == [(e["iri"], e["classes"]) for e in whole.garments]
    assert [(p["iri"], p["classes"]) for p in fast.patterns] == [(p["iri"], p["classes"]) for p in whole.patterns]
    assert len(fast.patterns) > 200
    assert {e["classes"][0] for e in fast.garments} >= {"Trousers", "Skirt", "Dress", "Pullover", "UpperGarment",
                                                         "Garment"}


def test_is_sewed_with_matches_hermit_property_values():
    store = varied_store(80, seed=3)
    fast = classify(store, "hermit")
    fast_graph = set(store.graph_triples(Graphs.INFERRED))
    whole = classify(store, "hermit", modules="whole")  # HermiT -Y: isSewedWith inferred by HermiT
    assert [e["classes"] for e in fast.garments] == [e["classes"] for e in whole.garments]
    whole_graph = set(store.graph_triples(Graphs.INFERRED))
    assert fast_graph == whole_graph
    assert sum(1 for t in whole_graph if t.predicate.value.endswith("isSewedWith")) > 100
