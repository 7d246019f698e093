"""Coarse to fine: a finer mesh of the same patterns mapped into a coarse one, and a drape started
coarse that carries on, and ends, on the fine meshes."""

import numpy as np
import pytest
from shapely.geometry import Point, Polygon

from kb.garmentcode import load_garment_file
from kb.library import library_garments
from physics.meshing import mesh_garment
from physics.refine import pattern_map, refine
from seamantic.dress import COARSE_SETTLE, SETTLE_DAMPING, dress
from seamantic.scenarios import garment_mesh


@pytest.fixture(scope="module")
def shirt_meshes():
    gf = load_garment_file(library_garments()["shirt"])
    return mesh_garment(gf, 0.06), mesh_garment(gf, 0.02)


def test_every_fine_vertex_lies_in_a_coarse_triangle_of_its_own_panel(shirt_meshes):
    coarse, fine = shirt_meshes
    ids, weights = pattern_map(coarse, fine)
    assert np.allclose(weights.sum(axis=1), 1.0)
    assert (coarse.panel_of_vertex[ids] == fine.panel_of_vertex[:, None]).all()
    for name, panel in coarse.panels.items():
        outline = Polygon(panel.vertices2d[np.concatenate([e[:-1] for e in panel.edge_vertices.values()])])
        start = fine.offsets[name]
        for k, p in enumerate(fine.panels[name].vertices2d):
            if outline.buffer(-1e-6).contains(Point(p)):  # inside the coarse mesh: held, not extrapolated
                assert weights[start + k].min() >= -1e-9, (name, k)
    outside = weights.min(axis=1) < -1e-9  # fine outline points on curves, beyond the coarse chords
    assert 0 < outside.sum() < 0.1 * len(outside)


def test_refine_carries_a_linear_field_exactly_and_a_drape_onto_its_surface(shirt_meshes):
    coarse, fine = shirt_meshes
    ids, weights = pattern_map(coarse, fine)
    lift = np.array([[0.3, -1.2, 0.5], [0.9, 0.1, -0.4]])
    assert np.allclose(refine(coarse.vertices2d @ lift + 0.7, ids, weights), fine.vertices2d @ lift + 0.7)
    bent = np.column_stack([coarse.vertices2d, np.sin(8 * coarse.vertices2d[:, 0])])
    carried = refine(bent, ids, weights)
    inside = weights.min(axis=1) >= 0
    corners = bent[ids[inside]]
    normal = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    assert np.abs(np.einsum("ij,ij->i", carried[inside] - corners[:, 0], normal)).max() < 1e-12


def test_a_drape_started_coarse_carries_on_and_ends_on_the_fine_meshes():
    result = dress("fig4", edge_length=0.03, max_steps=60, coarse_edge_length=0.05, metrics_every=10)
    coarse, fine = result.stages
    assert (coarse["edge_length"], fine["edge_length"]) == (0.05, 0.03)
    assert (coarse["damping"], fine["damping"]) == (4.0, SETTLE_DAMPING)  # cotton's, then the settling's
    # the fine meshes take over 15 steps after the seams are sewn (step 30), or once the coarse drape is static
    assert coarse["first_step"] == 0 and 40 <= coarse["last_step"] == fine["first_step"] <= 45
    assert fine["last_step"] == result.steps == 60 and result.seconds == pytest.approx(1.0)
    assert coarse["vertices"] < 0.5 * fine["vertices"]
    for name, x in result.positions.items():
        assert len(x) == len(garment_mesh("fig4", name, 0.03).vertices2d), name
    assert [f["step"] for f in result.frames] == [10, 20, 30, 40, 50, 60]
    assert not result.nan and result.penetrating_vertices_pct <= 1.0 and result.edges_through_body == 0
    assert result.seam_gap_p95_mm < 3.0
    assert result.extra["cloth_intersections"] == 0 and result.extra["layer_violation_pct"] <= 0.5


def test_a_fine_drape_without_a_coarse_start_settles_at_the_settling_damping():
    """From ``COARSE_SETTLE`` steps after the sewing (step 30) on."""
    for steps, damping in ((30 + COARSE_SETTLE, 4.0), (31 + COARSE_SETTLE, SETTLE_DAMPING)):
        stages = dress("skirt", edge_length=0.025, max_steps=steps, self_collision=False, coarse_edge_length=None).stages
        assert [(s["edge_length"], s["damping"]) for s in stages] == [(0.025, damping)]


def test_no_coarse_start_at_or_below_the_coarse_edge_length():
    assert [s["edge_length"] for s in dress("skirt", edge_length=0.06, max_steps=2, self_collision=False,
                                            coarse_edge_length=0.06).stages] == [0.06]
    assert [s["edge_length"] for s in dress("skirt", edge_length=0.06, max_steps=2, self_collision=False,
                                            coarse_edge_length=None).stages] == [0.06]
