"""The dressing order of patterns: a stratified default rule outside the DL reasoner.

Default: ``isDressedAfter(A, B)`` gives ``isDressedAfterP(X, Y)`` for every pattern X of A and Y of B.
An explicit ``g:OrderOverride`` (X after Y) wins over the default for that pair in either direction.
It also wins by transitivity: a default (X after Y) is defeated when Y is explicitly after a pattern
that is already dressed after X (the paper's collar: explicitly after the pullover, which is after
the trousers, so the default "trousers after the whole shirt" no longer holds for the collar).
Layers are longest-path depths (0 = innermost). A cycle is bad input (:class:`CycleError`).
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass, field

import pyoxigraph as ox

from kb.errors import InputError
from kb.namespaces import GARMENT, RDF, RDFS, XSD, Graphs
from kb.store import GarmentStore

_G = f"<{GARMENT}"


class CycleError(InputError):
    """The dressing order of an outfit has a cycle; the message names it."""


@dataclass
class OutfitOrder:
    """The pattern order of one outfit. ``pairs``: (after, before) → "default" | "explicit"."""

    iri: str
    name: str
    garment_of: dict[str, str] = field(default_factory=dict)
    names: dict[str, str] = field(default_factory=dict)
    pairs: dict[tuple[str, str], str] = field(default_factory=dict)
    layer: dict[str, int] = field(default_factory=dict)


def compute_order(store: GarmentStore) -> dict[str, OutfitOrder]:
    """Order every outfit of the store and replace ``graph/order`` with the result."""
    outfits = _read(store)
    for outfit in outfits.values():
        _resolve(outfit)
    _write(store, outfits.values())
    return outfits


def _resolve(o: OutfitOrder) -> None:
    explicit = {pair for pair, src in o.pairs.items() if src == "explicit"}
    covered = explicit | {(b, a) for a, b in explicit}
    defaults = {pair for pair, src in o.pairs.items() if src == "default" and pair not in covered}
    graph = defaultdict(set)
    for a, b in explicit | defaults:
        graph[a].add(b)
    above = {y: _reach(graph, {b for a, b in explicit if a == y}) for y in {a for a, _ in explicit}}
    defaults = {(x, y) for x, y in defaults if x not in above.get(y, ())}
    o.pairs = {**{p: "default" for p in defaults}, **{p: "explicit" for p in explicit}}
    after = defaultdict(set)
    for a, b in o.pairs:
        after[a].add(b)
    state: dict[str, int] = {}
    for p in sorted(o.garment_of):
        _depth(p, after, state, o, [])


def _reach(graph: dict[str, set], start: set[str]) -> set[str]:
    seen, todo = set(start), list(start)
    while todo:
        for nxt in graph.get(todo.pop(), ()):
            if nxt not in seen:
                seen.add(nxt)
                todo.append(nxt)
    return seen


def _depth(p: str, after: dict[str, set], state: dict[str, int], o: OutfitOrder, path: list[str]) -> int:
    """Longest-path layer of ``p``; ``state`` -1 marks patterns on the current path (a cycle)."""
    if state.get(p) == -1:
        cycle = path[path.index(p):] + [p]
        raise CycleError(f"{o.name}: dressing order has a cycle: " + " → ".join(o.names[x] for x in cycle))
    if p not in state:
        state[p] = -1
        path.append(p)
        state[p] = 1 + max((_depth(q, after, state, o, path) for q in sorted(after[p])), default=-1)
        path.pop()
        o.layer[p] = state[p]
    return state[p]


def _read(store: GarmentStore) -> dict[str, OutfitOrder]:
    asserted = f"<{Graphs.ASSERTED.value}>"
    rows = lambda q: store.query(f"SELECT * WHERE {{ GRAPH {asserted} {{ {q} }} }}", union=False)  # noqa: E731
    outfits: dict[str, OutfitOrder] = {}
    for r in rows(f"?o a {_G}Outfit> OPTIONAL {{ ?o <{RDFS}label> ?l }}"):
        iri = r["o"].value
        outfits[iri] = OutfitOrder(iri, r["l"].value if r["l"] else iri.rsplit("/", 1)[-1])
    garments: dict[str, list[str]] = defaultdict(list)
    for r in rows(f"?o {_G}hasGarment> ?g . {{ ?g {_G}hasPart> ?p }} UNION {{ ?p {_G}isPartOf> ?g }} "
                  f"OPTIONAL {{ ?g <{RDFS}label> ?gl }} OPTIONAL {{ ?p <{RDFS}label> ?pl }}"):
        o = outfits.get(r["o"].value)
        if o is None:
            continue
        gar, pat = r["g"].value, r["p"].value
        o.garment_of[pat] = gar
        gname = r["gl"].value if r["gl"] else gar.rsplit("/", 1)[-1]
        o.names[gar] = gname
        o.names[pat] = f"{gname}/{r['pl'].value if r['pl'] else pat.rsplit('/', 1)[-1]}"
        garments[(o.iri, gar)].append(pat)
    for r in rows(f"?o {_G}hasGarment> ?a, ?b . ?a {_G}isDressedAfter> ?b"):
        o = outfits.get(r["o"].value)
        if o is not None:
            for x in garments[(o.iri, r["a"].value)]:
                for y in garments[(o.iri, r["b"].value)]:
                    o.pairs[(x, y)] = "default"
    for r in rows(f"?s a {_G}OrderOverride> ; {_G}inOutfit> ?o ; {_G}afterPattern> ?a ; {_G}beforePattern> ?b"):
        o = outfits.get(r["o"].value)
        if o is None:
            continue
        a, b = r["a"].value, r["b"].value
        for pat in (a, b):
            if pat not in o.garment_of:
                raise InputError(f"{o.name}: order override names pattern <{pat}>, which is not in the outfit")
        o.pairs[(a, b)] = "explicit"
    return outfits


def _write(store: GarmentStore, outfits) -> None:
    t = lambda s, p, o: ox.Triple(s, ox.NamedNode(p), o)  # noqa: E731
    triples = []
    for o in outfits:
        for k, ((a, b), src) in enumerate(sorted(o.pairs.items())):
            x, y = ox.NamedNode(a), ox.NamedNode(b)
            node = ox.NamedNode(f"{o.iri}/order/{k}")
            triples += [t(x, GARMENT + "isDressedAfterP", y), t(node, RDF + "type", ox.NamedNode(GARMENT + "PatternOrder")),
                        t(node, GARMENT + "afterPattern", x), t(node, GARMENT + "beforePattern", y),
                        t(node, GARMENT + "orderSource", ox.Literal(src))]
        triples += [t(ox.NamedNode(p), GARMENT + "layer", ox.Literal(str(n), datatype=ox.NamedNode(XSD + "integer")))
                    for p, n in o.layer.items()]
    store.replace_graph(Graphs.ORDER, triples)
    store.flush()
