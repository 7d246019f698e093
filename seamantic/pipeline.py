"""The pipeline that wires the parts: garment files → store (with geometry) → reasoner → layers.

Each step reads and writes the store, so a step can be rerun on its own (``seamantic classify``
after ``seamantic import``) and its named graph is recomputed from scratch.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

from pyoxigraph import Quad

import dataclasses

from kb.errors import InputError
from kb.extract import outfit_quads, pattern_iris
from kb.garmentcode import parse_garment, read_json
from kb.importer import ImportReport, import_paths
from kb.library import library_garments, library_outfits
from kb.namespaces import Graphs, g, instance
from kb.outfit import Outfit, parse_outfit
from kb.pattern import GarmentFile
from kb.store import GarmentStore
from physics.anchors import derive_anchors
from physics.body import Body, body_from_spec
from physics.hull import SegmentHull, segment_hulls
from physics.lying_on import garmentcode_lying_on
from physics.placement import place_garment
from physics.sdf import SDF
from reasoning.classify import classify
from reasoning.layers import layers as reasoned_layers
from reasoning.order import compute_order
from reasoning.report import ClassificationReport
from reasoning.summary import summarise

DEFAULT_BODY = "mannequin:mean"
"""The body that GarmentCode placements (and the library's) are made around: an equivalent of
GarmentCode's mean body, generated from its measurements."""


Layers = dict[tuple[str, str], int]
"""Layer (0 = innermost) per pattern, keyed by (garment, panel)."""

DRESS_BODY = "mannequin:M"
"""The body that outfits are pre-positioned on and dressed on when neither they nor the user name one."""

PLACEMENT_EDGE = 0.03
"""Edge length (m) of the pattern meshes that pre-positioning uses to find isLyingOn."""


@lru_cache(maxsize=4)
def _body(spec: str) -> tuple[Body, dict[str, SegmentHull], SDF]:
    body = body_from_spec(spec)
    return body, segment_hulls(body), SDF.from_mesh(body.mesh, 0.01)


def lying_on(gf: GarmentFile, body: str = DEFAULT_BODY) -> dict[str, str]:
    """The hull each pattern of ``gf`` mostly lies on, by geometry.

    A garment with anchors is pre-positioned on ``body`` and each pattern lies on the hull that
    pre-positioning wraps it around (the paper's reading of isLyingOn); a garment without anchors (a
    GarmentCode file) is judged from its own 3D placement around the body.
    """
    shape, hulls, sdf = _body(body)
    if any(panel.anchor is not None for panel in gf.panels.values()):
        return place_garment(gf, shape, hulls, edge_length=PLACEMENT_EDGE, sdf=sdf).hull
    return garmentcode_lying_on(gf, shape)


def geometry_quads(gf: GarmentFile, body: str = DEFAULT_BODY) -> list[Quad]:
    """``isLyingOn`` of every pattern of ``gf`` (see :func:`lying_on`), in ``graph/geometry``."""
    iris = pattern_iris(gf)
    lying = lying_on(gf, body)
    return [Quad(iris[panel], g("isLyingOn"), g(hull), Graphs.GEOMETRY)
            for panel, hull in lying.items()]


def import_with_geometry(store: GarmentStore, paths: list[str | Path], body: str = DEFAULT_BODY,
                         outline: bool = True) -> list[ImportReport]:
    """Import garment files and outfits, with ``isLyingOn`` computed from geometry, in one write;
    without ``outline``, edges and seams are read from the files when needed (``kb.outline``)."""
    return import_paths(store, paths, enrich=lambda gf: geometry_quads(gf, body), outline=outline)


def infer(store: GarmentStore, reasoner: str = "hermit") -> ClassificationReport:
    """Recompute every inferred graph: classes and isSewedWith (the DL reasoner), the pattern order
    and layers of every outfit (the default rule), and the summaries the queries start from."""
    report = classify(store, reasoner)
    compute_order(store)
    summarise(store)
    return report


def load_outfit(source: str) -> Outfit:
    """A library outfit or garment name, or an outfit or garment file, as an outfit. A garment file
    is an outfit of its garments, named after the file, without an order or a body."""
    path = library_outfits().get(source) or library_garments().get(source) or Path(source)
    if not path.is_file():
        raise InputError(f"{source}: no such outfit or garment file, library outfit "
                         f"({', '.join(library_outfits())}) or library garment ({', '.join(library_garments())})")
    data = read_json(path)
    if "outfit" in (data.get("seamantic") or {}):
        return parse_outfit(data, path)
    gf = parse_garment(data, path)
    garments = {x.name: GarmentFile(gf.path, gf.source, {p: gf.panels[p] for p in x.panels},
                                    [s for s in gf.stitches if s.a[0] in x.panels], [x])
                for x in gf.garments}
    return Outfit(gf.path, gf.source, None, garments, [], [])


def outfit_layers(outfit: Outfit) -> Layers:
    """The reasoner's pattern layers: the outfit (with ``isLyingOn`` from geometry) in an in-memory
    store, ordered by ``reasoning.layers``."""
    store = GarmentStore(None)
    store.add(outfit_quads(outfit) + [q for gf in outfit.garments.values() for q in geometry_quads(gf)])
    return {(r["garment"], r["pattern"][len(r["garment"]) + 1:]): r["layer"]
            for r in reasoned_layers(store, instance("outfit", outfit.name).value)}


def with_anchors(gf: GarmentFile) -> GarmentFile:
    """``gf`` itself if any pattern has an anchor, else a copy with anchors derived from its
    GarmentCode placement around the GarmentCode mean body (``DEFAULT_BODY``)."""
    if any(p.anchor is not None for p in gf.panels.values()):
        return gf
    mean, hulls, _ = _body(DEFAULT_BODY)
    anchors = derive_anchors(gf, mean, hulls, garmentcode_lying_on(gf, mean))
    panels = {n: dataclasses.replace(p, anchor=anchors.get(n)) for n, p in gf.panels.items()}
    return dataclasses.replace(gf, panels=panels)
