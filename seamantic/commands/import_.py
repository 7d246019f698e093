"""``seamantic import PATH...``: garment files, outfits, folders or ``library`` into the store."""

from __future__ import annotations

import argparse
import json
from dataclasses import asdict

from kb.store import DEFAULT_STORE, GarmentStore
from seamantic.pipeline import DEFAULT_BODY, import_with_geometry

HELP = "import garment files, outfits, folders of them, or 'library' into the store"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("paths", nargs="+", metavar="PATH",
                        help="a garment or outfit JSON file, a folder (recursive), or 'library'")
    parser.add_argument("--store", default=DEFAULT_STORE, metavar="DIR",
                        help=f"store directory (default: {DEFAULT_STORE})")
    parser.add_argument("--body", default=DEFAULT_BODY, metavar="NAME|FILE",
                        help="the body that the files' 3D placement is around, for isLyingOn "
                             "(default: %(default)s; or an .obj with a GarmentCode segmentation)")
    parser.add_argument("--no-outline", action="store_true",
                        help="leave the patterns' edges and seams in the files (two thirds of the quads); "
                             "they are read from there when a query or validation needs them")
    parser.add_argument("--json", action="store_true", help="print the result as JSON")


def run(args: argparse.Namespace) -> int:
    reports = import_with_geometry(GarmentStore(args.store), args.paths, body=args.body,
                                   outline=not args.no_outline)
    if args.json:
        print(json.dumps({"imported": [asdict(r) for r in reports]}, indent=2))
        return 0
    rows = [(r.file, ", ".join(r.garments), str(r.patterns), str(r.stitches)) for r in reports]
    header = ("file", "garments", "patterns", "stitches")
    widths = [max(len(row[i]) for row in [header, *rows]) for i in range(4)]
    for file, garments, patterns, stitches in [header, *rows]:
        print(f"{file:<{widths[0]}}  {garments:<{widths[1]}}  {patterns:>{widths[2]}}  "
              f"{stitches:>{widths[3]}}")
    garments = sum(len(r.garments) for r in reports)
    print(f"{len(reports)} files, {garments} garments imported into {args.store}")
    return 0
