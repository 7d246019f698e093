"""The RDF store: pyoxigraph, embedded on disk (or in memory), with one named graph per producer."""

from __future__ import annotations

import hashlib
import os
from collections.abc import Iterable, Mapping
from importlib import resources
from pathlib import Path

import pyoxigraph as ox

from kb.errors import InputError
from kb.namespaces import PREFIXES, Graphs

DEFAULT_STORE = Path(".seamantic") / "store"
"""Where the store lives when no ``--store DIR`` is given, relative to the working directory."""


def ontology_path(name: str = "garment.ttl") -> Path:
    """Path of a bundled ontology file (``garment.ttl`` or ``shapes.ttl``)."""
    return Path(str(resources.files("kb") / "ontology" / name))


class GarmentStore:
    """A pyoxigraph store holding the TBox, the asserted data and the inferred graphs.

    ``path=None`` gives an in-memory store. Writes of one call are transactional.
    """

    def __init__(self, path: str | os.PathLike | None = DEFAULT_STORE) -> None:
        self.path = None if path is None else Path(path)
        try:
            if self.path is None:
                self.store = ox.Store()
            else:
                self.path.mkdir(parents=True, exist_ok=True)
                self.store = ox.Store(str(self.path))
        except OSError as exc:
            raise InputError(f"{path}: cannot open the store ({exc})") from None
        self._ensure_tbox()

    def _ensure_tbox(self) -> None:
        source = ontology_path().read_bytes()
        marker = ox.Quad(Graphs.TBOX, ox.NamedNode(PREFIXES["g"] + "sourceDigest"),
                         ox.Literal(hashlib.sha256(source).hexdigest()), Graphs.TBOX)
        if marker in self.store:
            return
        if self.store.contains_named_graph(Graphs.TBOX):
            self.store.remove_graph(Graphs.TBOX)
        self.store.load(source, format=ox.RdfFormat.TURTLE, to_graph=Graphs.TBOX)
        self.store.add(marker)

    def add(self, quads: Iterable[ox.Quad]) -> None:
        """Add quads in one transaction: all of them or none."""
        self.store.extend(quads)

    def replace_graph(self, graph: ox.NamedNode, triples: Iterable[ox.Triple | ox.Quad]) -> None:
        """Replace a named graph's content with ``triples`` (recomputed graphs use this)."""
        quads = [ox.Quad(t.subject, t.predicate, t.object, graph) for t in triples]
        if self.store.contains_named_graph(graph):
            self.store.remove_graph(graph)
        self.store.extend(quads)
        self.store.add_graph(graph)

    def remove(self, quads: Iterable[ox.Quad]) -> None:
        for quad in list(quads):
            self.store.remove(quad)

    def query(self, sparql: str, bindings: Mapping[str, ox.NamedNode | ox.Literal] | None = None,
              union: bool = True):
        """Run a SPARQL query over all graphs (their union by default), with variables bound as RDF terms."""
        subs = {ox.Variable(k): v for k, v in (bindings or {}).items()}
        return self.store.query(sparql, prefixes=PREFIXES, substitutions=subs,
                                use_default_graph_as_union=union)

    def update(self, sparql: str) -> None:
        self.store.update(sparql, prefixes=PREFIXES)

    def graph_triples(self, graph: ox.NamedNode) -> list[ox.Triple]:
        return [ox.Triple(q.subject, q.predicate, q.object)
                for q in self.store.quads_for_pattern(None, None, None, graph)]

    def count(self, graph: ox.NamedNode | None = None) -> int:
        return sum(1 for _ in self.store.quads_for_pattern(None, None, None, graph))

    def dump(self, path: str | os.PathLike, format: ox.RdfFormat = ox.RdfFormat.TRIG) -> None:
        """Write the whole dataset (all named graphs) to a file."""
        self.store.dump(str(path), format=format)

    def flush(self) -> None:
        if self.path is not None:
            self.store.flush()
