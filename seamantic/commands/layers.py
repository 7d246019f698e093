"""``seamantic layers OUTFIT``: the dressing order of an outfit's patterns, by layer."""

from __future__ import annotations

import argparse
import json

from kb.library import resolve_outfit
from kb.namespaces import instance
from kb.outfit import load_outfit_file
from kb.store import DEFAULT_STORE, GarmentStore
from reasoning.layers import layers
from seamantic.pipeline import import_with_geometry

HELP = "compute the dressing order of an outfit's patterns and print their layers"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("outfit", metavar="OUTFIT", help="library outfit name (fig4 ... sleeves) or outfit file")
    parser.add_argument("--store", default=str(DEFAULT_STORE), help="store directory (default: %(default)s)")
    parser.add_argument("--json", action="store_true", help="print JSON")


def run(args: argparse.Namespace) -> int:
    store = GarmentStore(args.store)
    path = resolve_outfit(args.outfit)
    name = load_outfit_file(path).name
    iri = instance("outfit", name).value
    if not bool(store.query(f"ASK {{ <{iri}> a g:Outfit }}")):
        import_with_geometry(store, [path])
    rows = layers(store, iri)
    if args.json:
        print(json.dumps({"outfit": name, "patterns": [
            {k: r[k] for k in ("pattern", "garment", "layer", "source")} for r in rows]}, indent=2))
        return 0
    width = max([len("pattern")] + [len(r["pattern"]) for r in rows])
    print(f"layer  {'pattern':<{width}}  source")
    for r in rows:
        print(f"{r['layer']:>5}  {r['pattern']:<{width}}  {r['source']}")
    return 0
