"""A garment's outline in RDF: its patterns' edges and the seams that sew them (``graph/asserted``).

The outline is about two thirds of a garment's quads, and only seam-level questions read it, so a
large collection can be imported without it (``import_paths(..., outline=False)``). ``ensure_outlines``
then reads a garment's outline from its ``g:sourceFile`` when something needs it (a query whose header
says ``# outline: PARAM``, SHACL validation), under the IRIs a full import gives it, and keeps it.
"""

from __future__ import annotations

from collections.abc import Iterable

from pyoxigraph import Literal, NamedNode, Quad

from kb.errors import InputError
from kb.garmentcode import load_garment_file
from kb.namespaces import LABEL, TYPE, Graphs, g
from kb.pattern import GarmentFile
from kb.store import GarmentStore


def adder(quads: list[Quad]):
    """``add(s, p, o)``: append the triple to ``quads`` in ``graph/asserted``."""
    def add(s, p, o) -> None:
        quads.append(Quad(s, p, o, Graphs.ASSERTED))
    return add


def outline_quads(gf: GarmentFile, patterns: dict[str, NamedNode], garment: NamedNode) -> list[Quad]:
    """The edges of the named panels (``<pattern>/edge/<i>``) and the file's stitches among them
    (``<garment>/seam/<k>``, ``k`` the stitch's position in the file); lengths in metres."""
    quads: list[Quad] = []
    add = adder(quads)

    for name, pattern in patterns.items():
        panel = gf.panels[name]
        for i, edge in enumerate(panel.edges):
            e = _edge(pattern, i)
            add(pattern, g("hasEdge"), e)
            add(e, TYPE, g("Edge"))
            add(e, g("edgeIndex"), Literal(i))
            add(e, g("startVertex"), Literal(edge.start))
            add(e, g("endVertex"), Literal(edge.end))
            add(e, g("curvature"), Literal(edge.curvature.kind))
            add(e, g("length"), Literal(edge.length(panel.vertices)))
            if edge.label:
                add(e, LABEL, Literal(edge.label))
    for k, stitch in enumerate(gf.stitches):
        if stitch.a[0] in patterns and stitch.b[0] in patterns:
            seam = NamedNode(f"{garment.value}/seam/{k}")
            add(seam, TYPE, g("Seam"))
            add(seam, g("seamSide"), _edge(patterns[stitch.a[0]], stitch.a[1]))
            add(seam, g("seamSide"), _edge(patterns[stitch.b[0]], stitch.b[1]))
    return quads


def _edge(pattern: NamedNode, index: int) -> NamedNode:
    return NamedNode(f"{pattern.value}/edge/{index}")


_MISSING = """
SELECT ?garment ?path ?pattern ?label WHERE { GRAPH <%s> {
  ?garment a g:Garment ; g:sourceFile ?path ; g:hasPart ?pattern .
  ?pattern rdfs:label ?label .
  FILTER NOT EXISTS { ?garment g:hasPart/g:hasEdge ?edge }
} }""" % Graphs.ASSERTED.value


def ensure_outlines(store: GarmentStore, garments: Iterable[NamedNode] | None = None) -> int:
    """Load the outline of each garment (every garment when None) whose patterns have no edges in the
    store, from its source file; return how many quads were added. A file that cannot be read, or no
    longer has a pattern, raises ``InputError`` naming garment and file, and nothing is written."""
    found: dict[NamedNode, tuple[str, dict[str, NamedNode]]] = {}
    for bound in [None] if garments is None else [{"garment": x} for x in set(garments)]:
        for row in store.query(_MISSING, bound):
            garment = bound["garment"] if bound else row["garment"]
            path, patterns = found.setdefault(garment, (row["path"].value, {}))
            patterns[row["label"].value] = row["pattern"]
    quads: list[Quad] = []
    for garment, (path, patterns) in found.items():
        try:
            gf = load_garment_file(path)
        except InputError as exc:
            raise InputError(f"garment {garment.value}: its outline is not in the store, and {exc}") from None
        unknown = sorted(set(patterns) - set(gf.panels))
        if unknown:
            raise InputError(f"{path}: has no panel {unknown[0]!r}, a pattern of garment {garment.value} "
                             f"(the file changed since it was imported; import it again)")
        quads += outline_quads(gf, patterns, garment)
    store.add(quads)
    store.flush()
    return len(quads)
