"""Semantic layering (paper 3.2.1): a wrongly layered pair of cloths on a sphere is put in order by
the pass in each mode and stays wrong without it; set_layer mid-run reorders; the metrics by hand."""

import numpy as np
import pytest
import trimesh

from kb.errors import InputError
from physics.cloth import ClothModel, ClothSolver, ClothState
from physics.cloth.collision import SpatialHash
from physics.intersections import cloth_intersections, intersecting_pairs, layer_violation_pct
from physics.layering import SemanticLayering
from test_cloth import RADIUS, sphere, square  # noqa: F401 (sphere is a fixture)

N, SIZE, STEPS = 21, 0.4, 40
THICKNESS = 0.003
SEARCH = 2.5 * THICKNESS


def crossed_pair() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Layer 0 flat at 3 cm over the sphere's top; layer 1 below it, tilted so that it pokes through
    it on the +x side (grids offset, so that the crossing is generic). Vertices, triangles, layer."""
    outer, t = square(N, SIZE, RADIUS + 0.03)
    inner, _ = square(N, SIZE, RADIUS + 0.02, x0=0.0063, z0=0.0081)
    inner[:, 1] += 0.1 * inner[:, 0]
    return np.vstack([outer, inner]), np.vstack([t, t + len(outer)]), np.repeat([0, 1], len(outer))


def simulate(sdf, passes: list[str], steps: int = STEPS):
    v, t, layer = crossed_pair()
    model = ClothModel(v, t, np.zeros((0, 2)), layer, layer, sdf, thickness=THICKNESS)
    state = ClothState(model)
    solver = ClothSolver(model, substeps=4, iterations=4,
                         post_collision_passes=[SemanticLayering(model, radius=SEARCH, mode=m) for m in passes])
    for _ in range(steps):
        solver.step(state)
    return model, state, solver


def quality(model: ClothModel, x: np.ndarray, sdf) -> tuple[float, int]:
    return (layer_violation_pct(x, model.triangles, model.layers(), sdf, SEARCH, THICKNESS),
            cloth_intersections(x, model.triangles, model.garment_id))


def radial_gap(model: ClothModel, x: np.ndarray) -> np.ndarray:
    """Along 40 rays from the sphere's centre through its cap: where layer 1 is hit minus where
    layer 0 is (m), by exact ray–mesh intersection."""
    rng = np.random.default_rng(7)
    theta, phi = rng.uniform(0, 0.5, 40), rng.uniform(0, 2 * np.pi, 40)
    dirs = np.column_stack([np.sin(theta) * np.cos(phi), np.cos(theta), np.sin(theta) * np.sin(phi)])
    n = len(x) // 2
    hit = []
    for part in (slice(0, n), slice(n, None)):
        mesh = trimesh.Trimesh(x[part], model.triangles[: len(model.triangles) // 2], process=False)
        where, ray, _ = mesh.ray.intersects_location(np.zeros_like(dirs), dirs, multiple_hits=False)
        r = np.full(len(dirs), np.nan)
        r[ray] = np.linalg.norm(where, axis=1)
        hit.append(r)
    gap = hit[1] - hit[0]
    return gap[np.isfinite(gap)]


def test_start_is_wrongly_layered_and_interpenetrating(sphere):
    v, t, layer = crossed_pair()
    assert cloth_intersections(v, t, layer) > 20
    assert layer_violation_pct(v, t, layer, sphere, SEARCH, THICKNESS) > 10.0


@pytest.fixture(scope="module")
def without_pass(sphere):
    model, state, _ = simulate(sphere, [])
    return quality(model, state.positions(), sphere)


@pytest.mark.parametrize("mode", ["vertex", "feature", "both"])
def test_pass_puts_the_layers_in_order(sphere, without_pass, mode):
    model, state, _ = simulate(sphere, [mode])
    x = state.positions()
    violation, crossings = quality(model, x, sphere)
    assert violation <= 0.5 and crossings == 0
    gap = radial_gap(model, x)
    assert len(gap) >= 30 and (gap > 0.5 * THICKNESS).all()  # layer 1 lies outside layer 0
    assert np.isfinite(x).all() and (sphere.distance(x) > 0.5 * THICKNESS).all()
    bad_violation, bad_crossings = without_pass
    assert bad_violation > 30.0 and bad_crossings > 20  # the contacts alone keep the wrong order


def test_set_layer_mid_run_reorders_within_bounded_steps(sphere):
    model, state, solver = simulate(sphere, ["vertex"], steps=25)
    assert quality(model, state.positions(), sphere) == (0.0, 0)
    model.set_layer(1 - model.layers())  # the dressing order changes (paper, Fig. 8)
    assert quality(model, state.positions(), sphere)[0] > 50.0
    for steps in range(1, 31):
        solver.step(state)
        violation, crossings = quality(model, state.positions(), sphere)
        if violation <= 0.5 and crossings == 0:
            break
    assert violation <= 0.5 and crossings == 0 and steps <= 10, (steps, violation, crossings)
    assert (radial_gap(model, state.positions()) < -0.5 * THICKNESS).all()  # layer 0's cloth now outside


def test_pass_runs_less_often_while_the_layering_is_clean(sphere):
    lower, t = square(5, 0.04, RADIUS + 0.01)
    upper, _ = square(5, 0.04, RADIUS + 0.014)
    v, layer = np.vstack([lower, upper]), np.repeat([0, 1], 25)
    model = ClothModel(v, np.vstack([t, t + 25]), np.zeros((0, 2)), layer, layer, sphere, thickness=THICKNESS)
    state = ClothState(model)
    solver = ClothSolver(model, self_collision=False)
    check = SemanticLayering(model, radius=0.01, every=1, clean_every=3)
    found = []
    for call in range(4):
        if call == 1:
            model.set_layer(1 - layer)  # wrong from here on; the pass waits out its clean interval
        check(solver, state)
        found.append(check.corrected > 0)
    assert found == [False, False, False, True]


@pytest.mark.parametrize("layers", [(0, 1, 2), (31, 0, 35)])
def test_the_feature_search_finds_the_closest_other_layer_triangle(sphere, layers):
    """The pass's closest other-layer feature per vertex (``feature`` / ``bary``) is the brute-force
    closest point on a triangle of another layer within the radius, before and right after the layers
    are permuted with nothing moved (the lists follow the new layers at once); layers from 30 on, which
    share one list, still tell each other apart."""
    cloths = [square(9, 0.08, RADIUS + 0.010 + 0.004 * k, x0=0.03 * k) for k in range(3)]
    v = np.vstack([c[0] for c in cloths])
    t = np.vstack([c[1] + 81 * k for k, c in enumerate(cloths)])
    per_cloth = np.repeat(np.arange(3), 81)
    model = ClothModel(v, t, np.zeros((0, 2)), per_cloth, np.asarray(layers)[per_cloth], sphere, thickness=THICKNESS)
    state, solver = ClothState(model), ClothSolver(model, self_collision=False)
    check = SemanticLayering(model)
    check.max_move = 0.0  # nothing moves: only the search is checked
    v = state.positions()
    for order in (layers, layers[1:] + layers[:1]):
        layer = np.asarray(order)[per_cloth]
        model.set_layer(layer)
        check(solver, state)
        corner = v[t]
        other = layer[t[:, 0]][None, :] != layer[:, None]
        rows, cols = np.nonzero(other)
        closest = trimesh.triangles.closest_point(corner[cols], v[rows])
        dist = np.full(other.shape, np.inf)
        dist[rows, cols] = np.linalg.norm(closest - v[rows], axis=1)
        best = dist.min(axis=1)
        feature, bary = check.feature.to_numpy(), check.bary.to_numpy()
        found = feature >= 0
        np.testing.assert_array_equal(found, best < check.radius)
        assert 0 < found.sum() < len(v)
        assert (layer[t[feature[found], 0]] != layer[found]).all()
        q = np.einsum("ij,ijk->ik", bary[found], corner[feature[found]])
        np.testing.assert_allclose(np.linalg.norm(q - v[found], axis=1), best[found], atol=1e-6)
        np.testing.assert_array_equal(state.positions(), v)


def test_a_run_moves_no_vertex_more_than_max_move(sphere):
    lower, t = square(5, 0.04, RADIUS + 0.01)
    upper, _ = square(5, 0.04, RADIUS + 0.014)
    v, layer = np.vstack([lower, upper]), np.repeat([1, 0], 25)  # wrong: layer 1 lies under layer 0
    model = ClothModel(v, np.vstack([t, t + 25]), np.zeros((0, 2)), layer, layer, sphere, thickness=THICKNESS)
    state = ClothState(model)
    check = SemanticLayering(model, radius=0.01)
    check.max_move = 0.0005
    check(ClothSolver(model, self_collision=False), state)
    moved = np.linalg.norm(state.positions() - v, axis=1)
    assert check.corrected == 50 and 0.0004 < moved.max() <= 0.0005 + 1e-6


def test_layer_spans_widen_near_a_seam_between_layers(sphere):
    """A panel of layer 2 sewn to a panel of layer 0 of the same garment (a collar on a shirt): the
    vertices within the reach of the seam along the cloth, on either side, span both layers; the
    rest, and another garment's, span their own. ``set_layer`` recomputes them."""
    a, t = square(5, 0.04, RADIUS + 0.01)  # columns 1 cm apart, x = -0.02 .. 0.02
    b, c = a + [0.05, 0.0, 0.0], a + [0.0, 0.0, 0.05]
    seam = np.column_stack([np.flatnonzero(a[:, 0] > 0.015), 25 + np.flatnonzero(b[:, 0] < 0.035)])
    layer, garment = np.repeat([0, 2, 1], 25), np.repeat([0, 0, 1], 25)
    model = ClothModel(np.vstack([a, b, c]), np.vstack([t, t + 25, t + 50]), seam, garment, layer, sphere,
                       layer_reach=0.015)
    near = np.r_[a[:, 0] > 0.005, b[:, 0] < 0.045, np.zeros(25, bool)]
    span = model.layer_span.to_numpy()
    assert np.array_equal(span[near], np.tile([0, 2], (near.sum(), 1)))
    assert np.array_equal(span[~near], np.column_stack([layer, layer])[~near])
    model.set_layer(np.repeat([0, 0, 1], 25))
    assert np.array_equal(model.layer_span.to_numpy(), np.repeat([[0, 0], [0, 0], [1, 1]], 25, axis=0))


