"""What it looks like: bodies, segment hulls, distance field, meshing, pre-positioning, cloth."""

from kb.lazy import lazy_api

__all__, __getattr__ = lazy_api(__name__, {
    "Body": "physics.body", "load_body": "physics.body", "body_from_spec": "physics.body",
    "Measurements": "physics.mannequin", "PRESETS": "physics.mannequin", "mannequin": "physics.mannequin",
    "SegmentHull": "physics.hull", "segment_hulls": "physics.hull",
    "projected_feature_points": "physics.hull",
    "SDF": "physics.sdf",
    "mesh_panel": "physics.meshing", "mesh_garment": "physics.meshing",
    "lying_on": "physics.lying_on", "garmentcode_lying_on": "physics.lying_on",
    "place_garment": "physics.placement", "place_outfit": "physics.placement",
    "PlacedGarment": "physics.placement", "derive_anchors": "physics.anchors",
    "Tight": "physics.ease", "tight_layers": "physics.ease",
    "Grade": "physics.grading", "grade_factors": "physics.grading", "grade_garment": "physics.grading",
    "render_views": "physics.render", "contact_sheet": "physics.render",
    "ClothModel": "physics.cloth", "ClothState": "physics.cloth", "ClothSolver": "physics.cloth",
    "SemanticLayering": "physics.layering",
    "layer_violation_pct": "physics.intersections", "cloth_intersections": "physics.intersections",
    "intersecting_pairs": "physics.intersections",
    "export_garments": "physics.export",
})
