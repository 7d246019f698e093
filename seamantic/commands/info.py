"""``seamantic info``: what the store holds: garments, patterns, seams, outfits, anchors, graphs."""

from __future__ import annotations

import argparse
import json

from kb.namespaces import Graphs, g
from kb.store import DEFAULT_STORE, GarmentStore

HELP = "show what the store holds: garments, patterns, seams, outfits, anchors, triples per graph"

COUNTED = {"garments": "Garment", "patterns": "ClothPattern", "seams": "Seam", "outfits": "Outfit",
           "anchors": "Anchor"}
"""Reported counts: asserted individuals of these classes."""

GRAPHS = {"tbox": Graphs.TBOX, "asserted": Graphs.ASSERTED, "geometry": Graphs.GEOMETRY,
          "inferred": Graphs.INFERRED, "order": Graphs.ORDER}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--store", default=DEFAULT_STORE, metavar="DIR",
                        help=f"store directory (default: {DEFAULT_STORE})")
    parser.add_argument("--json", action="store_true", help="print the result as JSON")


def run(args: argparse.Namespace) -> int:
    store = GarmentStore(args.store)
    counts = {}
    for key, cls in COUNTED.items():
        rows = store.query(f"SELECT (COUNT(DISTINCT ?x) AS ?n) "
                           f"WHERE {{ GRAPH {Graphs.ASSERTED} {{ ?x a {g(cls)} }} }}")
        counts[key] = int(next(iter(rows))["n"].value)
    graphs = {name: store.count(graph) for name, graph in GRAPHS.items()}
    if args.json:
        print(json.dumps({**counts, "triples": graphs}, indent=2))
        return 0
    for key, n in counts.items():
        print(f"{key:<10} {n:>9}")
    print("triples per named graph:")
    for name, n in graphs.items():
        print(f"  {name:<10} {n:>9}")
    return 0
