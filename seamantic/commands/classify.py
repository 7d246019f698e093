"""``seamantic classify``: classify every garment in the store with HermiT or Pellet."""

from __future__ import annotations

import argparse
import json
import sys

from kb.store import DEFAULT_STORE, GarmentStore
from reasoning.classify import InconsistentError
from reasoning.owl import ReasonerError
from reasoning.report import render
from seamantic.pipeline import infer

HELP = ("classify the store's garments and patterns (HermiT or Pellet); recompute the inferred, "
        "order and summary graphs")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--store", default=str(DEFAULT_STORE), help="store directory (default: %(default)s)")
    parser.add_argument("--reasoner", choices=["hermit", "pellet"], default="hermit")
    parser.add_argument("--json", action="store_true", help="print JSON (same as --format json)")
    parser.add_argument("--format", choices=["table", "markdown", "json"], default="table")


def run(args: argparse.Namespace) -> int:
    store = GarmentStore(args.store)
    try:
        report = infer(store, args.reasoner)
    except InconsistentError as exc:
        if args.json:
            print(json.dumps({"reasoner": args.reasoner, "inconsistent": str(exc)}))
        print(f"seamantic: inconsistent: {exc}", file=sys.stderr)
        return 1
    except ReasonerError as exc:  # Java failed: not bad input, no answer
        if args.debug:
            raise
        print(f"seamantic: reasoner failed: {exc}", file=sys.stderr)
        return 1
    print(render(report, "json" if args.json else args.format))
    return 0
