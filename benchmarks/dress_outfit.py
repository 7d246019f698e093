"""Wall time of ``seamantic dress fig4`` (shirt over trousers) on the default mannequin, JIT included.

Runs the dressing twice, each in a fresh process sharing one Taichi offline cache that starts
empty: the first run compiles the kernels, the second loads them, so the difference is the JIT.
Prints steps, how the run stopped, the solver's share and its time per step, peak RSS per run, and
the 60 s target. A drape stops when static (``physics.cloth.ClothSolver.run``), so two runs may take
different step counts on several threads; the JIT estimate allows for that.

    python benchmarks/dress_outfit.py [--outfit fig4] [--edge-length 0.01] [--max-steps 400] [--arch cpu]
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


def child(args: argparse.Namespace) -> None:
    """One dressing in this process; prints its numbers as JSON."""
    start = time.perf_counter()
    from seamantic.dress import dress

    result = dress(args.outfit, edge_length=args.edge_length, max_steps=args.max_steps, arch=args.arch,
                   metrics_every=args.max_steps)
    print(json.dumps({"total_s": time.perf_counter() - start, "solver_s": result.wall_s, "steps": result.steps,
                      "stopped_by": result.stopped_by, "vertices": int(sum(len(x) for x in result.positions.values())),
                      "rss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--outfit", default="fig4")
    parser.add_argument("--edge-length", type=float, default=0.01)
    parser.add_argument("--max-steps", type=int, default=400)
    parser.add_argument("--arch", default="cpu", choices=["cpu", "cuda"])
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        child(args)
        return
    rows = []
    with tempfile.TemporaryDirectory(prefix="ticache-") as cache:
        env = {**os.environ, "TI_OFFLINE_CACHE_FILE_PATH": cache}
        for run in ("first (cold JIT)", "second (cache warm)"):
            out = subprocess.run([sys.executable, __file__, "--child", *sys.argv[1:]], env=env,
                                 capture_output=True, text=True, check=True).stdout
            rows.append((run, json.loads(out.strip().splitlines()[-1])))
    first, second = rows[0][1], rows[1][1]
    print(f"{args.outfit} at {args.edge_length} m ({first['vertices']} vertices) on the default mannequin, "
          f"arch {args.arch}, max {args.max_steps} steps")
    print(f"{'run':<20} {'total s':>8} {'solver s':>9} {'steps':>6} {'s/step':>7} {'stopped_by':>11} {'peak RSS MiB':>13}")
    for name, r in rows:
        print(f"{name:<20} {r['total_s']:8.1f} {r['solver_s']:9.1f} {r['steps']:6d} {r['solver_s'] / r['steps']:7.2f} "
              f"{r['stopped_by']:>11} {r['rss_mib']:13.0f}")
    # a static stop may come at another step in each run (the atomics' order varies on several threads)
    jit = first["total_s"] - second["total_s"] - (first["steps"] - second["steps"]) * second["solver_s"] / second["steps"]
    print(f"JIT (first - second, the step counts' difference at the second's s/step): {jit:.1f} s; "
          f"target {TARGET_S:.0f} s for the first run -> {'ok' if first['total_s'] <= TARGET_S else 'OVER'}")


if __name__ == "__main__":
    main()
