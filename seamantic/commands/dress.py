"""``seamantic dress OUTFIT``: pre-position an outfit with the reasoner's layers, drape it, write
meshes, metrics and a picture."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from physics.materials import MATERIALS

HELP = "dress a body with an outfit: pre-position, simulate, write meshes, metrics.json and drape.png"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("outfit", metavar="OUTFIT",
                        help="library outfit or garment name (fig4, shirt, ...), or an outfit or garment file")
    parser.add_argument("--body", metavar="NAME|FILE", help="mannequin:S|M|XL|mean|mean_apart or an .obj "
                                                            "file (default: the outfit's body, else mannequin:M)")
    parser.add_argument("--out", type=Path, metavar="DIR", help="output folder (default: ./seamantic-out/dress-OUTFIT)")
    parser.add_argument("--json", action="store_true", help="print the final metrics as JSON")
    parser.add_argument("--material", default="cotton", help=f"fabric preset: {', '.join(MATERIALS)} (default: %(default)s)")
    parser.add_argument("--edge-length", type=float, default=0.01, metavar="M",
                        help="triangle side of the cloth meshes, metres (default: %(default)s)")
    parser.add_argument("--coarse-edge-length", type=float, default=0.03, metavar="M",
                        help="where longer than --edge-length, start the drape on meshes of this edge length and "
                             "carry it on at --edge-length once the seams are sewn (0: no coarse start; "
                             "default: %(default)s)")
    parser.add_argument("--max-steps", type=int, default=400, metavar="N",
                        help="step limit, 1/60 s each (default: %(default)s)")
    parser.add_argument("--switch-at", type=int, metavar="N",
                        help="step at which an outfit's order switch (Fig. 8) takes effect (default: the outfit's)")
    parser.add_argument("--no-semantic", dest="semantic", action="store_false",
                        help="drape without the semantic layering pass (and the layered contacts and untangling)")
    parser.add_argument("--no-grade", dest="grade", action="store_false",
                        help="dress the patterns as drafted (for GarmentCode's mean body), not graded to the body")
    parser.add_argument("--edge-contacts", choices=["outline", "garments", "all"], default="garments",
                        help="edges the cloth contacts check edge to edge: the panels' outlines; also where two "
                             "garments' panel insides cross; all (default: %(default)s)")
    parser.add_argument("--arch", choices=["cpu", "cuda"], default="cpu", help="Taichi backend (default: cpu)")
    parser.add_argument("--reproducible", action="store_true",
                        help="one CPU thread and IEEE arithmetic: the same drape bit for bit on every run and machine")


def run(args: argparse.Namespace) -> int:
    from seamantic.dress import dress  # Taichi prints a banner on import: only when dressing

    out = args.out or Path("seamantic-out") / f"dress-{Path(args.outfit).stem}"
    result = dress(args.outfit, args.body, out, edge_length=args.edge_length, material=args.material,
                   max_steps=args.max_steps, semantic=args.semantic, arch=args.arch, reproducible=args.reproducible,
                   grade=args.grade, edge_contacts=args.edge_contacts, switch_at=args.switch_at,
                   coarse_edge_length=args.coarse_edge_length or None)
    summary = result.summary()
    for tight in result.tight:
        print(f"warning: {tight}", file=sys.stderr)
    if args.json:
        print(json.dumps(summary, indent=2))
        return 0
    print(f"{result.outfit} on {result.body}: {result.steps} steps ({result.stopped_by}), "
          f"{result.seconds:.2f} s simulated in {result.wall_s:.1f} s")
    for key in ("penetrating_vertices_pct", "seam_gap_p95_mm", "nan", "edges_through_body", *result.extra):
        value = summary[key]
        print(f"  {key:<26} {value:.3f}" if isinstance(value, float) else f"  {key:<26} {value}")
    if result.grade is not None:
        girth = ", ".join(f"{pattern} {f:.3f}" for pattern, f in result.grade["girth"].items())
        print(f"graded: length {result.grade['length']:.3f}, girth {girth}")
    print(f"wrote {len(result.files)} files to {out}")
    return 0
