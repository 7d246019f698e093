"""Classification of garments and patterns by HermiT or Pellet, at 100k-garment scale.

A garment's classes follow from its closed module alone (see :mod:`reasoning.closure`), so garments
with the same signature (asserted types + multiset of pattern hulls and types) get the same classes.
The reasoner runs once per distinct signature: the representative modules are batched into a few
reasoner runs, fanned out over an executor, and the results mapped back by pattern position.
``isSewedWith`` is the transitive, symmetric closure of the seams within a garment: every ordered
pair of patterns of one seam-connected component, ``x isSewedWith x`` included (as HermiT infers it).
``modules="whole"`` reasons over all modules in one run instead (the reference for the fast path).
"""

from __future__ import annotations

import os
import time
from collections import defaultdict
from concurrent.futures import Executor, ProcessPoolExecutor

import pyoxigraph as ox

from kb.errors import InputError
from kb.namespaces import GARMENT, OWL, RDF, Graphs
from kb.store import GarmentStore
from reasoning import owl
from reasoning.closure import GarmentFacts, module_ntriples, read_garments
from reasoning.report import ClassificationReport, because, clash

CHUNK = 150
"""Representative modules per reasoner run (HermiT time grows faster than linearly with size)."""


class InconsistentError(Exception):
    """The asserted data contradicts the ontology; the message names the garments and the clash."""


def classify(store: GarmentStore, reasoner: str = "hermit", executor: Executor | None = None,
             modules: str = "signature") -> ClassificationReport:
    """Classify every garment and pattern in ``store``; replace ``graph/inferred`` with the result.

    ``reasoner``: "hermit" or "pellet". ``executor`` runs the reasoner chunks (default: in-process
    for one chunk, else a process pool). ``modules``: "signature" (one reasoning per distinct
    signature) or "whole" (one monolithic run). Raises :class:`InconsistentError`.
    """
    if reasoner not in owl.REASONERS:
        raise InputError(f"unknown reasoner '{reasoner}' (choose {' or '.join(owl.REASONERS)})")
    start = time.perf_counter()
    garments = read_garments(store)
    tbox = owl.tbox_ntriples(store)
    if modules == "whole":
        types, sewed, depths = _reason_whole(tbox, reasoner, garments)
    elif modules == "signature":
        types, depths = _reason_signatures(tbox, reasoner, garments, executor)
        sewed = sewed_pairs(garments)
    else:
        raise InputError(f"unknown module strategy '{modules}' (choose signature or whole)")
    report = _report(reasoner, garments, types, depths, owl.definitions(owl.tbox_world(tbox)))
    _write(store, report, sewed)
    report.seconds = time.perf_counter() - start
    return report


def sewed_pairs(garments: list[GarmentFacts]) -> set[tuple[str, str]]:
    """isSewedWith: all ordered pairs (self-pairs too) within each seam-connected set of patterns."""
    pairs = set()
    for garment in garments:
        parent = list(range(len(garment.patterns)))

        def root(i: int) -> int:
            while parent[i] != i:
                parent[i] = parent[parent[i]]
                i = parent[i]
            return i

        for a, b in garment.sewn:
            parent[root(a)] = root(b)
        components = defaultdict(list)
        for i in {i for pair in garment.sewn for i in pair}:
            components[root(i)].append(garment.patterns[i].iri)
        pairs.update((x, y) for comp in components.values() for x in comp for y in comp)
    return pairs


def _reason_signatures(tbox: bytes, reasoner: str, garments: list[GarmentFacts], executor: Executor | None):
    counting = can_count(tbox)
    groups: dict[tuple, list[GarmentFacts]] = defaultdict(list)
    for garment in garments:
        groups[garment.signature(counting)].append(garment)
    reps = [members[0] if counting else members[0].reduced() for members in groups.values()]
    chunks = [reps[i:i + CHUNK] for i in range(0, len(reps), CHUNK)]
    jobs = [(tbox, reasoner, c) for c in chunks]
    if executor is None and len(chunks) > 1:
        with ProcessPoolExecutor(max_workers=min(len(chunks), os.cpu_count() or 1)) as pool:
            results = list(pool.map(_reason_chunk, jobs))
    else:
        results = list((executor.map if executor else map)(_reason_chunk, jobs))
    failed = [c for c, r in zip(chunks, results) if r is None]
    if failed:
        bad = [g for c in failed for g in _locate(tbox, reasoner, c)]
        raise InconsistentError(_clash_message([m for g in bad for m in groups[g.signature(counting)]], tbox))
    types: dict[str, set] = {}
    for rep_types, _ in results:
        types.update(rep_types)
    for rep, members in zip(reps, groups.values()):
        by_key = {p.key: types[p.iri] for p in rep.patterns}  # equal keys, equal classes
        for garment in members:
            types[garment.iri] = types[rep.iri]
            types.update((p.iri, by_key[p.key]) for p in garment.patterns)
    return types, results[0][1] if results else {}


