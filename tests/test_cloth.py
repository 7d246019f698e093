"""The Taichi cloth solver: drape on a sphere, seams, materials, cloth–cloth contact, layers, outputs."""

import re

import numpy as np
import pytest
import taichi as ti
import trimesh

from kb.errors import InputError
from physics.cloth import ClothModel, ClothSolver, ClothState, init
from physics.cloth.body_field import GRID
from physics.cloth.collision import SpatialHash
from physics.cloth.launch import kernel
from physics.cloth.ndarrays import F1, I1, V3
from physics.export import export_garments
from physics.intersections import cloth_intersections
from physics.metrics import edges_through_body, measure, penetration_percent, seam_gap_p95
from physics.sdf import SDF

RADIUS = 0.15


@pytest.fixture(scope="module")
def sphere() -> SDF:
    """Exact signed distance of a sphere of radius 0.15 m at the origin, on a 1 cm grid."""
    h, half = 0.01, 0.45
    axis = np.arange(-half, half + h / 2, h)
    x, y, z = np.meshgrid(axis, axis, axis, indexing="ij")
    return SDF(np.full(3, -half), h, (np.sqrt(x**2 + y**2 + z**2) - RADIUS).astype(np.float32))


def square(n: int, size: float, y: float, x0: float = 0.0, z0: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """A flat ``n`` × ``n`` vertex grid of side ``size`` m at height ``y``, centred at (x0, z0)."""
    u = np.linspace(-size / 2, size / 2, n)
    gx, gz = np.meshgrid(u + x0, u + z0, indexing="ij")
    vertices = np.column_stack([gx.ravel(), np.full(n * n, y), gz.ravel()])
    idx = np.arange(n * n).reshape(n, n)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    return vertices, np.concatenate([np.column_stack([a, b, c]), np.column_stack([a, c, d])])


def drape(vertices, triangles, sdf, seams=np.zeros((0, 2)), garment=None, material="cotton",
          max_steps=300, **solver):
    n = len(vertices)
    garment = np.zeros(n) if garment is None else garment
    model = ClothModel(vertices, triangles, seams, garment, np.zeros(n), sdf, material=material)
    state = ClothState(model)
    result = ClothSolver(model, substeps=6, iterations=8, **solver).run(state, max_steps=max_steps)
    return model, state, result


def test_square_drapes_on_sphere_and_stops_static(sphere, tmp_path):
    v, t = square(17, 0.5, RADIUS + 0.02)
    model, state, result = drape(v, t, sphere)
    m = measure(model, state, trimesh.creation.icosphere(4, RADIUS))
    assert result.stopped_by == "static" and result.steps < 300
    assert not m.nan
    assert m.penetrating_percent <= 1.0
    assert m.edges_through_body == 0
    x = state.positions()
    assert x[:, 1].min() < 0.0  # the rim hangs below the equator
    paths = export_garments(tmp_path, x, model.triangles, model.garment_id, model.layers(), names=["square"])
    assert [p.name for p in paths] == ["square.obj", "square.ply", "square.glb"]
    back = trimesh.load(tmp_path / "square.ply", process=False)
    assert back.vertices.shape == x.shape and np.allclose(back.vertices, x, atol=1e-6)
    assert back.visual.vertex_colors.shape == (len(x), 4)


def test_a_cloth_gone_nan_is_not_static(sphere):
    v, t = square(5, 0.2, RADIUS + 0.05)
    model = ClothModel(v, t, np.zeros((0, 2)), np.zeros(len(v)), np.zeros(len(v)), sphere)
    state = ClothState(model, velocities=np.full((len(v), 3), np.nan))
    result = ClothSolver(model, substeps=2, iterations=2, self_collision=False).run(state, max_steps=50)
    assert np.isnan(state.positions()).all() and result.stopped_by == "step_limit" and result.steps == 50


def test_two_squares_sewn_along_an_edge_close_the_seam(sphere):
    left, t = square(11, 0.2, RADIUS + 0.03, x0=-0.12)
    right, _ = square(11, 0.2, RADIUS + 0.03, x0=0.12)
    v = np.vstack([left, right])
    seams = np.column_stack([np.arange(110, 121), 121 + np.arange(11)])  # left's +x edge to right's -x edge
    assert np.allclose(np.linalg.norm(v[seams[:, 0]] - v[seams[:, 1]], axis=1), 0.04)
    model, state, result = drape(v, np.vstack([t, t + 121]), sphere, seams=seams, seam_ramp=0.4)
    assert result.stopped_by == "static"
    assert seam_gap_p95(state.positions(), seams) < 3.0
    assert penetration_percent(state.positions(), sphere) <= 1.0


def test_seams_close_layer_by_layer(sphere):
    """Two sewn pairs of squares, apart, on layers 0 and 1: the inner pair's seam closes first, the outer
    one's starts later and closes by the end of the ramp (an outer sleeve closes round a sewn inner one)."""
    a, t = square(6, 0.1, 0.3, x0=-0.06)
    b, _ = square(6, 0.1, 0.3, x0=0.06)
    v = np.vstack([a, b, a + [0.0, 0.0, 0.3], b + [0.0, 0.0, 0.3]])
    seam = np.column_stack([np.arange(30, 36), 36 + np.arange(6)])  # a's +x edge to b's -x edge
    seams = np.vstack([seam, seam + 72])
    layer = np.repeat([0, 1], 72)
    model = ClothModel(v, np.vstack([t + k * 36 for k in range(4)]), seams, layer, layer, sphere)
    assert model.seam_stages == 2
    solver = ClothSolver(model, substeps=6, iterations=8, gravity=(0.0, 0.0, 0.0), seam_ramp=0.4, self_collision=False)
    state = ClothState(model)
    gaps = []
    for _ in range(30):
        solver.step(state)
        x = state.positions()
        gaps.append([np.linalg.norm(x[s[:, 0]] - x[s[:, 1]], axis=1).max() for s in (seam, seam + 72)])
    inner, outer = np.array(gaps).T
    start = 0.02  # the initial gap, m
    assert np.all(inner <= outer + 1e-4)
    closed = int(np.argmax(inner < 0.002))
    assert 0 < closed < 24 and outer[closed] > 0.15 * start
    assert outer[2] > 0.99 * start > inner[2]  # the outer seam has not started yet
    assert outer[-1] < 0.002 and solver.seam_scale() == 0.0


def test_denim_sags_less_than_knit(sphere):
    v, t = square(17, 0.5, RADIUS + 0.02)
    sag = {}
    for material in ("denim", "knit"):
        _, state, _ = drape(v, t, sphere, material=material, max_steps=100, self_collision=False)
        sag[material] = RADIUS - state.positions()[:, 1].mean()
    assert sag["denim"] < sag["knit"] - 0.005


def test_a_falling_cloth_reaches_the_terminal_velocity_of_its_damping(sphere):
    """Beside the body, a cloth falls at g / damping once the damping has had time: the material's
    (cotton, 4/s), or the solver's where it is set."""
    v, t = square(5, 0.1, 0.3, x0=1.0)
    n = len(v)
    model = ClothModel(v, t, np.zeros((0, 2)), np.zeros(n), np.zeros(n), sphere)
    for damping, expected in ((None, 9.81 / 4.0), (24.0, 9.81 / 24.0)):
        state = ClothState(model)
        solver = ClothSolver(model, substeps=10, iterations=2, self_collision=False, damping=damping)
        for _ in range(150):
            solver.step(state)
        speed = -state.velocities()[:, 1]
        assert speed == pytest.approx(np.full(n, expected), rel=0.01)


def test_stacked_cloths_do_not_pass_through_each_other(sphere):
    lower, t = square(17, 0.4, RADIUS + 0.02)
    upper, _ = square(17, 0.4, RADIUS + 0.035)
    v = np.vstack([lower, upper])
    garment = np.repeat([0, 1], len(lower))
    model, state, result = drape(v, np.vstack([t, t + len(lower)]), sphere, garment=garment, max_steps=200)
    x = state.positions()
    radius = np.linalg.norm(x, axis=1)
    top = np.linalg.norm(x[:, [0, 2]], axis=1) < 0.08  # the cap of the sphere, where both lie
    gap = radius[top & (garment == 1)].mean() - radius[top & (garment == 0)].mean()
    assert gap > 0.7 * model.thickness
    assert penetration_percent(x, sphere) <= 1.0


def test_outline_edges_passing_through_each_other_are_pushed_back(sphere):
    """Two triangles' outline edges cross in a substep, edge through edge, no vertex near the other
    triangle: only the edge–edge contacts see it, and push each edge back to its side."""
    a = np.array([[-0.03, 0.0, 0.0], [0.03, 0.0, 0.0], [0.0, -0.03, -0.03]])
    b = np.array([[0.0, -0.03, 0.002], [0.0, 0.03, 0.002], [0.03, 0.0, 0.03]])
    v = np.vstack([a, b]) + [0.0, 0.0, 0.3]
    model = ClothModel(v, np.array([[0, 1, 2], [3, 4, 5]]), np.zeros((0, 2)), np.repeat([0, 1], 3),
                       np.zeros(6), sphere, thickness=0.005)
    state = ClothState(model)
    x = v.copy()
    x[3:5, 2] -= 0.003  # b's edge 3-4 from 2 mm above a's edge 0-1 to 1 mm below it
    state.x.from_numpy(x.astype(np.float32))
    pushes = {}
    for mode in (None, "outline"):
        contacts = SpatialHash(model, edge_edge=mode)
        contacts.contacts(state.x, state.x_prev, friction=0.0)
        pushes[mode] = contacts.dp.to_numpy()
    assert np.abs(pushes[None]).max() == 0.0
    dz = pushes["outline"][:, 2]
    assert (dz[:2] < 0).all() and (dz[3:5] > 0).all()
    assert np.isclose(dz[3] - dz[0], 0.005 + 0.001, rtol=1e-3)  # to a thickness apart, on b's side
    with pytest.raises(InputError, match="unknown edge contacts 'some'"):
        SpatialHash(model, edge_edge="some")


@pytest.mark.parametrize("mode, garments, pushed", [("outline", (0, 1), False), ("garments", (0, 1), True),
                                                    ("garments", (0, 0), False), ("all", (0, 0), True)])
def test_creases_of_two_garments_passing_through_each_other_are_pushed_back(sphere, mode, garments, pushed):
    """Two creased cloths' crease edges (each inside its cloth) cross in a substep, edge through edge,
    no vertex near the other cloth: the crossings of different garments' interior edges (``"garments"``)
    or all edges' contacts see it, a garment's own folds are left to the other contacts."""
    a = np.array([[-0.03, 0.0, 0.0], [0.03, 0.0, 0.0], [0.0, -0.03, -0.03], [0.0, 0.03, -0.03]])
    b = np.array([[0.0, -0.03, 0.002], [0.0, 0.03, 0.002], [0.03, 0.0, 0.03], [-0.03, 0.0, 0.03]])
    v = np.vstack([a, b]) + [0.0, 0.0, 0.3]
    model = ClothModel(v, np.array([[0, 1, 2], [1, 0, 3], [4, 5, 6], [5, 4, 7]]), np.zeros((0, 2)),
                       np.repeat(garments, 4), np.zeros(8), sphere, thickness=0.005)
    state = ClothState(model)
    x = v.copy()
    x[4:6, 2] -= 0.003  # b's crease 4-5 from 2 mm above a's crease 0-1 to 1 mm below it
    state.x.from_numpy(x.astype(np.float32))
    contacts = SpatialHash(model, edge_edge=mode)
    contacts.contacts(state.x, state.x_prev, friction=0.0)
    dz = contacts.dp.to_numpy()[:, 2]
    if pushed:
        assert (dz[:2] < 0).all() and (dz[4:6] > 0).all()
        assert np.isclose(dz[4] - dz[0], 0.005 + 0.001, rtol=1e-3)  # to a thickness apart, on b's side
    else:
        assert np.abs(dz).max() == 0.0


@pytest.mark.parametrize("mode", ["outline", "garments"])
def test_a_crease_falling_onto_another_garments_crease_stays_on_it(sphere, mode):
    """A creased cloth falls at 1 m/s onto another garment's crease, crossed: the creases meet edge to
    edge, far from each other's vertices, so that with outline contacts alone the falling crease passes
    through (intersecting triangles by the exact test) and with the crossings' contacts it does not."""
    a = np.array([[-0.03, 0.0, 0.0], [0.03, 0.0, 0.0], [0.0, -0.03, -0.03], [0.0, 0.03, -0.03]])
    b = np.array([[0.0, -0.03, 0.008], [0.0, 0.03, 0.008], [0.05, 0.0, 0.038], [-0.05, 0.0, 0.038]])
    v, garment = np.vstack([a, b]) + [0.0, 0.0, 0.3], np.repeat([0, 1], 4)
    t = np.array([[0, 1, 2], [1, 0, 3], [4, 5, 6], [5, 4, 7]])
    model = ClothModel(v, t, np.zeros((0, 2)), garment, np.zeros(8), sphere, thickness=0.005)
    state = ClothState(model, velocities=np.repeat([[0.0, 0.0, 0.0], [0.0, 0.0, -1.0]], 4, axis=0))
    solver = ClothSolver(model, substeps=10, iterations=4, gravity=(0.0, 0.0, 0.0), edge_edge=mode)
    crossings = []
    for _ in range(4):
        solver.run(state, 1, static_steps=10)
        crossings.append(cloth_intersections(state.positions(), t, garment))
    assert (max(crossings) > 0) == (mode == "outline"), crossings


def crumpled_pair(sphere):
    """Two crumpled 12 cm cloths of two garments, one 2-5 mm above the other: their model and state."""
    lower, t = square(12, 0.12, 0.3)
    upper = lower + [0.003, 0.002, 0.004]
    v = np.vstack([lower, upper])
    v[:, 1] += 0.004 * np.sin(40 * v[:, 0]) * np.cos(30 * v[:, 2])
    model = ClothModel(v, np.vstack([t, t + len(lower)]), np.zeros((0, 2)), np.repeat([0, 1], len(lower)),
                       np.zeros(len(v)), sphere)
    state = ClothState(model)
    return model, state


def test_contact_candidates_hold_until_a_vertex_moves_past_the_slack(sphere):
    """Two crumpled cloths, 2 mm apart: moved by less than the slack, the contacts from the kept
    candidates are those of a fresh search; moved by more, the candidates are found anew."""
    rng = np.random.default_rng(7)
    model, state = crumpled_pair(sphere)
    kept = SpatialHash(model)
    kept.contacts(state.x, state.x_prev, friction=0.3)
    for step, moved in enumerate((0.45, 0.45, 1.5)):  # in slacks: 0.9 of it in all, then past it
        x = state.positions()
        move = rng.normal(size=x.shape)
        move *= moved * kept.near_slack / np.linalg.norm(move, axis=1, keepdims=True)
        state.x.from_numpy((x + move).astype(np.float32))
        kept.contacts(state.x, state.x_prev, friction=0.3)
        fresh = SpatialHash(model)
        fresh.contacts(state.x, state.x_prev, friction=0.3)
        assert kept.rebuilds == (1 if step < 2 else 2)
        assert fresh.hits.to_numpy().sum() > 100
        np.testing.assert_array_equal(kept.hits.to_numpy(), fresh.hits.to_numpy())
        np.testing.assert_allclose(kept.dp.to_numpy(), fresh.dp.to_numpy(), atol=1e-7)


def test_crossings_of_the_vertices_moved_past_the_slack_are_found_on_their_own(sphere):
    """Two crumpled cloths of two garments, 2 mm apart, all vertices moved within the slack but a few past
    it: the crossings of those few are found anew on their own and the contacts are those of a fresh
    search; once more than ``DIRTY_FRACTION`` of the vertices have moved past it, all crossings are."""
    rng = np.random.default_rng(11)
    model, state = crumpled_pair(sphere)
    kept = SpatialHash(model)
    kept.contacts(state.x, state.x_prev, friction=0.3)
    for step, past in enumerate((6, 6, 40)):  # vertices moved past the slack: 12 in all, then 52 of 338 (> 5 %)
        x = state.positions()
        move = rng.normal(size=x.shape)
        scale = np.full(len(x), 0.3)
        scale[rng.choice(len(x), past, replace=False)] = 1.5
        move *= scale[:, None] * kept.near_slack / np.linalg.norm(move, axis=1, keepdims=True)
        state.x.from_numpy((x + move).astype(np.float32))
        kept.contacts(state.x, state.x_prev, friction=0.3)
        fresh, outline = SpatialHash(model), SpatialHash(model, edge_edge="outline")
        for contacts in (fresh, outline):
            contacts.contacts(state.x, state.x_prev, friction=0.3)
        assert kept.crossings.rebuilds == (1 if step < 2 else 2)
        assert np.abs(fresh.dp.to_numpy() - outline.dp.to_numpy()).max() > 1e-4  # the crossings push
        np.testing.assert_array_equal(kept.hits.to_numpy(), fresh.hits.to_numpy())
        np.testing.assert_allclose(kept.dp.to_numpy(), fresh.dp.to_numpy(), atol=1e-7)


def test_a_blown_up_triangle_is_left_out_with_one_warning_per_step(sphere):
    vertices, triangles = square(3, 0.1, 0.3)
    model = ClothModel(vertices, triangles, np.zeros((0, 2)), np.zeros(9), np.zeros(9), sphere)
    state = ClothState(model)
    x = state.positions()
    x[8] = [1e9, 0.0, 0.0]
    state.x.from_numpy(x.astype(np.float32))
    with pytest.warns(RuntimeWarning) as caught:
        ClothSolver(model, substeps=2, iterations=3).step(state)
    messages = [str(w.message) for w in caught]
    assert len(messages) == 2
    assert re.match(r"\d+ triangle checks skipped in the cloth contacts \(not finite", messages[0])
    assert "skipped in the edge contacts" in messages[1]


def test_layer_field_can_be_updated_between_steps(sphere):
    v, t = square(9, 0.3, RADIUS + 0.02)
    n = len(v)
    model = ClothModel(v, t, np.zeros((0, 2)), np.zeros(n), np.zeros(n), sphere)
    state = ClothState(model)
    seen = []
    solver = ClothSolver(model, substeps=2, iterations=2,
                         post_collision_passes=[lambda s, st: seen.append(s.model.layers().max())])
    solver.step(state)
    model.set_layer(np.full(n, 2))
    solver.step(state)
    assert seen == [0, 0, 2, 2]
    assert np.array_equal(model.layers(), np.full(n, 2))
    with pytest.raises(InputError, match="layer needs one entry per vertex"):
        model.set_layer(np.zeros(n - 1))


def test_bad_input_names_the_problem(sphere):
    v, t = square(3, 0.1, 0.3)
    with pytest.raises(InputError, match="skirt: triangle 1 has a vertex id out of range"):
        ClothModel(v, np.vstack([t[:1], [[0, 1, 99]]]), np.zeros((0, 2)), np.zeros(9), np.zeros(9),
                   sphere, name="skirt")
    with pytest.raises(InputError, match="unknown material 'silk'"):
        ClothModel(v, t, np.zeros((0, 2)), np.zeros(9), np.zeros(9), sphere, material="silk")
    with pytest.raises(InputError, match="skirt: layer reach must be at least 0, got -0.01"):
        ClothModel(v, t, np.zeros((0, 2)), np.zeros(9), np.zeros(9), sphere, layer_reach=-0.01, name="skirt")


def test_edge_through_body_is_found(sphere):
    x = np.array([[-0.3, 0.0, 0.0], [0.3, 0.0, 0.0], [0.3, 0.3, 0.0]])
    edges = np.array([[0, 1], [1, 2]])
    assert edges_through_body(x, edges, sphere) == 1
    assert edges_through_body(x, edges, sphere, trimesh.creation.icosphere(3, RADIUS)) == 1


def test_a_cloth_thrown_from_afar_is_caught_by_the_body(sphere):
    """Each vertex's first body look-up is 25 cm off; the bound from it must call for new ones as the
    cloth rushes in at 4 m/s, or it would fall through the sphere unseen."""
    v, t = square(9, 0.2, RADIUS + 0.25)
    n = len(v)
    model = ClothModel(v, t, np.zeros((0, 2)), np.zeros(n), np.zeros(n), sphere)
    state = ClothState(model, velocities=np.tile([0.0, -4.0, 0.0], (n, 1)))
    solver = ClothSolver(model, substeps=6, iterations=8)
    for _ in range(40):
        solver.step(state)
    x = state.positions()
    assert np.all(sphere.distance(x) > 0.0) and x[:, 1].max() > RADIUS


def _scatter(x: V3, grid: GRID, ids: I1, scale: ti.f32, shift: ti.template(), out: F1) -> ti.math.ivec2:
    """Shared body of the two kernels below: every kind of argument the cloth kernels take."""
    total = 0
    for i in range(x.shape[0]):
        out[i] = scale * x[i].norm() + grid[ids[i] % grid.shape[0], 1, 2] + shift
        total += ids[i]
    return ti.math.ivec2(total, x.shape[0])


_bound_scatter, _plain_scatter = kernel(_scatter), ti.kernel(_scatter)


def test_kernels_reusing_their_argument_set_up_compute_what_taichi_launches_compute():
    """``physics.cloth.launch.kernel`` against ``ti.kernel`` on the same function: vector, 3D and
    integer arrays, scalars that change between calls, a template argument, a return value, arrays
    replaced by new ones (also at a freed one's address) and resized."""
    init()
    rng = np.random.default_rng(5)

    def arrays(n: int):
        x = ti.Vector.ndarray(3, ti.f32, n)
        x.from_numpy(rng.normal(size=(n, 3)).astype(np.float32))
        grid = ti.ndarray(ti.f32, (4, 3, 5))
        grid.from_numpy(rng.normal(size=(4, 3, 5)).astype(np.float32))
        ids = ti.ndarray(ti.i32, n)
        ids.from_numpy(rng.integers(0, 100, n).astype(np.int32))
        return x, grid, ids, ti.ndarray(ti.f32, n), ti.ndarray(ti.f32, n)

    args = arrays(50)
    for call in range(12):
        if call in (4, 8):
            del args
            args = arrays(50 if call == 4 else 70)
        x, grid, ids, out_bound, out_plain = args
        scale, shift = 0.5 + call, call % 2
        got = _bound_scatter(x, grid, ids, scale, shift, out_bound)
        want = _plain_scatter(x, grid, ids, scale, shift, out_plain)
        assert tuple(got) == tuple(want) == (int(ids.to_numpy().sum()), x.shape[0])
        np.testing.assert_array_equal(out_bound.to_numpy(), out_plain.to_numpy())
        del x, grid, ids, out_bound, out_plain
    assert _bound_scatter.reused == 6  # 12 calls, 3 sets of arrays, 2 values of the template each


def band(rest_radius: float, radius: float, y: float, rows: int, cols: int, height: float = 0.05):
    """A tube of cloth (``rows`` × ``cols`` vertices, ``height`` m) at ``radius`` (m) round the y axis from
    height ``y``, its rest shape the same tube at ``rest_radius``."""
    a = np.linspace(0.0, 2 * np.pi, cols, endpoint=False)
    ring = np.column_stack([np.cos(a), np.zeros(cols), np.sin(a)])
    idx = np.arange(rows * cols).reshape(rows, cols)
    nxt = np.roll(idx, -1, axis=1)
    a0, b0, c0, d0 = idx[:-1].ravel(), nxt[:-1].ravel(), nxt[1:].ravel(), idx[1:].ravel()
    return ([np.concatenate([r * ring + [0.0, y + dy, 0.0] for dy in np.linspace(0.0, height, rows)])
             for r in (radius, rest_radius)] + [np.concatenate([np.column_stack([a0, b0, c0]), np.column_stack([a0, c0, d0])])])


def test_a_band_stretched_round_a_pole_is_held_up_by_friction():
    """A fine band (5 mm edges) 10 % short of a vertical pole's girth, round it: its tension presses it
    on the pole, and the friction of those pushes, summed over the substep's sweeps, holds it against
    gravity. With the largest push alone it slid 9 cm in 60 steps."""
    h, r, thickness = 0.01, 0.1, 0.003
    x, y, z = np.meshgrid(*(np.arange(-0.2, 0.2 + h / 2, h),) * 3, indexing="ij")
    pole = SDF(np.full(3, -0.2), h, (np.sqrt(x**2 + z**2) - r).astype(np.float32))
    v, rest, t = band(0.9 * (r + thickness), r + thickness, 0.05, rows=12, cols=128)
    n = len(v)
    model = ClothModel(v, t, np.zeros((0, 2)), np.zeros(n), np.zeros(n), pole, rest=rest, thickness=thickness)
    state = ClothState(model)
    solver = ClothSolver(model, substeps=40, iterations=2, self_collision=False)
    solver.run(state, max_steps=60, static_fraction=2.0)  # a fraction over 1: never static, all 60 steps
    assert 0.05 - state.positions()[:, 1].min() < 0.01