@pytest.mark.parametrize("layered, reach, in_order", [("all", None, True), ("apart", None, True), ("off", None, False),
                                                      ("all", 0.1, True), ("apart", 0.1, False),
                                                      ("apart", 0.01, True)])
def test_layered_contacts_put_a_shallow_crossing_in_order(sphere, layered, reach, in_order):
    """Layer 1 starts 1 mm under layer 0 (within the contacts' depth), no layering pass: with layered
    sides the contacts push it out over layer 0; with the sides of the substep's start they keep it
    under. "apart" takes the layers' sides only where the layers do not interleave: with ``reach``,
    the lower square's +x edge is of layer 2 (a part of its garment over the other), and within
    ``reach`` of it along the cloth the garments interleave and the start's side holds (the centre
    lies 3 cm from that edge)."""
    lower, t = square(9, 0.06, RADIUS + 0.01)
    upper, _ = square(9, 0.06, RADIUS + 0.009, x0=0.0031, z0=0.0043)
    layer, garment = np.repeat([0, 1], len(lower)), np.repeat([0, 1], len(lower))
    if reach is not None:
        layer[: len(lower)][lower[:, 0] > 0.029] = 2
    model = ClothModel(np.vstack([lower, upper]), np.vstack([t, t + len(lower)]), np.zeros((0, 2)), garment, layer,
                       sphere, thickness=THICKNESS, layer_reach=reach or 0.0)
    state = ClothState(model)
    solver = ClothSolver(model, substeps=4, iterations=4, gravity=(0.0, 0.0, 0.0))
    solver.hash.layered = layered
    for _ in range(5):
        solver.step(state)
    x = state.positions()
    centre = np.linalg.norm(x[:, [0, 2]], axis=1) < 0.015
    gap = x[centre & (layer == 1), 1].mean() - x[centre & (layer == 0), 1].mean()
    assert (gap > 0.5 * THICKNESS) if in_order else (gap < 0)


