"""Garment files and outfits as RDF quads in ``graph/asserted``, in the vocabulary of
``docs/architecture.md`` (IRIs from ``kb.namespaces.instance``; lengths in metres)."""

from __future__ import annotations

from pyoxigraph import Literal, NamedNode, Quad

from kb.namespaces import LABEL, OWL, TYPE, g, instance
from kb.outfit import Outfit
from kb.outline import adder, outline_quads
from kb.pattern import GarmentFile

INDIVIDUAL = NamedNode(OWL + "NamedIndividual")


def garment_file_quads(gf: GarmentFile, outline: bool = True) -> list[Quad]:
    """Garments, patterns, anchors and ``isDirectlySewedWith`` of one garment file, under
    ``id/<source>/``; with ``outline``, also its edges and seams (``kb.outline``)."""
    return _file_quads(gf, outline)


def pattern_iris(gf: GarmentFile) -> dict[str, NamedNode]:
    """The IRI of each panel of a garment file: ``id/<source>/<garment>/<panel>``."""
    return {name: instance(gf.source, garment.name, name)
            for garment in gf.garments for name in garment.panels}


def outfit_quads(outfit: Outfit, outline: bool = True) -> list[Quad]:
    """An outfit: its garments instantiated under ``id/<outfit name>/`` (with their outlines, if
    ``outline``), ``isDressedAfter`` pairs and one ``g:OrderOverride`` node per overridden pattern pair."""
    quads = [q for gf in outfit.garments.values() for q in _file_quads(gf, outline)]
    node = instance("outfit", outfit.name)
    add = adder(quads)
    add(node, TYPE, g("Outfit"))
    add(node, TYPE, INDIVIDUAL)
    add(node, LABEL, Literal(outfit.name))
    if outfit.body is not None:
        add(node, g("body"), Literal(outfit.body))
    for local in outfit.garments:
        add(node, g("hasGarment"), instance(outfit.name, local))
    for a, b in outfit.dressed_after:
        add(instance(outfit.name, a), g("isDressedAfter"), instance(outfit.name, b))
    for k, o in enumerate(outfit.overrides):
        override = instance("outfit", outfit.name, "override", str(k))
        add(override, TYPE, g("OrderOverride"))
        add(override, g("afterPattern"), instance(outfit.name, *o.after))
        add(override, g("beforePattern"), instance(outfit.name, *o.before))
        add(override, g("inOutfit"), node)
    return quads


def _file_quads(gf: GarmentFile, outline: bool) -> list[Quad]:
    quads: list[Quad] = []
    add = adder(quads)
    pattern_iri = pattern_iris(gf)
    for garment in gf.garments:
        node = instance(gf.source, garment.name)
        add(node, TYPE, g("Garment"))
        add(node, TYPE, INDIVIDUAL)
        add(node, LABEL, Literal(garment.name))
        add(node, g("sourceFile"), Literal(gf.path))
        if garment.type:
            add(node, TYPE, g(garment.type))
        for name in garment.panels:
            pattern = pattern_iri[name]
            add(node, g("hasPart"), pattern)
            add(pattern, g("isPartOf"), node)
        if outline:
            quads += outline_quads(gf, {name: pattern_iri[name] for name in garment.panels}, node)
    for name, panel in gf.panels.items():
        pattern = pattern_iri[name]
        add(pattern, TYPE, g("ClothPattern"))
        add(pattern, TYPE, INDIVIDUAL)
        add(pattern, LABEL, Literal(name))
        add(pattern, g("vertexCount"), Literal(len(panel.vertices)))
        if panel.anchor:
            a = NamedNode(f"{pattern.value}/anchor")
            add(pattern, g("hasAnchor"), a)
            add(a, TYPE, g("Anchor"))
            add(a, g("anchorFeaturePoint"), g(panel.anchor.feature_point))
            add(a, g("anchorSegment"), g(panel.anchor.segment))
            add(a, g("anchorU"), Literal(float(panel.anchor.position[0])))
            add(a, g("anchorV"), Literal(float(panel.anchor.position[1])))
            add(a, g("upU"), Literal(float(panel.anchor.up[0])))
            add(a, g("upV"), Literal(float(panel.anchor.up[1])))
            add(g(panel.anchor.feature_point), g("liesOn"), pattern)
    sewn = set()
    for stitch in gf.stitches:
        a, b = pattern_iri[stitch.a[0]], pattern_iri[stitch.b[0]]
        if a != b:
            sewn |= {(a, b), (b, a)}
    for a, b in sorted(sewn, key=lambda pair: (pair[0].value, pair[1].value)):
        add(a, g("isDirectlySewedWith"), b)
    return quads
