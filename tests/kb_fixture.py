"""A small KB written quad by quad in the vocabulary of docs/architecture.md, for query tests.

Outfit ``layered``: a shirt (collar, front, back, two sleeves), a pullover over it (front, back,
two sleeves) and trousers (two legs). An explicit override puts the shirt's collar over the
pullover's front. Outfit ``looped``: a skirt and a dress, each stated to be dressed after the other
(a cycle). The dress lacks an anchor on torsoAndLegs; the skirt is asserted a Dress but inferred a
Skirt. The file ``catalog.json`` holds a polo and a tee with the shirt's hull profile, in no outfit.
"""

from __future__ import annotations

import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from functools import cache
from pathlib import Path

from pyoxigraph import BlankNode, Literal, NamedNode, Quad

from kb.namespaces import RDF, RDFS, XSD, Graphs, g, instance
from kb.store import GarmentStore
from queries.endpoint import Endpoint, push
from reasoning.classify import classify
from reasoning.order import compute_order
from reasoning.summary import summarise
from seamantic.pipeline import import_with_geometry

TYPE = NamedNode(RDF + "type")
LABEL = NamedNode(RDFS + "label")

# garment -> (asserted type or None, inferred types, {panel: (hull, pattern class, anchored)})
GARMENTS = {
    "shirt": (None, ["UpperGarment", "Shirt"], {
        "collar": ("neck", "Collar", True), "front": ("torso", "TorsoPattern", True),
        "back": ("torso", "TorsoPattern", False), "lsleeve": ("leftArm", "Sleeve", True),
        "rsleeve": ("rightArm", "Sleeve", True)}),
    "pullover": ("Pullover", ["UpperGarment", "Pullover"], {
        "front": ("torso", "TorsoPattern", True), "back": ("torso", "TorsoPattern", False),
        "lsleeve": ("leftArm", "Sleeve", True), "rsleeve": ("rightArm", "Sleeve", True)}),
    "trousers": (None, ["Trousers"], {
        "lleg": ("leftLeg", "LegPattern", True), "rleg": ("rightLeg", "LegPattern", True)}),
    "skirt": ("Dress", ["Skirt"], {
        "front": ("bothLegs", "LegPattern", True), "back": ("bothLegs", "LegPattern", False)}),
    "dress": (None, ["Dress"], {
        "front": ("torsoAndLegs", "TorsoPattern", False), "back": ("torsoAndLegs", "TorsoPattern", False)}),
    "polo": (None, ["UpperGarment", "Shirt"], {
        "collar": ("neck", "Collar", True), "body": ("torso", "TorsoPattern", True),
        "lsleeve": ("leftArm", "Sleeve", True), "rsleeve": ("rightArm", "Sleeve", True)}),
    "tee": (None, ["UpperGarment"], {
        "band": ("neck", "Collar", True), "body": ("torso", "TorsoPattern", True),
        "lsleeve": ("leftArm", "Sleeve", True), "rsleeve": ("rightArm", "Sleeve", True)}),
}
OUTFITS = {"layered": ["shirt", "pullover", "trousers"], "looped": ["skirt", "dress"]}
CATALOG = ["polo", "tee"]
DRESSED_AFTER = {"layered": [("pullover", "shirt"), ("shirt", "trousers"), ("pullover", "trousers")],
                 "looped": [("dress", "skirt"), ("skirt", "dress")]}
OVERRIDES = {"layered": [(("shirt", "collar"), ("pullover", "front"))], "looped": []}


def integer(n: int) -> Literal:
    return Literal(str(n), datatype=NamedNode(XSD + "integer"))


def garment_iri(outfit: str, garment: str) -> NamedNode:
    return instance(outfit, garment)


def pattern_iri(outfit: str, garment: str, panel: str) -> NamedNode:
    return instance(outfit, garment, panel)


