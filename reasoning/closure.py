"""The closed ABox module of a garment: its facts read from the store, plus closure axioms.

A garment's module is the garment, its patterns, the hulls they lie on and their asserted types.
The closure axioms make negation work under the open world: ``hasPart only {its patterns}``,
``isLyingOn only {its hulls}`` (``only Nothing`` without hulls), and the patterns pairwise different
(the hulls are pairwise different in the TBox). They are generated fresh from the current data on
every run and never stored.
"""

from __future__ import annotations

import json
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from functools import partial
from itertools import chain, repeat

import numpy as np
import pyoxigraph as ox

from kb.namespaces import GARMENT, OWL, RDF, RDFS, Graphs
from kb.store import GarmentStore

_ASSERTED = f"<{Graphs.ASSERTED.value}>"
_GEOMETRY = f"<{Graphs.GEOMETRY.value}>"


@dataclass(slots=True)
class PatternFacts:
    """A cloth pattern: IRI, name (its label), hulls it lies on and asserted classes (full IRIs);
    ``key`` (sorted hulls, sorted classes) is what its classes depend on."""

    iri: str
    name: str
    hulls: frozenset = frozenset()
    types: frozenset = frozenset()
    key: tuple = ((), ())


@dataclass(slots=True)
class GarmentFacts:
    """A garment: IRI, name, asserted classes, patterns (sorted by IRI) and seams (pattern
    positions, both directions as asserted: a sequence of pairs, from the store an (n, 2) array)."""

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


_NOT_CLASSES = ", ".join([*(f"<{GARMENT}{c}>" for c in ("ClothPattern", "Edge", "Seam", "Anchor")), f"<{OWL}NamedIndividual>"])


@dataclass(slots=True)
class Structure:
    """Which patterns make up which garment, and the seams: garment IRIs (sorted), the pattern IRIs
    of all garments in garment order (each garment's sorted), the pattern count of each garment and
    the asserted isDirectlySewedWith pairs within one garment as positions into ``patterns``
    (an (m, 2) array, grouped by garment)."""

    garments: list[str]
    patterns: list[str]
    sizes: np.ndarray
    seams: np.ndarray

    @property
    def owner(self) -> np.ndarray:
        """The garment position of each pattern."""
        return np.repeat(np.arange(len(self.garments)), self.sizes)


def read_structure(store: GarmentStore) -> Structure:
    """Garments, their parts (``hasPart`` or ``isPartOf``) and seams from ``graph/asserted``: what
    ``isSewedWith`` needs, read before the rest of the facts so that it can be written meanwhile."""
    has, of, sewn = f"<{GARMENT}hasPart>", f"<{GARMENT}isPartOf>", f"<{GARMENT}isDirectlySewedWith>"
    with ThreadPoolExecutor(4) as pool:  # pyoxigraph evaluates and serializes without the GIL
        tables = list(pool.map(partial(_tsv, store), [
            f"SELECT ?g WHERE {{ GRAPH {_ASSERTED} {{ ?g a <{GARMENT}Garment> }} }}",
            f"SELECT ?g ?p WHERE {{ GRAPH {_ASSERTED} {{ ?g {has} ?p }} }}",
            f"SELECT ?g ?p WHERE {{ GRAPH {_ASSERTED} {{ ?p {of} ?g FILTER NOT EXISTS {{ ?g {has} ?p }} }} }}",
            f"SELECT ?a ?b WHERE {{ GRAPH {_ASSERTED} {{ ?a {sewn} ?b }} }}"]))
    parts: dict[str, list] = {gar: [] for gar in _iris(tables[0])}
    for table in tables[1:3]:  # each (garment, pattern) pair once
        flat = _iris(table)
        for gar, pat in zip(flat[0::2], flat[1::2]):
            parts.setdefault(gar, []).append(pat)
    garments = sorted(parts)
    members = [sorted(parts[gar]) for gar in garments]
    patterns = list(chain.from_iterable(members))
    sizes = np.fromiter(map(len, members), dtype=np.int64, count=len(members))
    structure = Structure(garments, patterns, sizes, np.zeros((0, 2), dtype=np.int64))
    index = dict(zip(patterns, range(len(patterns))))
    flat = _iris(tables[3])
    ends = np.fromiter(map(index.get, flat, repeat(-1)), dtype=np.int64, count=len(flat)).reshape(-1, 2)
    owner = structure.owner
    ends = ends[(ends >= 0).all(axis=1)]
    ends = ends[owner[ends[:, 0]] == owner[ends[:, 1]]]  # seams within one garment
    structure.seams = ends[np.argsort(owner[ends[:, 0]], kind="stable")]
    return structure


