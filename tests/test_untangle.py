"""Untangling (after Baraff, Witkin and Kass 2003): a lower layer's vertex poked out through a higher
layer is found as the wrong-side end of its edges, and the contacts pull it back through."""

import numpy as np

from physics.cloth import ClothModel, ClothSolver, ClothState
from physics.intersections import cloth_intersections
from physics.untangle import Untangling
from test_cloth import RADIUS, sphere, square  # noqa: F401 (sphere is a fixture)

N, SIZE, THICKNESS = 11, 0.1, 0.003
POKED = N * N // 2  # the centre vertex of the lower sheet


def poked(height: float = 0.012) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Layer 0 flat 2 cm over the sphere's top, its centre vertex lifted ``height`` m out through layer
    1, flat 5 mm over it (grids offset, so that the crossing is generic). Vertices, triangles, layer."""
    lower, t = square(N, SIZE, RADIUS + 0.02)
    upper, _ = square(N, SIZE, RADIUS + 0.025, x0=0.0031, z0=0.0043)
    lower[POKED, 1] += height
    return np.vstack([lower, upper]), np.vstack([t, t + len(lower)]), np.repeat([0, 1], len(lower))


def marked(sdf, v, t, layer, garment) -> np.ndarray:
    """The vertices one look of the pass marks."""
    model = ClothModel(v, t, np.zeros((0, 2)), garment, layer, sdf, thickness=THICKNESS)
    solver, state = ClothSolver(model), ClothState(model)
    look = Untangling(model, every=1)
    look(solver, state)
    assert look.tangled == solver.hash.tangled.to_numpy().sum()
    return np.flatnonzero(solver.hash.tangled.to_numpy())


def test_the_wrong_side_ends_of_a_crossing_are_marked(sphere):
    """The lifted vertex is marked, and the higher layer's vertices that its tent covers (on the inner
    side of the lower cloth there) may be; nothing is marked without the crossing, between two layers
    of one garment, or between two garments of one layer."""
    v, t, layer = poked()
    found = marked(sphere, v, t, layer, layer)
    assert POKED in found
    tent = N * N + np.flatnonzero(np.linalg.norm(v[N * N:, [0, 2]], axis=1) < 0.02)
    assert set(found) - {POKED} <= set(tent)
    flat, _, _ = poked(0.0)
    assert cloth_intersections(flat, t, layer) == 0 and len(marked(sphere, flat, t, layer, layer)) == 0
    assert len(marked(sphere, v, t, layer, np.zeros_like(layer))) == 0
    assert len(marked(sphere, v, t, np.zeros_like(layer), layer)) == 0


def drape(sdf, untangle: bool) -> tuple[ClothModel, np.ndarray]:
    v, t, layer = poked()
    model = ClothModel(v, t, np.zeros((0, 2)), layer, layer, sdf, thickness=THICKNESS)
    state = ClothState(model)
    passes = [Untangling(model, every=2)] if untangle else []
    solver = ClothSolver(model, substeps=8, iterations=4, gravity=(0.0, 0.0, 0.0), post_collision_passes=passes)
    for _ in range(30):
        solver.step(state)
    return model, state.positions()


def test_the_contacts_pull_a_marked_crossing_back_through(sphere):
    """Without the pass the contacts hold the lifted vertex on the side it came to, over layer 1,
    and the sheets stay crossed; with it the vertex goes back under layer 1 and the crossing is
    gone."""
    model, x = drape(sphere, untangle=False)
    assert cloth_intersections(x, model.triangles, model.garment_id) > 0
    model, x = drape(sphere, untangle=True)
    assert cloth_intersections(x, model.triangles, model.garment_id) == 0
    above = x[N * N:][np.argmin(np.linalg.norm(x[N * N:, [0, 2]] - x[POKED, [0, 2]], axis=1)), 1]
    assert x[POKED, 1] < above
