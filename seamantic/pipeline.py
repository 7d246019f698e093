"""The pipeline that wires the parts: garment files → store (with geometry) → reasoner → layers.

Each step reads and writes the store, so a step can be rerun on its own (``seamantic classify``
after ``seamantic import``) and its named graph is recomputed from scratch.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

from pyoxigraph import Quad

from kb.extract import pattern_iris
from kb.importer import ImportReport, import_paths
from kb.namespaces import Graphs, g
from kb.pattern import GarmentFile
from kb.store import GarmentStore
from physics.body import Body, body_from_spec
from physics.lying_on import garmentcode_lying_on

DEFAULT_BODY = "mannequin:mean"
"""The body that GarmentCode placements (and the library's) are made around: an equivalent of
GarmentCode's mean body, generated from its measurements."""


@lru_cache(maxsize=4)
def _body(spec: str) -> Body:
    return body_from_spec(spec)


def geometry_quads(gf: GarmentFile, body: str = DEFAULT_BODY) -> list[Quad]:
    """``isLyingOn`` of every pattern of ``gf``, from its 3D placement around ``body``, in
    ``graph/geometry``."""
    iris = pattern_iris(gf)
    lying = garmentcode_lying_on(gf, _body(body))
    return [Quad(iris[panel], g("isLyingOn"), g(hull), Graphs.GEOMETRY)
            for panel, hull in lying.items()]


def import_with_geometry(store: GarmentStore, paths: list[str | Path],
                         body: str = DEFAULT_BODY) -> list[ImportReport]:
    """Import garment files and outfits, with ``isLyingOn`` computed from geometry, in one write."""
    return import_paths(store, paths, enrich=lambda gf: geometry_quads(gf, body))
