"""Pictures: the numpy z-buffer rasteriser and contact sheets."""

import time

import numpy as np
from PIL import Image

from kb.garmentcode import load_garment_file
from kb.library import library_garments
from physics.body import load_body
from physics.hull import segment_hulls
from physics.placement import place_garment
from physics.render import BACKGROUND, BODY_COLOUR, HULL_COLOURS, contact_sheet, render_views
from physics.sdf import SDF


def _scene(shared_data):
    body = load_body(shared_data / "garmentcode" / "mean_all.obj")
    hulls = segment_hulls(body)
    placed = place_garment(load_garment_file(library_garments()["shirt"]), body, hulls, edge_length=0.01,
                           sdf=SDF.from_mesh(body.mesh, 0.01))
    colours = np.array([HULL_COLOURS[placed.hull[p]] for p in placed.mesh.panel_of_vertex])
    return [(body.vertices, body.faces, np.array(BODY_COLOUR)), (placed.positions, placed.mesh.faces, colours)]


def test_render_views_shows_body_and_cloth_colours(shared_data, tmp_path):
    scene = _scene(shared_data)
    assert len(scene[0][1]) > 40_000 and len(scene[1][1]) > 20_000
    start = time.perf_counter()
    path = render_views(scene, tmp_path / "views.png", title="shirt on mean_all")
    assert time.perf_counter() - start < 10.0
    image = np.asarray(Image.open(path).convert("RGB"))
    assert image.shape == (800, 1200, 3)
    drawn = np.any(image != BACKGROUND, axis=2)
    assert drawn.mean() > 0.05
    for third in np.split(drawn, 3, axis=1):  # each view shows the figure
        assert third.mean() > 0.03
    pixels = image.reshape(-1, 3).astype(float)
    for hull in ("torso", "leftArm", "rightArm", "neck"):
        rgb = np.array(HULL_COLOURS[hull], float)
        cos = pixels @ rgb / np.maximum(np.linalg.norm(pixels, axis=1) * np.linalg.norm(rgb), 1e-9)
        assert (cos > 0.999).sum() > 200, hull  # shaded versions of the hull's colour
    grey = (np.ptp(pixels, axis=1) < 3) & (pixels[:, 0] < 250)
    assert grey.sum() > 5000  # the grey body


def test_contact_sheet_tiles_captioned_pictures(tmp_path):
    triangle = (np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float), np.array([[0, 1, 2]]), np.array([200, 40, 40]))
    paths = [(f"view {k}", render_views([triangle], tmp_path / f"{k}.png", views=("front",), size=(200, 150)))
             for k in range(5)]
    sheet = Image.open(contact_sheet(paths, tmp_path / "sheet.png", columns=3))
    assert sheet.size == (600, 2 * (150 + 30))
    image = np.asarray(sheet.convert("RGB"))
    assert np.any(image[:30] != BACKGROUND)  # the first caption
    assert np.all(image[180:, 400:] == BACKGROUND)  # the sixth cell stays empty
