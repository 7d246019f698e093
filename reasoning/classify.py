"""Classification of garments and patterns by HermiT or Pellet, at 100k-garment scale.

A garment's classes follow from its closed module alone (see :mod:`reasoning.closure`), so garments
with the same signature (asserted types + multiset of pattern hulls and types) get the same classes.
The reasoner runs once per distinct signature: the representative modules are batched into a few
reasoner runs, fanned out over an executor, and the results mapped back by pattern key.
``isSewedWith`` is the transitive, symmetric closure of the seams within a garment: every ordered
pair of patterns of one seam-connected group, ``x isSewedWith x`` included (as HermiT infers it).
It needs only the garments' parts and seams, so it is streamed as Turtle into ``graph/inferred``
on a writer thread while the other facts are read and the reasoner runs.
``modules="whole"`` reasons over all modules in one run instead (the reference for the fast path).
"""

from __future__ import annotations

import gc
import multiprocessing
import os
import queue
import threading
import time
from collections import defaultdict
from collections.abc import Iterable, Iterator
from concurrent.futures import Executor, ProcessPoolExecutor
from contextlib import contextmanager
from itertools import chain

import numpy as np
import pyoxigraph as ox
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from kb.errors import InputError
from kb.namespaces import GARMENT, OWL, RDF, Graphs
from kb.store import GarmentStore
from reasoning import owl
from reasoning.closure import GarmentFacts, Structure, module_ntriples, read_garments, read_structure
from reasoning.report import ClassificationReport, because, clash

CHUNK = 32
"""Representative modules per reasoner run. HermiT's time over a run grows much faster than its size:
90 modules of one or two patterns take 57 s in one run, in chunks of 30 about 3.4 s each."""
BATCH = 32 << 20
"""Bytes of Turtle per chunk handed to the writer thread (about 450k isSewedWith triples)."""
_SEWED, _TYPE = f" <{GARMENT}isSewedWith> ", f" <{RDF}type> "


class InconsistentError(Exception):
    """The asserted data contradicts the ontology; the message names the garments and the clash."""


def classify(store: GarmentStore, reasoner: str = "hermit", executor: Executor | None = None,
             modules: str = "signature", property_values: bool = True) -> ClassificationReport:
    """Classify every garment and pattern in ``store``; replace ``graph/inferred`` with the result.

    ``reasoner``: "hermit" or "pellet". ``executor`` runs the reasoner chunks (default: this
    process for one chunk, else a process pool). ``modules``: "signature" (one reasoning per distinct
    signature) or "whole" (one monolithic run; with ``property_values`` it also infers isSewedWith,
    else isSewedWith comes from the seams as in the fast path). Raises :class:`InconsistentError`
    (``graph/inferred`` is then left empty) or :class:`reasoning.owl.ReasonerError`.
    """
    if reasoner not in owl.REASONERS:
        raise InputError(f"unknown reasoner '{reasoner}' (choose {' or '.join(owl.REASONERS)})")
    if modules not in ("signature", "whole"):
        raise InputError(f"unknown module strategy '{modules}' (choose signature or whole)")
    start = time.perf_counter()
    with _without_gc():
        report = _classify(store, reasoner, executor, modules, property_values)
    report.seconds = time.perf_counter() - start
    return report


@contextmanager
def _without_gc() -> Iterator[None]:
    """Pause the cyclic garbage collector: its passes over millions of new acyclic objects (facts,
    report rows) cost more than the work itself at 100k garments."""
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


def _classify(store: GarmentStore, reasoner: str, executor: Executor | None, modules: str,
              property_values: bool) -> ClassificationReport:
    structure = read_structure(store)
    tbox = owl.tbox_ntriples(store)
    defs = owl.definitions(owl.tbox_world(tbox))
    with InferredWriter(store) as writer:
        if modules == "whole":
            garments = read_garments(store, structure)
            types, sewed, depths = _reason_whole(tbox, reasoner, garments, property_values)
            writer.write(sewed_turtle(structure) if sewed is None else _pairs_turtle(sewed))
        else:  # isSewedWith needs only the structure: it loads while the rest is read and reasoned
            writer.write(sewed_turtle(structure))
            garments = read_garments(store, structure)
            types, depths = _reason_signatures(tbox, reasoner, garments, executor)
        report = _report(reasoner, garments, types, depths, defs)
        writer.write(_types_turtle(report))
    return report


