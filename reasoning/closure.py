"""The closed ABox module of a garment: its facts read from the store, plus closure axioms.

A garment's module is the garment, its patterns, the hulls they lie on and their asserted types.
The closure axioms make negation work under the open world: ``hasPart only {its patterns}``,
``isLyingOn only {its hulls}`` (``only Nothing`` without hulls), and the patterns pairwise different
(the hulls are pairwise different in the TBox). They are generated fresh from the current data on
every run and never stored.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field

import pyoxigraph as ox

from kb.namespaces import GARMENT, OWL, RDF, RDFS, Graphs
from kb.store import GarmentStore

_ASSERTED = f"<{Graphs.ASSERTED.value}>"
_GEOMETRY = f"<{Graphs.GEOMETRY.value}>"


@dataclass(slots=True)
class PatternFacts:
    """A cloth pattern: IRI, name (its label), hulls it lies on and asserted classes (full IRIs)."""

    iri: str
    name: str
    hulls: frozenset = frozenset()
    types: frozenset = frozenset()

    @property
    def key(self) -> tuple:
        return tuple(sorted(self.hulls)), tuple(sorted(self.types))


@dataclass(slots=True)
class GarmentFacts:
    """A garment: IRI, name, asserted classes, patterns and seams (pairs of pattern positions)."""

    iri: str
    name: str
    types: frozenset = frozenset()
    patterns: list = field(default_factory=list)
    sewn: list = field(default_factory=list)

    def signature(self, counting: bool = True) -> tuple:
        """What determines the garment's classes: its types and the multiset of its pattern keys
        (their set, where the TBox cannot count patterns)."""
        keys = [p.key for p in self.patterns]
        return tuple(sorted(self.types)), tuple(sorted(keys if counting else set(keys)))

    def reduced(self) -> GarmentFacts:
        """The garment with one pattern per key: same classes where the TBox cannot count."""
        first = {}
        for p in self.patterns:
            first.setdefault(p.key, p)
        return GarmentFacts(self.iri, self.name, self.types, list(first.values()))


def read_garments(store: GarmentStore) -> list[GarmentFacts]:
    """All garments of the store with their patterns, hulls (asserted or geometry), types and seams.

    Asserted facts come from ``graph/asserted`` only, so earlier inferences never feed back.
    """
    garments: dict[str, GarmentFacts] = {}
    for gar, in _rows(store, f"SELECT ?g WHERE {{ GRAPH {_ASSERTED} {{ ?g a <{GARMENT}Garment> }} }}"):
        garments[gar] = GarmentFacts(gar, _tail(gar))
    patterns: dict[str, PatternFacts] = {}
    owner: dict[str, GarmentFacts] = {}
    for gar, pat in _rows(store, f"""SELECT DISTINCT ?g ?p WHERE {{ GRAPH {_ASSERTED} {{
            {{ ?g <{GARMENT}hasPart> ?p }} UNION {{ ?p <{GARMENT}isPartOf> ?g }} }} }}"""):
        garment = garments.setdefault(gar, GarmentFacts(gar, _tail(gar)))
        if pat not in patterns:
            patterns[pat] = PatternFacts(pat, _tail(pat))
            owner[pat] = garment
            garment.patterns.append(patterns[pat])
    for s, label in _rows(store, f"SELECT ?s ?l WHERE {{ GRAPH {_ASSERTED} {{ ?s <{RDFS}label> ?l }} }}"):
        if s in garments:
            garments[s].name = label
        elif s in patterns:
            patterns[s].name = label
    hulls: dict[str, set] = {}
    for pat, hull in _rows(store, f"""SELECT DISTINCT ?p ?h WHERE {{ VALUES ?gr {{ {_ASSERTED} {_GEOMETRY} }}
            GRAPH ?gr {{ ?p <{GARMENT}isLyingOn> ?h }} }}"""):
        hulls.setdefault(pat, set()).add(hull)
    types: dict[str, set] = {}
    for s, t in _rows(store, f"SELECT ?s ?t WHERE {{ GRAPH {_ASSERTED} {{ ?s a ?t }} }}"):
        if t.startswith(GARMENT) and (s in garments or s in patterns):
            types.setdefault(s, set()).add(t)
    for pat, facts in patterns.items():
        facts.hulls = frozenset(hulls.get(pat, ()))
        facts.types = frozenset(types.get(pat, ()))
    for gar, facts in garments.items():
        facts.types = frozenset(types.get(gar, ()) | {GARMENT + "Garment"})
    position = {p.iri: i for g in garments.values() for i, p in enumerate(g.patterns)}
    for a, b in _rows(store, f"SELECT ?a ?b WHERE {{ GRAPH {_ASSERTED} {{ ?a <{GARMENT}isDirectlySewedWith> ?b }} }}"):
        if a in owner and owner.get(b) is owner[a]:
            owner[a].sewn.append((position[a], position[b]))
    return sorted(garments.values(), key=lambda g: g.iri)


def module_ntriples(garments: list[GarmentFacts], sewing: bool = False) -> str:
    """The closed ABox modules of ``garments`` as N-Triples (with their seams if ``sewing``)."""
    lines: list[str] = []
    for k, garment in enumerate(garments):
        _module(garment, f"m{k}", lines, sewing)
    return "\n".join(lines) + "\n"


_T, _FIRST, _REST, _NIL = f"<{RDF}type>", f"<{RDF}first>", f"<{RDF}rest>", f"<{RDF}nil>"
_RESTRICTION, _ON, _ALL, _ONEOF, _CLASS = (f"<{OWL}Restriction>", f"<{OWL}onProperty>",
                                          f"<{OWL}allValuesFrom>", f"<{OWL}oneOf>", f"<{OWL}Class>")
_HAS_PART, _LYING, _SEWN = f"<{GARMENT}hasPart>", f"<{GARMENT}isLyingOn>", f"<{GARMENT}isDirectlySewedWith>"


def _module(garment: GarmentFacts, b: str, lines: list[str], sewing: bool) -> None:
    gi = f"<{garment.iri}>"
    lines.extend(f"{gi} {_T} <{t}> ." for t in sorted(garment.types))
    members = [f"<{p.iri}>" for p in garment.patterns]
    for i, (p, pi) in enumerate(zip(garment.patterns, members)):
        lines.append(f"{pi} {_T} <{GARMENT}ClothPattern> .")
        lines.extend(f"{pi} {_T} <{t}> ." for t in sorted(p.types))
        lines.append(f"{gi} {_HAS_PART} {pi} .")
        lines.extend(f"{pi} {_LYING} <{h}> ." for h in sorted(p.hulls))
        hulls = [f"<{h}>" for h in sorted(p.hulls)]
        filler = _one_of(hulls, f"{b}p{i}", lines) if hulls else f"<{OWL}Nothing>"
        _only(pi, _LYING, filler, f"{b}p{i}", lines)
    _only(gi, _HAS_PART, _one_of(members, f"{b}g", lines) if members else f"<{OWL}Nothing>", f"{b}g", lines)
    if len(members) > 1:
        lines.append(f"_:{b}d {_T} <{OWL}AllDifferent> .")
        lines.append(f"_:{b}d <{OWL}distinctMembers> {_list(members, f'{b}dl', lines)} .")
    if sewing:
        lines.extend(f"{members[x]} {_SEWN} {members[y]} ." for x, y in garment.sewn)


def _only(subject: str, prop: str, filler: str, b: str, lines: list[str]) -> None:
    """``subject rdf:type (prop only filler)``."""
    lines += [f"{subject} {_T} _:{b}r .", f"_:{b}r {_T} {_RESTRICTION} .", f"_:{b}r {_ON} {prop} .",
              f"_:{b}r {_ALL} {filler} ."]


def _one_of(members: list[str], b: str, lines: list[str]) -> str:
    lines += [f"_:{b}o {_T} {_CLASS} .", f"_:{b}o {_ONEOF} {_list(members, b + 'ol', lines)} ."]
    return f"_:{b}o"


def _list(items: list[str], b: str, lines: list[str]) -> str:
    for i, item in enumerate(items):
        rest = f"_:{b}{i + 1}" if i + 1 < len(items) else _NIL
        lines += [f"_:{b}{i} {_FIRST} {item} .", f"_:{b}{i} {_REST} {rest} ."]
    return f"_:{b}0"


def _rows(store: GarmentStore, sparql: str) -> list[tuple[str, ...]]:
    """A SELECT's rows as tuples of IRIs / literal values, parsed from TSV (fast for 100k rows)."""
    data = store.store.query(sparql).serialize(format=ox.QueryResultsFormat.TSV).decode()
    return [tuple(_term(t) for t in line.split("\t")) for line in data.splitlines()[1:] if line]


def _term(text: str) -> str:
    if text.startswith("<"):
        return text[1:-1]
    if text.startswith('"'):
        end = text.rindex('"')
        return json.loads(text[:end + 1]) if "\\" in text else text[1:end]
    return text


def _tail(iri: str) -> str:
    return iri.rsplit("/", 1)[-1]
