"""Wall time of ``seamantic dress fig4`` (shirt over trousers) on the default mannequin, JIT included.

Dresses the outfit two ways: as ``dress`` does by default, the drape started on 3 cm meshes and
carried on at the edge length once the seams are sewn (``physics.refine``), and the baseline, the
whole drape at the edge length. Each way runs twice a round, each run in a fresh process, the two
sharing a Taichi offline cache that starts empty: the first run compiles the kernels, the second loads
them, so the difference is the JIT. The two ways' runs alternate (cold, cold, warm, warm), so that a
drift of the machine's speed falls on both. Prints steps, how the run stopped, the solver's share and
its time per step, peak RSS and the final quality per run, the ratio of the two ways' cold runs, and
the 60 s target; with ``--rounds`` above 1, also the medians of the rounds' cold and warm runs. A drape
stops when static (``physics.cloth.ClothSolver.run``), so two runs may take different step counts on
several threads; the JIT estimate allows for that.

    python benchmarks/dress_outfit.py [--outfit fig4] [--edge-length 0.01] [--max-steps 400]
        [--coarse-edge-length 0.03] [--arch cpu] [--rounds 1]
"""

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

TARGET_S = 60.0
QUALITY = ("penetrating_vertices_pct", "seam_gap_p95_mm", "edges_through_body", "layer_violation_pct",
           "cloth_intersections")


def child(args: argparse.Namespace) -> None:
    """One dressing in this process; prints its numbers as JSON."""
    start = time.perf_counter()
    from seamantic.dress import dress

    result = dress(args.outfit, edge_length=args.edge_length, max_steps=args.max_steps, arch=args.arch,
                   metrics_every=args.max_steps, coarse_edge_length=args.coarse_edge_length or None)
    summary = result.summary()
    print(json.dumps({"total_s": time.perf_counter() - start, "solver_s": result.wall_s, "steps": result.steps,
                      "stopped_by": result.stopped_by, "vertices": int(sum(len(x) for x in result.positions.values())),
                      "rss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
                      "coarse_steps": result.stages[0]["last_step"] if len(result.stages) > 1 else 0,
                      **{k: summary[k] for k in QUALITY}}))


def dressings(ways: dict[str, float], argv: list[str]) -> dict[str, tuple[dict, dict]]:
    """A cold and a warm run of each way (its ``--coarse-edge-length``), each way on a fresh offline
    cache, the ways' runs alternating."""
    out: dict[str, list[dict]] = {way: [] for way in ways}
    with tempfile.TemporaryDirectory(prefix="ticache-") as caches:
        for _ in range(2):
            for k, (way, coarse) in enumerate(ways.items()):
                env = {**os.environ, "TI_OFFLINE_CACHE_FILE_PATH": os.path.join(caches, str(k))}
                cmd = [sys.executable, __file__, "--child", *argv, "--coarse-edge-length", str(coarse)]
                text = subprocess.run(cmd, env=env, capture_output=True, text=True, check=True).stdout
                out[way].append(json.loads(text.strip().splitlines()[-1]))
    return {way: (cold, warm) for way, (cold, warm) in out.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--outfit", default="fig4")
    parser.add_argument("--edge-length", type=float, default=0.01)
    parser.add_argument("--max-steps", type=int, default=400)
    parser.add_argument("--coarse-edge-length", type=float, default=0.03)
    parser.add_argument("--arch", default="cpu", choices=["cpu", "cuda"])
    parser.add_argument("--rounds", type=int, default=1, help="rounds of the four runs (fresh caches each)")
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.rounds < 1:
        parser.error(f"--rounds must be at least 1, got {args.rounds}")
    if args.child:
        child(args)
        return
    argv = ["--outfit", args.outfit, "--edge-length", str(args.edge_length), "--max-steps", str(args.max_steps),
            "--arch", args.arch]
    ways = {f"coarse start ({args.coarse_edge_length} m)": args.coarse_edge_length, "baseline (no coarse start)": 0.0}
    rounds = [dressings(ways, argv) for _ in range(args.rounds)]
    first = rounds[0][next(iter(ways))][0]
    print(f"{args.outfit} at {args.edge_length} m ({first['vertices']} vertices) on the default mannequin, "
          f"arch {args.arch}, max {args.max_steps} steps, {args.rounds} round(s), the ways' runs alternating")
    print(f"{'way':<28} {'run':<9} {'total s':>8} {'solver s':>9} {'steps':>6} {'s/step':>7} {'coarse':>7} "
          f"{'stopped_by':>11} {'RSS MiB':>8}  inside %  seam p95 mm  through body  violation %  crossing pairs")
    for i, done in enumerate(rounds, 1):
        for way, (cold, warm) in done.items():
            for run, r in ((f"{i} cold", cold), (f"{i} warm", warm)):
                print(f"{way:<28} {run:<9} {r['total_s']:8.1f} {r['solver_s']:9.1f} {r['steps']:6d} "
                      f"{r['solver_s'] / r['steps']:7.2f} {r['coarse_steps']:7d} {r['stopped_by']:>11} {r['rss_mib']:8.0f}  "
                      f"{r['penetrating_vertices_pct']:8.3f}  {r['seam_gap_p95_mm']:11.3f}  {r['edges_through_body']:12d}  "
                      f"{r['layer_violation_pct']:11.3f}  {r['cloth_intersections']:14d}")
    for i, done in enumerate(rounds, 1):
        (cold, warm), (base, _) = done.values()
        # a static stop may come at another step in each run (the atomics' order varies on several threads)
        jit = cold["total_s"] - warm["total_s"] - (cold["steps"] - warm["steps"]) * warm["solver_s"] / warm["steps"]
        print(f"round {i}: JIT (cold - warm, the step counts' difference at the warm run's s/step) {jit:.1f} s; "
              f"baseline / coarse start (cold) {base['total_s'] / cold['total_s']:.2f}x; target {TARGET_S:.0f} s for the "
              f"cold run -> {'ok' if cold['total_s'] <= TARGET_S else 'OVER'}")
    if len(rounds) > 1:
        for way in ways:
            cold, warm = (statistics.median(r[way][k]["total_s"] for r in rounds) for k in (0, 1))
            print(f"median of {len(rounds)} rounds, {way}: cold {cold:.1f} s, warm {warm:.1f} s")


if __name__ == "__main__":
    main()
