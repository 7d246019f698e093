"""What is stated: the ontology, garment files and importers, the abstract body, the RDF store."""

from kb.lazy import lazy_api

__all__, __getattr__ = lazy_api(__name__, {
    "InputError": "kb.errors",
    "FEATURE_POINTS": "kb.anatomy", "HULLS": "kb.anatomy", "FEATURE_POINTS_ON_SEGMENT": "kb.anatomy",
    "Panel": "kb.pattern", "Edge": "kb.pattern", "Curvature": "kb.pattern", "Anchor": "kb.pattern",
    "Stitch": "kb.pattern", "Garment": "kb.pattern", "GarmentFile": "kb.pattern",
    "load_garment_file": "kb.garmentcode", "load_outfit_file": "kb.outfit", "Outfit": "kb.outfit",
    "library_garments": "kb.library", "library_outfits": "kb.library", "resolve_outfit": "kb.library",
    "garment_file_quads": "kb.extract", "outfit_quads": "kb.extract", "pattern_iris": "kb.extract",
    "outline_quads": "kb.outline", "ensure_outlines": "kb.outline",
    "import_paths": "kb.importer", "ImportReport": "kb.importer",
    "GarmentStore": "kb.store", "DEFAULT_STORE": "kb.store",
    "Graphs": "kb.namespaces", "GARMENT": "kb.namespaces", "g": "kb.namespaces",
    "instance": "kb.namespaces",
})