def _garment_quads(outfit: str, name: str) -> list[Quad]:
    """A garment of ``outfit`` (or of the catalog), its patterns, edges, anchors and seams."""
    asserted_type, inferred, panels = GARMENTS[name]
    A, I, G = Graphs.ASSERTED, Graphs.INFERRED, Graphs.GEOMETRY
    garment = garment_iri(outfit, name)
    quads = [Quad(garment, TYPE, g("Garment"), A), Quad(garment, LABEL, Literal(name), A),
             Quad(garment, g("sourceFile"), Literal(f"{outfit}.json"), A)]
    if asserted_type:
        quads.append(Quad(garment, TYPE, g(asserted_type), A))
    quads += [Quad(garment, TYPE, g(t), I) for t in inferred]
    patterns = []
    for panel, (hull, pclass, anchored) in panels.items():
        p = pattern_iri(outfit, name, panel)
        patterns.append(p)
        quads += [Quad(p, TYPE, g("ClothPattern"), A), Quad(p, LABEL, Literal(panel), A),
                  Quad(p, g("isPartOf"), garment, A), Quad(garment, g("hasPart"), p, A),
                  Quad(p, g("vertexCount"), integer(4), A),
                  Quad(p, g("isLyingOn"), g(hull), G), Quad(p, TYPE, g(pclass), I)]
        for i in range(4):
            edge = instance(outfit, name, panel, "edge", str(i))
            quads += [Quad(p, g("hasEdge"), edge, A), Quad(edge, TYPE, g("Edge"), A),
                      Quad(edge, g("edgeIndex"), integer(i), A)]
        if anchored:
            anchor = instance(outfit, name, panel, "anchor")
            quads += [Quad(p, g("hasAnchor"), anchor, A), Quad(anchor, TYPE, g("Anchor"), A),
                      Quad(anchor, g("anchorSegment"), g(hull), A)]
    # a ring of seams: edge 1 of each pattern to edge 3 of the next
    for k, (p, q) in enumerate(zip(patterns, patterns[1:] + patterns[:1])):
        if p == q or (len(patterns) == 2 and k == 1):
            continue
        seam = instance(outfit, "seam", f"{name}-{k}")
        quads += [Quad(seam, TYPE, g("Seam"), A),
                  Quad(seam, g("seamSide"), NamedNode(p.value + "/edge/1"), A),
                  Quad(seam, g("seamSide"), NamedNode(q.value + "/edge/3"), A),
                  Quad(p, g("isDirectlySewedWith"), q, A), Quad(q, g("isDirectlySewedWith"), p, A)]
    return quads


def _order_quads(outfit: str) -> list[Quad]:
    """isDressedAfterP by the default rule unless overridden, with provenance, and longest-path layers."""
    A, O = Graphs.ASSERTED, Graphs.ORDER
    oiri = instance("outfit", outfit)
    quads = [Quad(oiri, TYPE, g("Outfit"), A), Quad(oiri, LABEL, Literal(outfit), A),
             Quad(oiri, g("body"), Literal("mannequin:mean_all"), A)]
    quads += [Quad(oiri, g("hasGarment"), garment_iri(outfit, n), A) for n in OUTFITS[outfit]]
    quads += [Quad(garment_iri(outfit, a), g("isDressedAfter"), garment_iri(outfit, b), A)
              for a, b in DRESSED_AFTER[outfit]]
    explicit = {(pattern_iri(outfit, *a), pattern_iri(outfit, *b)) for a, b in OVERRIDES[outfit]}
    for a, b in explicit:
        node = BlankNode()
        quads += [Quad(node, TYPE, g("OrderOverride"), A), Quad(node, g("afterPattern"), a, A),
                  Quad(node, g("beforePattern"), b, A), Quad(node, g("inOutfit"), oiri, A)]
    pairs = {(pattern_iri(outfit, a, x), pattern_iri(outfit, b, y)): "default"
             for a, b in DRESSED_AFTER[outfit] for x in GARMENTS[a][2] for y in GARMENTS[b][2]}
    for a, b in explicit:
        pairs.pop((b, a), None)
        pairs[(a, b)] = "explicit"
    for (a, b), source in pairs.items():
        node = BlankNode()
        quads += [Quad(a, g("isDressedAfterP"), b, O), Quad(node, TYPE, g("PatternOrder"), O),
                  Quad(node, g("afterPattern"), a, O), Quad(node, g("beforePattern"), b, O),
                  Quad(node, g("orderSource"), Literal(source), O)]
    for p, layer in _layers(outfit, pairs).items():
        quads.append(Quad(p, g("layer"), integer(layer), O))
    return quads


