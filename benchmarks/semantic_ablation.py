"""Semantic ablation: every scenario dressed with and without the semantic layering pass.

The two runs are otherwise the same (``seamantic.scenarios.run_scenarios``). Prints, per scenario,
the final layer violation (%), cloth intersections, penetrating vertices (%) and cloth edges through
the body with the pass, without it, and their ratio; for Fig. 8 also the steps after the order switch
until the layer violation is at most 0.5 %. Writes the drapes and the contact sheet (with the pass) under ``--out``.
Prints the wall time and the peak RSS of the largest process (``--workers``: scenarios dressed at a time,
each in its own process). ``--reproducible`` drapes on one thread with IEEE arithmetic, so that the
table is the same on every run (``physics.cloth.init``).

    python benchmarks/semantic_ablation.py [--out DIR] [--edge-length 0.03] [--max-steps 90] [--self-collision]
        [--edge-contacts outline|garments|all] [--workers 1] [--reproducible]
"""

import argparse
import resource
import time
from pathlib import Path

from physics.cloth.collision import EDGE_MODES
from seamantic.scenarios import (
    EDGE_LENGTH,
    MAX_STEPS,
    SCENARIOS,
    contact_sheet_png,
    run_scenarios,
)

METRICS = ("layer_violation_pct", "cloth_intersections", "penetrating_vertices_pct", "edges_through_body")
TARGET_PCT = 0.5


def value(result, metric: str) -> float:
    return result.extra[metric] if metric in result.extra else getattr(result, metric)


def steps_to_order(result, at: int) -> int | None:
    """Steps after ``at`` until the layer violation is at most TARGET_PCT (None: never)."""
    return next((f["step"] - at for f in result.frames if f["step"] > at and f["layer_violation_pct"] <= TARGET_PCT),
                None)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("seamantic-out/ablation"), metavar="DIR")
    parser.add_argument("--edge-length", type=float, default=EDGE_LENGTH, metavar="M")
    parser.add_argument("--max-steps", type=int, default=MAX_STEPS, metavar="N")
    parser.add_argument("--self-collision", action="store_true", help="the solver's cloth contacts on in both runs")
    parser.add_argument("--edge-contacts", choices=[m for m in EDGE_MODES if m], default="garments",
                        help="edges the cloth contacts check edge to edge (seamantic dress --edge-contacts)")
    parser.add_argument("--workers", type=int, default=1, metavar="N", help="scenarios dressed at a time")
    parser.add_argument("--reproducible", action="store_true", help="one thread, IEEE arithmetic: the same table each run")
    args = parser.parse_args()
    start = time.perf_counter()
    runs = {semantic: run_scenarios(args.out / ("with" if semantic else "without"), semantic=semantic,
                                    edge_length=args.edge_length, max_steps=args.max_steps,
                                    self_collision=args.self_collision, edge_contacts=args.edge_contacts,
                                    workers=args.workers, reproducible=args.reproducible)
            for semantic in (True, False)}
    sheet = contact_sheet_png(runs[True], args.out / "scenarios.png")
    print(f"{len(SCENARIOS)} scenarios at {args.edge_length} m, {args.max_steps} drape steps, "
          f"self collision {'on' if args.self_collision else 'off'}, edge contacts {args.edge_contacts}")
    print(f"{'scenario':<9} {'metric':<26} {'with':>9} {'without':>9} {'ratio':>7}")
    for name in SCENARIOS:
        for metric in METRICS:
            w, wo = value(runs[True][name], metric), value(runs[False][name], metric)
            ratio = f"{w / wo:7.2f}" if wo else ("      -" if not w else "    inf")
            print(f"{name:<9} {metric:<26} {w:9.3f} {wo:9.3f} {ratio}")
        at = runs[True][name].switched_at
        if at is not None:
            reached = {s: steps_to_order(runs[s][name], at) for s in (True, False)}
            print(f"{name:<9} steps after the switch at {at} to <= {TARGET_PCT} %: "
                  f"with {reached[True]}, without {reached[False] if reached[False] is not None else 'never'}")
    rss = max(resource.getrusage(who).ru_maxrss for who in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN))
    print(f"contact sheet {sheet}; {time.perf_counter() - start:.0f} s with {args.workers} worker(s), "
          f"peak RSS {rss / 1024:.0f} MiB")


if __name__ == "__main__":
    main()