def test_bad_settings_are_input_errors(sphere):
    v, t, layer = crossed_pair()
    model = ClothModel(v, t, np.zeros((0, 2)), layer, layer, sphere)
    with pytest.raises(InputError, match="unknown layering mode 'swap'"):
        SemanticLayering(model, mode="swap")
    with pytest.raises(InputError, match="unknown layered sides 'some'"):
        SpatialHash(model).layered = "some"
    with pytest.raises(InputError, match="radius must be positive"):
        SemanticLayering(model, radius=0.0)
    with pytest.raises(InputError, match="'clean_every' must be at least 1"):
        SemanticLayering(model, clean_every=0)


def test_crossing_triangles_count_once():
    x = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0.2, 0.2, -0.5], [0.3, 0.2, 0.5], [0.2, 0.3, 0.5]], float)
    t = np.array([[0, 1, 2], [3, 4, 5]])
    assert cloth_intersections(x, t, np.array([0, 0, 0, 1, 1, 1])) == 1
    assert cloth_intersections(x, t, np.zeros(6)) == 0  # the same garment: not counted


def test_intersecting_pairs_name_the_crossing_triangles():
    """A third triangle beside the crossing pair, apart from both: only the pair is listed."""
    x = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0.2, 0.2, -0.5], [0.3, 0.2, 0.5], [0.2, 0.3, 0.5],
                  [3, 0, 0], [4, 0, 0], [3, 1, 0]], float)
    t = np.array([[0, 1, 2], [6, 7, 8], [3, 4, 5]])
    pairs = intersecting_pairs(x, t, np.array([0, 0, 0, 1, 1, 1, 1, 1, 1]))
    assert sorted(map(sorted, pairs.tolist())) == [[0, 2]]
    assert intersecting_pairs(x, t, np.zeros(9)).shape == (0, 2)