class InferredWriter:
    """Replaces ``graph/inferred`` by Turtle chunks loaded on a thread (pyoxigraph releases the GIL
    while it loads, so reading, reasoning and the report go on meanwhile). On an exception the graph
    is removed, so no partial result stays."""

    def __init__(self, store: GarmentStore) -> None:
        self.store = store
        self._pending: queue.Queue = queue.Queue()
        self._error: BaseException | None = None
        self._cancelled = threading.Event()
        self._thread = threading.Thread(target=self._load, daemon=True)

    def __enter__(self) -> InferredWriter:
        if self.store.store.contains_named_graph(Graphs.INFERRED):
            self.store.store.remove_graph(Graphs.INFERRED)
        self._thread.start()
        return self

    def write(self, statements: Iterable[str]) -> None:
        """Queue Turtle statements (each ending in a newline) in chunks; the text is made here, so
        that the loading thread never waits for the GIL."""
        for data in _batches(statements):
            if self._error is not None:
                raise self._error
            self._pending.put(data)

    def _load(self) -> None:
        while (data := self._pending.get()) is not None:
            if self._cancelled.is_set():
                continue
            try:
                self.store.store.load(data, format=ox.RdfFormat.TURTLE, to_graph=Graphs.INFERRED, lenient=True)
            except Exception as exc:  # re-raised on the main thread
                self._error = exc
                self._cancelled.set()

    def __exit__(self, kind, exc, tb) -> None:
        if kind is not None:
            self._cancelled.set()
        self._pending.put(None)
        self._thread.join()
        if kind is None and self._error is None:
            self.store.store.add_graph(Graphs.INFERRED)
        else:
            self.store.store.remove_graph(Graphs.INFERRED)
        self.store.flush()
        if kind is None and self._error is not None:
            raise self._error


def _batches(statements: Iterable[str]) -> Iterator[bytes]:
    """The statements joined into chunks of about ``BATCH`` bytes."""
    parts, size = [], 0
    for text in statements:
        parts.append(text)
        size += len(text)
        if size >= BATCH:
            yield "".join(parts).encode()
            parts, size = [], 0
    if parts:
        yield "".join(parts).encode()


