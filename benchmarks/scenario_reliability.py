"""How reliably a scenario ends clean: the same drape run several times, as the scenario tests run it.

Runs differ by the solver's float atomics, so one drape says little about whether a scenario ends with
its garments in order. This dresses a scenario ``--runs`` times (``seamantic.scenarios.run_scenarios``
with the cloth contacts on, the tests' settings by default) and prints per run: the final layer
violation (%) and crossing triangle pairs, the first recorded step with a crossing and how many steps
had one, and where the final crossings lie: the two garments and the nearest body feature point (the
paper's bfp) with its distance. Then how many runs ended clean, the wall time and the peak RSS of the
largest process (``--workers``: runs at a time, each in its own process).

    python benchmarks/scenario_reliability.py fig6 [--runs 6] [--workers 2] [--max-steps 60]
        [--edge-length 0.03] [--metrics-every 6]
"""

import argparse
import multiprocessing
import resource
import tempfile
import time
from collections import Counter
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from physics.intersections import intersecting_pairs
from seamantic.dress import DressResult, body_scene
from seamantic.scenarios import EDGE_LENGTH, SCENARIOS, garment_mesh, run_scenarios

TARGET_PCT = 0.5


def dress_once(name: str, max_steps: int, edge_length: float, metrics_every: int) -> DressResult:
    """One drape of scenario ``name`` with the cloth contacts on, written to a scratch folder."""
    with tempfile.TemporaryDirectory() as out:
        return run_scenarios(Path(out), names=[name], edge_length=edge_length, max_steps=max_steps,
                             metrics_every=metrics_every, self_collision=True)[name]


def crossing_sites(result: DressResult, name: str, edge_length: float) -> Counter:
    """The final crossing triangle pairs, counted by (garment, garment, nearest feature point, cm to it)."""
    garments = list(result.positions)
    faces, offset = [], 0
    for garment in garments:
        faces.append(garment_mesh(name, garment, edge_length).faces + offset)
        offset += len(result.positions[garment])
    x = np.concatenate([result.positions[g] for g in garments])
    owner = np.repeat(np.arange(len(garments)), [len(result.positions[g]) for g in garments])
    triangles = np.concatenate(faces)
    pairs = intersecting_pairs(x, triangles, owner)
    points = body_scene(result.body)[0].feature_points
    names, at = list(points), np.array(list(points.values()))
    sites: Counter = Counter()
    for p, q in pairs:
        centre = x[triangles[[p, q]]].reshape(-1, 3).mean(axis=0)
        dist = np.linalg.norm(at - centre, axis=1)
        k = int(np.argmin(dist))
        pair = sorted((garments[owner[triangles[p, 0]]], garments[owner[triangles[q, 0]]]))
        sites[(*pair, names[k], round(100 * float(dist[k])))] += 1
    return sites


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario", choices=list(SCENARIOS))
    parser.add_argument("--runs", type=int, default=6, metavar="N")
    parser.add_argument("--workers", type=int, default=2, metavar="N", help="runs at a time")
    parser.add_argument("--max-steps", type=int, default=60, metavar="N",
                        help="drape steps (after the order switch, for Fig. 8); the scenario tests' 60 by default")
    parser.add_argument("--edge-length", type=float, default=EDGE_LENGTH, metavar="M")
    parser.add_argument("--metrics-every", type=int, default=6, metavar="N", help="steps between recorded frames")
    args = parser.parse_args()
    start = time.perf_counter()
    settings = (args.scenario, args.max_steps, args.edge_length, args.metrics_every)
    with ProcessPoolExecutor(args.workers, mp_context=multiprocessing.get_context("spawn")) as pool:
        results = list(pool.map(dress_once, *zip(*[settings] * args.runs)))
    print(f"{args.scenario} ({SCENARIOS[args.scenario]}): {args.runs} runs at {args.edge_length} m, "
          f"{args.max_steps} drape steps, cloth contacts on, a frame every {args.metrics_every} steps")
    print(f"{'run':>3}  {'violation %':>11}  {'crossings':>9}  {'first crossed':>13}  {'frames crossed':>14}  "
          "final crossings (garments, nearest feature point, cm: pairs)")
    clean = 0
    for k, result in enumerate(results, 1):
        crossed = [f["step"] for f in result.frames if f.get("cloth_intersections", 0) > 0]
        violation, crossings = result.extra["layer_violation_pct"], result.extra["cloth_intersections"]
        clean += violation <= TARGET_PCT and crossings == 0
        sites = "; ".join(f"{a}/{b} at {point} ({cm} cm): {n}"
                          for (a, b, point, cm), n in crossing_sites(result, args.scenario, args.edge_length).items())
        first = crossed[0] if crossed else "-"
        print(f"{k:>3}  {violation:>11.2f}  {crossings:>9}  {first:>13}  {len(crossed):>5} of {len(result.frames):<6}  "
              f"{sites or '-'}")
    children = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    print(f"ended clean (violation <= {TARGET_PCT} %, no crossing): {clean} of {args.runs} runs")
    print(f"wall {time.perf_counter() - start:.0f} s with {args.workers} workers; peak RSS {children:.0f} MiB")


if __name__ == "__main__":
    main()
