"""kb.anatomy, the TBox and the JSON Schema name the same feature points, hulls and Table 1."""

import json

import rdflib

from kb.anatomy import FEATURE_POINTS, FEATURE_POINTS_ON_SEGMENT, HULLS
from kb.namespaces import GARMENT
from kb.store import ontology_path

G = rdflib.Namespace(GARMENT)


def test_anatomy_matches_the_tbox():
    tbox = rdflib.Graph().parse(ontology_path(), format="turtle")
    local = lambda term: str(term)[len(GARMENT):]  # noqa: E731
    assert {local(s) for s in tbox.subjects(rdflib.RDF.type, G.BodyFeaturePoint)} == set(FEATURE_POINTS)
    assert {local(s) for s in tbox.subjects(rdflib.RDF.type, G.BodySegmentHull)} == set(HULLS)
    pairs = {(local(s), local(o)) for s, o in tbox.subject_objects(G.featurePointsOnSegment)}
    assert pairs == {(h, p) for h, ps in FEATURE_POINTS_ON_SEGMENT.items() for p in ps}
    assert len(pairs) == 25


def test_anatomy_matches_the_schema():
    schema = json.loads(ontology_path("seamantic.schema.json").read_text())
    text = json.dumps(schema)
    for name in (*FEATURE_POINTS, *HULLS):
        assert f'"{name}"' in text