def seam_groups(structure: Structure) -> Iterator[list[str]]:
    """The IRIs of each seam-connected group of patterns (within a garment); unsewn patterns are in none."""
    pairs, n = structure.seams, len(structure.patterns)
    if not len(pairs):
        return
    graph = coo_matrix((np.ones(len(pairs), dtype=np.int8), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    _, labels = connected_components(graph, directed=False)
    nodes = np.unique(pairs.ravel())
    nodes = nodes[np.argsort(labels[nodes], kind="stable")]
    iris = structure.patterns
    for group in np.split(nodes, np.flatnonzero(np.diff(labels[nodes])) + 1):
        yield [iris[i] for i in group.tolist()]


def sewed_turtle(structure: Structure) -> Iterator[str]:
    """isSewedWith as Turtle, one statement per pattern: ``<x> g:isSewedWith <y1>, <y2>, ... .``
    with every member of its seam group as object (itself included)."""
    for group in seam_groups(structure):
        members = [f"<{iri}>" for iri in group]
        objects = ", ".join(members) + " .\n"
        yield from (m + _SEWED + objects for m in members)


def _pairs_turtle(pairs: Iterable[tuple[str, str]]) -> Iterator[str]:
    return (f"<{a}>{_SEWED}<{b}> .\n" for a, b in sorted(pairs))


def _types_turtle(report: ClassificationReport) -> Iterator[str]:
    """rdf:type of every garment and pattern; the object list is built once per distinct class list."""
    objects: dict[int, str] = {}
    for entry in chain(report.garments, report.patterns):
        classes = entry["classes"]
        if classes:
            text = objects.get(id(classes))
            if text is None:
                text = objects[id(classes)] = ", ".join(f"<{GARMENT}{c}>" for c in classes) + " .\n"
            yield f"<{entry['iri']}>{_TYPE}{text}"


def _reason_signatures(tbox: bytes, reasoner: str, garments: list[GarmentFacts],
                       executor: Executor | None) -> tuple[dict, dict]:
    """Garment / pattern IRI → classes, and class depths."""
    counting = can_count(tbox)
    groups: dict[tuple, list[GarmentFacts]] = defaultdict(list)
    for garment in garments:
        groups[garment.signature(counting)].append(garment)
    reps = [members[0] if counting else members[0].reduced() for members in groups.values()]
    chunks = [reps[i:i + CHUNK] for i in range(0, len(reps), CHUNK)]
    jobs = [(tbox, reasoner, c) for c in chunks]
    if executor is not None:
        results = _gather(executor, jobs)
    elif len(chunks) > 1:  # fresh interpreters: a forked child would count the parent's pages as its own
        workers = min(len(chunks), os.cpu_count() or 1)
        with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn")) as pool:
            results = _gather(pool, jobs)
    else:
        results = [_reason_chunk(job) for job in jobs]
    failed = [c for c, r in zip(chunks, results) if r is None]
    if failed:
        bad = [g for c in failed for g in _locate(tbox, reasoner, c)]
        raise InconsistentError(_clash_message([m for g in bad for m in groups[g.signature(counting)]], tbox))
    types: dict[str, set] = {}
    for found, _ in results:
        types.update(found)
    for rep, members in zip(reps, groups.values()):
        by_key = {p.key: types[p.iri] for p in rep.patterns}  # equal keys, equal classes
        for garment in members:
            types[garment.iri] = types[rep.iri]
            types.update((p.iri, by_key[p.key]) for p in garment.patterns)
    return types, results[0][1] if results else {}


def _gather(executor: Executor, jobs: list) -> list:
    futures = [executor.submit(_reason_chunk, job) for job in jobs]
    return [f.result() for f in futures]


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


def _reason_whole(tbox: bytes, reasoner: str, garments: list[GarmentFacts], property_values: bool):
    """One run over all modules: garment / pattern IRI → classes, isSewedWith pairs (``None``
    without ``property_values``) and class depths."""
    world = owl.tbox_world(tbox)
    owl.add_abox(world, module_ntriples(garments, sewing=property_values))
    try:
        owl.reason(world, reasoner, property_values=property_values)
    except owl.ReasonerInconsistency:
        bad = _locate(tbox, reasoner, garments)
        raise InconsistentError(_clash_message(bad, tbox)) from None
    patterns = {p.iri for g in garments for p in g.patterns}
    types = owl.types_of(world, [g.iri for g in garments] + sorted(patterns))
    sewed = None
    if property_values:
        sewed = {(a, b) for a, b in owl.property_pairs(world, "isSewedWith") if a in patterns}
    return types, sewed, _depths(world)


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
    """The report; equal class sets share one ordered list (1M patterns at 100k garments)."""
    report = ClassificationReport(reasoner, 0.0)
    ordered: dict[int, tuple[set, list[str]]] = {}  # id of a class set → (the set, kept alive; its order)

    def order(names: set) -> list[str]:
        if id(names) not in ordered:
            ordered[id(names)] = names, sorted(names, key=lambda n: (-depth.get(n, 0), n))
        return ordered[id(names)][1]

    for garment in garments:
        classes = order(types.get(garment.iri, set()))
        report.garments.append({"iri": garment.iri, "name": garment.name, "classes": classes,
                                "because": because(garment, classes[0] if classes else "Garment", defs, types)})
        report.patterns.extend({"iri": p.iri, "name": p.name, "garment": garment.iri,
                                "classes": order(types.get(p.iri, set()))} for p in garment.patterns)
    return report