def read_garments(store: GarmentStore, structure: Structure | None = None) -> list[GarmentFacts]:
    """All garments of the store with their patterns, hulls (asserted or geometry), types and seams.

    Asserted facts come from ``graph/asserted`` only, so earlier inferences never feed back. Flat
    SELECTs, one per predicate, parsed from TSV in bulk (no per-row RDF term objects). Sorted by
    garment IRI, patterns by IRI. ``structure`` is :func:`read_structure`'s result, if already read.
    """
    structure = structure or read_structure(store)
    names = dict(_pairs(store, f"SELECT ?s ?l WHERE {{ GRAPH {_ASSERTED} {{ ?s <{RDFS}label> ?l }} }}", True))
    single: dict[str, str] = {}  # pattern → its hull; patterns on several hulls also in ``several``
    several: dict[str, set] = {}
    for graph in (_ASSERTED, _GEOMETRY):
        for pat, hull in _pairs(store, f"SELECT ?p ?h WHERE {{ GRAPH {graph} {{ ?p <{GARMENT}isLyingOn> ?h }} }}"):
            if single.setdefault(pat, hull) != hull:
                several.setdefault(pat, {single[pat]}).add(hull)
    types: dict[str, set] = {}
    for s, t in _pairs(store, f"""SELECT ?s ?t WHERE {{ GRAPH {_ASSERTED} {{ ?s a ?t
            FILTER(?t NOT IN ({_NOT_CLASSES})) }} }}"""):
        if t.startswith(GARMENT):
            types.setdefault(s, set()).add(t)
    keys: dict[tuple, tuple] = {}  # key → (key, hulls, types), one object per distinct key

    def facts_key(hulls: set | frozenset, kinds: set | frozenset) -> tuple:
        key = (tuple(sorted(hulls)), tuple(sorted(kinds)))
        return keys.setdefault(key, (key, frozenset(hulls), frozenset(kinds)))

    by_hull: dict[str | None, tuple] = {}  # the usual pattern: one hull (or none), no asserted class
    garments = []
    ends = np.cumsum(structure.sizes)
    starts = ends - structure.sizes
    owners = structure.owner[structure.seams[:, 0]]
    counts = np.bincount(owners, minlength=len(structure.garments))
    seams = np.split(structure.seams - starts[owners][:, None], np.cumsum(counts)[:-1])
    for gar, start, end, sewn in zip(structure.garments, starts.tolist(), ends.tolist(), seams):
        facts = GarmentFacts(gar, names.get(gar) or _tail(gar), frozenset(types.get(gar, ()) | {_GARMENT}),
                             sewn=sewn)
        for pat in structure.patterns[start:end]:
            if pat in types or pat in several:
                key = facts_key(several.get(pat) or {single[pat]} if pat in single else (), types.get(pat, ()))
            else:
                hull = single.get(pat)
                key = by_hull.get(hull) or by_hull.setdefault(hull, facts_key(() if hull is None else (hull,), ()))
            facts.patterns.append(PatternFacts(pat, names.get(pat) or _tail(pat), key[1], key[2], key[0]))
        garments.append(facts)
    return garments


_GARMENT = GARMENT + "Garment"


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


def _tsv(store: GarmentStore, sparql: str) -> str:
    """A SELECT's results as TSV text without its header line."""
    data = store.store.query(sparql).serialize(format=ox.QueryResultsFormat.TSV).decode()
    return data[data.find("\n") + 1:]


def _iris(table: str) -> list[str]:
    """The IRIs of a TSV table of IRIs, row by row (IRIs hold no '<', '>' or whitespace)."""
    return table.replace("<", "").replace(">", "").split()


def _pairs(store: GarmentStore, sparql: str, literal: bool = False) -> zip:
    """The (IRI, IRI) rows of a two-column SELECT, or (IRI, literal value) rows if ``literal``."""
    text = _tsv(store, sparql)
    if not literal:
        flat = _iris(text)
        return zip(flat[0::2], flat[1::2])
    flat = text.replace("\n", "\t").split("\t")  # TSV escapes tabs and newlines inside literals
    return zip([s[1:-1] for s in flat[0:-1:2]], map(_literal, flat[1::2]))


def _literal(text: str) -> str:
    """The lexical value of a literal in TSV (N-Triples) syntax."""
    if text.endswith('"') and "\\" not in text:
        return text[1:-1]
    end = text.rindex('"')
    return json.loads(text[:end + 1]) if "\\" in text else text[1:end]


def _tail(iri: str) -> str:
    return iri.rsplit("/", 1)[-1]
