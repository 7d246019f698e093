"""IRIs: the TBox namespace, the named graphs of the store, and IRIs for instance data."""

from urllib.parse import quote

from pyoxigraph import NamedNode

GARMENT = "https://w3id.org/seamantic/garment#"
"""The TBox namespace (classes, properties and the body individuals of the paper)."""

ID = "https://w3id.org/seamantic/id/"
"""Instance data: garments, patterns, edges, seams, anchors, outfits."""

GRAPH = "https://w3id.org/seamantic/graph/"
RDF = "http://www.w3.org/1999/02/22-rdf-syntax-ns#"
RDFS = "http://www.w3.org/2000/01/rdf-schema#"
OWL = "http://www.w3.org/2002/07/owl#"
XSD = "http://www.w3.org/2001/XMLSchema#"


TYPE = NamedNode(RDF + "type")
LABEL = NamedNode(RDFS + "label")


def g(local: str) -> NamedNode:
    """A term of the TBox, e.g. ``g("isLyingOn")``."""
    return NamedNode(GARMENT + local)


def instance(*parts: str) -> NamedNode:
    """An instance IRI from path parts (file stem, garment, pattern, ...), each percent-encoded."""
    return NamedNode(ID + "/".join(quote(p, safe="-_.~") for p in parts))


class Graphs:
    """The store's named graphs. Each inferred graph is recomputed from scratch by its producer."""

    TBOX = NamedNode(GRAPH + "tbox")
    """The ontology (garment.ttl)."""
    ASSERTED = NamedNode(GRAPH + "asserted")
    """What import states: patterns, edges, seams, anchors, garments, outfits, dressing order."""
    GEOMETRY = NamedNode(GRAPH + "geometry")
    """isLyingOn, as computed from placed geometry."""
    INFERRED = NamedNode(GRAPH + "inferred")
    """What the DL reasoner infers: rdf:type of garments and patterns, isSewedWith."""
    ORDER = NamedNode(GRAPH + "order")
    """The stratified default rule: isDressedAfterP with its source, and layer numbers."""
    SUMMARY = NamedNode(GRAPH + "summary")
    """Per-garment summaries for selective queries (hull profile, pattern count, missing anchors)."""


PREFIXES = {
    "g": GARMENT,
    "id": ID,
    "rdf": RDF,
    "rdfs": RDFS,
    "owl": OWL,
    "xsd": XSD,
}
"""Prefixes that every query of the project may use."""
