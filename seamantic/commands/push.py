"""``seamantic push``: upload each named graph of the store to a remote store (Graph Store protocol)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from kb.errors import InputError
from kb.store import DEFAULT_STORE, GarmentStore
from queries.endpoint import Endpoint, push

HELP = "upload each named graph of the store to a remote store (SPARQL 1.1 Graph Store protocol)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--endpoint", required=True, metavar="URL",
                        help="oxigraph serve base URL (or its /query URL)")
    parser.add_argument("--gsp", metavar="URL", help="Graph Store protocol URL (default: URL/store)")
    parser.add_argument("--store", type=Path, default=DEFAULT_STORE, help="store directory")
    parser.add_argument("--json", action="store_true", help="print triples per graph as JSON")


def run(args: argparse.Namespace) -> int:
    if not args.store.is_dir():
        raise InputError(f"{args.store}: no store here (seamantic import first, or --store DIR)")
    sent = push(GarmentStore(args.store), Endpoint.at(args.endpoint, args.gsp))
    if args.json:
        print(json.dumps(sent, indent=2))
    else:
        for graph, n in sent.items():
            print(f"{graph}: {n} triples")
    return 0
