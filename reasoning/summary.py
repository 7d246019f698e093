"""Summary triples that let queries start from a selective pattern instead of aggregating over
every garment: per garment its hull profile, pattern count and the hulls it lacks an anchor for, and
per garment class its number of garments. Computed from the store after classification (it reads
``isLyingOn``, the anchors and the asserted and inferred types) into ``graph/summary``.

Vocabulary (prefix ``g:``):

- ``g:coversHull`` (Garment → bsh): a hull that one of the garment's patterns ``isLyingOn``;
- ``g:hullProfile`` (Garment → xsd:string): the covered hulls' local names, sorted, space-separated;
- ``g:patternCount`` (Garment → xsd:integer): the number of its patterns (``isPartOf``);
- ``g:lacksAnchorOn`` (Garment → bsh): a covered hull that no pattern's anchor has as ``anchorSegment``;
- ``g:garmentCount`` (class → xsd:integer): garments of each ``g:`` garment class, asserted or inferred;
- a ``g:HullCoverage`` node ``<garment>/coverage/<hull>`` per covered hull: ``g:coverageOf`` the
  garment, ``g:coverageHull`` the hull, ``g:coveragePatterns`` how many of its patterns lie there;
- ``g:classSet`` (Garment → ``g:ClassSet``): one node per distinct set of ``rdf:type`` objects
  (asserted or inferred, over all graphs), ``graph/summary/classes/<digest>``, with a
  ``g:setClass`` per member, so that comparing two garments' classes joins two small sets.
"""

from __future__ import annotations

import hashlib
from collections import Counter, defaultdict

import pyoxigraph as ox

from kb.namespaces import GARMENT, RDF, Graphs, g
from kb.store import GarmentStore

TYPE = ox.NamedNode(RDF + "type")


def _objects(store: GarmentStore, predicate: str) -> dict[ox.NamedNode, set]:
    """subject → its objects of ``g:<predicate>``, over all graphs."""
    found = defaultdict(set)
    for q in store.store.quads_for_pattern(None, g(predicate), None, None):
        found[q.subject].add(q.object)
    return found


def summary_triples(store: GarmentStore) -> list[ox.Triple]:
    """The summary of every garment of the store, and the garment count of every class."""
    garments = {q.subject for q in store.store.quads_for_pattern(None, TYPE, g("Garment"), None)}
    parts = defaultdict(set)
    for q in store.store.quads_for_pattern(None, g("isPartOf"), None, None):
        parts[q.object].add(q.subject)
    lying, anchors = _objects(store, "isLyingOn"), _objects(store, "hasAnchor")
    segments = _objects(store, "anchorSegment")
    triples, counts, sets = [], Counter(), {}
    for garment in garments:
        patterns = parts.get(garment, set())
        on_hull = Counter(h for p in patterns for h in lying.get(p, ()))
        hulls = set(on_hull)
        anchored = {s for p in patterns for a in anchors.get(p, ()) for s in segments.get(a, ())}
        triples.append(ox.Triple(garment, g("patternCount"), ox.Literal(len(patterns))))
        triples += [ox.Triple(garment, g("coversHull"), h) for h in hulls]
        for hull, n in on_hull.items():
            node = ox.NamedNode(f"{garment.value}/coverage/{hull.value[len(GARMENT):]}")
            triples += [ox.Triple(node, g("coverageOf"), garment), ox.Triple(node, g("coverageHull"), hull),
                        ox.Triple(node, g("coveragePatterns"), ox.Literal(n))]
        triples += [ox.Triple(garment, g("lacksAnchorOn"), h) for h in hulls - anchored]
        profile = " ".join(sorted(h.value[len(GARMENT):] for h in hulls))
        triples.append(ox.Triple(garment, g("hullProfile"), ox.Literal(profile)))
        classes = frozenset(q.object for q in store.store.quads_for_pattern(garment, TYPE, None, None))
        counts.update(c for c in classes if c.value.startswith(GARMENT) and c != g("Garment"))
        triples.append(ox.Triple(garment, g("classSet"), sets.get(classes) or sets.setdefault(classes, _class_set(classes))))
    triples += [ox.Triple(c, g("garmentCount"), ox.Literal(n)) for c, n in counts.items()]
    triples += [ox.Triple(node, g("setClass"), c) for classes, node in sets.items() for c in classes]
    return triples


def _class_set(classes: frozenset) -> ox.NamedNode:
    digest = hashlib.sha1(" ".join(sorted(c.value for c in classes)).encode()).hexdigest()[:16]
    return ox.NamedNode(f"{Graphs.SUMMARY.value}/classes/{digest}")


def summarise(store: GarmentStore) -> int:
    """Replace ``graph/summary`` with the summary triples; returns how many were written."""
    triples = summary_triples(store)
    raw = store.store
    if raw.contains_named_graph(Graphs.SUMMARY):
        raw.remove_graph(Graphs.SUMMARY)
    raw.bulk_extend(ox.Quad(t.subject, t.predicate, t.object, Graphs.SUMMARY) for t in triples)
    raw.add_graph(Graphs.SUMMARY)
    return len(triples)
