"""``seamantic validate``: check the store's data against the SHACL shapes."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from kb.errors import InputError
from kb.store import DEFAULT_STORE, GarmentStore
from reasoning.validate import validate

HELP = "check the store against the SHACL shapes (exit 1 on a violation; warnings are reported only)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--store", type=Path, default=DEFAULT_STORE, metavar="DIR",
                        help=f"the store directory (default: {DEFAULT_STORE})")
    parser.add_argument("--json", action="store_true", help='print {"conforms": bool, "results": [...]}')


def run(args: argparse.Namespace) -> int:
    if not args.store.is_dir():
        raise InputError(f"{args.store}: no store there (run `seamantic import` first)")
    report = validate(GarmentStore(args.store))
    if args.json:
        print(json.dumps({"conforms": report.conforms, "results": report.results}, indent=2))
    else:
        for r in report.results:
            print(f"{r['severity']}: {r['focus']}" + (f" [{r['path']}]" if r["path"] else ""))
            print(f"    {r['message']}")
        counts = {s: sum(r["severity"] == s for r in report.results) for s in ("Violation", "Warning", "Info")}
        summary = ", ".join(f"{n} {s.lower()}{'s' if n != 1 else ''}" for s, n in counts.items() if n)
        print(("conforms" if report.conforms else "does not conform") + (f" ({summary})" if summary else ""))
    return 0 if report.conforms else 1
