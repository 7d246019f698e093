"""``seamantic demo``: the main job, end to end on the bundled library.

Builds a store from the library (with isLyingOn from geometry), validates it with SHACL, classifies
every garment with HermiT, orders every outfit's patterns, then dresses the default mannequin with
each of the paper's scenarios (Fig. 6 among them: from the KB to a picture) and writes it all,
with a contact sheet of the scenarios, under ``--out``.
"""

from __future__ import annotations

import argparse
import json
import shutil
import time
from pathlib import Path

from kb.namespaces import instance
from kb.store import GarmentStore
from reasoning.layers import layers
from reasoning.report import render
from reasoning.validate import validate
from seamantic.pipeline import import_with_geometry, infer

HELP = ("build, validate, classify and order the bundled library, dress the paper's scenarios; "
        "write the results and a contact sheet under --out")
DEMO_STEPS = 40
"""Drape steps per scenario in the demo (coarse, with the cloth contacts and the layering pass as
``seamantic dress`` runs them: about 90 s in all on 2 cores)."""
DEMO_EVERY = 5
"""Steps between the frames the demo's drapes record (each frame's layering metrics cost about a
quarter of a second at 3 cm; the last step is always recorded)."""
DEMO_WORKERS = 2
"""Scenarios dressed at a time, each in its own process: on 2 cores two coarse drapes take about two
thirds of the time of one after the other. Each runs reproducibly, on one thread (``physics.cloth.init``):
the demo's pictures and figures are the same on every run."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", type=Path, default=Path("seamantic-out"), metavar="DIR",
                        help="output folder (default: %(default)s); its store is rebuilt")
    parser.add_argument("--reasoner", choices=["hermit", "pellet"], default="hermit")
    parser.add_argument("--steps", type=int, default=DEMO_STEPS, metavar="N",
                        help="drape steps per scenario (default: %(default)s; 0 skips the drapes)")


def run(args: argparse.Namespace) -> int:
    out: Path = args.out
    start = time.perf_counter()
    store_dir = out / "store"
    if store_dir.exists():
        shutil.rmtree(store_dir)
    out.mkdir(parents=True, exist_ok=True)
    store = GarmentStore(store_dir)

    imported = import_with_geometry(store, ["library"])
    garments = {name for r in imported for name in r.garments}
    patterns = sum(r.patterns for r in imported)
    seams = sum(r.stitches for r in imported)
    print(f"store     {store_dir}: {len(imported)} files, {len(garments)} garment kinds, "
          f"{patterns} patterns, {seams} seams")

    report = validate(store)
    warnings = sum(r["severity"] == "Warning" for r in report.results)
    violations = sum(r["severity"] == "Violation" for r in report.results)
    print(f"SHACL     {'conforms' if report.conforms else 'does not conform'} "
          f"({violations} violations, {warnings} warnings)")
    for r in report.results:
        print(f"          {r['severity']}: {r['focus']}: {r['message']}")

    classes = infer(store, args.reasoner)
    print(f"classify  {classes.reasoner}: {len(classes.garments)} garments in {classes.seconds:.1f} s")
    print(render(classes, "table"))

    fig6 = layers(store, instance("outfit", "fig6").value)
    print("layers    fig6 (shirt, trousers, pullover; the shirt's collar on top):")
    for row in fig6:
        print(f"          {row['layer']}  {row['pattern']:<28} {row['source']}")

    (out / "classification.md").write_text(render(classes, "markdown"))
    (out / "classification.json").write_text(render(classes, "json"))
    (out / "validation.json").write_text(json.dumps(
        {"conforms": report.conforms, "results": report.results}, indent=2))
    (out / "layers-fig6.json").write_text(json.dumps(
        {"outfit": "fig6", "patterns": [{k: r[k] for k in ("pattern", "garment", "layer", "source")}
                                        for r in fig6]}, indent=2))
    store.dump(out / "seamantic.trig")
    store.flush()
    written = "seamantic.trig, classification.md/.json, validation.json, layers-fig6.json"
    if args.steps > 0:
        from seamantic.scenarios import contact_sheet_png, run_scenarios  # Taichi: only when draping

        results = run_scenarios(out / "scenarios", max_steps=args.steps, metrics_every=DEMO_EVERY,
                                workers=DEMO_WORKERS, reproducible=True)
        for name, r in results.items():
            print(f"dress     {name:<8} {r.steps} steps ({r.stopped_by}), layer violation "
                  f"{r.extra['layer_violation_pct']:.2f} %, cloth intersections "
                  f"{r.extra['cloth_intersections']}, penetrating {r.penetrating_vertices_pct:.2f} %")
        contact_sheet_png(results, out / "scenarios.png")
        written += ", scenarios/<name>/ (meshes, metrics.json, drape.png), scenarios.png"
    print(f"wrote     {out}/: {written} ({time.perf_counter() - start:.1f} s)")
    return 0