def _layers(outfit: str, pairs) -> dict[NamedNode, int]:
    """Longest-path depth; patterns on a cycle keep the depth reached before it closes."""
    patterns = [pattern_iri(outfit, n, p) for n in OUTFITS[outfit] for p in GARMENTS[n][2]]
    layer = dict.fromkeys(patterns, 0)
    for _ in patterns:
        for a, b in pairs:
            layer[a] = max(layer[a], min(layer[b] + 1, len(patterns)))
    return layer


@cache
def library_store() -> GarmentStore:
    """The bundled library KB, built once per test run (read it, do not change it): imported with
    geometry, classified, ordered and summarised."""
    store = GarmentStore(None)
    import_with_geometry(store, ["library"])
    classify(store)
    compute_order(store)
    summarise(store)
    return store


LIBRARY_PARAMS = {"class": "g:Garment", "hull": "g:torso", "outfit": "id:outfit/fig6", "n": "6", "limit": "100", "offset": "0",
                  "garment": "id:fig6/shirt", "source": "garments/shirt.json"}
"""A value for every param name, naming things the library KB holds."""


def build_store(path=None) -> GarmentStore:
    """A GarmentStore (in memory, or on disk at ``path``) holding both outfits and the catalog."""
    store = GarmentStore(path)
    for outfit, garments in OUTFITS.items():
        store.add([q for n in garments for q in _garment_quads(outfit, n)] + _order_quads(outfit))
    store.add([q for n in CATALOG for q in _garment_quads("catalog", n)])
    summarise(store)
    return store


SAMPLE_PARAMS = {"class": "g:Dress", "hull": "g:torso", "outfit": "id:outfit/layered", "n": "4", "limit": "100", "offset": "0",
                 "garment": "id:layered/shirt", "source": "layered.json"}
"""A value for every param name the library uses, naming things the fixture holds."""


def oxigraph_server(tmp_path_factory):
    """Start a real ``oxigraph serve`` (in memory, union default graph) on a free 127.0.0.1 port;
    yields its base URL. Used as a session fixture by the endpoint and injection tests."""
    exe = shutil.which("oxigraph") or str(Path(sys.executable).with_name("oxigraph"))
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    log = tmp_path_factory.mktemp("oxigraph") / "serve.log"
    with open(log, "wb") as out:
        proc = subprocess.Popen([exe, "serve", "--bind", f"127.0.0.1:{port}", "--union-default-graph"],
                                stdout=out, stderr=subprocess.STDOUT)
    url = f"http://127.0.0.1:{port}"
    try:
        for _ in range(200):
            if proc.poll() is not None:
                raise RuntimeError(f"oxigraph serve exited: {log.read_text()}")
            try:
                urllib.request.urlopen(url + "/query?query=ASK%7B%7D", timeout=1).read()
                break
            except OSError:
                time.sleep(0.05)
        else:
            raise RuntimeError("oxigraph serve did not answer within 10 s")
        yield url
    finally:
        proc.terminate()
        proc.wait(timeout=10)


def pushed(server_url: str, store: GarmentStore) -> tuple[Endpoint, dict[str, int]]:
    """An endpoint on ``server_url`` holding ``store``'s graphs, and the triples sent per graph."""
    endpoint = Endpoint.at(server_url)
    return endpoint, push(store, endpoint)
