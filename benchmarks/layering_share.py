"""Cost of the semantic layering pass: its share of a solver step on two N × N cloths on a sphere.

The cloths start in the wrong order (layer 1 under layer 0) and settle with the pass for
``--settle`` steps, so that they are in contact (the untangling compiled too). From that snapshot, rounds alternate ``--steps``
steps with the pass, with the pass and the untangling (``physics.untangle``, every
``seamantic.dress.UNTANGLE_EVERY`` substeps, as ``seamantic dress`` runs them), and without either (the
solver's defaults otherwise, cloth contacts on); a share is (with − without) / with, on the median
round. Prints the times, the shares (budget: 25 %) and peak RSS.

    python benchmarks/layering_share.py [--n 64] [--settle 15] [--steps 3] [--rounds 3] [--arch cpu]
"""

import argparse
import resource
import statistics
import time

import numpy as np

SIZE, RADIUS = 1.0, 0.3


def cloth(n: int, y: float, shift: float) -> tuple[np.ndarray, np.ndarray]:
    """An ``n`` × ``n`` flat cloth of side SIZE m at height ``y``, offset by ``shift`` m in x and z."""
    u = np.linspace(-SIZE / 2, SIZE / 2, n) + shift
    gx, gz = np.meshgrid(u, u, indexing="ij")
    vertices = np.column_stack([gx.ravel(), np.full(n * n, y), gz.ravel()])
    idx = np.arange(n * n).reshape(n, n)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    return vertices, np.concatenate([np.column_stack([a, b, c]), np.column_stack([a, c, d])])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=64, help="vertices per cloth side")
    parser.add_argument("--settle", type=int, default=15, help="steps before timing")
    parser.add_argument("--steps", type=int, default=3, help="steps per timed round")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--arch", default="cpu", choices=["cpu", "cuda"])
    args = parser.parse_args()

    import taichi as ti

    from physics.cloth import ClothModel, ClothSolver, ClothState, init
    from physics.layering import SemanticLayering
    from physics.sdf import SDF
    from physics.untangle import Untangling
    from seamantic.dress import UNTANGLE_EVERY

    init(args.arch)
    h = 0.01
    axis = np.arange(-0.8, 0.8 + h / 2, h)
    x, y, z = np.meshgrid(axis, axis, axis, indexing="ij")
    sdf = SDF(np.full(3, -0.8), h, (np.sqrt(x**2 + y**2 + z**2) - RADIUS).astype(np.float32))
    outer, t = cloth(args.n, RADIUS + 0.03, 0.0)
    inner, _ = cloth(args.n, RADIUS + 0.015, 0.3 * SIZE / args.n)
    layer = np.repeat([0, 1], len(outer))
    model = ClothModel(np.vstack([outer, inner]), np.vstack([t, t + len(outer)]), np.zeros((0, 2)),
                       layer, layer, sdf)
    layering, untangling = SemanticLayering(model), Untangling(model, every=UNTANGLE_EVERY)
    solver = ClothSolver(model, post_collision_passes=[layering, untangling])  # both compiled before timing
    state = ClothState(model)
    start = time.perf_counter()
    for _ in range(args.settle):
        solver.step(state)
    ti.sync()
    print(f"{2 * args.n}x{args.n} vertices, {solver.substeps} substeps x {solver.iterations} iterations, "
          f"arch {args.arch}; settle {args.settle} steps (JIT included): {time.perf_counter() - start:.1f} s, "
          f"{layering.corrected} vertices corrected in the last substep")
    snapshot = state.positions(), state.velocities()

    arms = {"with": [layering], "with untangling": [layering, untangling], "without": []}
    times: dict[str, list[float]] = {name: [] for name in arms}
    for _ in range(args.rounds):
        for name, passes in arms.items():
            solver.post_collision_passes = passes
            state = ClothState(model, *snapshot)
            ti.sync()
            start = time.perf_counter()
            for _ in range(args.steps):
                solver.step(state)
            ti.sync()
            times[name].append((time.perf_counter() - start) / args.steps)
    median = {name: statistics.median(t) for name, t in times.items()}
    print(f"step with the pass {1000 * median['with']:.1f} ms, with the untangling too "
          f"{1000 * median['with untangling']:.1f} ms, without {1000 * median['without']:.1f} ms "
          f"(median of {args.rounds} rounds of {args.steps} steps)")
    for name, what in (("with", "layering"), ("with untangling", "layering and untangling")):
        share = (median[name] - median["without"]) / median[name]
        print(f"{what} share of a step: {100 * share:.1f} % (budget 25 %) -> {'ok' if share <= 0.25 else 'OVER'}")
    print(f"peak RSS: {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MiB")


if __name__ == "__main__":
    main()