def test_parallel_offset_triangles_do_not_intersect():
    a = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float)
    x = np.vstack([a, a + [0.1, 0.1, 0.002]])
    assert cloth_intersections(x, np.array([[0, 1, 2], [3, 4, 5]]), np.repeat([0, 1], 3)) == 0


def test_pairs_sharing_a_vertex_are_excluded():
    # triangle 2 passes through triangle 1 and shares its corner 0 by index (a seam vertex)
    x = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0.4, 0.4, -0.5], [0.4, 0.4, 0.5], [0, 0, 0]], float)
    garment = np.array([0, 0, 0, 1, 1, 1])
    assert cloth_intersections(x, np.array([[0, 1, 2], [3, 4, 0]]), garment) == 0
    assert cloth_intersections(x, np.array([[0, 1, 2], [3, 4, 5]]), garment) == 1  # a copy is no seam


def test_violation_counts_higher_vertices_under_a_lower_surface(sphere):
    lower, t = square(5, 0.04, RADIUS + 0.01)
    upper, _ = square(5, 0.04, RADIUS + 0.014)
    t2 = np.vstack([t, t + 25])
    layer = np.repeat([0, 1], 25)
    assert layer_violation_pct(np.vstack([lower, upper]), t2, layer, sphere, 0.01, THICKNESS) == 0.0
    assert layer_violation_pct(np.vstack([upper, lower]), t2, layer, sphere, 0.01, THICKNESS) == 100.0
    far = np.vstack([lower, upper + [0, 0.05, 0]])  # no lower surface within the radius
    assert layer_violation_pct(far, t2, layer, sphere, 0.01, THICKNESS) == 0.0


def test_violation_leaves_out_the_lower_pattern_a_vertex_is_sewn_to(sphere):
    """A collar sewn onto a neckline meets it at the seam: the seam row is not counted as under it,
    while the rest of a collar lying under the neckline still is."""
    lower, t = square(5, 0.04, RADIUS + 0.01)
    upper = lower + [0.0, -0.002, 0.0]  # 2 mm under the lower cloth, all of it
    t2 = np.vstack([t, t + 25])
    layer = np.repeat([0, 1], 25)
    partner = np.full(50, -1)
    seam = np.arange(5) * 5  # one row of the upper cloth sewn to the same row below
    partner[25 + seam], partner[seam] = seam, 25 + seam
    x = np.vstack([lower, upper])
    x[25 + seam] = lower[seam]
    assert layer_violation_pct(x, t2, layer, sphere, 0.005, THICKNESS) == 100.0
    assert layer_violation_pct(x, t2, layer, sphere, 0.005, THICKNESS, partner) == 80.0


@pytest.mark.parametrize("edge_edge, under", [("outline", False), (False, False), ("outline", True)])
def test_an_edge_through_a_higher_layers_outline_is_put_under_it(sphere, edge_edge, under):
    """A lower strip rises out through a higher patch 5 mm inside its outline edge, as a shirt's side
    seam through a waistband: no vertex lies within the search radius of the other layer, so only the
    rule for edge pairs sees it. It puts the strip under the outline in a few runs of the pass. The
    crossing stays without the contacts' edge candidates, and where the patch is sewn to a part of its
    garment (``under``, off to the side) below the strip's layer, as a collar to a shirt under a
    pullover: within the layer reach of that seam the layers interleave."""
    upper, t = square(2, 0.06, RADIUS + 0.03, x0=-0.03)  # x in [-0.06, 0]: its outline edge at x = 0
    x, z = np.array([-0.03, 0.05, 0.05, -0.03]), np.array([-0.005, -0.005, 0.005, 0.005])
    lower = np.column_stack([x, RADIUS + 0.02 + 0.4 * (x + 0.03), z])  # 1 cm under the patch at x = -0.03
    far, _ = square(2, 0.02, RADIUS + 0.02, x0=0.1, z0=0.1)  # the patch's garment's other part
    v = np.vstack([upper, lower, far])
    layer, garment = np.repeat([2, 1, 0 if under else 2], 4), np.repeat([1, 0, 1], 4)
    seam = np.column_stack([np.arange(4), 8 + np.arange(4)])  # the patch sewn corner to corner to its other part
    model = ClothModel(v, np.vstack([t, t + 4, t + 8]), seam, garment, layer, sphere, thickness=THICKNESS)
    state = ClothState(model)
    solver, check = ClothSolver(model, edge_edge=edge_edge), SemanticLayering(model, radius=SEARCH)
    assert cloth_intersections(v, model.triangles, garment) > 0
    for _ in range(10):
        check(solver, state)
    crossings = cloth_intersections(state.positions(), model.triangles, garment)
    assert (crossings == 0) if edge_edge and not under else (crossings > 0 and check.corrected == 0)
