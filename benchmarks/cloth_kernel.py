"""Cloth kernel throughput: a 128×128 cloth falling onto a sphere, through this project's Taichi
XPBD solver and NVIDIA Warp's CPU ``warp.sim.XPBDIntegrator`` (GarmentCode's simulator), with the
same substeps and iterations. Prints vertex-iterations per second (vertices × iterations ×
substeps × steps / wall time; JIT excluded and reported apart), the ratio, and peak RSS. The two are
timed in ``--rounds`` alternating rounds, so that both see the same machine: each round's rates and
ratio are printed, then their medians.

    python benchmarks/cloth_kernel.py [--steps 20] [--warp-steps 2] [--rounds 3] [--substeps 10] [--iterations 10]

Needs ``warp-lang==1.9.1`` (the last release with ``warp.sim``), a benchmark-only dependency.
"""

import argparse
import resource
import time
from typing import Callable

import numpy as np

N, SIZE, RADIUS, DROP = 128, 1.0, 0.3, 0.05


def grid() -> tuple[np.ndarray, np.ndarray]:
    """The N × N cloth (metres) just above the sphere, and its triangles."""
    u = np.linspace(-SIZE / 2, SIZE / 2, N)
    gx, gz = np.meshgrid(u, u, indexing="ij")
    vertices = np.column_stack([gx.ravel(), np.full(N * N, RADIUS + DROP), gz.ravel()])
    idx = np.arange(N * N).reshape(N, N)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    return vertices, np.concatenate([np.column_stack([a, b, c]), np.column_stack([a, c, d])])


def timed(step: Callable[[], None], steps: int) -> float:
    """Seconds for ``steps`` calls of ``step``."""
    start = time.perf_counter()
    for _ in range(steps):
        step()
    return time.perf_counter() - start


def taichi_run(substeps: int, iterations: int, dt: float) -> tuple[float, Callable[[], None]]:
    """(JIT + first step seconds, one step) of this project's solver."""
    from physics.cloth import ClothModel, ClothSolver, ClothState
    from physics.sdf import SDF

    h = 0.01
    axis = np.arange(-0.8, 0.8 + h / 2, h)
    x, y, z = np.meshgrid(axis, axis, axis, indexing="ij")
    sdf = SDF(np.full(3, -0.8), h, (np.sqrt(x**2 + y**2 + z**2) - RADIUS).astype(np.float32))
    vertices, triangles = grid()
    n = len(vertices)
    model = ClothModel(vertices, triangles, np.zeros((0, 2)), np.zeros(n), np.zeros(n), sdf)
    state = ClothState(model)
    solver = ClothSolver(model, dt=dt, substeps=substeps, iterations=iterations, self_collision=False)

    def step() -> None:
        solver.step(state)

    return timed(step, 1), step


def warp_run(substeps: int, iterations: int, dt: float) -> tuple[float, Callable[[], None]]:
    """The same for ``warp.sim.XPBDIntegrator`` on Warp's CPU device."""
    import warp as wp
    import warp.sim

    wp.init()
    with wp.ScopedDevice("cpu"):
        builder = warp.sim.ModelBuilder()
        cell = SIZE / (N - 1)
        builder.add_cloth_grid(pos=wp.vec3(-SIZE / 2, RADIUS + DROP, -SIZE / 2), rot=wp.quat_identity(),
                               vel=wp.vec3(0.0), dim_x=N - 1, dim_y=N - 1, cell_x=cell, cell_y=cell,
                               mass=0.15 * cell * cell, add_springs=True, spring_ke=1e4, spring_kd=0.0,
                               edge_ke=1e-2, particle_radius=0.003)
        builder.add_shape_sphere(body=-1, radius=RADIUS)
        model = builder.finalize("cpu")
        model.ground = False
        model.particle_max_radius = 0.0  # no particle–particle contacts: stretch, bending, body only
        integrator = warp.sim.XPBDIntegrator(iterations=iterations)
    states = [model.state(), model.state()]
    sub = dt / substeps

    def step() -> None:
        with wp.ScopedDevice("cpu"):
            for _ in range(substeps):
                a, b = states
                a.clear_forces()
                warp.sim.collide(model, a)
                integrator.simulate(model, a, b, sub)
                states.reverse()
            wp.synchronize()

    return timed(step, 1), step


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20)
    parser.add_argument("--warp-steps", type=int, default=2, help="Warp's CPU path is slow")
    parser.add_argument("--rounds", type=int, default=3, help="alternating timed rounds of both")
    parser.add_argument("--substeps", type=int, default=10)
    parser.add_argument("--iterations", type=int, default=10)
    args = parser.parse_args()
    dt = 1 / 60
    work = N * N * args.iterations * args.substeps
    runs = {"taichi": (taichi_run, args.steps), "warp": (warp_run, args.warp_steps)}
    steppers = {}
    for name, (run, _) in runs.items():
        jit, steppers[name] = run(args.substeps, args.iterations, dt)
        print(f"{name:7s} {N}x{N} cloth, {args.substeps} substeps x {args.iterations} iterations: "
              f"JIT + first step {jit:.2f} s")
    rates: dict[str, list[float]] = {name: [] for name in runs}
    for k in range(args.rounds):
        for name, (_, steps) in runs.items():
            rates[name].append(work * steps / timed(steppers[name], steps))
        print(f"round {k + 1}: taichi {rates['taichi'][-1]:.3g}, warp {rates['warp'][-1]:.3g} vertex-iterations/s, "
              f"ratio {rates['taichi'][-1] / rates['warp'][-1]:.1f}x")
    ratios = [t / w for t, w in zip(rates["taichi"], rates["warp"])]
    print(f"median of {args.rounds} rounds ({args.steps} taichi steps, {args.warp_steps} warp steps each): "
          f"taichi {np.median(rates['taichi']):.3g}, warp {np.median(rates['warp']):.3g} vertex-iterations/s; "
          f"ratio taichi / warp {np.median(ratios):.1f}x")
    print(f"peak RSS: {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MiB")


if __name__ == "__main__":
    main()
