"""SHACL validation of the store (kb/ontology/shapes.ttl) through pyshacl.

The data graph is graph/asserted plus graph/geometry, merged with the store's TBox (subclasses, the
body individuals, Table 1) into one in-memory pyoxigraph store that pyshacl reads through oxrdflib,
so that the shapes' SPARQL runs on Oxigraph's engine rather than rdflib's. Warnings, such as a
garment without anchors, do not break conformance.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import pyoxigraph as ox
import pyshacl
import rdflib
from oxrdflib import OxigraphStore
from rdflib.collection import Collection
from rdflib.graph import DATASET_DEFAULT_GRAPH_ID
from rdflib.namespace import SH

from kb.namespaces import Graphs
from kb.outline import ensure_outlines
from kb.store import GarmentStore, ontology_path

_SEVERITY_ORDER = {"Violation": 0, "Warning": 1, "Info": 2}


@dataclass
class ValidationReport:
    """``conforms``: no sh:Violation. ``results``: ``{focus, path, message, severity}`` dicts, with IRIs
    as strings, ``path`` in SPARQL property-path syntax (or None) and severity "Violation", "Warning"
    or "Info"; sorted by severity, focus, path and message."""

    conforms: bool
    results: list[dict] = field(default_factory=list)


def _data_graph(store: GarmentStore) -> rdflib.Graph:
    """graph/asserted + graph/geometry + graph/tbox as the default graph of a fresh in-memory store."""
    merged = ox.Store()
    for graph in (Graphs.ASSERTED, Graphs.GEOMETRY, Graphs.TBOX):
        merged.load(store.store.dump(format=ox.RdfFormat.N_TRIPLES, from_graph=graph),
                    format=ox.RdfFormat.N_TRIPLES)
    return rdflib.Graph(store=OxigraphStore(store=merged), identifier=DATASET_DEFAULT_GRAPH_ID)


def _path(report: rdflib.Graph, path) -> str | None:
    """A SHACL path as SPARQL property-path text."""
    if path is None:
        return None
    inverse = report.value(path, SH.inversePath)
    if inverse is not None:
        return "^" + _path(report, inverse)
    alternatives = report.value(path, SH.alternativePath)
    if alternatives is not None:
        return "(" + "|".join(_path(report, p) for p in Collection(report, alternatives)) + ")"
    return str(path)


def _results(report: rdflib.Graph) -> list[dict]:
    results = []  # top-level results only: the nested sh:detail results of sh:node are left out
    for result in report.objects(None, SH.result):
        results.append({
            "focus": str(report.value(result, SH.focusNode)),
            "path": _path(report, report.value(result, SH.resultPath)),
            "message": str(report.value(result, SH.resultMessage)),
            "severity": str(report.value(result, SH.resultSeverity)).rsplit("#", 1)[-1],
        })
    return sorted(results, key=lambda r: (_SEVERITY_ORDER.get(r["severity"], 3), r["focus"],
                                          r["path"] or "", r["message"]))


def validate(store: GarmentStore) -> ValidationReport:
    """Validate graph/asserted + graph/geometry of ``store`` against the project's SHACL shapes;
    outlines left in their files at import are loaded first (``kb.outline.ensure_outlines``)."""
    ensure_outlines(store)
    shapes = rdflib.Graph().parse(ontology_path("shapes.ttl"), format="turtle")
    _, report, text = pyshacl.validate(_data_graph(store), shacl_graph=shapes, inference="none",
                                       advanced=True, allow_warnings=True, inplace=True)
    if not isinstance(report, rdflib.Graph):  # pyshacl's ValidationFailure: the shapes are at fault
        raise RuntimeError(f"{ontology_path('shapes.ttl')}: {text}")
    results = _results(report)
    return ValidationReport(conforms=not any(r["severity"] == "Violation" for r in results),
                            results=results)
