"""Wall time of ``seamantic dress fig4`` (shirt over trousers) on the default mannequin, JIT included.

Dresses the outfit two ways: as ``dress`` does by default, the drape started on 3 cm meshes and
carried on at the edge length once the seams are sewn (``physics.refine``), and the baseline, the
whole drape at the edge length. Each way runs twice, each run in a fresh process, the two sharing a
Taichi offline cache that starts empty: the first run compiles the kernels, the second loads them,
so the difference is the JIT. Prints steps, how the run stopped, the solver's share and its time per
step, peak RSS and the final quality per run, the ratio of the two ways' first runs, and the 60 s
target. A drape stops when static (``physics.cloth.ClothSolver.run``), so two runs may take different
step counts on several threads; the JIT estimate allows for that.

    python benchmarks/dress_outfit.py [--outfit fig4] [--edge-length 0.01] [--max-steps 400]
        [--coarse-edge-length 0.03] [--arch cpu]
"""

import argparse
import json
import os
import resource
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


def runs(coarse: float, argv: list[str]) -> list[dict]:
    """A cold and a warm run with ``--coarse-edge-length coarse``, sharing a fresh offline cache."""
    out = []
    with tempfile.TemporaryDirectory(prefix="ticache-") as cache:
        env = {**os.environ, "TI_OFFLINE_CACHE_FILE_PATH": cache}
        for _ in range(2):
            cmd = [sys.executable, __file__, "--child", *argv, "--coarse-edge-length", str(coarse)]
            text = subprocess.run(cmd, env=env, capture_output=True, text=True, check=True).stdout
            out.append(json.loads(text.strip().splitlines()[-1]))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--outfit", default="fig4")
    parser.add_argument("--edge-length", type=float, default=0.01)
    parser.add_argument("--max-steps", type=int, default=400)
    parser.add_argument("--coarse-edge-length", type=float, default=0.03)
    parser.add_argument("--arch", default="cpu", choices=["cpu", "cuda"])
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        child(args)
        return
    argv = ["--outfit", args.outfit, "--edge-length", str(args.edge_length), "--max-steps", str(args.max_steps),
            "--arch", args.arch]
    ways = {f"coarse start ({args.coarse_edge_length} m)": runs(args.coarse_edge_length, argv),
            "baseline (no coarse start)": runs(0.0, argv)}
    first = next(iter(ways.values()))[0]
    print(f"{args.outfit} at {args.edge_length} m ({first['vertices']} vertices) on the default mannequin, "
          f"arch {args.arch}, max {args.max_steps} steps")
    print(f"{'way':<28} {'run':<6} {'total s':>8} {'solver s':>9} {'steps':>6} {'s/step':>7} {'coarse':>7} "
          f"{'stopped_by':>11} {'RSS MiB':>8}  inside %  seam p95 mm  through body  violation %  crossing pairs")
    for way, (cold, warm) in ways.items():
        for run, r in (("cold", cold), ("warm", warm)):
            print(f"{way:<28} {run:<6} {r['total_s']:8.1f} {r['solver_s']:9.1f} {r['steps']:6d} "
                  f"{r['solver_s'] / r['steps']:7.2f} {r['coarse_steps']:7d} {r['stopped_by']:>11} {r['rss_mib']:8.0f}  "
                  f"{r['penetrating_vertices_pct']:8.3f}  {r['seam_gap_p95_mm']:11.3f}  {r['edges_through_body']:12d}  "
                  f"{r['layer_violation_pct']:11.3f}  {r['cloth_intersections']:14d}")
    (cold, warm), (base, _) = ways.values()
    # a static stop may come at another step in each run (the atomics' order varies on several threads)
    jit = cold["total_s"] - warm["total_s"] - (cold["steps"] - warm["steps"]) * warm["solver_s"] / warm["steps"]
    print(f"JIT (cold - warm, the step counts' difference at the warm run's s/step): {jit:.1f} s; baseline / coarse "
          f"start (cold): {base['total_s'] / cold['total_s']:.2f}x; target {TARGET_S:.0f} s for the cold run -> "
          f"{'ok' if cold['total_s'] <= TARGET_S else 'OVER'}")


if __name__ == "__main__":
    main()
