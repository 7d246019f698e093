"""How reliably a scenario ends clean: the same drape run several times, as the scenario tests run it.

Runs differ by the solver's float atomics, so one drape says little about whether a scenario ends with
its garments in order. This dresses a scenario ``--runs`` times (``seamantic.scenarios.run_scenarios``
with the cloth contacts on, the tests' settings by default) and prints per run: the final layer
violation (%) and crossing triangle pairs, the first recorded step with a crossing and how many steps
had one, and where the final crossings lie: the two garments and the nearest body feature point (the
paper's bfp) with its distance; and the cloth edges through the body, by garment and nearest feature
point. Then how many runs ended clean, the wall time and the peak RSS of the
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
from physics.metrics import body_piercing_edges
from seamantic.dress import DressResult, body_scene
from seamantic.scenarios import EDGE_LENGTH, SCENARIOS, garment_mesh, run_scenarios

TARGET_PCT = 0.5


def dress_once(name: str, max_steps: int, edge_length: float, metrics_every: int) -> DressResult:
    """One drape of scenario ``name`` with the cloth contacts on, written to a scratch folder."""
    with tempfile.TemporaryDirectory() as out:
        return run_scenarios(Path(out), names=[name], edge_length=edge_length, max_steps=max_steps,
                             metrics_every=metrics_every, self_collision=True)[name]


def _nearest_point(points: dict[str, np.ndarray], at: np.ndarray) -> tuple[str, int]:
    """The body feature point nearest to ``at`` and its distance, cm."""
    dist = np.linalg.norm(np.array(list(points.values())) - at, axis=1)
    k = int(np.argmin(dist))
    return list(points)[k], round(100 * float(dist[k]))


def crossing_sites(result: DressResult, name: str, edge_length: float) -> tuple[Counter, Counter]:
    """The final crossing triangle pairs, counted by (garment, garment, nearest feature point, cm to
    it), and the edges through the body, by (garment, nearest feature point, cm)."""
    garments = list(result.positions)
    meshes = {g: garment_mesh(name, g, edge_length) for g in garments}
    faces, offset = [], 0
    for garment in garments:
        faces.append(meshes[garment].faces + offset)
        offset += len(result.positions[garment])
    x = np.concatenate([result.positions[g] for g in garments])
    owner = np.repeat(np.arange(len(garments)), [len(result.positions[g]) for g in garments])
    triangles = np.concatenate(faces)
    body, _, sdf = body_scene(result.body)
    points = body.feature_points
    crossings: Counter = Counter()
    for p, q in intersecting_pairs(x, triangles, owner):
        pair = sorted((garments[owner[triangles[p, 0]]], garments[owner[triangles[q, 0]]]))
        crossings[(*pair, *_nearest_point(points, x[triangles[[p, q]]].reshape(-1, 3).mean(axis=0)))] += 1
    piercing: Counter = Counter()
    for garment in garments:
        f, at = meshes[garment].faces, result.positions[garment]
        edges = np.unique(np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1), axis=0)
        for e in body_piercing_edges(at, edges, sdf, body.mesh):
            piercing[(garment, *_nearest_point(points, at[edges[e]].mean(axis=0)))] += 1
    return crossings, piercing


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
          "final crossings (garments, nearest feature point, cm: pairs) | edges through the body")
    clean = 0
    for k, result in enumerate(results, 1):
        crossed = [f["step"] for f in result.frames if f.get("cloth_intersections", 0) > 0]
        violation, crossings = result.extra["layer_violation_pct"], result.extra["cloth_intersections"]
        clean += violation <= TARGET_PCT and crossings == 0 and result.edges_through_body == 0
        crossings_at, piercing_at = crossing_sites(result, args.scenario, args.edge_length)
        sites = "; ".join(f"{a}/{b} at {point} ({cm} cm): {n}" for (a, b, point, cm), n in crossings_at.items())
        pierced = "; ".join(f"{g} at {point} ({cm} cm): {n}" for (g, point, cm), n in piercing_at.items())
        first = crossed[0] if crossed else "-"
        print(f"{k:>3}  {violation:>11.2f}  {crossings:>9}  {first:>13}  {len(crossed):>5} of {len(result.frames):<6}  "
              f"{sites or '-'} | {pierced or '-'}")
    children = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    print(f"ended clean (violation <= {TARGET_PCT} %, no crossing, no edge through the body): {clean} of {args.runs} runs")
    print(f"wall {time.perf_counter() - start:.0f} s with {args.workers} workers; peak RSS {children:.0f} MiB")


if __name__ == "__main__":
    main()