def can_count(tbox: bytes) -> bool:
    """Whether the TBox can tell two patterns with the same hulls and types apart by number
    (cardinality restrictions or functional part-of/lying-on properties)."""
    text = tbox.decode()
    functional = any(f"<{GARMENT}{p}> <{RDF}type> <{OWL}{kind}Property>" in text
                     for p in ("hasPart", "isPartOf", "isLyingOn") for kind in ("Functional", "InverseFunctional"))
    return functional or "Cardinality>" in text


def _reason_chunk(job) -> tuple[dict, dict] | None:
    """Reason over the modules of a chunk of garments; ``None`` if they are inconsistent."""
    tbox, reasoner, garments = job
    world = owl.tbox_world(tbox)
    owl.add_abox(world, module_ntriples(garments))
    try:
        owl.reason(world, reasoner)
    except owl.ReasonerInconsistency:
        return None
    iris = [g.iri for g in garments] + [p.iri for g in garments for p in g.patterns]
    return owl.types_of(world, iris), _depths(world)


def _reason_whole(tbox: bytes, reasoner: str, garments: list[GarmentFacts]):
    world = owl.tbox_world(tbox)
    owl.add_abox(world, module_ntriples(garments, sewing=True))
    try:
        owl.reason(world, reasoner, property_values=True)
    except owl.ReasonerInconsistency:
        bad = _locate(tbox, reasoner, garments)
        raise InconsistentError(_clash_message(bad, tbox)) from None
    patterns = {p.iri for g in garments for p in g.patterns}
    iris = [g.iri for g in garments] + sorted(patterns)
    sewed = {(a, b) for a, b in owl.property_pairs(world, "isSewedWith") if a in patterns}
    return owl.types_of(world, iris), sewed, _depths(world)


def _locate(tbox: bytes, reasoner: str, garments: list[GarmentFacts]) -> list[GarmentFacts]:
    """The garments whose own modules are inconsistent, found by bisection with the reasoner."""
    if len(garments) == 1:
        return garments
    half = len(garments) // 2
    bad = []
    for part in (garments[:half], garments[half:]):
        if _reason_chunk((tbox, reasoner, part)) is None:
            bad += _locate(tbox, reasoner, part)
    return bad


def _clash_message(bad: list[GarmentFacts], tbox: bytes) -> str:
    defs = owl.definitions(owl.tbox_world(tbox))
    words = [clash(g, defs) for g in bad[:5]]
    more = f" (and {len(bad) - 5} more inconsistent garments)" if len(bad) > 5 else ""
    return "; ".join(words) + more


def _depths(world) -> dict[str, int]:
    """Named class → number of its named superclasses (its depth, for "most specific first")."""
    return {cls.name: len(list(cls.ancestors())) for cls in world.classes() if cls.iri.startswith(GARMENT)}


def _report(reasoner, garments, types, depth, defs) -> ClassificationReport:
    report = ClassificationReport(reasoner, 0.0)
    order = lambda names: sorted(names, key=lambda n: (-depth.get(n, 0), n))  # noqa: E731
    for garment in garments:
        classes = order(types.get(garment.iri, set()))
        report.garments.append({"iri": garment.iri, "name": garment.name, "classes": classes,
                                "because": because(garment, classes[0] if classes else "Garment", defs, types)})
        for p in garment.patterns:
            report.patterns.append({"iri": p.iri, "name": p.name, "garment": garment.iri,
                                    "classes": order(types.get(p.iri, set()))})
    return report


def _write(store: GarmentStore, report: ClassificationReport, sewed: set[tuple[str, str]]) -> None:
    """Replace ``graph/inferred``: rdf:type of garments and patterns, isSewedWith; one bulk load."""
    lines = [f"<{e['iri']}> <{RDF}type> <{GARMENT}{c}> ." for e in report.garments + report.patterns
             for c in e["classes"]]
    lines += [f"<{a}> <{GARMENT}isSewedWith> <{b}> ." for a, b in sewed]
    raw = store.store
    if raw.contains_named_graph(Graphs.INFERRED):
        raw.remove_graph(Graphs.INFERRED)
    raw.load(("\n".join(lines) + "\n").encode(), format=ox.RdfFormat.N_TRIPLES, to_graph=Graphs.INFERRED)
    raw.add_graph(Graphs.INFERRED)
    store.flush()

