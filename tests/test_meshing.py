"""Pattern meshing on the shared GarmentCode files: quality, area, seam sample counts."""

import numpy as np
import pytest
from shapely.geometry import Polygon

from kb.garmentcode import load_garment_file
from physics.meshing import mesh_garment

H = 0.02
FILES = ["dress_pencil", "hoody_mean", "js_mean_all", "shirt_mean"]


@pytest.fixture(scope="module", params=FILES)
def meshed(request, shared_data):
    gf = load_garment_file(shared_data / "garmentcode" / f"{request.param}_specification.json")
    return gf, mesh_garment(gf, H)


def _angles(v, f):
    a, b, c = (v[f[:, k]] for k in range(3))

    def at(p, q, r):
        u, w = q - p, r - p
        cos = (u * w).sum(1) / np.linalg.norm(u, axis=1) / np.linalg.norm(w, axis=1)
        return np.degrees(np.arccos(np.clip(cos, -1, 1)))

    return np.stack([at(a, b, c), at(b, c, a), at(c, a, b)], axis=1)


def test_triangle_quality(meshed):
    gf, gm = meshed
    for name, pm in gm.panels.items():
        v, f = pm.vertices2d, pm.faces
        # outline edges shorter than h/2 are the file's own geometry: judge the triangles away from them
        short = [ids for ids in pm.edge_vertices.values()
                 if np.linalg.norm(np.diff(v[ids], axis=0), axis=1).min() < H / 2]
        near = np.isin(f, np.concatenate(short)).any(1) if short else np.zeros(len(f), bool)
        ok = f[~near]
        assert _angles(v, ok).min() >= 25.0, name
        e = np.linalg.norm(v[ok] - v[np.roll(ok, 1, axis=1)], axis=2)
        assert 0.49 * H <= e.min() and e.max() <= 1.6 * H, (name, e.min(), e.max())
        a, b, c = (v[f[:, k]] for k in range(3))
        cross = (b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0]
        assert (cross > 0).all(), f"{name}: faces not counter-clockwise"


def test_area_matches_outline(meshed):
    gf, gm = meshed
    for name, pm in gm.panels.items():
        v, f = pm.vertices2d, pm.faces
        a, b, c = (v[f[:, k]] for k in range(3))
        area = 0.5 * np.abs((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0]).sum()
        outline = Polygon(gf.panels[name].outline(0.001)).area
        assert area == pytest.approx(outline, rel=0.01), name


def test_seams_have_equal_samples_and_stay_close(meshed):
    gf, gm = meshed
    assert len(gm.vertices2d) == len(gm.panel_of_vertex)
    for st in gf.stitches:
        na = len(gm.panels[st.a[0]].edge_vertices[st.a[1]])
        nb = len(gm.panels[st.b[0]].edge_vertices[st.b[1]])
        assert na == nb, st
    assert len(gm.seam_pairs) == sum(len(gm.panels[s.a[0]].edge_vertices[s.a[1]]) for s in gf.stitches)
    # a seam's first and last pairs join the edges' corresponding ends in GarmentCode's placement
    world = np.zeros((len(gm.vertices2d), 3))
    for name, off in gm.offsets.items():
        n = len(gm.panels[name].vertices2d)
        world[off:off + n] = gf.panels[name].to_world(gm.vertices2d[off:off + n])
    d = np.linalg.norm(world[gm.seam_pairs[:, 0]] - world[gm.seam_pairs[:, 1]], axis=1)
    crossed = np.linalg.norm(world[gm.seam_pairs[:, 0]] - world[gm.seam_pairs[::-1, 1]], axis=1)
    assert np.median(d) < np.median(crossed)
