"""``seamantic query``: run a library query or a .rq file over the store or a remote endpoint."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from kb.errors import InputError
from kb.store import DEFAULT_STORE, GarmentStore
from queries.endpoint import Endpoint, run_remote
from queries.library import library
from queries.runner import FORMATS, format_result, run_query

HELP = "run a SPARQL query of the library (or a .rq file) over the store or a remote endpoint"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("query", nargs="?", help="a library query name or a .rq file")
    parser.add_argument("--list", action="store_true", help="list the library's queries and params")
    parser.add_argument("--store", type=Path, default=DEFAULT_STORE, help="store directory")
    parser.add_argument("--endpoint", metavar="URL",
                        help="a SPARQL 1.1 endpoint (oxigraph serve base URL or its /query URL) "
                             "whose default graph is the union of its graphs")
    parser.add_argument("--param", action="append", default=[], metavar="KEY=VALUE",
                        help="bind a declared param (repeatable)")
    parser.add_argument("--format", choices=FORMATS, default="table")
    parser.add_argument("--json", action="store_true", help="the same as --format json")
    parser.add_argument("--allow-update", action="store_true", help="let a SPARQL update run")


def parse_params(pairs: list[str]) -> dict[str, str]:
    params = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep or not key:
            raise InputError(f"--param {pair!r}: expected KEY=VALUE")
        if key in params:
            raise InputError(f"--param {key!r} given twice")
        params[key] = value
    return params


def list_library(as_json: bool) -> str:
    queries = library().values()
    if as_json:
        return json.dumps([{"name": q.name, "answers": q.answers,
                            "params": [{"name": p.name, "type": p.type, "meaning": p.meaning}
                                       for p in q.params]} for q in queries], indent=2) + "\n"
    lines = []
    for q in queries:
        lines.append(f"{q.name}: {q.answers}")
        lines += [f"    --param {p.name}=<{p.type}>  {p.meaning}" for p in q.params]
    return "\n".join(lines) + "\n"


def run(args: argparse.Namespace) -> int:
    fmt = "json" if args.json else args.format
    if args.list:
        sys.stdout.write(list_library(fmt == "json"))
        return 0
    if not args.query:
        raise InputError("give a query name or a .rq file (seamantic query --list)")
    params = parse_params(args.param)
    if args.endpoint:
        result = run_remote(Endpoint.at(args.endpoint), args.query, params, args.allow_update)
    else:
        if not args.store.is_dir():
            raise InputError(f"{args.store}: no store here (seamantic import first, or --store DIR)")
        store = GarmentStore(args.store)
        result = run_query(store, args.query, params, args.allow_update)
        store.flush()
    sys.stdout.write(format_result(result, fmt))
    return 0
